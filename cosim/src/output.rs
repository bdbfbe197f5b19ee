//! The output folder's bookkeeping: a lock so that two runs never write into one
//! folder, a `status.json` that says which run ended how (also after a crash, written
//! from the CSV writer thread, see [`crate::guard`]), outputs of an earlier run
//! removed before they could be taken for this run's, and files written under a
//! temporary name and renamed when complete.
//!
//! `status.json`: `{"state": "running" | "complete" | "failed" | "interrupted" |
//! "crashed" | "timed out", "message", "pid", "scenario", "runs": [{"name", "state",
//! "message"}]}`. A folder whose status says "running" while its pid is gone was left
//! by a process killed with SIGKILL (its CSVs are `<run>.csv.partial`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// Name of the lock file in the output folder.
pub const LOCK_FILE: &str = ".orchestrator.lock";
/// Name of the status file in the output folder.
pub const STATUS_FILE: &str = "status.json";

/// Writes `bytes` to `path` through `<path>.tmp` and a rename, so `path` is either
/// the old file or the whole new one.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes))
        .map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// The output folder's lock: `.orchestrator.lock` holding the pid and command line
/// of the holder; removed when dropped. A lock whose process is gone (killed) is
/// taken over.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

impl Lock {
    /// Takes the lock of `out`, or says who holds it.
    pub fn acquire(out: &Path) -> Result<Self> {
        let path = out.join(LOCK_FILE);
        let me = std::process::id();
        let cmd: Vec<String> = std::env::args().collect();
        let text = format!("{me}\n{}\n", cmd.join(" "));
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(text.as_bytes())
                        .map_err(|e| Error::io(&path, e))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let held = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut lines = held.lines();
                    let pid: Option<u32> = lines.next().and_then(|l| l.trim().parse().ok());
                    let holder_cmd = lines.next().unwrap_or("").to_owned();
                    match pid {
                        Some(pid) if pid != me && alive(pid) => {
                            return Err(Error::OutputLocked {
                                out: out.to_owned(),
                                holder: format!(
                                    "pid {pid}: {}",
                                    crate::error::shorten(&holder_cmd)
                                ),
                            });
                        }
                        // Left by a process that is gone (or unreadable): take it over.
                        _ => {
                            let _ = std::fs::remove_file(&path);
                        }
                    }
                }
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
        Err(Error::io(
            &path,
            std::io::Error::other("the lock file keeps reappearing"),
        ))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[derive(Clone, Debug, Serialize)]
struct RunStatus {
    name: String,
    state: String,
    #[serde(skip_serializing_if = "String::is_empty")]
    message: String,
}

#[derive(Clone, Debug, Serialize)]
struct Doc {
    state: String,
    #[serde(skip_serializing_if = "String::is_empty")]
    message: String,
    pid: u32,
    scenario: String,
    runs: Vec<RunStatus>,
}

/// The folder's `status.json`, rewritten at each change.
#[derive(Clone, Debug)]
pub struct Status {
    path: PathBuf,
    doc: Arc<Mutex<Doc>>,
}

impl Status {
    /// Removes what an earlier run left that this one would rewrite (`summary.json`,
    /// each run's CSV and partial CSV, the old status), writes the status "running",
    /// and registers it to be written by the crash machinery too.
    pub fn start(out: &Path, scenario: &Scenario) -> Result<Self> {
        let mut stale = vec![out.join("summary.json"), out.join(STATUS_FILE)];
        for r in &scenario.run {
            let csv = out.join(format!("{}.csv", r.name));
            stale.push(crate::record::partial_path(&csv));
            stale.push(csv);
        }
        for p in stale {
            match std::fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(Error::io(&p, e)),
            }
        }
        let s = Self {
            path: out.join(STATUS_FILE),
            doc: Arc::new(Mutex::new(Doc {
                state: "running".into(),
                message: String::new(),
                pid: std::process::id(),
                scenario: scenario.file.display().to_string(),
                runs: scenario
                    .run
                    .iter()
                    .map(|r| RunStatus {
                        name: r.name.clone(),
                        state: "not started".into(),
                        message: String::new(),
                    })
                    .collect(),
            })),
        };
        s.write()?;
        let hook = s.clone();
        crate::guard::set_status_hook(Some(Box::new(move |state, msg| {
            // From the CSV writer thread as the process ends: the running run and
            // the whole scenario end with `state`.
            if let Ok(mut d) = hook.doc.try_lock() {
                for r in d.runs.iter_mut().filter(|r| r.state == "running") {
                    r.state = state.into();
                    r.message = msg.into();
                }
                d.state = state.into();
                d.message = msg.into();
            }
            let _ = hook.write();
        })));
        Ok(s)
    }

    fn write(&self) -> Result<()> {
        let text = {
            let d = self.doc.lock().unwrap_or_else(|e| e.into_inner());
            serde_json::to_string_pretty(&*d).expect("plain values")
        };
        write_atomically(&self.path, (text + "\n").as_bytes())
    }

    /// Sets the state of run `name` (best effort: a failing status write must not
    /// hide the run's own result).
    pub fn run(&self, name: &str, state: &str, message: &str) {
        if let Ok(mut d) = self.doc.lock() {
            if let Some(r) = d.runs.iter_mut().find(|r| r.name == name) {
                r.state = state.into();
                r.message = message.into();
            }
        }
        let _ = self.write();
    }

    /// Sets the scenario's final state.
    pub fn finish(&self, state: &str, message: &str) {
        if let Ok(mut d) = self.doc.lock() {
            d.state = state.into();
            d.message = message.into();
        }
        let _ = self.write();
    }
}
