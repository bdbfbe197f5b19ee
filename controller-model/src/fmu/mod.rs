//! The controller's FMI 2.0 model: its variable table (the one source of truth for the
//! FMU's interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`].
//! The `fmu-controller` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! Timing (see [`crate::controller`]): `tau_robot` at a communication point depends
//! directly on the inputs set there (`theta`, `theta_dot`, and the reference inputs when
//! `reference_from_inputs` is true) and on the observer state; the estimates depend on
//! the state only. `fmi2DoStep` advances the observer with the inputs held.
//!
//! Files: `variables.rs` (the table), `hooks.rs` (the [`fmi2_slave::Model`] impl),
//! `state.rs` (the saved internal state), `docs.rs` (the FMU's documentation).

use crate::assist::{AssistParams, AssistState, AssistanceSource};
use crate::controller::{Controller, ControllerInputs, ControllerOutputs, ControllerParams};
use crate::design::{
    feedback_bound, feedforward_peak, CertifiedGains, DesignRequest, GainSource, RobustRequest,
};
use crate::error::ControllerError;
use crate::gains::Gains;
use crate::nominal::NominalModel;
use crate::premise::PremiseBounds;
use crate::reference::{ReferenceSample, SineReference};
use elbow_lmi::elbow::ObserverOutput;
use fmi2_slave::{
    Context, DefaultExperiment, Field, LogCategory, Mode, Model, ModelError, ModelInfo, StateError,
    StateReader, StateWriter,
};

mod docs;
mod hooks;
mod state;
#[cfg(test)]
mod tests;
mod variables;

use std::sync::Mutex;

pub use docs::*;
pub use state::*;
pub use variables::*;

/// Bit patterns of the parameters a design was computed from.
#[derive(Debug, Clone, PartialEq, Eq)]
struct DesignKey {
    synthesize: bool,
    assisted: bool,
    values: Vec<u64>,
}

/// The controller FMU's model: the [`Controller`] once initialized, the certified step of
/// its gains, and which warnings were already given.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerFmu {
    controller: Option<Controller>,
    premise_warned: bool,
    /// Whether the first saturation at `tau_max` was warned.
    saturation_warned: bool,
    /// `max_certified_step` of the gains in use (0: none), fixed at initialization.
    max_certified_step: f64,
    step_warned: bool,
    /// The design computed in initialization mode (a get of `F0[1]` or `tau_robot`
    /// there needs the gains) for the parameters of its key, reused by
    /// fmi2ExitInitializationMode and dropped there: the synthesis runs once per set of
    /// design parameters.
    pending: Option<KeptDesign>,
    /// Whether that design was computed by an earlier instance of this process
    /// ([`DESIGNS`]), for the log; false again once initialization is over (it is not
    /// part of the FMU state).
    reused: bool,
    /// The outputs last calculated in step mode, for the step that follows with the
    /// same time and inputs (dropped by every step, restore and initialization). The
    /// time must be the same to the bit. The slave calculates outputs at its own time
    /// `t_k + h` after a step. The orchestrator steps by `h = t_{k+1} - t_k` on its
    /// integer grid, which makes that sum `t_{k+1}` exactly (the difference of two
    /// doubles within a factor of two is exact), so every one of its steps finds the
    /// cache. A master that passes one constant `h` can hand a `t_{k+1}` one bit off at
    /// some steps (about 3 in 10 at 1 ms from 0); those compute the outputs again, so
    /// results are bit for bit those without the cache.
    calculated: Memo,
}

/// A cache of the outputs, which are a function of the rest of the FMU and its inputs:
/// it is not part of the FMU's value, so two FMUs equal in the rest are equal whatever
/// either has cached (an FMU restored from a serialized state has nothing cached).
#[derive(Debug, Clone, Copy, Default)]
struct Memo(Option<Calculated>);

impl PartialEq for Memo {
    fn eq(&self, _: &Memo) -> bool {
        true
    }
}

