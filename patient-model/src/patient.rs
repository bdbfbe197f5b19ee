//! The patient as one FMU sees it: what it senses, what it sends to the muscles, and
//! how that evolves over a communication step.
//!
//! At a communication point `t` the master gives the sensed signals ([`Sensed`]); over
//! the step to `t + h` the patient stores them, lets its fatigue and effort evolve, and
//! computes the excitations it sends at `t + h` from what it had sensed by `t`. So the
//! outputs never depend on the inputs of the same instant (no direct feedthrough), and
//! the loop patient -> arm -> patient carries at least one step of delay, within the
//! physiological delays that [`crate::delay`] applies.

use std::sync::Arc;

use arm26::{Arm26Model, N_MUSCLES};

use crate::delay::{History, Sample};
use crate::fatigue::Compartments;
use crate::reflex::ReflexParams;
use crate::voluntary::{MuscleModel, VoluntaryParams};
use noise::SplitMix64;

/// Number of sensed signals: theta, theta_dot, theta_d, theta_d_dot, then the fibre
/// lengths and the fibre velocities of the six muscles.
pub const N_SENSED: usize = 4 + 2 * N_MUSCLES;

/// What the patient senses at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensed {
    /// Elbow angle (rad), proprioception.
    pub theta: f64,
    /// Elbow angular velocity (rad/s).
    pub theta_dot: f64,
    /// Desired angle (rad): the movement the patient is asked to make.
    pub theta_d: f64,
    /// Desired velocity (rad/s).
    pub theta_d_dot: f64,
    /// Fibre lengths l_M (m), muscle spindles.
    pub fiber_length: [f64; N_MUSCLES],
    /// Fibre velocities l_M' (m/s), lengthening positive.
    pub fiber_velocity: [f64; N_MUSCLES],
}

impl Sensed {
    fn to_array(self) -> [f64; N_SENSED] {
        let mut v = [0.0; N_SENSED];
        v[0] = self.theta;
        v[1] = self.theta_dot;
        v[2] = self.theta_d;
        v[3] = self.theta_d_dot;
        v[4..4 + N_MUSCLES].copy_from_slice(&self.fiber_length);
        v[4 + N_MUSCLES..].copy_from_slice(&self.fiber_velocity);
        v
    }

    /// The signals as the history stores them (tests).
    #[doc(hidden)]
    pub fn to_array_for_test(self) -> [f64; N_SENSED] {
        self.to_array()
    }

    fn from_array(v: &[f64; N_SENSED]) -> Self {
        Sensed {
            theta: v[0],
            theta_dot: v[1],
            theta_d: v[2],
            theta_d_dot: v[3],
            fiber_length: std::array::from_fn(|i| v[4 + i]),
            fiber_velocity: std::array::from_fn(|i| v[4 + N_MUSCLES + i]),
        }
    }

    /// Name and value of the first non-finite signal, if any.
    pub fn first_non_finite(&self) -> Option<(usize, f64)> {
        self.to_array()
            .into_iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
    }
}

/// Every parameter of the patient. A saved FMU state carries them in this field order
/// (`fmi2_slave::state_record`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatientParams {
    /// Voluntary control.
    pub voluntary: VoluntaryParams,
    /// Stretch reflex.
    pub reflex: ReflexParams,
    /// Transcortical delay of the voluntary feedback (s).
    pub feedback_delay: f64,
    /// Spinal delay of the stretch reflex (s).
    pub reflex_delay: f64,
    /// Cap of the voluntary excitation in [0, 1] (0 relaxed or paralysed, 1 healthy).
    pub voluntary_drive: f64,
    /// Co-contraction level in [0, 1].
    pub cocontraction: f64,
    /// Fatigue rate F (1/s) of the three-compartment model; 0 disables fatigue.
    pub fatigue_rate: f64,
    /// Recovery rate R (1/s).
    pub recovery_rate: f64,
    /// Effort adaptation rate (1/s); 0 keeps the effort at 1.
    pub slacking_rate: f64,
    /// Tracking error (rad) at which the adapted effort settles at 1.
    pub slacking_error: f64,
    /// How far ahead (s) the feedforward takes the desired motion, to make up for the
    /// muscles' activation lag.
    pub feedforward_lead: f64,
    /// Signal-dependent noise: standard deviation of the voluntary excitation as a
    /// fraction of it; 0 disables noise.
    pub noise: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

