//! The arm26 muscle plant behind the arm FMU: OpenSim's arm26 forearm driven by six
//! Thelen 2003 muscles and the robot torque (the physics lives in the [`arm26`] crate;
//! this module adapts it to communication steps).
//!
//! An FMU state is exactly the data [`MusclePlant::save`] writes: arm26's integrator
//! builds its Jacobian from the state and inputs at the start of every step, and what it
//! keeps between calls (the last evaluation: path geometry, muscle forces, Jacobian) is a
//! function of the state, dropped on restore and recomputed by the same code, so the
//! numbers do not change. A state restored from bytes therefore continues bit for bit
//! like the original.

use crate::error::ArmError;
use std::sync::{Arc, OnceLock};

use arm26::path_table::PathTable;
use arm26::{Arm26Model, Inputs, Outputs, State, Stats, N_MUSCLES};
use fmi2_slave::Field;

/// Muscle names in arm26's file order, which is the order of every per-muscle array here
/// and of the FMU's `excitation.<m>`, `activation.<m>`, ... variables.
pub use arm26::MUSCLES;

/// Number of `f64` values [`MusclePlant::save`] writes.
pub const SAVED_LEN: usize = saved_len();

/// The saved record's entries in order, with how many numbers each has and the range a
/// restored value must lie in (generous physical bounds: a corrupt state outside them is
/// refused naming the entry; [`MusclePlant::save`] writes them in this order). The
/// angle and velocity bounds are those of the controller's observer record; fibre
/// lengths are positive and at most 1 m (arm26's optimal fibre lengths are 0.06 to
/// 0.15 m).
pub const SAVED_FIELDS: [(Field, usize); 8] = [
    (Field::new("time", f64::MIN, f64::MAX), 1),
    (Field::new("theta", -1e3, 1e3), 1),
    (Field::new("theta_dot", -1e4, 1e4), 1),
    (Field::new("activation", 0.0, 1.0), N_MUSCLES),
    (
        Field::new("fiber_length", f64::MIN_POSITIVE, 1.0),
        N_MUSCLES,
    ),
    (Field::new("integrator step", f64::MIN_POSITIVE, 1e3), 1),
    (
        Field::new("integrator counter", 0.0, 9.007_199_254_740_991e15),
        2,
    ),
    (Field::new("record tag", 1.0, 1.0), 1),
];

const fn saved_len() -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < SAVED_FIELDS.len() {
        n += SAVED_FIELDS[i].1;
        i += 1;
    }
    n
}

/// The arm26 plant at a communication point.
#[derive(Debug, Clone)]
pub struct MusclePlant {
    model: Arc<Arm26Model>,
    state: State,
    /// The outputs at `state` from the evaluation that ended the last step (none after
    /// a start or restore): what `fmi2GetReal` reads after `fmi2DoStep`, so that they
    /// are not computed twice. They do not depend on the inputs but for theta''.
    last: Option<Outputs>,
}

/// Builds arm26 from the `.osim` file embedded in the `arm26` crate and checks that its
/// muscles are the six this FMU names, in the same order.
pub fn build_model() -> Result<Arm26Model, ArmError> {
    let model =
        Arm26Model::from_osim_str(arm26::ARM26_OSIM).map_err(|e| ArmError::Model(e.to_string()))?;
    if model.muscle_names() != MUSCLES {
        return Err(ArmError::Model(format!(
            "arm26 muscles are {:?}, the FMU's variables name {MUSCLES:?}",
            model.muscle_names()
        )));
    }
    Ok(model)
}

/// arm26's path table ([`arm26::path_table::PathTable`]), built once per process from
/// [`build_model`] (33 to 55 ms, the time of some 10,000 exact steps) and shared by
/// every instance: their paths are all the embedded arm26's, which a subject does not
/// change.
pub fn path_table() -> Result<Arc<PathTable>, ArmError> {
    static TABLE: OnceLock<Arc<PathTable>> = OnceLock::new();
    if let Some(t) = TABLE.get() {
        return Ok(t.clone());
    }
    let model = build_model()?;
    Ok(TABLE
        .get_or_init(|| Arc::new(PathTable::build(&model)))
        .clone())
}

/// Checks that every excitation is in [0, 1], naming the first bad one.
pub fn check_excitations(excitation: &[f64; N_MUSCLES]) -> Result<(), ArmError> {
    match excitation
        .iter()
        .zip(MUSCLES)
        .find(|(u, _)| !(0.0..=1.0).contains(*u))
    {
        Some((u, m)) => Err(ArmError::Input(format!(
            "excitation.{m} = {u} is outside [0, 1]"
        ))),
        None => Ok(()),
    }
}