/// Outputs of the controller at a time and inputs, compared by their bits.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Calculated {
    time: u64,
    inputs: [u64; 5],
    outputs: ControllerOutputs,
}

impl Calculated {
    fn key(time: f64, i: &ControllerInputs) -> (u64, [u64; 5]) {
        let r = &i.reference;
        let inputs = [i.theta, i.theta_dot, r.theta, r.theta_dot, r.theta_ddot];
        (time.to_bits(), inputs.map(f64::to_bits))
    }

    fn new(time: f64, inputs: &ControllerInputs, outputs: ControllerOutputs) -> Self {
        let (time, inputs) = Self::key(time, inputs);
        Calculated {
            time,
            inputs,
            outputs,
        }
    }

    /// The outputs if they were calculated at this time and these inputs.
    fn at(&self, time: f64, inputs: &ControllerInputs) -> Option<ControllerOutputs> {
        (Self::key(time, inputs) == (self.time, self.inputs)).then_some(self.outputs)
    }
}

/// Designs computed in this process (most recently used last), reused bit for bit by any
/// instance with the same design parameters: the synthesis is a deterministic function
/// of them, and a sweep of patients under one controller then designs it once per
/// process rather than once per case and run.
static DESIGNS: Mutex<Vec<KeptDesign>> = Mutex::new(Vec::new());
/// A design and the parameters it was computed from.
type KeptDesign = (DesignKey, Result<CertifiedGains, ControllerError>);
/// How many designs [`DESIGNS`] keeps.
const KEPT_DESIGNS: usize = 16;

fn invalid(message: impl std::fmt::Display) -> ModelError {
    ModelError::error(format!("controller parameters refused: {message}"))
}

impl ControllerFmu {
    /// The design for the current parameters: synthesized or the user's gains checked,
    /// computed once per set of design parameters.
    fn design(&mut self, vars: &ControllerVars) -> Result<CertifiedGains, ControllerError> {
        let key = vars.design_key();
        if let Some((k, r)) = &self.pending {
            if *k == key {
                return r.clone();
            }
        }
        let kept = |designs: &mut Vec<KeptDesign>| {
            let i = designs.iter().position(|(k, _)| *k == key)?;
            let d = designs.remove(i);
            let r = d.1.clone();
            designs.push(d);
            Some(r)
        };
        if let Some(r) = kept(&mut DESIGNS.lock().unwrap_or_else(|e| e.into_inner())) {
            self.reused = true;
            self.pending = Some((key, r.clone()));
            return r;
        }
        self.reused = false;
        let request = vars.design_request();
        let r = match (vars.synthesize_gains, vars.assistance_mode == 1) {
            _ if vars.observer_output == 2 => request.synthesize_angle_only(),
            _ if vars.is_robust() => vars
                .robust_request()
                .and_then(|robust| request.synthesize_robust(&robust)),
            (true, false) => request.synthesize(),
            (false, false) => request.certify_user(vars.user_gains()),
            (true, true) => request.synthesize_assisted(vars.lambda_min),
            (false, true) => request.certify_user_assisted(vars.user_gains(), vars.lambda_min),
        };
        let mut designs = DESIGNS.lock().unwrap_or_else(|e| e.into_inner());
        // Another instance may have kept the same design meanwhile: keep it once.
        if !designs.iter().any(|(k, _)| *k == key) {
            if designs.len() >= KEPT_DESIGNS {
                drop(designs.remove(0));
            }
            designs.push((key.clone(), r.clone()));
        }
        drop(designs);
        self.pending = Some((key, r.clone()));
        r
    }
}

/// The largest communication step `fmi2DoStep` takes (s): 10 s, 10,000 times the
/// paper's 1 ms and far beyond any certified step of a useful design. The exact
/// discretisation itself would go further, but the loop's spectral radius (the warning
/// for a step beyond `max_certified_step`) and the observer estimate overflow for steps
/// of hundreds of seconds (a 500 s step never returned before this limit).
pub const MAX_STEP: f64 = 10.0;
