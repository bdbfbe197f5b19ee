//! The identification stage and the `identify` subcommand: the plumbing errors of a
//! scenario (each named before anything runs) and the fit on a recorded CSV.

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

fn scenario_error(dir: &Path, extra: &str) -> String {
    let fmu = build_test_fmu(dir, "t", &[]);
    let text = format!(
        "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"{}\"\n\
         [[run]]\nname = \"movement\"\nrecord = [\"a.x\", \"a.y\", \"a.u\"]\n\
         [[run]]\nname = \"later\"\n{extra}",
        fmu.display()
    );
    let s = write_scenario(dir, &text);
    run(&s, dir).unwrap_err().to_string()
}

const FIT: &str = "[[identification]]\nname = \"joint\"\nrun = \"movement\"\n\
    model = \"rigid_pendulum\"\nangle = \"a.x\"\nvelocity = \"a.y\"\ntorque = \"a.u\"\ngravity = 9.81\n";

#[test]
fn scenario_errors_name_the_problem() {
    let d = tempfile::tempdir().unwrap();
    // A later run uses an identification that does not exist.
    let e = scenario_error(d.path(), "use_identified = [\"jiont\"]\n");
    assert!(e.contains("no [[identification]] named \"jiont\""), "{e}");
    // ... or one fitted on a run that comes after it.
    let e = scenario_error(
        d.path(),
        &format!(
            "use_identified = [\"joint\"]\n{}",
            FIT.replace("\"movement\"", "\"later\"")
        ),
    );
    assert!(e.contains("must come before this run"), "{e}");
    // The fitted run does not record a column.
    let e = scenario_error(d.path(), &FIT.replace("\"a.u\"", "\"a.gain\""));
    assert!(e.contains("does not record \"a.gain\""), "{e}");
    // An unknown run, with a suggestion.
    let e = scenario_error(
        d.path(),
        &FIT.replace("run = \"movement\"", "run = \"movment\""),
    );
    assert!(
        e.contains("movment") && e.contains("did you mean movement"),
        "{e}"
    );
    // An unknown quantity, listing the known ones.
    let e = scenario_error(
        d.path(),
        &format!("{FIT}assign = {{ \"a.gain\" = \"weight\" }}\n"),
    );
    assert!(
        e.contains("unknown quantity") && e.contains("inertia"),
        "{e}"
    );
    // An assignment to a variable that cannot be set is caught by the plan of the
    // run that uses it, before anything runs.
    let e = scenario_error(
        d.path(),
        &format!("use_identified = [\"joint\"]\n{FIT}assign = {{ \"a.y\" = \"mass\" }}\n"),
    );
    assert!(e.contains("a.y") && e.contains("output"), "{e}");
}

/// A pendulum I th'' + G sin th = u, integrated finely under u held over each 10 ms
/// sample, written as a CSV with a time column.
fn pendulum_csv(path: &Path, inertia: f64, gravity_torque: f64) {
    let h = 0.01;
    let (mut th, mut om) = (0.3_f64, 0.0_f64);
    let mut text = String::from("time,angle,velocity,torque_a,torque_b\n");
    for k in 0..2000 {
        let t = k as f64 * h;
        let u = 1.2 + 0.6 * (2.0 * t).sin() + 0.25 * (6.0 * t).sin();
        // Split the known torque over two columns, which the CLI sums.
        text += &format!("{t},{th},{om},{},{}\n", 0.25 * u, 0.75 * u);
        let dt = h / 200.0;
        for _ in 0..200 {
            let f = |th: f64| (u - gravity_torque * th.sin()) / inertia;
            let (k1t, k1o) = (om, f(th));
            let (k2t, k2o) = (om + 0.5 * dt * k1o, f(th + 0.5 * dt * k1t));
            let (k3t, k3o) = (om + 0.5 * dt * k2o, f(th + 0.5 * dt * k2t));
            let (k4t, k4o) = (om + dt * k3o, f(th + dt * k3t));
            th += dt / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
            om += dt / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
        }
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn identify_subcommand_fits_a_recorded_movement() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("movement.csv");
    pendulum_csv(&csv, 0.08, 2.5);
    let out = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .args(["identify"])
        .arg(&csv)
        .args(["--angle", "angle", "--velocity", "velocity"])
        .args([
            "--torque", "torque_a", "--torque", "torque_b", "--after", "1.0",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let id: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (i, g) = (
        id["inertia"].as_f64().unwrap(),
        id["gravity_torque"].as_f64().unwrap(),
    );
    // 10 ms samples: the fit's O(h²) discretization error is a few 1e-4.
    assert!((i / 0.08 - 1.0).abs() < 2e-3, "{id}");
    assert!((g / 2.5 - 1.0).abs() < 2e-3, "{id}");
    let (m, l) = (id["mass"].as_f64().unwrap(), id["length"].as_f64().unwrap());
    assert!((m * l * l / i - 1.0).abs() < 1e-12 && (m * 9.81 * l / g - 1.0).abs() < 1e-12);

    // A misspelt column: non-zero exit, the name and the closest ones.
    let out = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .arg("identify")
        .arg(&csv)
        .args([
            "--angle",
            "angel",
            "--velocity",
            "velocity",
            "--torque",
            "torque_a",
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("no column \"angel\"") && e.contains("angle"),
        "{e}"
    );
}
