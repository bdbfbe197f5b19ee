//! Where FMU messages go: the terminal, a log file in the output folder, and a short
//! per-instance memory so an error report can show what the FMU said before failing.

use std::collections::{HashMap, VecDeque};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::Mutex;

use fmi2_sys::fmi2Status;

use crate::error::{Error, Result};

/// How many recent messages are kept per instance for error reports.
const KEEP: usize = 8;

/// Receives every message the FMUs log (through `fmi2_host`'s logger shim).
#[derive(Debug)]
pub struct LogSink {
    inner: Mutex<Inner>,
}

#[derive(Debug)]
struct Inner {
    file: Option<BufWriter<File>>,
    quiet: bool,
    // Nothing on the terminal (a sweep's cases: their errors are in the table).
    silent: bool,
    recent: HashMap<String, VecDeque<String>>,
}

impl LogSink {
    /// A sink that prints to stderr (only warnings and worse when `quiet`) and, if `file`
    /// is given, writes every message there.
    pub fn new(file: Option<&Path>, quiet: bool) -> Result<Self> {
        let file = file
            .map(|p| {
                File::create(p)
                    .map(BufWriter::new)
                    .map_err(|e| Error::io(p, e))
            })
            .transpose()?;
        Ok(Self {
            inner: Mutex::new(Inner {
                file,
                quiet,
                silent: false,
                recent: HashMap::new(),
            }),
        })
    }

    /// A sink that writes to `file` only, never to the terminal.
    pub fn file_only(file: &Path) -> Result<Self> {
        let s = Self::new(Some(file), true)?;
        if let Ok(mut inner) = s.inner.lock() {
            inner.silent = true;
        }
        Ok(s)
    }

    /// Records one message. Never panics (it runs inside an FFI callback).
    pub fn message(&self, instance: &str, status: fmi2Status, category: &str, text: &str) {
        let line = format!("[{instance}] {} [{category}] {text}", status.name());
        let Ok(mut inner) = self.inner.lock() else {
            return;
        };
        if !inner.silent && (!inner.quiet || status.0 >= fmi2Status::Warning.0) {
            eprintln!("{line}");
        }
        if let Some(f) = inner.file.as_mut() {
            // A failing log file must not stop the simulation; the terminal still has it.
            let _ = writeln!(f, "{line}");
        }
        let q = inner.recent.entry(instance.to_owned()).or_default();
        if q.len() == KEEP {
            q.pop_front();
        }
        q.push_back(format!("{} [{category}] {text}", status.name()));
    }

    /// A note from the master itself (not from an FMU), written to the log file and,
    /// unless quiet, the terminal.
    pub fn note(&self, text: &str) {
        let Ok(mut inner) = self.inner.lock() else {
            return;
        };
        if !inner.quiet {
            eprintln!("{text}");
        }
        if let Some(f) = inner.file.as_mut() {
            let _ = writeln!(f, "{text}");
        }
    }

    /// A warning from the master itself: like [`Self::note`], but shown with `--quiet`
    /// too (as FMU warnings are).
    pub fn warning(&self, text: &str) {
        let Ok(mut inner) = self.inner.lock() else {
            return;
        };
        if !inner.silent {
            eprintln!("warning: {text}");
        }
        if let Some(f) = inner.file.as_mut() {
            let _ = writeln!(f, "warning: {text}");
        }
    }

    /// The recent messages of `instance`, oldest first.
    pub fn recent(&self, instance: &str) -> Vec<String> {
        self.inner
            .lock()
            .ok()
            .and_then(|i| i.recent.get(instance).map(|q| q.iter().cloned().collect()))
            .unwrap_or_default()
    }

    /// Flushes the log file.
    pub fn flush(&self) {
        if let Ok(mut inner) = self.inner.lock() {
            if let Some(f) = inner.file.as_mut() {
                let _ = f.flush();
            }
        }
    }
}

impl fmi2_host::Logger for LogSink {
    fn message(&self, instance: &str, status: fmi2Status, category: &str, text: &str) {
        LogSink::message(self, instance, status, category, text)
    }

    fn recent(&self, instance: &str) -> Vec<String> {
        LogSink::recent(self, instance)
    }
}

impl Drop for LogSink {
    fn drop(&mut self) {
        self.flush();
    }
}
