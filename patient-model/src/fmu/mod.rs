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
//!
//! Files: `variables.rs` (the table), `hooks.rs` (the [`fmi2_slave::Model`] impl),
//! `state.rs` (the saved internal state), `docs.rs` (the FMU's documentation).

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

mod docs;
mod hooks;
mod state;
#[cfg(test)]
mod tests;
mod variables;

pub use docs::*;
pub use state::*;
pub use variables::*;

/// The patient FMU's model: the internal model of the muscles (built once per
/// instance, when first needed) and the patient once initialized.
#[derive(Debug, Clone)]
pub struct PatientFmu {
    muscles: Option<Arc<MuscleModel>>,
    patient: Option<Patient>,
}

fn invalid(e: impl std::fmt::Display) -> ModelError {
    ModelError::error(format!("patient parameters refused: {e}"))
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

/// Largest communication step the patient FMU takes, s (a longer one is refused with
/// fmi2Error naming it). The delays are exact for any step that divides them, and a
/// step longer than both delays holds the sensed values of its start; 10 s is the
/// maximum of the arm and controller FMUs too, far beyond any step that resolves a
/// reflex (tens of ms).
pub const MAX_STEP: f64 = 10.0;
