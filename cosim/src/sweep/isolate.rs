//! `--isolate`: each case of a sweep in a child process of its own, so that an FMU
//! that crashes (a segfault, an abort, `exit()`), hangs past `--call-timeout` or is
//! killed ends only its case, recorded as failed with what the child said, while the
//! other cases go on.
//!
//! The child is a command the program names ([`Isolation`]); it is given the sweep
//! file, the case index and the case's folder, runs that one case with
//! [`serve_case`], and prints its record as one JSON line on stdout. A child that ends
//! any other way is a failed case whose message has the way it ended (the signal or
//! the exit status) and the last lines of its standard error: the crash report of
//! [`crate::guard`], which names the instance, the FMI function and the time.

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use super::exec::{metric_columns, run_case};
use super::spec::{Case, Sweep};
use super::table::Record;
use crate::error::{Error, Result};
use crate::identification::Methods;

/// Most characters of a child's standard error kept in a failed case's message (its
/// end: the crash report is the last thing a dying child writes).
const STDERR_KEPT: usize = 2000;

/// The command that runs one case in a child process: `program` with `args`, then
/// the sweep file, the case index and the case folder (see the module doc).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Isolation {
    /// The program (the orchestrator binary itself, for `orchestrator sweep`).
    pub program: PathBuf,
    /// Its arguments before the sweep file (the subcommand, `--call-timeout S`).
    pub args: Vec<OsString>,
}

/// Runs `case` in a child process. An interruption of this process (SIGINT/SIGTERM)
/// while the child ran is returned as `Err`, as it is not an outcome of the case.
pub fn run_case_isolated(
    sweep: &Sweep,
    case: &Case,
    metrics: &[String],
    dir: &Path,
    iso: &Isolation,
) -> std::result::Result<Record, Error> {
    let started = Instant::now();
    let output = Command::new(&iso.program)
        .args(&iso.args)
        .arg(&sweep.file)
        .arg(case.index.to_string())
        .arg(dir)
        .stdin(Stdio::null())
        .output();
    let wall_time_s = started.elapsed().as_secs_f64();
    if let Some(signal) = crate::guard::stop_signal() {
        return Err(Error::Interrupted {
            signal,
            time: f64::NAN,
        });
    }
    let failed = |message: String| Record {
        index: case.index,
        metrics: vec![None; metrics.len()],
        error: Some(message),
        wall_time_s,
    };
    let output = match output {
        Ok(o) => o,
        Err(e) => {
            return Ok(failed(format!(
                "cannot start the case's process {}: {e}",
                iso.program.display()
            )))
        }
    };
    let said = last_words(&output.stderr);
    if output.status.success() {
        let stdout = String::from_utf8_lossy(&output.stdout);
        let line = stdout.lines().rev().find(|l| !l.trim().is_empty());
        return Ok(match line.map(Record::from_json_line) {
            Some(Ok(mut r)) if r.index == case.index && r.metrics.len() == metrics.len() => {
                r.wall_time_s = wall_time_s;
                r
            }
            Some(Ok(r)) => failed(format!(
                "the case's process answered for case {} with {} metrics, not case {} with {}",
                r.index,
                r.metrics.len(),
                case.index,
                metrics.len()
            )),
            Some(Err(e)) => failed(format!("the case's process printed no record: {e}")),
            None => failed(format!(
                "the case's process printed nothing{}",
                said.map(|s| format!(": {s}")).unwrap_or_default()
            )),
        });
    }
    Ok(failed(format!(
        "the case's process {}{}",
        ended(&output.status),
        said.map(|s| format!(": {s}")).unwrap_or_default()
    )))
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

/// The child's side: runs case `index` of the sweep file in `dir` and prints its
/// record as one JSON line on stdout. The crash handlers are installed, so a crash in
/// an FMU is reported on stderr naming it before the process ends.
pub fn serve_case(file: &Path, index: u64, dir: &Path, methods: &Methods) -> Result<()> {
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
    let record = run_case(&sweep, case, &metrics, dir, methods)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", record.to_json_line())
        .and_then(|()| out.flush())
        .map_err(|e| Error::io("<stdout>", e))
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
