//! The patient's FMI 2.0 model: its variable table (one source of truth for the FMU's
//! interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`]. The
//! `fmu-patient` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! The outputs at a communication point are computed during the step that ends there,
//! from what was sensed up to its start: they depend on no input of the same instant
//! (`dependencies=""`), so a master places the patient before the arm and the loop
//! patient -> arm -> patient is no algebraic loop. In initialization mode the outputs
//! are those of a patient at rest in the start posture that has sensed the current angle
//! and desired motion forever (its spindle inputs are read from the first step on).

use std::sync::Arc;

use arm26::{MUSCLES, N_MUSCLES};
use fmi2_slave::{
    Context, DefaultExperiment, Field, Mode, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

use crate::delay::{History, Sample};
use crate::fatigue::Compartments;
use crate::patient::{
    build_muscle_model, Outputs, Patient, PatientParams, PatientState, Sensed, N_SENSED,
};
use crate::reflex::ReflexParams;
use crate::voluntary::{MuscleModel, VoluntaryParams};
use noise::SplitMix64;

/// Transcortical (voluntary, proprioceptive) feedback delay, s: about 100 ms
/// (Franklin and Wolpert 2011, Neuron 72:425, "Computational mechanisms of
/// sensorimotor control": proprioceptive feedback delays of about 100 ms).
pub const FEEDBACK_DELAY: f64 = 0.1;
/// Spinal stretch-reflex delay, s: the short-latency (M1) response of the elbow
/// flexors to stretch, 20-30 ms (Matthews 1991, Trends Neurosci 14:87; Lee and Tatton
/// 1975, Can J Neurol Sci 2:285).
pub const REFLEX_DELAY: f64 = 0.025;
/// Recovery rate R of the elbow in the three-compartment model, 1/s (Frey-Law, Looft,
/// Heitsman 2012, J Biomech 45:1803, elbow parameters; the elbow's fatigue rate there is
/// F = 0.00912 1/s, used by the presets; the default `fatigue_rate` is 0, off).
pub const RECOVERY_RATE: f64 = 0.00094;
/// Fatigue rate F of the elbow, 1/s (Frey-Law, Looft, Heitsman 2012): the presets' value.
pub const ELBOW_FATIGUE_RATE: f64 = 0.00912;
/// Internal model inertia, kg m^2: arm26's forearm about the elbow (0.0706 in the
/// `.osim` file; the README's identification recovers 0.07062).
pub const MODEL_INERTIA: f64 = 0.0706;
/// Internal model gravity torque at the horizontal, N m: arm26's forearm (2.727).
pub const MODEL_GRAVITY_TORQUE: f64 = 2.727;

/// The model's equations and the sources of its defaults, for the FMU's
/// `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>The patient's motor control of the elbow: what a human sends to the six arm26 muscles (TRIlong, TRIlat,
TRImed, BIClong, BICshort, BRA) given the movement asked of them (<code>theta_d</code>, <code>theta_d_dot</code>) and
what proprioception and the muscle spindles report (<code>theta</code>, <code>theta_dot</code>,
<code>fiber_length.&lt;m&gt;</code>, <code>fiber_velocity.&lt;m&gt;</code>, to be connected from the arm FMU's outputs of the
same names). Its outputs <code>excitation.&lt;m&gt;</code> drive the arm FMU's inputs of the same names.</p>
<h3>Voluntary control</h3>
<pre>tau_v = E [ I_m theta_d'' + G_m sin(theta_d) + K_p (theta_d - theta)(t - D_fb) + K_d (theta_d' - theta')(t - D_fb) ]
c_m   = |r_m(theta)| F_iso,m f_L(l_M,m / l_o,m) f_V(l_M,m' / ((0.25 + 0.75 a_m) v_max l_o,m))   (what muscle m can give: moment arm x force)
tau_p = sum_m r_m(theta) F_iso,m f_PE(l_M,m / l_o,m)                     (the muscles' passive torque)
C_f, C_e = sums of c_m over flexors (r_m &gt; 0) and extensors (r_m &lt; 0),   tau_cc = cocontraction min(C_f, C_e)
u_v,m = min( (max(+-(tau_v - tau_p), 0) + tau_cc) / C_group,  voluntary_drive (1 - M_F,m) ) (1 + noise xi_m)</pre>
<p>f_L, f_PE and f_V are Thelen's (2003) active and passive force-length and force-velocity curves with arm26's
parameters (f_V solved for the force: Hill's hyperbola (1 + x)/(1 - x/A_f) when shortening,
(1 + x k F_len)/(1 + x k), k = (2 + 2/A_f)/(F_len - 1), when lengthening); a_m is the excitation sent before, theta,
l_M, l_M' the newest sensed values.</p>
<p>An internal model of the own arm (I_m = <code>model_inertia</code>, G_m = <code>model_gravity_torque</code>: arm26's forearm,
0.0706 kg m^2 and 2.727 N m in reference/arm26.osim) gives the feedforward of the desired motion; theta_d is
extrapolated by one communication step from the last sample, plus <code>feedforward_lead</code> (s, default 0: a
lead that makes up for the muscles' activation lag, chosen per subject, not measured), theta_d'' is the difference of
the last two samples of theta_d_dot. Feedback of the angle and velocity errors as sensed <code>feedback_delay</code> earlier (default 0.1 s:
transcortical / proprioceptive feedback delays of about 100 ms, Franklin and Wolpert 2011, Neuron 72:425), with gains
<code>feedback_stiffness</code>, <code>feedback_damping</code> (defaults chosen for a stable loop with that delay on
arm26's forearm: the largest gains found stable in the closed loop with arm26 at 1 ms, K_p = 3 N m/rad, K_d = 0.5 N m s/rad; K_p = 5 oscillates).
r_m, F_iso, l_o, gamma are arm26's (the patient's internal model of its muscles is built from the same
<code>.osim</code> file; it does not know of <code>strength.&lt;m&gt;</code> or <code>hand_load_mass</code> set in the arm:
the feedback absorbs what it misses). Every muscle of a group gets the same excitation, so each contributes in
proportion to its capacity; the co-contraction adds equal and opposite torques (default <code>cocontraction</code> 0:
no co-contraction, a value to set per subject). <code>voluntary_drive</code> in [0, 1] caps the voluntary excitation
(weakness: 0 is a relaxed or paralysed arm).</p>
<h3>Stretch reflex (Feldman's lambda model)</h3>
<pre>p_m = (l_M,m / l_o,m - l_min,m) / (l_max,m - l_min,m),   p_m' = (l_M,m' / l_o,m) / (l_max,m - l_min,m)   (sensed reflex_delay earlier)
u_r,m = min(1, k [p_m + mu p_m' - rho]^+),   rho = rho_h + s (rho_s - rho_h),   k = k_h + s (k_s - k_h)</pre>
<p>s = <code>spasticity</code> in [0, 1] (default 0, healthy) moves the threshold and gain from the healthy values to
the spastic ones.</p>
<p>The form is Feldman's lambda model (Feldman 1986, J Mot Behav 18:17), whose dynamic threshold lambda* = lambda - mu v
falls with the stretch velocity; in spasticity the tonic stretch reflex threshold moves inside the joint's range
(Levin and Feldman 1994, Brain Res 657:23; Calota, Feldman, Levin 2008, Clin Neurophysiol 119:2329), while in healthy
subjects at rest it lies beyond it. l_min, l_max bound each fibre's length over the elbow's nominal range
(0..2.269 rad, rigid tendon at slack length), so p is the stretch as a fraction of the muscle's range.
<code>reflex_delay</code> default 0.025 s: the short-latency (spinal, M1) stretch response of the elbow muscles,
20-30 ms (Matthews 1991, Trends Neurosci 14:87). The thresholds and gains are chosen, not measured: rho_h =
<code>reflex_threshold</code> 1.5 (beyond the range with room for mu p' at 4 rad/s, so a healthy subject shows no
reflex in the stretch test), rho_s = <code>spastic_threshold</code> 0.4 (a catch within the range),
k_h = <code>reflex_gain</code> 1, k_s = <code>spastic_gain</code> 4, mu = <code>reflex_velocity_gain</code> 0.1 s.
The excitation sent is min(1, u_v + u_r).</p>
<h3>Fatigue (Xia and Frey Law 2008, J Biomech 41:3046)</h3>
<pre>M_A' = C - F M_A,   M_R' = -C + R M_F,   M_F' = F M_A - R M_F,   TL = u_v,m
C = L_D (TL - M_A) if M_A &lt; TL and M_R &gt; TL - M_A;  L_D M_R if M_A &lt; TL and M_R &lt;= TL - M_A;  L_R (TL - M_A) if M_A &gt;= TL</pre>
<p>One model per muscle, the target load being its voluntary excitation; the fatigued fraction M_F caps what can
still be recruited (1 - M_F above). L_D = L_R = 10 1/s (Xia and Frey Law 2008). F = <code>fatigue_rate</code>
(default 0: off; the elbow's F = 0.00912 1/s of Frey-Law, Looft, Heitsman 2012, J Biomech 45:1803, for a tiring
subject), R = <code>recovery_rate</code> (default 0.00094 1/s, the elbow's R there). Explicit Euler in substeps of
at most 1 ms.</p>
<h3>Effort adaptation, "slacking" (Emken, Benitez, Sideris, Bobrow, Reinkensmeyer 2007, J Neurophysiol 97:3997)</h3>
<pre>E' = a ( min(1, |theta_d - theta|(t - D_fb) / e_0) - E ),   E(t0) = 1</pre>
<p>Emken et al. model motor adaptation as the error-based update with a forgetting factor u_{i+1} = f u_i + g e_i
(greedy minimization of error and effort); this is its continuous-time form with the forgetting rate a =
<code>slacking_rate</code> ((1 - f) per trial time) and e_0 = <code>slacking_error</code> = (1 - f)/g: the error at
which effort stays full. Under a robot that removes the error, the effort decays (Reinkensmeyer et al. 2009,
"slacking"). Default a = 0 (off); e_0 = 0.05 rad is chosen. Solved exactly over a step with the error held.
<code>effort</code> = E multiplies the voluntary torque.</p>
<h3>Signal-dependent noise (Harris and Wolpert 1998, Nature 394:780)</h3>
<p>The voluntary excitation is multiplied by 1 + <code>noise</code> xi_m, xi_m standard normal, drawn anew at every
communication step (noise whose standard deviation grows with the motor command). Default 0 (off). The generator is
SplitMix64 (Steele, Lea, Flood 2014) seeded by <code>seed</code>, Box-Muller for the normal deviates, so a seed gives
the same run bit for bit on every machine.</p>
<h3>Delays and state</h3>
<p>The sensed signals of every communication point are kept with their times as long as the longer delay needs them.
A delayed value is the stored sample at exactly t - D when there is one (within 1e-9 s), so a delay that is a whole
number of communication steps is exact; otherwise it is interpolated linearly between the two samples around it, and
a delay shorter than the communication step acts as one step. Before the start time the history is the start
sample, in which the patient is at rest in the start posture: the spindles report the fibre lengths of the internal
model at theta (rigid tendons) and no velocity; the inputs at the start time replace it at the first step. The outputs at t + h come from the samples up to t (no direct feedthrough). Everything that evolves (the
history, the fatigue compartments, the effort, the generator and its last draws) is the FMU state:
fmi2GetFMUstate / fmi2SetFMUstate / serialization continue bit for bit.</p>
"#;

fmi2_slave::variables! {
    /// Variables of the patient FMU.
    pub struct PatientVars {
        theta: f64 {
            vr: 0, name: "theta", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Elbow angle (proprioception; from the arm)",
        },
        theta_dot: f64 {
            vr: 1, name: "theta_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Elbow angular velocity (proprioception; from the arm)",
        },
        theta_d: f64 {
            vr: 2, name: "theta_d", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Desired elbow angle: the movement the patient is asked to make (from the controller)",
        },
        theta_d_dot: f64 {
            vr: 3, name: "theta_d_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Desired elbow angular velocity (from the controller)",
        },
        fiber_length: [f64; N_MUSCLES] {
            vr: 10, name: "fiber_length", keys: &MUSCLES, causality: Input, variability: Continuous,
            start: [0.0; N_MUSCLES],
            unit: "m",
            description: "Fibre length l_M of {key} (muscle spindle; from the arm FMU's output of the same name)",
        },
        fiber_velocity: [f64; N_MUSCLES] {
            vr: 20, name: "fiber_velocity", keys: &MUSCLES, causality: Input, variability: Continuous,
            start: [0.0; N_MUSCLES],
            unit: "m/s",
            description: "Fibre velocity l_M' of {key}, lengthening positive (muscle spindle; from the arm FMU's output of the same name)",
        },
        excitation: [f64; N_MUSCLES] {
            vr: 30, name: "excitation", keys: &MUSCLES, causality: Output, variability: Continuous,
            description: "Excitation u of {key} in [0, 1] sent to the arm: voluntary plus reflex",
            depends_on: [],
        },
        reflex_excitation: [f64; N_MUSCLES] {
            vr: 40, name: "reflex_excitation", keys: &MUSCLES, causality: Output, variability: Continuous,
            description: "Stretch-reflex part of the excitation of {key}",
            depends_on: [],
        },
        voluntary_torque: f64 {
            vr: 50, name: "voluntary_torque", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Torque the patient means to produce (effort included, before the drive and fatigue caps), positive flexes",
            depends_on: [],
        },
        effort: f64 {
            vr: 51, name: "effort", causality: Output, variability: Continuous,
            description: "Current voluntary effort level E in [0, 1] (1 unless slacking_rate > 0)",
            depends_on: [],
        },
        feedback_delay: f64 {
            vr: 60, name: "feedback_delay", causality: Parameter, variability: Fixed,
            start: FEEDBACK_DELAY, unit: "s",
            description: "Transcortical delay of the voluntary angle and velocity feedback (Franklin and Wolpert 2011: about 100 ms)",
        },
        reflex_delay: f64 {
            vr: 61, name: "reflex_delay", causality: Parameter, variability: Fixed,
            start: REFLEX_DELAY, unit: "s",
            description: "Spinal delay of the stretch reflex (short-latency response, 20-30 ms, Matthews 1991)",
        },
        voluntary_drive: f64 {
            vr: 62, name: "voluntary_drive", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Cap of the voluntary excitation in [0, 1]: 0 relaxed or paralysed, 1 healthy",
        },
        cocontraction: f64 {
            vr: 63, name: "cocontraction", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Co-contraction level in [0, 1]: equal and opposite torque of both groups as a fraction of the weaker group's capacity",
        },
        spasticity: f64 {
            vr: 64, name: "spasticity", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Spasticity in [0, 1]: lowers the stretch-reflex threshold and raises its gain",
        },
        fatigue_rate: f64 {
            vr: 65, name: "fatigue_rate", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "1/s",
            description: "Fatigue rate F of the three-compartment model (Xia and Frey Law 2008); 0 disables fatigue (elbow: 0.00912, Frey-Law et al. 2012)",
        },
        recovery_rate: f64 {
            vr: 66, name: "recovery_rate", causality: Parameter, variability: Fixed,
            start: RECOVERY_RATE, unit: "1/s",
            description: "Recovery rate R of the three-compartment model (elbow, Frey-Law et al. 2012)",
        },
        slacking_rate: f64 {
            vr: 67, name: "slacking_rate", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "1/s",
            description: "Forgetting rate of the error-based effort adaptation (Emken et al. 2007); 0 keeps the effort at 1",
        },
        slacking_error: f64 {
            vr: 68, name: "slacking_error", causality: Parameter, variability: Fixed,
            start: 0.05, unit: "rad",
            description: "Tracking error at which the adapted effort settles at 1 (chosen)",
        },
        noise: f64 {
            vr: 69, name: "noise", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Signal-dependent motor noise: standard deviation of the voluntary excitation as a fraction of it (Harris and Wolpert 1998); 0 disables it",
        },
        seed: i32 {
            vr: 70, name: "seed", causality: Parameter, variability: Fixed,
            start: 1,
            description: "Seed of the noise generator (SplitMix64): the same seed gives the same run bit for bit",
        },
        model_inertia: f64 {
            vr: 71, name: "model_inertia", causality: Parameter, variability: Fixed,
            start: MODEL_INERTIA, unit: "kg.m2",
            description: "Internal model: forearm inertia about the elbow (arm26: 0.0706)",
        },
        model_gravity_torque: f64 {
            vr: 72, name: "model_gravity_torque", causality: Parameter, variability: Fixed,
            start: MODEL_GRAVITY_TORQUE, unit: "N.m",
            description: "Internal model: gravity torque of the forearm at the horizontal (arm26: 2.727)",
        },
        feedback_stiffness: f64 {
            vr: 73, name: "feedback_stiffness", causality: Parameter, variability: Fixed,
            start: 3.0, unit: "N.m/rad",
            description: "Gain K_p on the delayed angle error (chosen for a stable loop with feedback_delay)",
        },
        feedback_damping: f64 {
            vr: 74, name: "feedback_damping", causality: Parameter, variability: Fixed,
            start: 0.5, unit: "N.m.s/rad",
            description: "Gain K_d on the delayed velocity error (chosen for a stable loop with feedback_delay)",
        },
        reflex_threshold: f64 {
            vr: 75, name: "reflex_threshold", causality: Parameter, variability: Fixed,
            start: 1.5,
            description: "Stretch-reflex threshold rho_h of a healthy subject, as a fraction of each fibre's length range (beyond the range: no reflex)",
        },
        spastic_threshold: f64 {
            vr: 76, name: "spastic_threshold", causality: Parameter, variability: Fixed,
            start: 0.4,
            description: "Stretch-reflex threshold rho_s at spasticity 1 (inside the range)",
        },
        reflex_gain: f64 {
            vr: 77, name: "reflex_gain", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Stretch-reflex gain k_h of a healthy subject (excitation per unit of stretch beyond the threshold)",
        },
        spastic_gain: f64 {
            vr: 78, name: "spastic_gain", causality: Parameter, variability: Fixed,
            start: 4.0,
            description: "Stretch-reflex gain k_s at spasticity 1",
        },
        reflex_velocity_gain: f64 {
            vr: 79, name: "reflex_velocity_gain", causality: Parameter, variability: Fixed,
            start: 0.1, unit: "s",
            description: "Velocity sensitivity mu of the dynamic threshold (lambda model: lambda* = lambda - mu v)",
        },
        feedforward_lead: f64 {
            vr: 80, name: "feedforward_lead", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "s",
            description: "How far ahead the feedforward takes the desired motion, to make up for the muscles' activation lag (chosen)",
        },
    }
}

impl PatientVars {
    /// The patient's parameters these variables hold.
    pub fn params(&self) -> PatientParams {
        PatientParams {
            voluntary: VoluntaryParams {
                inertia: self.model_inertia,
                gravity_torque: self.model_gravity_torque,
                stiffness: self.feedback_stiffness,
                damping: self.feedback_damping,
            },
            reflex: ReflexParams {
                threshold_healthy: self.reflex_threshold,
                threshold_spastic: self.spastic_threshold,
                gain_healthy: self.reflex_gain,
                gain_spastic: self.spastic_gain,
                velocity_gain: self.reflex_velocity_gain,
                spasticity: self.spasticity,
            },
            feedback_delay: self.feedback_delay,
            reflex_delay: self.reflex_delay,
            voluntary_drive: self.voluntary_drive,
            cocontraction: self.cocontraction,
            fatigue_rate: self.fatigue_rate,
            recovery_rate: self.recovery_rate,
            slacking_rate: self.slacking_rate,
            slacking_error: self.slacking_error,
            noise: self.noise,
            feedforward_lead: self.feedforward_lead,
            // Every i32 is a seed: its two's-complement bits.
            seed: self.seed as u32 as u64,
        }
    }

    /// The sensed inputs.
    pub fn sensed(&self) -> Sensed {
        Sensed {
            theta: self.theta,
            theta_dot: self.theta_dot,
            theta_d: self.theta_d,
            theta_d_dot: self.theta_d_dot,
            fiber_length: self.fiber_length,
            fiber_velocity: self.fiber_velocity,
        }
    }

    /// Sets the sensed inputs (tests, other hosts).
    pub fn set_sensed(&mut self, s: &Sensed) {
        self.theta = s.theta;
        self.theta_dot = s.theta_dot;
        self.theta_d = s.theta_d;
        self.theta_d_dot = s.theta_d_dot;
        self.fiber_length = s.fiber_length;
        self.fiber_velocity = s.fiber_velocity;
    }

    fn set_outputs(&mut self, o: &Outputs) {
        self.excitation = o.excitation;
        self.reflex_excitation = o.reflex_excitation;
        self.voluntary_torque = o.voluntary_torque;
        self.effort = o.effort;
    }
}

/// The patient FMU's model: the internal model of the muscles (built once per
/// instance, when first needed) and the patient once initialized.
#[derive(Debug, Clone)]
pub struct PatientFmu {
    muscles: Option<Arc<MuscleModel>>,
    patient: Option<Patient>,
}

fn invalid(message: String) -> ModelError {
    ModelError::error(format!("patient parameters refused: {message}"))
}

impl PatientFmu {
    fn muscles(&mut self) -> Result<Arc<MuscleModel>, ModelError> {
        if self.muscles.is_none() {
            let m = build_muscle_model().map_err(|e| {
                ModelError::error(format!("patient: cannot build the muscle model: {e}"))
            })?;
            self.muscles = Some(Arc::new(m));
        }
        Ok(self.muscles.clone().expect("just built"))
    }

    fn fresh(&mut self, vars: &PatientVars, ctx: &Context<'_>) -> Result<Patient, ModelError> {
        let muscles = self.muscles()?;
        let mut sensed = vars.sensed();
        // At the start the patient is at rest in the start posture: its spindles report
        // what its internal model gives at theta (rigid tendons, no velocity). So the
        // start outputs depend on theta and theta_d alone, and a master's fixed point of
        // initialization through the arm converges at once (the arm's start fibre
        // velocities are round-off around 0). The first step stores the inputs at t0.
        sensed.fiber_length = muscles.rest_fiber_length(sensed.theta);
        sensed.fiber_velocity = [0.0; N_MUSCLES];
        if let Some((i, v)) = sensed.first_non_finite() {
            return Err(invalid(format!("sensed input {i} = {v} is not finite")));
        }
        Patient::new(vars.params(), muscles, ctx.time(), &sensed).map_err(invalid)
    }

    /// The patient once initialized (tests, diagnostics).
    pub fn patient(&self) -> Option<&Patient> {
        self.patient.as_ref()
    }
}

/// Tag written before a saved patient, so that a record of another FMU is refused.
const STATE_TAG: u32 = 0x5041_5431; // "PAT1"

/// Largest communication step the patient FMU takes, s (a longer one is refused with
/// fmi2Error naming it). The delays are exact for any step that divides them, and a
/// step longer than both delays holds the sensed values of its start; 10 s is the
/// maximum of the arm and controller FMUs too, far beyond any step that resolves a
/// reflex (tens of ms).
pub const MAX_STEP: f64 = 10.0;

/// The values of a restored state that have a physical range, checked with their name
/// before the state is used (a state with a right checksum may still be corrupt).
pub const STATE_FIELDS: StateFields = StateFields {
    effort: Field::new("effort", 0.0, 1.0),
    compartment: Field::new("fatigue compartment", 0.0, 1.0),
    excitation: Field::new("previous excitation", 0.0, 1.0),
    time: Field::new("time", -1e12, 1e12),
    sensed: Field::new("sensed history value", -1e6, 1e6),
};

/// The ranges of [`STATE_FIELDS`].
pub struct StateFields {
    /// Voluntary effort level.
    pub effort: Field,
    /// Each of the active, fatigued and resting fractions of a muscle's motor units.
    pub compartment: Field,
    /// The excitations sent before the current ones.
    pub excitation: Field,
    /// Times (of the outputs and of the history samples).
    pub time: Field,
    /// Sensed angles, velocities, fibre lengths and velocities in the delay history.
    pub sensed: Field,
}

impl Model for PatientFmu {
    const MAX_STEP: f64 = MAX_STEP;

    type Variables = PatientVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim patient",
            model_identifier: "patient",
            description: "The human's motor control of the elbow: excitations of the six arm26 \
                          muscles from an internal model, delayed feedback and the stretch \
                          reflex, with weakness, spasticity, fatigue, effort adaptation and \
                          motor noise",
            author: Some("exo-cosim contributors"),
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 20.0,
                step_size: 1e-3,
                tolerance: None,
            },
        }
    }

    fn new(_vars: &PatientVars) -> Self {
        PatientFmu {
            muscles: None,
            patient: None,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        let p = self.fresh(vars, ctx)?;
        vars.set_outputs(p.outputs());
        self.patient = Some(p);
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        match (&self.patient, ctx.mode()) {
            (Some(p), Mode::Step | Mode::Terminated) => vars.set_outputs(p.outputs()),
            // Before initialization is over: a patient that sensed the current inputs
            // forever, with the current parameters.
            _ => {
                let p = self.fresh(vars, ctx)?;
                vars.set_outputs(p.outputs());
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let t = ctx.time();
        let p = self
            .patient
            .as_mut()
            .ok_or_else(|| ModelError::error("patient: do_step before initialization"))?;
        p.step(t, step, &vars.sensed())
            .map_err(|e| ModelError::error(format!("patient: step from t = {t}: {e}")))?;
        vars.set_outputs(p.outputs());
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.u32(STATE_TAG);
        let Some(p) = &self.patient else {
            out.bool(false);
            return;
        };
        out.bool(true);
        let s = p.state();
        let q = p.params();
        // The parameters the state was made with (a master may change start values
        // between saving and restoring; the state carries its own).
        fmi2_slave::state_record::save(out, q);
        out.f64(s.time);
        out.f64(s.effort);
        out.u64(s.rng.state);
        out.f64s(&s.noise_draw);
        out.f64s(&s.previous_excitation);
        fmi2_slave::state_record::save(out, &s.fatigue);
        out.u32(s.history.samples().count() as u32);
        for sample in s.history.samples() {
            out.f64(sample.time);
            out.f64s(&sample.values);
        }
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        if input.u32()? != STATE_TAG {
            return Err(StateError("not a patient FMU state".into()));
        }
        if !input.bool()? {
            self.patient = None;
            return Ok(());
        }
        let params: PatientParams = fmi2_slave::state_record::restore(input)
            .map_err(|e| StateError(format!("patient parameters: {e}")))?;
        let time = input.f64()?;
        let effort = input.f64()?;
        let rng = SplitMix64 {
            state: input.u64()?,
        };
        let noise_draw: [f64; N_MUSCLES] = input.f64_array()?;
        let previous_excitation: [f64; N_MUSCLES] = input.f64_array()?;
        let fatigue: [Compartments; N_MUSCLES] = fmi2_slave::state_record::restore(input)
            .map_err(|e| StateError(format!("patient fatigue: {e}")))?;
        let n = input.u32()? as usize;
        // Each sample takes 8 (1 + N_SENSED) bytes: refuse a count the data cannot hold
        // before allocating for it.
        if n == 0 || n > input.remaining() / (8 * (1 + N_SENSED)) {
            return Err(StateError(format!("patient state: bad history length {n}")));
        }
        let mut samples = Vec::with_capacity(n);
        for _ in 0..n {
            let time = input.f64()?;
            let values: [f64; N_SENSED] = input.f64_array()?;
            samples.push(Sample { time, values });
        }
        let f = &STATE_FIELDS;
        f.time.check(time, None)?;
        f.effort.check(effort, None)?;
        for (i, &v) in previous_excitation.iter().enumerate() {
            f.excitation.check(v, Some(i))?;
        }
        for (i, c) in fatigue.iter().enumerate() {
            for v in [c.active, c.fatigued, c.resting] {
                f.compartment.check(v, Some(i))?;
            }
        }
        if let Some(i) = noise_draw.iter().position(|v| !v.is_finite()) {
            return Err(StateError(format!(
                "noise draw[{i}] = {:?} is not finite",
                noise_draw[i]
            )));
        }
        for s in &samples {
            f.time.check(s.time, None)?;
            for (i, &v) in s.values.iter().enumerate() {
                f.sensed.check(v, Some(i))?;
            }
        }
        let span = params.feedback_delay.max(params.reflex_delay);
        let history = History::from_samples(samples, span)
            .ok_or_else(|| StateError("patient state: history times do not increase".into()))?;
        let state = PatientState {
            time,
            history,
            fatigue,
            effort,
            rng,
            noise_draw,
            previous_excitation,
        };
        let muscles = self.muscles().map_err(|e| StateError(e.message))?;
        self.patient = Some(
            Patient::restore(params, muscles, state)
                .map_err(|e| StateError(format!("patient state: {e}")))?,
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MUSCLES;
    use fmi2_slave::{Logger, Variables};

    #[test]
    fn table_obeys_the_standard_and_names_every_muscle_variable() {
        let table = PatientVars::table();
        assert_eq!(table.check(), Ok(()));
        for m in MUSCLES {
            for q in [
                "excitation",
                "reflex_excitation",
                "fiber_length",
                "fiber_velocity",
            ] {
                assert!(table.by_name(&format!("{q}.{m}")).is_some(), "{q}.{m}");
            }
        }
        for n in [
            "theta",
            "theta_dot",
            "theta_d",
            "theta_d_dot",
            "voluntary_torque",
            "effort",
        ] {
            assert!(table.by_name(n).is_some(), "{n}");
        }
    }

    #[test]
    fn every_parameter_and_its_default_is_documented() {
        // The documentation is where a parameter's default value gets its source (or
        // is said to be chosen): each one must appear there by name.
        let table = PatientVars::table();
        let params: Vec<_> = table
            .variables()
            .iter()
            .filter(|v| v.causality == fmi2_slave::Causality::Parameter)
            .map(|v| v.name.as_str())
            .collect();
        assert!(params.len() >= 20, "{params:?}");
        let missing: Vec<_> = params
            .iter()
            .filter(|n| !EQUATIONS_HTML.contains(&format!("<code>{n}</code>")))
            .collect();
        assert!(missing.is_empty(), "undocumented parameters: {missing:?}");
    }

    /// Inputs of a moving arm at time t (a smooth stand-in for the arm FMU's outputs).
    fn sensed_at(t: f64) -> Sensed {
        let theta = 1.0 + 0.6 * (1.3 * t).sin();
        let theta_dot = 0.78 * (1.3 * t).cos();
        Sensed {
            theta,
            theta_dot,
            theta_d: 1.0 + 0.8 * t.sin(),
            theta_d_dot: 0.8 * t.cos(),
            fiber_length: std::array::from_fn(|i| {
                0.1 + 0.01 * (i as f64) + 0.02 * (1.3 * t + i as f64).sin()
            }),
            fiber_velocity: std::array::from_fn(|i| 0.026 * (1.3 * t + i as f64).cos()),
        }
    }

    fn busy_patient() -> PatientVars {
        PatientVars {
            spasticity: 0.7,
            voluntary_drive: 0.4,
            fatigue_rate: 0.05,
            slacking_rate: 0.5,
            noise: 0.2,
            seed: 42,
            ..PatientVars::default()
        }
    }

    fn steps(
        m: &mut PatientFmu,
        v: &mut PatientVars,
        logger: &Logger,
        k0: usize,
        n: usize,
        h: f64,
    ) -> Vec<PatientVars> {
        let mut out = Vec::new();
        for k in k0..k0 + n {
            let t = k as f64 * h;
            v.set_sensed(&sensed_at(t));
            m.do_step(v, &Context::new(t, Mode::Step, logger), h)
                .unwrap();
            m.calculate_values(v, &Context::new(t + h, Mode::Step, logger))
                .unwrap();
            out.push(v.clone());
        }
        out
    }

    #[test]
    fn a_saved_state_continues_bit_for_bit_and_a_seed_repeats_the_run() {
        let logger = Logger::silent("test");
        let h = 1e-3;
        let mut v = busy_patient();
        v.set_sensed(&sensed_at(0.0));
        let mut m = PatientFmu::new(&v);
        m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        steps(&mut m, &mut v, &logger, 0, 300, h);
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut back = PatientFmu::new(&PatientVars::default());
        let mut r = StateReader::new(&bytes);
        back.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        let mut v2 = v.clone();
        let a = steps(&mut m, &mut v, &logger, 300, 400, h);
        let b = steps(&mut back, &mut v2, &logger, 300, 400, h);
        assert!(a == b, "the restored copy continues differently");
        // The run did something: noise, reflex, fatigue and slacking all moved.
        let last = a.last().unwrap();
        assert!(last.effort < 1.0, "effort {}", last.effort);
        assert!(a
            .iter()
            .any(|x| x.reflex_excitation[1] > 0.0 && x.reflex_excitation[5] > 0.0));
        // Truncated state: an error, not a panic.
        let mut r = StateReader::new(&bytes[..bytes.len() - 3]);
        assert!(PatientFmu::new(&v).restore_state(&mut r).is_err());

        // The same seed again from the start: the same numbers; another seed: others.
        let run = |seed: i32| {
            let mut v = PatientVars {
                seed,
                ..busy_patient()
            };
            v.set_sensed(&sensed_at(0.0));
            let mut m = PatientFmu::new(&v);
            m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
                .unwrap();
            steps(&mut m, &mut v, &logger, 0, 700, h)
        };
        let first = run(42);
        assert_eq!(first, run(42));
        assert_ne!(first, run(43));
        assert_eq!(
            first[699], a[399],
            "the saved-and-restored run is the same run"
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let logger = Logger::silent("test");
        for (v, name) in [
            (
                PatientVars {
                    voluntary_drive: 1.5,
                    ..Default::default()
                },
                "voluntary_drive",
            ),
            (
                PatientVars {
                    spasticity: -0.1,
                    ..Default::default()
                },
                "spasticity",
            ),
            (
                PatientVars {
                    feedback_delay: f64::NAN,
                    ..Default::default()
                },
                "feedback_delay",
            ),
            (
                PatientVars {
                    noise: -1.0,
                    ..Default::default()
                },
                "noise",
            ),
        ] {
            let mut v = v;
            let err = PatientFmu::new(&v)
                .exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
                .unwrap_err();
            assert!(err.message.contains(name), "{}", err.message);
        }
    }

    #[test]
    fn delays_that_are_whole_steps_are_exact_at_any_such_step() {
        // A delay of 0.1 s seen at 1 ms and at 10 ms: the feedback term at the same
        // communication time uses the same sample, so the voluntary torque agrees.
        let logger = Logger::silent("test");
        let at = |h: f64, n: usize| {
            let mut v = PatientVars::default();
            v.set_sensed(&sensed_at(0.0));
            let mut m = PatientFmu::new(&v);
            m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
                .unwrap();
            steps(&mut m, &mut v, &logger, 0, n, h);
            let p = m.patient().unwrap();
            let fb = p.state().history.at(p.state().time - 0.1);
            ((), fb)
        };
        let (_, fine) = at(1e-3, 500);
        let (_, coarse) = at(1e-2, 50);
        // The sample of t = 0.4 s exactly as it was given, in both (no interpolation).
        assert_eq!(fine, sensed_at(400.0 * 1e-3).to_array_for_test());
        assert_eq!(coarse, sensed_at(40.0 * 1e-2).to_array_for_test());
    }
}
