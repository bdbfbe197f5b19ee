//! A logger callback that records every message, for tests to assert on.
//!
//! The standard's `fmi2CallbackLogger` is variadic. Stable Rust cannot define a variadic
//! function, so [`record`] is an ordinary `extern "C"` function taking the format and
//! exactly one extra pointer argument, cast to the variadic type. On the x86-64 System V
//! and AArch64 Linux ABIs a variadic call passes its integer/pointer arguments in the same
//! registers, in the same order, as a non-variadic one, so `record` receives them
//! unchanged; our FMUs always log as `logger(env, name, status, category, "%s", message)`,
//! so the one extra argument is the message. For any other format (a foreign FMU) the
//! format string itself is recorded and the extra argument is not read. Other ABIs are
//! refused at compile time.

use std::ffi::{c_char, CStr};
use std::sync::{Arc, Mutex};

use fmi2_sys::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2String};

#[cfg(not(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
)))]
compile_error!("tests::log relies on the x86-64 SysV / AArch64 Linux variadic calling convention");

/// One logged message.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Instance name passed by the FMU.
    pub instance: String,
    /// Status passed by the FMU.
    pub status: fmi2Status,
    /// Category passed by the FMU.
    pub category: String,
    /// The message (formatted).
    pub message: String,
}

/// Messages recorded by [`record`], shared with the test.
#[derive(Clone, Debug, Default)]
pub struct Log(Arc<Mutex<Vec<Record>>>);

impl Log {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// The `componentEnvironment` to pass at instantiation: [`record`] appends here. The
    /// pointer stays valid while this `Log` (or a clone) is alive.
    pub fn env(&self) -> fmi2ComponentEnvironment {
        Arc::as_ptr(&self.0) as fmi2ComponentEnvironment
    }

    /// Every message so far.
    pub fn records(&self) -> Vec<Record> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Forgets every message so far.
    pub fn clear(&self) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }

    /// Whether a message with this status contains `needle`.
    pub fn has(&self, status: fmi2Status, needle: &str) -> bool {
        self.records()
            .iter()
            .any(|r| r.status == status && r.message.contains(needle))
    }

    /// All messages, one per line, for assertion failures.
    pub fn dump(&self) -> String {
        self.records()
            .iter()
            .map(|r| {
                format!(
                    "[{} {} {}] {}",
                    r.instance,
                    r.status.name(),
                    r.category,
                    r.message
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<null>".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The logger: appends to the [`Log`] whose [`Log::env`] is `env`.
///
/// # Safety
/// `env` is a [`Log::env`] of a live `Log`; the strings are NUL-terminated; `arg` is read
/// only when `format` is `"%s"` (see the module docs).
pub unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let format = text(format);
    let message = if format == "%s" { text(arg) } else { format };
    // SAFETY: env is the Arc's pointee, kept alive by the test (see `Log::env`).
    let log = unsafe { &*(env as *const Mutex<Vec<Record>>) };
    log.lock().unwrap_or_else(|e| e.into_inner()).push(Record {
        instance: text(instance),
        status,
        category: text(category),
        message,
    });
}

/// [`record`] as the standard's (variadic) logger type; see the module docs for why this
/// cast is sound on the supported ABIs.
pub fn logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        *const c_char,
    );
    // SAFETY: same size (function pointers); the calling convention argument holds on the
    // ABIs this module compiles for (see the module docs).
    unsafe { std::mem::transmute::<Fixed, fmi2CallbackLogger>(record as Fixed) }
}
