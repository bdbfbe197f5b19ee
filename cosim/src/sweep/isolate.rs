//! `--isolate`: each case of a sweep in a child process of its own, so that an FMU
//! that crashes (a segfault, an abort, `exit()`), hangs past `--call-timeout` or is
//! killed ends only its case, recorded as failed with what the child said, while the
//! other cases go on.
//!
//! The child is a command the program names ([`Isolation`]); it is given the sweep
//! file, the case index and the case's folder, runs that one case with
//! [`serve_case`], and writes its record with the sweep's fingerprint to
//! [`RECORD_FILE`] in that folder (a file, not stdout, which an FMU may write to). A
//! child that ends any other way is a failed case whose message has the way it ended
//! (the signal or the exit status) and the last lines of its standard error: the crash
//! report of [`crate::guard`], which names the instance, the FMI function and the time.
//!
//! What is not an outcome of the case stops the sweep instead of being journaled (a
//! journaled case is never run again): a child that cannot be started, a child that
//! read another sweep (the file or a base it extends was edited since the sweep
//! started: its fingerprint differs), and an interruption. On SIGINT or SIGTERM the
//! running children are killed, so the sweep ends at once; their cases run again when
//! it is resumed.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use super::exec::{metric_columns, run_case};
use super::spec::{Case, Sweep};
use super::table::{fingerprint, Record};
use crate::error::{Error, Result};
use crate::identification::Methods;

/// Most characters of a child's standard error kept in a failed case's message (its
/// end: the crash report is the last thing a dying child writes).
const STDERR_KEPT: usize = 2000;

/// The file in a case's folder that an isolated case's process writes its record to.
pub const RECORD_FILE: &str = "record.json";

/// The flag, after [`Isolation::args`], by which a child is told to write the case's
/// CSVs (a case kept with `--keep-csv`); without it the rows stay in memory.
pub const KEEP_CSV_FLAG: &str = "--keep-csv";

/// How often a waiting worker looks at its child and at the stop signal.
const POLL: Duration = Duration::from_millis(5);

/// The command that runs one case in a child process: `program` with `args`, then
/// [`KEEP_CSV_FLAG`] for a kept case, `--`, the sweep file, the case index and the
/// case folder (see the module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Isolation {
    /// The program (the orchestrator binary itself, for `orchestrator sweep`).
    pub program: PathBuf,
    /// Its arguments before the sweep file (the subcommand, `--call-timeout S`).
    pub args: Vec<OsString>,
}

/// Runs `case` in a child process. An interruption of this process (SIGINT/SIGTERM),
/// a child that cannot start and a child that ran another sweep are returned as `Err`:
/// they are not outcomes of the case (see the module doc).
pub fn run_case_isolated(
    sweep: &Sweep,
    case: &Case,
    metrics: &[String],
    dir: &Path,
    keep_csv: bool,
    iso: &Isolation,
) -> std::result::Result<Record, Error> {
    let started = Instant::now();
    let record_path = dir.join(RECORD_FILE);
    let _ = std::fs::remove_file(&record_path);
    let mut child = Command::new(&iso.program)
        .args(&iso.args)
        .args(keep_csv.then_some(KEEP_CSV_FLAG))
        .arg("--")
        .arg(&sweep.file)
        .arg(case.index.to_string())
        .arg(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| Error::io(&iso.program, e))?;
    // Read on a thread, so a child writing much to stderr never blocks on the pipe.
    let mut pipe = child.stderr.take().expect("stderr is piped");
    let reader = std::thread::spawn(move || {
        let mut buf = Vec::new();
        let _ = pipe.read_to_end(&mut buf);
        buf
    });
    let status = loop {
        if let Some(signal) = crate::guard::stop_signal() {
            let _ = child.kill();
            let _ = child.wait();
            return Err(interrupted(signal));
        }
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) => std::thread::sleep(POLL),
            Err(e) => {
                let _ = child.kill();
                return Err(Error::io(&iso.program, e));
            }
        }
    };
    let stderr = reader.join().unwrap_or_default();
    if let Some(signal) = crate::guard::stop_signal().or_else(|| stopped_by(&status)) {
        return Err(interrupted(signal));
    }
    // A failed case's time is the child's life; a case that ran reports its own.
    let wall_time_s = started.elapsed().as_secs_f64();
    let failed = |message: String| Record {
        index: case.index,
        metrics: vec![None; metrics.len()],
        error: Some(message),
        wall_time_s,
    };
    let said = last_words(&stderr);
    if !status.success() {
        return Ok(failed(format!(
            "the case's process {}{}",
            ended(&status),
            said.map(|s| format!(": {s}")).unwrap_or_default()
        )));
    }
    let answer = std::fs::read_to_string(&record_path)
        .map_err(|e| e.to_string())
        .and_then(|text| serde_json::from_str::<Value>(&text).map_err(|e| e.to_string()));
    let answer = match answer {
        Ok(v) => v,
        Err(e) => {
            return Ok(failed(format!(
                "the case's process ended without writing its record ({e}){}",
                said.map(|s| format!(": {s}")).unwrap_or_default()
            )))
        }
    };
    let expected = fingerprint(sweep, metrics);
    if answer["fingerprint"] != expected.as_str() {
        return Err(Error::Invalid {
            context: sweep.file.display().to_string(),
            message: format!(
                "the case's process for case {} read another sweep (fingerprint {}, not \
                 {expected}): the file or a base it extends changed since this sweep \
                 started; start the sweep again",
                case.index, answer["fingerprint"]
            ),
        });
    }
    Ok(match Record::from_json(&answer["record"]) {
        Ok(r) if r.index == case.index && r.metrics.len() == metrics.len() => r,
        Ok(r) => failed(format!(
            "the case's process answered for case {} with {} metrics, not case {} with {}",
            r.index,
            r.metrics.len(),
            case.index,
            metrics.len()
        )),
        Err(e) => failed(format!("the case's process wrote no record: {e}")),
    })
}

