//! scenarios/robust.toml end to end through the binary (issue 16): the nominal design
//! beside the robust one on patients over +-30 % of arm26's m, l, the input bound, and
//! the sensor in the loop (a 4096-count encoder, then with noise). The FMUs are built
//! with `cargo fmu` when missing or stale.

mod common;

use cosim::scenario::Scenario;
use elbow_experiment::paper;

/// scenarios/robust.toml.
fn robust_toml() -> std::path::PathBuf {
    paper::paper_scenario()
        .parent()
        .unwrap()
        .join("robust.toml")
}

/// `orchestrator run scenarios/robust.toml`: summary.json, and the folder holding the
/// run CSVs (`out/<run>.csv`).
fn run_robust() -> (serde_json::Value, tempfile::TempDir) {
    let path = robust_toml();
    paper::ensure_fmus(&Scenario::load(&path).unwrap(), true).unwrap();
    let dir = tempfile::tempdir().unwrap();
    (common::run_binary(&path, &dir.path().join("out")), dir)
}

/// The model the controller's law inverts, and its sine reference `th_d = A sin(omega
/// t + phase) + offset` (robust.toml's controller parameters).
struct LawModel {
    inertia: f64,
    gravity_torque: f64,
    omega: f64,
    offset: f64,
}

/// The disturbance torque of a run of a point-mass patient (I = `inertia`, G =
/// `gravity`) under the law `tau_r = I0 th_d'' - u + G0 sin(th_d) - tau_h^`, as the
/// robust design's error model has it: `I e'' = u - G (sin th_d - sin th) + w`, so
/// `w = (I - I0) th_d'' + (G - G0) sin(th_d) - (tau_h - tau_h^)`, with
/// `th_d'' = -omega^2 (th_d - offset)` for the sine; the run's angle error; and its
/// initial velocity.
fn disturbance_and_error(
    csv: &std::path::Path,
    law: &LawModel,
    inertia: f64,
    gravity: f64,
) -> (Vec<f64>, Vec<f64>, f64) {
    let (header, rows) = common::read_csv(csv);
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let (th, th_dot, thd, tau_h, tau_hat) = (
        col("arm.theta"),
        col("arm.theta_dot"),
        col("controller.theta_d"),
        col("arm.tau_human"),
        col("controller.tau_human_hat"),
    );
    let (w, e) = rows
        .iter()
        .map(|r| {
            let acc = -law.omega * law.omega * (r[thd] - law.offset);
            let w = (inertia - law.inertia) * acc + (gravity - law.gravity_torque) * r[thd].sin()
                - (r[tau_h] - r[tau_hat]);
            (w, r[thd] - r[th])
        })
        .unzip();
    (w, e, rows[0][th_dot])
}

/// Metric `<what>_<run>` of the run; None when undefined.
fn metric(s: &serde_json::Value, what: &str, run: &str) -> Option<f64> {
    let r = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == run)
        .unwrap_or_else(|| panic!("no run {run}"));
    r["metrics"][format!("{what}_{run}")].as_f64()
}