/// Why the patient model refused a value; the message names it.
#[derive(Debug, Clone, PartialEq)]
pub enum PatientError {
    /// A parameter outside its domain.
    Parameter(String),
    /// A restored state that is not physical.
    State(String),
    /// A step that cannot be taken: its size, or a sensed signal that is not finite.
    Step(String),
    /// The internal muscle model could not be built from arm26.
    MuscleModel(String),
}

impl std::fmt::Display for PatientError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PatientError::Parameter(m)
            | PatientError::State(m)
            | PatientError::Step(m)
            | PatientError::MuscleModel(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for PatientError {}

impl PatientParams {
    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), PatientError> {
        let v = &self.voluntary;
        let r = &self.reflex;
        let unit = |x: f64| (0.0..=1.0).contains(&x);
        let nonneg = |x: f64| x >= 0.0 && x.is_finite();
        let checks: [(&str, f64, bool, &str); 20] = [
            (
                "feedforward_lead",
                self.feedforward_lead,
                nonneg(self.feedforward_lead),
                ">= 0",
            ),
            (
                "feedback_delay",
                self.feedback_delay,
                nonneg(self.feedback_delay),
                ">= 0",
            ),
            (
                "reflex_delay",
                self.reflex_delay,
                nonneg(self.reflex_delay),
                ">= 0",
            ),
            (
                "voluntary_drive",
                self.voluntary_drive,
                unit(self.voluntary_drive),
                "in [0, 1]",
            ),
            (
                "cocontraction",
                self.cocontraction,
                unit(self.cocontraction),
                "in [0, 1]",
            ),
            ("spasticity", r.spasticity, unit(r.spasticity), "in [0, 1]"),
            (
                "fatigue_rate",
                self.fatigue_rate,
                nonneg(self.fatigue_rate),
                ">= 0",
            ),
            (
                "recovery_rate",
                self.recovery_rate,
                nonneg(self.recovery_rate),
                ">= 0",
            ),
            (
                "slacking_rate",
                self.slacking_rate,
                nonneg(self.slacking_rate),
                ">= 0",
            ),
            (
                "slacking_error",
                self.slacking_error,
                self.slacking_error > 0.0 && self.slacking_error.is_finite(),
                "> 0",
            ),
            ("noise", self.noise, nonneg(self.noise), ">= 0"),
            (
                "model_inertia",
                v.inertia,
                v.inertia > 0.0 && v.inertia.is_finite(),
                "> 0",
            ),
            (
                "model_gravity_torque",
                v.gravity_torque,
                nonneg(v.gravity_torque),
                ">= 0",
            ),
            (
                "feedback_stiffness",
                v.stiffness,
                nonneg(v.stiffness),
                ">= 0",
            ),
            ("feedback_damping", v.damping, nonneg(v.damping), ">= 0"),
            (
                "reflex_threshold",
                r.threshold_healthy,
                r.threshold_healthy.is_finite(),
                "finite",
            ),
            (
                "spastic_threshold",
                r.threshold_spastic,
                r.threshold_spastic.is_finite(),
                "finite",
            ),
            (
                "reflex_gain",
                r.gain_healthy,
                nonneg(r.gain_healthy),
                ">= 0",
            ),
            (
                "spastic_gain",
                r.gain_spastic,
                nonneg(r.gain_spastic),
                ">= 0",
            ),
            (
                "reflex_velocity_gain",
                r.velocity_gain,
                nonneg(r.velocity_gain),
                ">= 0",
            ),
        ];
        match checks.iter().find(|c| !c.2) {
            Some((name, value, _, want)) => Err(PatientError::Parameter(format!(
                "{name} = {value} must be {want}"
            ))),
            None => Ok(()),
        }
    }
}

