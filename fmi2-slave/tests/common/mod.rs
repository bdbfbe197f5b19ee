//! Shared by the framework's tests: a recording logger and a deliberately faulty model.
#![allow(dead_code)]

use std::ffi::{c_char, CStr};
use std::sync::Mutex;

use fmi2_slave::sys::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2String};
use fmi2_slave::{
    Context, DefaultExperiment, Logger, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

/// Messages recorded by [`record`]: (status, category, message).
pub type Records = Mutex<Vec<(fmi2Status, String, String)>>;

fn text(p: *const c_char) -> String {
    // SAFETY: the framework passes NUL-terminated strings.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// Non-variadic stand-in for the variadic logger (x86-64 SysV / AArch64 Linux pass the
/// fixed and the first variadic pointer argument identically; the framework always
/// calls `logger(env, name, status, category, "%s", message)`).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    message: *const c_char,
) {
    assert_eq!(text(format), "%s");
    // SAFETY: env is a &Records kept alive by the test.
    let r = unsafe { &*(env as *const Records) };
    r.lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

type Fixed = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    *const c_char,
);

/// [`record`] as the standard's logger type.
pub fn logger_fn() -> fmi2CallbackLogger {
    // SAFETY: see `record`.
    unsafe { std::mem::transmute::<Fixed, fmi2CallbackLogger>(record as Fixed) }
}

/// A Logger recording into `records`, all categories on.
pub fn logger(records: &Records, name: &str) -> Logger {
    Logger::new(
        Some(logger_fn()),
        records as *const Records as fmi2ComponentEnvironment,
        name,
        true,
    )
}

/// Whether a record with this status contains `needle`.
pub fn has(records: &Records, status: fmi2Status, needle: &str) -> bool {
    records
        .lock()
        .unwrap()
        .iter()
        .any(|(s, _, m)| *s == status && m.contains(needle))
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