#[test]
fn robust_gains_hold_every_patient_the_bound_holds_and_the_sensor_costs_what_it_says() {
    let (s, dir) = run_robust();
    let patients = [
        "light_short",
        "light_long",
        "heavy_short",
        "heavy_long",
        "nominal",
        "inside_a",
        "inside_b",
    ];
    // The robust design tracks every patient of the range (after 1 s) within 1e-4 rad
    // RMS and 1e-3 rad at most; the nominal one leaves that at the heavy, long corner.
    for p in patients {
        let run = format!("robust_{p}");
        let rms = metric(&s, "tracking_rms", &run).unwrap();
        let max = metric(&s, "tracking_max", &run).unwrap();
        assert!(rms < 1e-4 && max < 1e-3, "{run}: rms {rms}, max {max}");
        assert!(metric(&s, "gamma_certified", &run).unwrap() > 0.0, "{run}");
    }
    // The certified L2 gain, measured: each run starts on the reference (zero error, so
    // the bounded real lemma's bound has no initial-state term), and the energy of the
    // angle error stays below gamma^2 times that of the disturbance torque.
    let scenario = Scenario::load(&robust_toml()).unwrap();
    let model = |k: &str| scenario.fmu["controller"].parameters[k].as_float().unwrap();
    let (m0, l0, g) = (model("m"), model("l"), model("g"));
    let law = LawModel {
        inertia: m0 * l0 * l0,
        gravity_torque: m0 * g * l0,
        omega: model("reference_omega"),
        offset: model("reference_offset"),
    };
    for p in patients {
        let run = format!("robust_{p}");
        let spec = scenario.run.iter().find(|r| r.name == run).unwrap();
        let param = |k: &str| spec.parameters[k].as_float().unwrap();
        let csv = dir.path().join(format!("out/{run}.csv"));
        let (w, e, velocity_0) = disturbance_and_error(
            &csv,
            &law,
            param("arm.inertia"),
            param("arm.gravity_torque"),
        );
        // at rest on the reference: e(0) = 0, and e'(0) = th_d'(0) - th'(0) with
        // th_d'(0) = cos(1.5 pi), 0 to 2e-16
        assert!(
            e[0].abs() < 1e-12 && velocity_0 == 0.0,
            "{run} starts off the reference: e(0) = {}, th'(0) = {velocity_0}",
            e[0]
        );
        let energy = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let ratio = energy(&e) / energy(&w);
        let gamma = metric(&s, "gamma_certified", &run).unwrap();
        eprintln!("{run}: ||e||_2 / ||w||_2 = {ratio:.3e}, certified gamma {gamma:.3e}");
        assert!(
            ratio < gamma,
            "{run}: measured L2 ratio {ratio} >= certified {gamma}"
        );
    }
    let nominal = metric(&s, "tracking_rms", "nominal_heavy_long");
    assert!(
        nominal.is_none_or(|x| x > 1.0),
        "the nominal design at the heavy, long corner: {nominal:?}"
    );
    // The observer designed for the coupled loop (10 1/s at every corner): at the heavy,
    // long corner, where the nominal observer's loop decays slowest, it tracks 14 times
    // closer (1.4e-6 against 1.9e-5 rad RMS); elsewhere as the robust runs do.
    let nominal_observer = metric(&s, "tracking_rms", "robust_heavy_long").unwrap();
    let coupled = metric(&s, "tracking_rms", "coupled_heavy_long").unwrap();
    assert!(
        coupled < nominal_observer / 5.0,
        "{coupled} vs {nominal_observer}"
    );
    for p in ["heavy_long", "light_short", "nominal"] {
        let run = format!("coupled_{p}");
        let rms = metric(&s, "tracking_rms", &run).unwrap();
        let max = metric(&s, "tracking_max", &run).unwrap();
        assert!(rms < 1e-5 && max < 1e-5, "{run}: rms {rms}, max {max}");
        let decay = metric(&s, "observer_decay_certified", &run).unwrap();
        assert!(decay >= 10.0 * (1.0 - 1e-6), "{run}: {decay}");
    }
    // The input bound: |tau_robot| never exceeds tau_max.
    for (run, tau_max) in [
        ("robust_tau_max_nominal", 3.6),
        ("robust_tau_max_heavy_long", 5.0),
    ] {
        let peak = metric(&s, "tau_robot_peak", run).unwrap();
        assert!(peak <= tau_max, "{run}: peak {peak} > {tau_max}");
        // Saturated, the loop leaves the certified region (the human torque pushes it
        // out) but stays bounded: 0.12 and 0.15 rad RMS, under 0.9 rad at most.
        let max = metric(&s, "tracking_max", run).unwrap();
        assert!(
            max < 1.0,
            "{run}: the saturated loop reached an error of {max} rad"
        );
    }
    // The sensor: an encoder costs estimation accuracy, noise on top of it more; the
    // loop still tracks within 1e-3 rad RMS, the estimate within 10 %.
    let ideal = metric(&s, "torque_nrmse", "nominal_nominal").unwrap();
    let encoder = metric(&s, "torque_nrmse", "nominal_encoder_4096").unwrap();
    let noisy = metric(&s, "torque_nrmse", "nominal_encoder_4096_noise").unwrap();
    assert!(
        ideal < encoder && encoder < noisy && noisy < 0.1,
        "{ideal} {encoder} {noisy}"
    );
    // The angle-only observer (observer_output = 2, no velocity connected): through the
    // same encoder it estimates better than the filtered difference does, and the loop
    // still tracks.
    let angle_only = metric(&s, "torque_nrmse", "angle_only_encoder_4096").unwrap();
    let angle_only_noisy = metric(&s, "torque_nrmse", "angle_only_encoder_4096_noise").unwrap();
    let angle_only_ideal = metric(&s, "torque_nrmse", "angle_only_ideal").unwrap();
    assert!(
        angle_only_ideal < angle_only && angle_only < angle_only_noisy && angle_only < encoder,
        "{angle_only_ideal} {angle_only} {angle_only_noisy} vs {encoder}"
    );
    for run in [
        "angle_only_ideal",
        "angle_only_encoder_4096",
        "angle_only_encoder_4096_noise",
    ] {
        let rms = metric(&s, "tracking_rms", run).unwrap();
        assert!(rms < 1e-3, "{run}: {rms}");
        let h = metric(&s, "max_certified_step", run).unwrap();
        assert!(h > 1e-3, "{run}: certified step {h} below the run's 1 ms");
    }
    for run in ["nominal_encoder_4096", "nominal_encoder_4096_noise"] {
        let rms = metric(&s, "tracking_rms", run).unwrap();
        assert!(rms < 1e-3, "{run}: {rms}");
        // The velocity the controller reads is a filtered difference, not the truth.
        let v = metric(&s, "velocity_error_rms", run).unwrap();
        assert!(v > 0.01 && v < 0.5, "{run}: velocity error {v}");
    }
}