/// What the patient sends at a communication point, and what explains it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// Excitation of each muscle in [0, 1]: voluntary plus reflex.
    pub excitation: [f64; N_MUSCLES],
    /// The reflex part of each excitation.
    pub reflex_excitation: [f64; N_MUSCLES],
    /// The voluntary part of each excitation (after the drive and fatigue caps and the
    /// noise): the fatigue model's target load.
    pub voluntary_excitation: [f64; N_MUSCLES],
    /// The torque the patient means to produce (N m), effort included, positive flexes.
    pub voluntary_torque: f64,
    /// The current voluntary effort level in [0, 1].
    pub effort: f64,
}

/// Everything that evolves (the FMU state).
#[derive(Debug, Clone, PartialEq)]
pub struct PatientState {
    /// Time of the current outputs (s).
    pub time: f64,
    /// The sensed signals up to the newest communication point.
    pub history: History<N_SENSED>,
    /// Fatigue compartments per muscle.
    pub fatigue: [Compartments; N_MUSCLES],
    /// Effort level in [0, 1].
    pub effort: f64,
    /// The noise generator.
    pub rng: SplitMix64,
    /// The standard normal deviates of the current outputs, per muscle.
    pub noise_draw: [f64; N_MUSCLES],
    /// The excitations sent before the current ones: the activation estimate of the
    /// force-velocity relation in the muscles' capacity.
    pub previous_excitation: [f64; N_MUSCLES],
}

/// The patient: parameters, internal model, state and its current outputs.
#[derive(Debug, Clone)]
pub struct Patient {
    params: PatientParams,
    muscles: Arc<MuscleModel>,
    state: PatientState,
    outputs: Outputs,
}

impl Patient {
    /// The patient at time `t0` having sensed `first` forever before (at rest in the
    /// start posture), rested and at full effort.
    pub fn new(
        params: PatientParams,
        muscles: Arc<MuscleModel>,
        t0: f64,
        first: &Sensed,
    ) -> Result<Self, PatientError> {
        params.validate()?;
        let span = params.feedback_delay.max(params.reflex_delay);
        let state = PatientState {
            time: t0,
            history: History::new(
                Sample {
                    time: t0,
                    values: first.to_array(),
                },
                span,
            ),
            fatigue: [Compartments::default(); N_MUSCLES],
            effort: 1.0,
            rng: SplitMix64::new(params.seed),
            noise_draw: [0.0; N_MUSCLES],
            previous_excitation: [0.0; N_MUSCLES],
        };
        Self::restore(params, muscles, state)
    }

    /// The patient with a saved state; the outputs are recomputed from it (the same
    /// numbers as before saving).
    pub fn restore(
        params: PatientParams,
        muscles: Arc<MuscleModel>,
        state: PatientState,
    ) -> Result<Self, PatientError> {
        params.validate()?;
        if !(0.0..=1.0).contains(&state.effort) || !state.fatigue.iter().all(|c| c.is_valid()) {
            return Err(PatientError::State(
                "patient state: effort or fatigue fractions out of [0, 1]".into(),
            ));
        }
        let mut p = Patient {
            params,
            muscles,
            state,
            outputs: Outputs::default(),
        };
        p.outputs = p.compute_outputs();
        Ok(p)
    }

    /// The parameters.
    pub fn params(&self) -> &PatientParams {
        &self.params
    }

