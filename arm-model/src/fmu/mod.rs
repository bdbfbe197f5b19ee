//! The arm's FMI 2.0 model: its variable table (one source of truth for the FMU's
//! interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`]. The
//! `fmu-arm` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! The structural parameter `model` chooses the plant:
//! - [`MODEL_ARM26`] (1, the default, the paper's plant): OpenSim's arm26 forearm moved
//!   by six Thelen 2003 muscles driven by the inputs `excitation.<m>`, and by
//!   `tau_robot` ([`crate::muscle_plant`], physics in the `arm26` crate);
//! - [`MODEL_POINT_MASS`] (2): the point-mass elbow of eq. 23 driven by a parametric
//!   human torque ([`crate::point_mass`]), kept for the theory tests (the controller's
//!   nominal model). Only this plant reads `inertia`, `gravity_torque` and `human_*`.
//!
//! Outputs are the values at the current communication point. `theta`, `theta_dot`,
//! `tau_human` and the muscle states depend on the plant's state only, never directly on
//! `tau_robot`, so a master can read them first and feed the controller. (Their declared
//! dependencies on the excitations are those of initialization: the start state's
//! fibres are in equilibrium with the start excitations.)
//!
//! Files: `variables.rs` (the table), `hooks.rs` (the [`fmi2_slave::Model`] impl),
//! `state.rs` (the saved internal state), `docs.rs` (the FMU's documentation).

use std::sync::Arc;

use crate::human_torque::{HumanTorqueProfile, SineTerm};
use crate::muscle_plant::{self, MusclePlant, MUSCLES, SAVED_LEN};
use crate::point_mass::{PointMassArm, PointMassParams};
use crate::sensor::{Sensor, SensorParams};
use crate::subject::Subject;
use arm26::{Arm26Model, Inputs, Outputs, N_MUSCLES};
use fmi2_slave::{
    Context, DefaultExperiment, Field, Mode, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

/// `model` value of the arm26 muscle plant (the default).
pub const MODEL_ARM26: i32 = 1;
/// `model` value of the point-mass plant of eq. 23.
pub const MODEL_POINT_MASS: i32 = 2;

/// `path_geometry` value: every musculotendon length and moment arm computed by
/// OpenSim's path algorithm at every evaluation (arm26's geometry to 1e-15 m).
pub const PATHS_EXACT: i32 = 1;
/// `path_geometry` value (the default): the lengths and moment arms read from
/// [`arm26::path_table::PathTable`] where it answers (within 1e-13 m of the exact
/// ones), exact elsewhere; less than half the instructions per step, and runs that
/// follow the exact ones to 3e-15 rad.
pub const PATHS_TABLE: i32 = 2;

/// Start value of every `excitation.<m>` input: a light, constant co-contraction (5 % of
/// full excitation in each muscle) that holds the elbow near its start angle as a relaxed
/// arm would, until a master drives the excitations.
pub const DEFAULT_EXCITATION: [f64; N_MUSCLES] = [0.05; N_MUSCLES];

mod docs;
mod hooks;
mod state;
#[cfg(test)]
mod tests;
mod variables;

pub use docs::*;
pub use variables::*;

/// The plant once initialized.
// One plant per instance, never moved around: boxing the big variant would only add an
// indirection to every step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Plant {
    PointMass(PointMassArm),
    Muscles(MusclePlant),
}

/// The arm FMU's model: the arm26 physics (built once per instance, when first needed)
/// and the plant once initialized.
#[derive(Debug, Clone)]
pub struct ArmFmu {
    arm26: Option<Arc<Arm26Model>>,
    /// arm26 changed to a subject, or on the path table (`path_geometry`), built when
    /// first needed. Boxed: behind a pointer the compiler does not compare the fields of
    /// an empty slot speculatively (valgrind's memcheck flagged the unboxed tuple's
    /// `i32` as read uninitialized in `model_for`).
    subject_model: Option<Box<(Subject, i32, Arc<Arm26Model>)>>,
    /// The subject the current arm26 plant was built for (saved with the state).
    plant_subject: Subject,
    plant: Option<Plant>,
    /// The sensor once initialized.
    sensor: Option<Sensor>,
    /// Whether theta was outside its nominal range at the last communication point (the
    /// warning is logged on the way out, once per excursion).
    out_of_range: bool,
}

fn invalid(message: impl std::fmt::Display) -> ModelError {
    ModelError::error(format!("arm parameters refused: {message}"))
}

