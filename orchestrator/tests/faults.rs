//! The master under faults, through the real `orchestrator` binary and the
//! fault-injecting test FMU (`examples/fault_fmu.rs`): crashes, exits, hangs and
//! signals keep every recorded row and say which FMU call failed.

mod common;
use common::fault::{model::function, model::kind, *};

/// (header, data rows) of a CSV, asserting its last line is complete.
fn complete_csv(path: &std::path::Path) -> Vec<Vec<f64>> {
    let (lines, ends_with_newline) = lines(path);
    assert!(
        ends_with_newline || lines.len() <= 1,
        "{}: last line truncated: {:?}",
        path.display(),
        lines.last()
    );
    assert_eq!(lines[0], "time,a.y,b.y");
    lines[1..]
        .iter()
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 3, "incomplete row {l:?}");
            v
        })
        .collect()
}

#[test]
fn the_fault_fmu_behaves_until_told_otherwise() {
    let d = tempfile::tempdir().unwrap();
    let a = fault_fmu(d.path(), "a", None);
    let s = two_fmu_scenario(d.path(), &a, &a, "", "", (1.0, 0.1), "");
    let out = d.path().join("out");
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = complete_csv(&out.join("r.csv"));
    assert_eq!(rows.len(), 11);
    // a.y = t; b.y integrates 1 + a.y = t + t²/2 (explicit: a.y is held over a step).
    assert!((rows[10][1] - 1.0).abs() < 1e-12, "{:?}", rows[10]);
    assert!(rows[10][2] > 1.4 && rows[10][2] < 1.5, "{:?}", rows[10]);

    let s = two_fmu_scenario(
        d.path(),
        &a,
        &a,
        "",
        &format!("fault = {}, fault_at = 0.5", kind::ERROR),
        (1.0, 0.1),
        "",
    );
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        e.contains("instance \"b\": fmi2DoStep answered fmi2Error at t = 0.5"),
        "{e}"
    );
    let _ = function::DO_STEP;
}

/// Runs `a -> b` on (stop, step) with `fault` in b's `fault_in` at `fault_at`;
/// returns the output folder and the process's output.
fn crash_run(
    d: &std::path::Path,
    fault: i32,
    fault_in: i32,
    fault_at: f64,
    grid: (f64, f64),
    args: &[&str],
) -> (std::path::PathBuf, std::process::Output) {
    let a = fault_fmu(d, "a", None);
    let s = two_fmu_scenario(
        d,
        &a,
        &a,
        "",
        &format!("fault = {fault}, fault_in = {fault_in}, fault_at = {fault_at}"),
        grid,
        "",
    );
    let out = d.join("out");
    let mut all = vec![
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    all.extend_from_slice(args);
    let o = orchestrator(&all);
    (out, o)
}

fn status(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("status.json")).unwrap()).unwrap()
}

/// The rows of a run that ended at `last` (every step of 0.01 from 0 up to it).
fn assert_rows_up_to(out: &std::path::Path, last: f64) {
    let rows = complete_csv(&out.join("r.csv"));
    let n = (last / 0.01).round() as usize + 1;
    assert_eq!(rows.len(), n, "rows up to t = {last}");
    assert!((rows[n - 1][0] - last).abs() < 1e-9, "{:?}", rows[n - 1]);
    assert!(
        !out.join("summary.json").exists(),
        "no summary for an incomplete run"
    );
}