impl MusclePlant {
    /// The plant at rest-or-moving start state (`theta_start`, `theta_dot_start`) at
    /// time `t0`, with each activation equal to its start excitation (raised to the
    /// muscle's minimum activation) and every fibre in equilibrium with its tendon
    /// (OpenSim's `equilibrateMuscles`).
    pub fn new(
        model: Arc<Arm26Model>,
        t0: f64,
        theta_start: f64,
        theta_dot_start: f64,
        excitation: &[f64; N_MUSCLES],
    ) -> Result<Self, ArmError> {
        check_excitations(excitation)?;
        let activation: [f64; N_MUSCLES] = std::array::from_fn(|i| {
            excitation[i].clamp(model.muscles[i].p.minimum_activation, 1.0)
        });
        let mut state = model
            .equilibrate(theta_start, theta_dot_start, &activation)
            .map_err(|e| ArmError::Physics(e.to_string()))?;
        state.time = t0;
        Ok(MusclePlant {
            model,
            state,
            last: None,
        })
    }

    /// The physics.
    pub fn model(&self) -> &Arm26Model {
        &self.model
    }

    /// The full arm26 state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Outputs at the current state (`inputs` only affect the reported acceleration, not
    /// the angle, velocity, muscle states, forces or moment arms). After a step these are
    /// the step's own final outputs, theta'' taken under `inputs` by the same expression
    /// as arm26's, so the numbers are those of a fresh evaluation.
    pub fn outputs(&self, inputs: &Inputs) -> Outputs {
        match self.last {
            Some(mut o) => {
                o.theta_ddot = (inputs.tau_robot + o.tau_human + o.tau_gravity)
                    / self.model.forearm.inertia_axis;
                o
            }
            None => self.model.outputs(&self.state, inputs),
        }
    }

    /// Advances from `t` to `t + h` under `inputs` held over the step, landing exactly on
    /// `t + h`. On error the state is unchanged.
    pub fn step(&mut self, t: f64, h: f64, inputs: &Inputs) -> Result<Outputs, arm26::Error> {
        // `advance` leaves the state as it was on error: only the time set here is undone
        // (no copy of the whole state per step).
        let t_before = self.state.time;
        self.state.time = t;
        match self.model.advance(&mut self.state, h, inputs) {
            Ok(out) => {
                self.last = Some(out);
                Ok(out)
            }
            Err(e) => {
                self.state.time = t_before;
                Err(e)
            }
        }
    }

    /// The state as [`SAVED_LEN`] numbers: time, theta, theta', activations, fibre
    /// lengths, the integrator's next step size, and its two counters.
    pub fn save(&self) -> [f64; SAVED_LEN] {
        let s = &self.state;
        let mut v = [0.0; SAVED_LEN];
        v[0] = s.time;
        v[1] = s.theta;
        v[2] = s.theta_dot;
        v[3..3 + N_MUSCLES].copy_from_slice(&s.activation);
        v[3 + N_MUSCLES..3 + 2 * N_MUSCLES].copy_from_slice(&s.fiber_length);
        v[3 + 2 * N_MUSCLES] = s.step_hint;
        // Counters below 2^53 are exact in an f64.
        v[4 + 2 * N_MUSCLES] = s.stats.accepted as f64;
        v[5 + 2 * N_MUSCLES] = s.stats.rejected as f64;
        v[6 + 2 * N_MUSCLES] = 1.0; // format tag, so a point-mass record is not taken for this
        v
    }