impl ArmFmu {
    /// The arm26 physics, built on first use.
    fn arm26(&mut self) -> Result<Arc<Arm26Model>, ModelError> {
        if self.arm26.is_none() {
            let m = muscle_plant::build_model()
                .map_err(|e| ModelError::error(format!("arm: cannot build arm26: {e}")))?;
            self.arm26 = Some(Arc::new(m));
        }
        Ok(self.arm26.clone().expect("just built"))
    }

    /// The physics of `subject` with the path geometry `paths` ([`PATHS_EXACT`] or
    /// [`PATHS_TABLE`]): arm26's own (shared) when it is arm26 on exact paths, else arm26
    /// changed to it (kept for the next call with the same subject and paths).
    fn model_for(&mut self, subject: &Subject, paths: i32) -> Result<Arc<Arm26Model>, ModelError> {
        let base = self.arm26()?;
        let table = match paths {
            PATHS_EXACT => None,
            PATHS_TABLE => Some(
                muscle_plant::path_table()
                    .map_err(|e| ModelError::error(format!("arm: cannot build arm26: {e}")))?,
            ),
            other => {
                return Err(invalid(format!(
                    "path_geometry = {other}; expected {PATHS_EXACT} (exact paths) or \
                     {PATHS_TABLE} (path table)"
                )))
            }
        };
        if subject.is_arm26() && table.is_none() {
            return Ok(base);
        }
        subject.validate(&muscle_plant::MUSCLES).map_err(invalid)?;
        match self.subject_model.as_deref() {
            Some((s, p, m)) if s == subject && *p == paths => Ok(m.clone()),
            _ => {
                let m = Arc::new(subject.apply(&base).with_path_table(table));
                self.subject_model = Some(Box::new((*subject, paths, m.clone())));
                Ok(m)
            }
        }
    }

    /// The plant at its start state for the current variables.
    fn start_plant(&mut self, vars: &ArmVars, ctx: &Context<'_>) -> Result<Plant, ModelError> {
        match vars.model {
            MODEL_ARM26 => {
                let model = self.model_for(&vars.subject(), vars.path_geometry)?;
                if let Some((name, v)) = [
                    ("theta_start", vars.theta_start),
                    ("theta_dot_start", vars.theta_dot_start),
                ]
                .into_iter()
                .find(|(_, v)| !v.is_finite())
                {
                    return Err(invalid(format!("{name} must be finite, got {v}")));
                }
                MusclePlant::new(
                    model,
                    ctx.time(),
                    vars.theta_start,
                    vars.theta_dot_start,
                    &vars.excitation,
                )
                .map(Plant::Muscles)
                .map_err(invalid)
            }
            MODEL_POINT_MASS => PointMassArm::new(vars.point_mass_params())
                .map(Plant::PointMass)
                .map_err(invalid),
            other => Err(invalid(format!(
                "model = {other}; expected {MODEL_ARM26} (arm26 muscle plant) or \
                 {MODEL_POINT_MASS} (point mass)"
            ))),
        }
    }

    /// The state of the point-mass plant, or the full arm26 state (tests, diagnostics).
    pub fn arm26_state(&self) -> Option<&arm26::State> {
        match &self.plant {
            Some(Plant::Muscles(p)) => Some(p.state()),
            _ => None,
        }
    }

    /// The sensor at the start, reading the plant's start outputs already in `vars`.
    fn start_sensor(vars: &ArmVars, ctx: &Context<'_>) -> Result<Sensor, ModelError> {
        Sensor::new(vars.sensor_params(), ctx.time(), vars.theta, vars.theta_dot).map_err(invalid)
    }

    fn write_outputs(plant: &Plant, vars: &mut ArmVars, t: f64) {
        match plant {
            Plant::PointMass(p) => {
                let [theta, theta_dot] = p.state();
                vars.theta = theta;
                vars.theta_dot = theta_dot;
                vars.tau_human = p.tau_human(t);
                let z = [0.0; N_MUSCLES];
                vars.activation = z;
                vars.fiber_length = z;
                vars.tendon_force = z;
                vars.moment_arm = z;
                vars.fiber_velocity = z;
            }
            Plant::Muscles(p) => vars.set_arm26_outputs(&p.outputs(&vars.arm26_inputs())),
        }
    }
}

/// The largest communication step `fmi2DoStep` takes (s): 10 s, 10,000 times the
/// paper's 1 ms. The integrators subdivide any step, so the limit bounds the work of
/// one call (and thus how long a master waits for it), not the accuracy.
pub const MAX_STEP: f64 = 10.0;