fn interrupted(signal: i32) -> Error {
    Error::Interrupted {
        signal,
        time: f64::NAN,
    }
}

/// The signal, when a child was ended by SIGINT or SIGTERM (killed by it, or exited
/// with 128 + it after handling it): the user stopped the sweep, not the case.
fn stopped_by(status: &std::process::ExitStatus) -> Option<i32> {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        let stop = [libc::SIGINT, libc::SIGTERM];
        if let Some(sig) = status.signal().filter(|s| stop.contains(s)) {
            return Some(sig);
        }
        if let Some(sig) = status.code().map(|c| c - 128).filter(|s| stop.contains(s)) {
            return Some(sig);
        }
    }
    let _ = status;
    None
}

/// How a child that did not succeed ended: by a signal, or with an exit status.
fn ended(status: &std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            let (name, what) = crate::guard::signal_name(sig);
            return format!("was killed by {name} ({what})");
        }
    }
    match status.code() {
        Some(c) => format!("exited with status {c}"),
        None => "ended".to_owned(),
    }
}

/// The end of a child's standard error as one line (it becomes a CSV cell).
fn last_words(stderr: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(stderr);
    let joined = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    if joined.is_empty() {
        return None;
    }
    Some(match joined.char_indices().rev().nth(STDERR_KEPT - 1) {
        None => joined,
        Some((i, _)) => format!("... {}", &joined[i..]),
    })
}

/// The child's side: runs case `index` of the sweep file in `dir` (its CSVs written
/// there if `keep_csv`, see [`super::exec::run_case`]) and writes its record, with the
/// sweep's fingerprint, to [`RECORD_FILE`] there (through a temporary name, so a record
/// is whole or absent). The crash handlers are installed, so a crash
/// in an FMU is reported on stderr naming it before the process ends.
pub fn serve_case(
    file: &Path,
    index: u64,
    dir: &Path,
    keep_csv: bool,
    methods: &Methods,
) -> Result<()> {
    crate::guard::install();
    // The check of case 0 (for the metric columns) and the case's runs unpack each FMU
    // once.
    let _reuse = fmi2_host::ReuseUnpacked::begin();
    let sweep = Sweep::load(file)?;
    let case = sweep
        .cases
        .get(index as usize)
        .ok_or_else(|| Error::Invalid {
            context: file.display().to_string(),
            message: format!(
                "case {index} does not exist (the sweep has {} cases)",
                sweep.cases.len()
            ),
        })?;
    let metrics = metric_columns(&sweep, methods)?;
    let record = run_case(&sweep, case, &metrics, dir, keep_csv, methods)?;
    let answer =
        json!({ "fingerprint": fingerprint(&sweep, &metrics), "record": record.to_json() });
    crate::output::write_atomically(&dir.join(RECORD_FILE), answer.to_string().as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_childs_last_words_are_one_line_ending_with_what_it_said_last() {
        assert_eq!(last_words(b""), None);
        assert_eq!(last_words(b"\n  \n"), None);
        assert_eq!(
            last_words(b"warning: x\n\nFMU instance \"b\" crashed (SIGSEGV)\n").as_deref(),
            Some("warning: x FMU instance \"b\" crashed (SIGSEGV)")
        );
        let long = format!("{}\nthe end\n", "x".repeat(5000));
        let w = last_words(long.as_bytes()).unwrap();
        assert!(w.starts_with("... ") && w.ends_with("x the end"), "{w}");
        assert_eq!(w.chars().count(), "... ".len() + STDERR_KEPT);
    }
}
