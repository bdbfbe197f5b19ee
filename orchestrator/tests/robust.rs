//! scenarios/robust.toml end to end through the binary (issue 16): the nominal design
//! beside the robust one on patients over +-30 % of arm26's m, l, the input bound, and
//! the sensor in the loop (a 4096-count encoder, then with noise). The FMUs are built
//! with `cargo fmu` when missing or stale.

mod common;

use cosim::scenario::Scenario;
use elbow_experiment::paper;

/// `orchestrator run scenarios/robust.toml`; summary.json.
fn run_robust() -> serde_json::Value {
    let path = paper::paper_scenario()
        .parent()
        .unwrap()
        .join("robust.toml");
    paper::ensure_fmus(&Scenario::load(&path).unwrap(), true).unwrap();
    let dir = tempfile::tempdir().unwrap();
    common::run_binary(&path, &dir.path().join("out"))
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
    let s = run_robust();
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
    let nominal = metric(&s, "tracking_rms", "nominal_heavy_long");
    assert!(
        nominal.is_none_or(|x| x > 1.0),
        "the nominal design at the heavy, long corner: {nominal:?}"
    );
    // The input bound: |tau_robot| never exceeds tau_max.
    for (run, tau_max) in [
        ("robust_tau_max_nominal", 3.6),
        ("robust_tau_max_heavy_long", 5.0),
    ] {
        let peak = metric(&s, "tau_robot_peak", run).unwrap();
        assert!(peak <= tau_max, "{run}: peak {peak} > {tau_max}");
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
