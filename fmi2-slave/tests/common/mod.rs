//! Shared by the framework's tests: a recording logger (`testkit::Log`) and a
//! deliberately faulty model.
#![allow(dead_code)]

use fmi2_slave::{
    Context, DefaultExperiment, Logger, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};
pub use testkit::Log;

/// A Logger recording into `log` (through the host's logger shim), all categories on.
pub fn logger(log: &Log, name: &str) -> Logger {
    let (function, environment) = log.logger_for(name);
    Logger::new(Some(function), environment, name, true)
}

fmi2_slave::variables! {
    /// Variables of the faulty model.
    pub struct FaultyVars {
        fault: i32 {
            vr: 0, name: "fault", causality: Parameter, variability: Tunable,
            start: 0, description: "0 none, 1 panic, 2 discard, 3 error, 4 fatal (in do_step)",
        },
        y: f64 {
            vr: 1, name: "y", causality: Output, variability: Continuous,
            description: "Time", depends_on: [],
        },
        label: String {
            vr: 2, name: "label", causality: Parameter, variability: Fixed,
            start: String::from("a<b & 'c' \"d\""),
            description: "A String parameter with a start value that needs escaping",
        },
    }
}

/// A model that fails in do_step as its `fault` parameter says.
#[derive(Clone, Debug)]
pub struct Faulty;

impl Model for Faulty {
    type Variables = FaultyVars;
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Faulty",
            model_identifier: "faulty",
            description: "fails on demand",
            author: None,
            version: "1",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
                tolerance: None,
            },
        }
    }
    fn new(_: &FaultyVars) -> Self {
        Faulty
    }
    fn exit_initialization(
        &mut self,
        _: &mut FaultyVars,
        _: &Context<'_>,
    ) -> Result<(), ModelError> {
        Ok(())
    }
    fn calculate_values(&mut self, v: &mut FaultyVars, c: &Context<'_>) -> Result<(), ModelError> {
        v.y = c.time();
        Ok(())
    }
    fn do_step(&mut self, v: &mut FaultyVars, _: &Context<'_>, _: f64) -> Result<(), ModelError> {
        match v.fault {
            1 => panic!("the faulty model panics on purpose"),
            2 => Err(ModelError::discard("step rejected on purpose")),
            3 => Err(ModelError::error("step failed on purpose")),
            4 => Err(ModelError::fatal("memory corrupted on purpose")),
            _ => Ok(()),
        }
    }
    fn save_state(&self, _: &mut StateWriter) {}
    fn restore_state(&mut self, _: &mut StateReader<'_>) -> Result<(), StateError> {
        Ok(())
    }
}
