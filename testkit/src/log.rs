//! A log that records every message an FMU sends, for tests to assert on.
//!
//! The messages come through `fmi2_host`'s logger shim, which formats them as a master
//! does (any printf format, any ABI), so a test sees exactly what a user would. Shared by
//! the C-ABI tests of the built FMUs (`tests`) and the slave framework's own tests.

use std::sync::{Arc, Mutex};

use fmi2_host::{Callbacks, Logger};
use fmi2_sys::fmi2Status;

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

/// Messages recorded from the instances given [`Log::callbacks`] (or, on the slave
/// side, [`Log::logger_for`]), shared with the test. Clones share the messages.
#[derive(Clone, Debug, Default)]
pub struct Log {
    records: Arc<Mutex<Vec<Record>>>,
    // Callbacks handed out by `logger_for`, kept for as long as the log lives.
    kept: Arc<Mutex<Vec<Callbacks>>>,
}

/// The part of a [`Log`] the callbacks hold.
#[derive(Debug)]
struct Sink(Arc<Mutex<Vec<Record>>>);

impl Logger for Sink {
    fn message(&self, instance: &str, status: fmi2Status, category: &str, text: &str) {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(Record {
                instance: instance.to_owned(),
                status,
                category: category.to_owned(),
                message: text.to_owned(),
            });
    }
}

impl Log {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Callbacks that record into this log; keep them alive as long as the instance
    /// given them (until its `fmi2FreeInstance` returned).
    pub fn callbacks(&self, instance: &str) -> Callbacks {
        Callbacks::new(Arc::new(Sink(self.records.clone())), instance)
    }

    /// The logger function and the component environment to call it with, for code
    /// that is handed the two pointers (the slave side's `fmi2_slave::Logger`). Valid
    /// as long as this log or a clone of it lives.
    pub fn logger_for(
        &self,
        instance: &str,
    ) -> (
        fmi2_sys::fmi2CallbackLogger,
        fmi2_sys::fmi2ComponentEnvironment,
    ) {
        let callbacks = self.callbacks(instance);
        let pair = (callbacks.logger(), callbacks.environment());
        self.kept
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(callbacks);
        pair
    }

    /// Every message so far.
    pub fn records(&self) -> Vec<Record> {
        self.records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Forgets every message so far.
    pub fn clear(&self) {
        self.records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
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