    /// The state.
    pub fn state(&self) -> &PatientState {
        &self.state
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// Advances from `t` (the current time) to `t + h` having sensed `sensed` at `t`.
    pub fn step(&mut self, t: f64, h: f64, sensed: &Sensed) -> Result<(), PatientError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(PatientError::Step(format!(
                "step {h} must be positive and finite"
            )));
        }
        if let Some((i, v)) = sensed.first_non_finite() {
            return Err(PatientError::Step(format!(
                "sensed signal {i} = {v} is not finite"
            )));
        }
        let p = self.params;
        self.state.history.push(Sample {
            time: t,
            values: sensed.to_array(),
        });
        // Fatigue under the voluntary excitation sent over the step (held).
        for (m, c) in self.state.fatigue.iter_mut().enumerate() {
            c.advance(
                h,
                self.outputs.voluntary_excitation[m],
                p.fatigue_rate,
                p.recovery_rate,
            );
        }
        // Effort adaptation (Emken et al. 2007 in continuous time): E' = a (|e| / e_0 - E),
        // solved exactly over the step with the delayed error held.
        if p.slacking_rate > 0.0 {
            let fb = Sensed::from_array(&self.state.history.at(t - p.feedback_delay));
            let target = ((fb.theta_d - fb.theta).abs() / p.slacking_error).min(1.0);
            let decay = (-p.slacking_rate * h).exp();
            self.state.effort = (target + (self.state.effort - target) * decay).clamp(0.0, 1.0);
        }
        if p.noise > 0.0 {
            for d in &mut self.state.noise_draw {
                *d = self.state.rng.normal();
            }
        }
        self.state.previous_excitation = self.outputs.excitation;
        self.state.time = t + h;
        self.outputs = self.compute_outputs();
        Ok(())
    }

    /// The outputs at the state's time from what was sensed by then.
    fn compute_outputs(&self) -> Outputs {
        let p = &self.params;
        let s = &self.state;
        let now = s.time;
        let newest = s.history.newest();
        let latest = Sensed::from_array(&newest.values);
        // Feedforward: the desired motion at `now`, extrapolated from the newest sample,
        // its acceleration from the last two.
        let lead = now - newest.time;
        let accel = match s.history.previous() {
            Some(prev) => (newest.values[3] - prev.values[3]) / (newest.time - prev.time),
            None => 0.0,
        };
        let lead = lead + p.feedforward_lead;
        let theta_d = latest.theta_d + lead * latest.theta_d_dot;
        let fb = Sensed::from_array(&s.history.at(now - p.feedback_delay));
        let torque = s.effort * p.voluntary.torque(theta_d, accel, &fb);
        // Distributed over the muscles by what they can give now.
        let demand = self.muscles.distribute(
            torque,
            p.cocontraction,
            latest.theta,
            &latest.fiber_length,
            &latest.fiber_velocity,
            &s.previous_excitation,
        );
        let mut out = Outputs {
            voluntary_torque: torque,
            effort: s.effort,
            ..Outputs::default()
        };
        let rx = Sensed::from_array(&s.history.at(now - p.reflex_delay));
        #[allow(clippy::needless_range_loop)] // five arrays indexed by muscle
        for m in 0..N_MUSCLES {
            let cap = p.voluntary_drive * s.fatigue[m].capacity();
            let mut u = demand[m].min(cap);
            if p.noise > 0.0 {
                u = (u * (1.0 + p.noise * s.noise_draw[m])).clamp(0.0, 1.0);
            }
            let (stretch, rate) = self
                .muscles
                .stretch(m, rx.fiber_length[m], rx.fiber_velocity[m]);
            let r = p.reflex.excitation(stretch, rate);
            out.voluntary_excitation[m] = u;
            out.reflex_excitation[m] = r;
            out.excitation[m] = (u + r).clamp(0.0, 1.0);
        }
        out
    }
}

/// The internal model of the own muscles, built once from arm26.
pub fn build_muscle_model() -> Result<MuscleModel, PatientError> {
    let arm = Arm26Model::from_osim_str(arm26::ARM26_OSIM)
        .map_err(|e| PatientError::MuscleModel(e.to_string()))?;
    Ok(MuscleModel::new(arm))
}