    /// The plant with the state [`MusclePlant::save`] wrote; every value is checked
    /// against [`SAVED_FIELDS`] (finite, within its physical range) and the error names
    /// the field.
    pub fn restore(model: Arc<Arm26Model>, v: &[f64; SAVED_LEN]) -> Result<Self, ArmError> {
        let mut at = 0;
        for (field, len) in SAVED_FIELDS {
            field
                .check_all(&v[at..at + len])
                .map_err(|e| ArmError::State(format!("arm26 state: {e}")))?;
            at += len;
        }
        if v[6 + 2 * N_MUSCLES] != 1.0 {
            return Err(ArmError::State("not an arm26 state record".into()));
        }
        let hint = v[3 + 2 * N_MUSCLES];
        if hint <= 0.0 {
            return Err(ArmError::State(format!(
                "arm26 integrator step {hint} must be > 0"
            )));
        }
        let counter = |x: f64| -> Result<u64, ArmError> {
            if x >= 0.0 && x.fract() == 0.0 && x < 9.007_199_254_740_992e15 {
                Ok(x as u64)
            } else {
                Err(ArmError::State(format!(
                    "arm26 integrator counter {x} is not a count"
                )))
            }
        };
        let state = State {
            time: v[0],
            theta: v[1],
            theta_dot: v[2],
            activation: std::array::from_fn(|i| v[3 + i]),
            fiber_length: std::array::from_fn(|i| v[3 + N_MUSCLES + i]),
            step_hint: hint,
            stats: Stats {
                accepted: counter(v[4 + 2 * N_MUSCLES])?,
                rejected: counter(v[5 + 2 * N_MUSCLES])?,
            },
            geometry: Default::default(),
            last_eval: Default::default(),
        };
        Ok(MusclePlant {
            model,
            state,
            last: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs() -> Inputs {
        Inputs {
            tau_robot: 0.3,
            excitation: [0.05, 0.05, 0.05, 0.3, 0.3, 0.3],
        }
    }

    #[test]
    fn saved_state_continues_bit_for_bit() {
        let model = Arc::new(build_model().unwrap());
        let mut a = MusclePlant::new(model.clone(), 0.0, 0.8, 0.1, &[0.1; 6]).unwrap();
        for k in 0..50 {
            a.step(k as f64 * 1e-3, 1e-3, &inputs()).unwrap();
        }
        let mut b = MusclePlant::restore(model, &a.save()).unwrap();
        for k in 50..120 {
            let t = k as f64 * 1e-3;
            let oa = a.step(t, 1e-3, &inputs()).unwrap();
            let ob = b.step(t, 1e-3, &inputs()).unwrap();
            assert_eq!(oa, ob, "step {k}");
        }
        assert_eq!(a.save(), b.save());
        assert_ne!(a.state().theta, 0.8, "it moved");
    }

    /// The outputs kept from a step are bit for bit those of a fresh evaluation at the
    /// new state, under the step's inputs and under others (theta'' follows tau_robot).
    #[test]
    fn kept_outputs_equal_a_fresh_evaluation() {
        let model = Arc::new(build_model().unwrap());
        let mut p = MusclePlant::new(model.clone(), 0.0, 1.3, 0.0, &[0.1; 6]).unwrap();
        let other = Inputs {
            tau_robot: -2.0,
            excitation: [0.3; 6],
        };
        for k in 0..200 {
            let out = p.step(k as f64 * 1e-3, 1e-3, &inputs()).unwrap();
            let fresh = model.outputs(p.state(), &inputs());
            assert_eq!(out, fresh, "step {k}");
            assert_eq!(p.outputs(&inputs()), fresh);
            assert_eq!(p.outputs(&other), model.outputs(p.state(), &other));
        }
        assert_ne!(
            p.outputs(&other).theta_ddot,
            p.outputs(&inputs()).theta_ddot
        );
    }

    #[test]
    fn start_state_is_in_equilibrium_with_the_start_excitations() {
        let model = Arc::new(build_model().unwrap());
        let u = [0.0, 0.2, 0.2, 0.4, 0.4, 1.0];
        let p = MusclePlant::new(model.clone(), 2.0, 1.1, 0.0, &u).unwrap();
        assert_eq!(p.state().time, 2.0);
        // Activation = excitation, raised to the minimum activation (0.01 in arm26).
        assert_eq!(
            p.state().activation[0],
            model.muscles[0].p.minimum_activation
        );
        assert_eq!(p.state().activation[1..], u[1..]);
        let direct = model.equilibrate(1.1, 0.0, &p.state().activation).unwrap();
        assert_eq!(p.state().fiber_length, direct.fiber_length);
    }

    #[test]
    fn bad_excitations_and_records_are_refused() {
        let model = Arc::new(build_model().unwrap());
        let err = MusclePlant::new(
            model.clone(),
            0.0,
            1.0,
            0.0,
            &[0.1, 0.1, 0.1, 1.5, 0.1, 0.1],
        )
        .unwrap_err();
        assert_eq!(
            err,
            ArmError::Input("excitation.BIClong = 1.5 is outside [0, 1]".into())
        );
        let p = MusclePlant::new(model.clone(), 0.0, 1.0, 0.0, &[0.1; 6]).unwrap();
        let mut v = p.save();
        v[6 + 2 * N_MUSCLES] = 0.0;
        assert!(MusclePlant::restore(model.clone(), &v).is_err());
        let mut v = p.save();
        v[3 + 2 * N_MUSCLES] = -1.0;
        assert!(MusclePlant::restore(model.clone(), &v).is_err());
        let mut v = p.save();
        v[1] = f64::NAN;
        assert!(MusclePlant::restore(model, &v).is_err());
    }
}
