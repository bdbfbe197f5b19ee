//! `orchestrator sweep --isolate`: an FMU that segfaults, calls `exit()` or hangs ends
//! only its case, recorded as failed with the instance, the call and the time, while
//! the other cases run (issue 19, point 2). Without `--isolate` the same crash ends the
//! whole sweep, as it ends a run.

mod common;
use common::fault::{model::function, model::kind, *};

/// A sweep of the two-FMU fault scenario over `b.fault` (at t = 0.5 in fmi2DoStep).
fn fault_sweep(d: &std::path::Path, faults: &[i32]) -> std::path::PathBuf {
    let a = fault_fmu(d, "a", None);
    two_fmu_scenario(
        d,
        &a,
        &a,
        "",
        &format!("fault_in = {}, fault_at = 0.5", function::DO_STEP),
        (1.0, 0.01),
        "",
    );
    let sweep = d.join("sweep.toml");
    let values: Vec<String> = faults.iter().map(i32::to_string).collect();
    std::fs::write(
        &sweep,
        format!(
            "extends = \"scenario.toml\"\n[sweep]\n[[sweep.axis]]\nname = \"b.fault\"\nvalues = [{}]\n",
            values.join(", ")
        ),
    )
    .unwrap();
    sweep
}

/// `cases.csv` as (status, error) by case, with the header checked.
fn outcomes(out: &std::path::Path) -> Vec<(String, String)> {
    let mut r = csv::Reader::from_path(out.join("cases.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (index, status, error) = (col("index"), col("status"), col("error"));
    r.records()
        .enumerate()
        .map(|(i, row)| {
            let row = row.unwrap();
            assert_eq!(row[index].parse::<usize>().unwrap(), i);
            (row[status].to_owned(), row[error].to_owned())
        })
        .collect()
}

#[test]
fn isolated_cases_that_crash_exit_or_hang_fail_alone_naming_the_fmu_call_and_time() {
    let d = tempfile::tempdir().unwrap();
    let faults = [
        kind::NONE,
        kind::SEGFAULT,
        kind::NONE,
        kind::EXIT,
        kind::HANG,
        kind::ABORT,
        kind::NONE,
    ];
    let sweep = fault_sweep(d.path(), &faults);
    let out = d.path().join("out");
    let o = sweep_into(&sweep, &out, "2", &["--isolate", "--call-timeout", "1"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    let got = outcomes(&out);
    assert_eq!(got.len(), faults.len());
    for (i, (status, error)) in got.iter().enumerate() {
        let expect: &[&str] = match faults[i] {
            kind::NONE => {
                assert_eq!((status.as_str(), error.as_str()), ("ok", ""), "case {i}");
                continue;
            }
            kind::SEGFAULT => &[
                "the case's process was killed by SIGSEGV (segmentation fault)",
                "FMU instance \"b\" crashed (SIGSEGV, segmentation fault) in fmi2DoStep at t = 0.5",
            ],
            kind::ABORT => &[
                "the case's process was killed by SIGABRT (abort)",
                "FMU instance \"b\" crashed (SIGABRT, abort) in fmi2DoStep at t = 0.5",
            ],
            kind::EXIT => &[
                "the case's process exited with status",
                "FMU instance \"b\" called exit() in fmi2DoStep at t = 0.5",
            ],
            kind::HANG => &[
                "the case's process exited with status 124",
                "FMU instance \"b\": fmi2DoStep at t = 0.5 did not return within 1 s (--call-timeout)",
            ],
            _ => unreachable!(),
        };
        assert_eq!(status, "failed", "case {i}: {error}");
        for part in expect {
            assert!(error.contains(part), "case {i}: {error:?} lacks {part:?}");
        }
    }
    // The summary counts them, and no case's folder is left behind.
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(summary["failed"], 4, "{summary}");
    assert!(!out.join(".work").exists());
}

#[test]
fn without_isolate_a_crashing_case_ends_the_sweep_and_with_it_the_sweep_goes_on() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fault_sweep(d.path(), &[kind::NONE, kind::SEGFAULT, kind::NONE]);
    let out = d.path().join("out");
    let o = sweep_into(&sweep, &out, "1", &[]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(signal_of(&o), Some(libc::SIGSEGV), "{e}");
    assert!(!out.join("cases.csv").exists());
    // Started again with --isolate, it resumes from the journal (case 0 done) and ends.
    let o = sweep_into(&sweep, &out, "1", &["--isolate"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = outcomes(&out);
    assert_eq!(got[0].0, "ok");
    assert_eq!(got[1].0, "failed");
    assert_eq!(got[2].0, "ok");
}

/// A kept case run in a child process writes its run CSVs into its folder (the child
/// is told so: without, its rows stay in memory); the others leave no folder.
#[test]
fn isolated_cases_kept_with_keep_csv_have_their_csvs() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fault_sweep(d.path(), &[kind::NONE, kind::NONE]);
    let out = d.path().join("out");
    let o = sweep_into(&sweep, &out, "2", &["--isolate", "--keep-csv", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(outcomes(&out).iter().all(|(status, _)| status == "ok"));
    let csvs = |case: &str| -> Vec<String> {
        std::fs::read_dir(out.join("cases").join(case))
            .map(|rd| {
                rd.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| n.ends_with(".csv"))
                    .collect()
            })
            .unwrap_or_default()
    };
    assert!(!csvs("1").is_empty(), "case 1 kept no CSV");
    assert!(!out.join("cases").join("0").exists());
}

/// Whether a process whose command line mentions `needle` still runs.
fn running_with(needle: &str) -> bool {
    std::fs::read_dir("/proc").unwrap().flatten().any(|e| {
        std::fs::read(e.path().join("cmdline"))
            .map(|c| String::from_utf8_lossy(&c).contains(needle))
            .unwrap_or(false)
    })
}

#[test]
fn sigterm_to_the_sweep_alone_kills_its_hung_child_and_a_resume_runs_the_case_again() {
    let d = tempfile::tempdir().unwrap();
    let sweep = fault_sweep(d.path(), &[kind::NONE, kind::HANG]);
    let out = d.path().join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .args(["--quiet", "sweep", sweep.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--jobs", "1", "--no-figures", "--isolate"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Case 0 journaled, case 1 hung in its child (no --call-timeout).
    let journal = out.join("journal.jsonl");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::fs::read_to_string(&journal).map_or(0, |j| j.lines().count()) < 2 {
        assert!(std::time::Instant::now() < deadline, "case 0 never ended");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    // SAFETY: kill(2) on the pid of a child this test spawned and has not reaped.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGTERM) }, 0);
    let started = std::time::Instant::now();
    let status = child.wait().unwrap();
    assert!(
        started.elapsed() < std::time::Duration::from_secs(10),
        "the sweep took {:?} to stop",
        started.elapsed()
    );
    assert!(!status.success());
    let mut e = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut e).unwrap();
    assert!(e.contains("stopped by SIGTERM"), "{e}");
    // The hung case's child is gone, not orphaned.
    std::thread::sleep(std::time::Duration::from_millis(200));
    assert!(
        !running_with(out.to_str().unwrap()),
        "a case's process outlived the sweep"
    );
    // Resumed with a call timeout, case 1 runs again (it was not journaled) and fails
    // by the timeout; case 0 comes from the journal.
    let o = sweep_into(&sweep, &out, "1", &["--isolate", "--call-timeout", "0.5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = outcomes(&out);
    assert_eq!(got[0].0, "ok");
    assert_eq!(got[1].0, "failed");
    assert!(
        got[1].1.contains("did not return within 0.5 s"),
        "{}",
        got[1].1
    );
}