#[test]
fn a_crash_in_do_step_keeps_every_row_and_names_the_fmu_call_and_time() {
    for (fault, signal, name) in [
        (kind::SEGFAULT, libc::SIGSEGV, "SIGSEGV"),
        (kind::ABORT, libc::SIGABRT, "SIGABRT"),
        (kind::SIGBUS, libc::SIGBUS, "SIGBUS"),
        (kind::SIGFPE, libc::SIGFPE, "SIGFPE"),
    ] {
        let d = tempfile::tempdir().unwrap();
        let (out, o) = crash_run(d.path(), fault, function::DO_STEP, 1.46, (3.0, 0.01), &[]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(signal_of(&o), Some(signal), "{e}");
        assert!(
            e.contains(&format!("FMU instance \"b\" crashed ({name}"))
                && e.contains("in fmi2DoStep at t = 1.46"),
            "{e}"
        );
        assert_rows_up_to(&out, 1.46);
        let st = status(&out);
        assert_eq!(st["state"], "crashed", "{st}");
        assert_eq!(st["runs"][0]["state"], "crashed", "{st}");
        assert!(
            st["message"]
                .as_str()
                .unwrap()
                .contains("fmi2DoStep at t = 1.46"),
            "{st}"
        );
    }
}

#[test]
fn an_fmu_calling_exit_keeps_every_row_and_its_exit_status() {
    let d = tempfile::tempdir().unwrap();
    let (out, o) = crash_run(
        d.path(),
        kind::EXIT,
        function::DO_STEP,
        1.46,
        (3.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("FMU instance \"b\" called exit() in fmi2DoStep at t = 1.46"),
        "{e}"
    );
    assert_rows_up_to(&out, 1.46);
    assert_eq!(status(&out)["state"], "crashed");
}

#[test]
fn crashes_in_instantiate_get_real_and_free_instance_are_named() {
    let d = tempfile::tempdir().unwrap();
    let (out, o) = crash_run(
        d.path(),
        kind::SEGFAULT,
        function::FREE_INSTANCE,
        0.0,
        (1.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(signal_of(&o), Some(libc::SIGSEGV), "{e}");
    assert!(
        e.contains("FMU instance \"b\" crashed (SIGSEGV")
            && e.contains("in fmi2FreeInstance at t = 1"),
        "{e}"
    );
    // Every row was written before the instances were freed.
    assert_eq!(complete_csv(&out.join("r.csv")).len(), 101);

    let (out, o) = crash_run(
        d.path(),
        kind::ABORT,
        function::GET_REAL,
        0.5,
        (1.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(signal_of(&o), Some(libc::SIGABRT), "{e}");
    assert!(e.contains("in fmi2GetReal at t = 0.5"), "{e}");
    // The row of 0.5 was not complete when b's outputs were read.
    assert_eq!(complete_csv(&out.join("r.csv")).len(), 50);

    let a = fault_fmu(d.path(), "a", None);
    let b = fault_fmu(d.path(), "b", Some("fault = 1\nfault_in = 1\n"));
    let s = two_fmu_scenario(d.path(), &a, &b, "", "", (1.0, 0.01), "");
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(signal_of(&o), Some(libc::SIGSEGV), "{e}");
    assert!(
        e.contains(
            "FMU instance \"b\" crashed (SIGSEGV, segmentation fault) in fmi2Instantiate at t = 0"
        ),
        "{e}"
    );
    assert_eq!(status(&out)["state"], "crashed");
}

/// Starts the orchestrator on a scenario whose b hangs in fmi2DoStep at t = 1, and
/// waits until it is hanging there (its status file says running and the FMU log
/// holds no more news: polled, then a second's margin for the 100 steps before).
fn start_hanging(d: &std::path::Path, out: &std::path::Path, args: &[&str]) -> std::process::Child {
    let a = fault_fmu(d, "a", None);
    let s = two_fmu_scenario(
        d,
        &a,
        &a,
        "",
        &format!("fault = {}, fault_at = 1.0", kind::HANG),
        (3.0, 0.01),
        "",
    );
    let mut all = vec![
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    all.extend_from_slice(args);
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .args(&all)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    while !out.join("status.json").exists() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_secs(1));
    child
}

#[test]
fn sigterm_during_a_hung_fmu_call_keeps_every_row_and_says_which_call_hung() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let child = start_hanging(d.path(), &out, &[]);
    // SAFETY: signalling our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(signal_of(&o), Some(libc::SIGTERM), "{e}");
    assert!(
        e.contains("SIGTERM: FMU instance \"b\" did not return from fmi2DoStep at t = 1"),
        "{e}"
    );
    assert_rows_up_to(&out, 1.0);
    assert_eq!(status(&out)["state"], "interrupted");
}

#[test]
fn call_timeout_names_the_hung_call_and_keeps_every_row() {
    let d = tempfile::tempdir().unwrap();
    let (out, o) = crash_run(
        d.path(),
        kind::HANG,
        function::DO_STEP,
        1.0,
        (3.0, 0.01),
        &["--call-timeout", "0.5"],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(124), "{e}");
    assert!(
        e.contains(
            "FMU instance \"b\": fmi2DoStep at t = 1 did not return within 0.5 s (--call-timeout)"
        ),
        "{e}"
    );
    assert_rows_up_to(&out, 1.0);
    let st = status(&out);
    assert_eq!(st["state"], "timed out", "{st}");
}

#[test]
fn a_second_run_into_a_busy_folder_is_refused_naming_the_holder() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let mut first = start_hanging(d.path(), &out, &[]);
    let before = std::fs::read(out.join("r.csv.partial")).ok();
    let s = d.path().join("scenario.toml");
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        e.contains("is in use by another orchestrator run (pid ")
            && e.contains(&format!("pid {}:", first.id())),
        "{e}"
    );
    assert!(e.len() < 2000, "{e}");
    // The second run touched nothing of the first's.
    assert_eq!(std::fs::read(out.join("r.csv.partial")).ok(), before);
    assert_eq!(status(&out)["pid"], first.id());
    first.kill().unwrap();
    first.wait().unwrap();
    // The lock of a killed run is taken over; the new run's outputs replace the old.
    let a = fault_fmu(d.path(), "a", None);
    let s = two_fmu_scenario(d.path(), &a, &a, "", "", (0.1, 0.01), "");
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(complete_csv(&out.join("r.csv")).len(), 11);
    assert!(!out.join("r.csv.partial").exists());
    assert_eq!(status(&out)["state"], "complete");
}

#[test]
fn a_failed_rerun_leaves_no_stale_summary_or_csv() {
    let d = tempfile::tempdir().unwrap();
    let a = fault_fmu(d.path(), "a", None);
    let out = d.path().join("out");
    let s = two_fmu_scenario(
        d.path(),
        &a,
        &a,
        "",
        "",
        (1.0, 0.01),
        "[[run]]\nname = \"second\"\nrecord = [\"a.y\"]\n",
    );
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("summary.json").exists() && out.join("second.csv").exists());
    assert_eq!(status(&out)["state"], "complete");

    let s = two_fmu_scenario(
        d.path(),
        &a,
        &a,
        "",
        &format!("fault = {}, fault_at = 0.5", kind::ERROR),
        (1.0, 0.01),
        "[[run]]\nname = \"second\"\nrecord = [\"a.y\"]\n",
    );
    let o = orchestrator(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(!o.status.success());
    assert!(
        !out.join("summary.json").exists(),
        "stale summary.json left"
    );
    assert!(!out.join("second.csv").exists(), "stale second.csv left");
    assert_eq!(complete_csv(&out.join("r.csv")).len(), 51);
    let st = status(&out);
    assert_eq!(st["state"], "failed", "{st}");
    assert_eq!(st["runs"][0]["state"], "failed", "{st}");
    assert!(
        st["runs"][0]["message"]
            .as_str()
            .unwrap()
            .contains("fmi2DoStep answered fmi2Error at t = 0.5"),
        "{st}"
    );
    assert_eq!(st["runs"][1]["state"], "not started", "{st}");
}

#[test]
fn discard_with_terminated_ends_the_run_normally_and_plain_discard_names_the_step() {
    let d = tempfile::tempdir().unwrap();
    let (out, o) = crash_run(
        d.path(),
        kind::DISCARD_TERMINATED,
        function::DO_STEP,
        0.5,
        (1.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    let rows = complete_csv(&out.join("r.csv"));
    assert_eq!(rows.len(), 51);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let run = &summary["runs"][0];
    assert_eq!(run["steps"], 50, "{summary}");
    assert_eq!(run["stop"], 0.5, "{summary}");
    assert_eq!(run["ended_early"]["instance"], "b", "{summary}");
    assert_eq!(run["ended_early"]["last_successful_time"], 0.5, "{summary}");
    assert_eq!(status(&out)["runs"][0]["state"], "ended early");
    let log = std::fs::read_to_string(out.join("fmu.log")).unwrap();
    assert!(
        log.contains("ended early at t = 0.5: instance \"b\" asked to end the simulation"),
        "{log}"
    );

    let (_, o) = crash_run(
        d.path(),
        kind::DISCARD,
        function::DO_STEP,
        0.5,
        (1.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        e.contains(
            "instance \"b\": fmi2DoStep answered fmi2Discard for the step from t = 0.5 to t = 0.51"
        ),
        "{e}"
    );
}

#[test]
fn after_an_initialization_failure_no_instance_gets_a_forbidden_call() {
    let d = tempfile::tempdir().unwrap();
    let (out, o) = crash_run(
        d.path(),
        kind::ERROR,
        function::EXIT_INITIALIZATION_MODE,
        0.0,
        (1.0, 0.01),
        &[],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("instance \"b\": fmi2ExitInitializationMode answered fmi2Error"),
        "{e}"
    );
    // a is still in initialization mode: fmi2Terminate is not allowed there (FMI 2.0
    // section 4.2.4), only fmi2FreeInstance.
    let log = std::fs::read_to_string(out.join("fmu.log")).unwrap();
    assert!(
        !log.contains("[a] fmi2Error"),
        "the innocent FMU logged an error:\n{log}"
    );
    assert!(!e.contains("[a] fmi2Error"), "{e}");
}

/// A sweep's step threads each have their own call record: with two cases running at
/// once, the crash of one is named by its own call and time, not by whatever the other
/// thread was calling (one record per process once mixed them up).
#[test]
fn a_crash_in_a_sweep_names_the_call_of_its_own_thread() {
    let d = tempfile::tempdir().unwrap();
    let a = fault_fmu(d.path(), "a", None);
    let s = two_fmu_scenario(
        d.path(),
        &a,
        &a,
        "",
        &format!("fault_in = {}, fault_at = 1.4567", function::DO_STEP),
        (3.0, 0.0001),
        "",
    );
    let sweep = d.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "extends = {:?}\n[sweep]\n[[sweep.axis]]\nname = \"b.fault\"\nvalues = [{}, {}]\n",
            s.display().to_string(),
            kind::NONE,
            kind::SEGFAULT
        ),
    )
    .unwrap();
    // Misattribution needs the other thread to call at the wrong moment: several runs.
    for run in 0..3 {
        let o = sweep_into(&sweep, &d.path().join(format!("out{run}")), "2", &[]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(signal_of(&o), Some(libc::SIGSEGV), "{e}");
        assert!(
            e.contains("FMU instance \"b\" crashed (SIGSEGV")
                && e.contains("in fmi2DoStep at t = 1.4567"),
            "run {run}: {e}"
        );
    }
}
