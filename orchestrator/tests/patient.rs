//! The patient FMU in the loop (issue 14) end to end on the project's FMUs (built with
//! `cargo fmu` when missing or stale): scenarios/patient.toml (four presets, alone and
//! assisted) and scenarios/patient-stretch.toml (the stretch test of spasticity).

use std::path::Path;

mod common;

use cosim::runner::{run_scenario, Options};
use cosim::scenario::Scenario;
use elbow_experiment::paper;

/// Held while `cargo fmu` may run, so that two tests never build at once.
fn run_lock() -> std::sync::MutexGuard<'static, ()> {
    static BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());
    BUILD.lock().unwrap_or_else(|p| p.into_inner())
}

fn run(file: &str) -> (tempfile::TempDir, serde_json::Value) {
    let path = paper::paper_scenario().parent().unwrap().join(file);
    let scenario = Scenario::load(&path).unwrap();
    {
        let _guard = run_lock();
        paper::ensure_fmus(&scenario, true).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    run_scenario(
        &scenario,
        &Options {
            out: dir.path().to_owned(),
            quiet: true,
            methods: elbow_experiment::methods(),
            in_memory: false,
        },
    )
    .unwrap();
    let summary =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    (dir, summary)
}

/// A metric of any run, by name.
fn metric(summary: &serde_json::Value, name: &str) -> f64 {
    summary["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find_map(|r| r["metrics"][name].as_f64())
        .unwrap_or_else(|| panic!("no metric {name}"))
}

#[test]
fn presets_grade_the_tracking_and_the_robot_restores_it() {
    let (_dir, s) = run("patient.toml");
    let presets = ["healthy", "mild", "moderate", "severe"];
    let alone: Vec<f64> = presets
        .iter()
        .map(|p| metric(&s, &format!("{p}_alone_tracking_rms_rad")))
        .collect();
    // The healthy patient follows closely, the severe one cannot; monotone between.
    assert!(alone[0] < 0.15, "healthy alone {}", alone[0]);
    assert!(alone[3] > 4.0 * alone[0], "{alone:?}");
    assert!(alone.windows(2).all(|w| w[0] < w[1]), "{alone:?}");
    for p in presets {
        let rms = metric(&s, &format!("{p}_assisted_tracking_rms_rad"));
        assert!(rms < 0.01, "{p} assisted {rms}");
        let share = metric(&s, &format!("{p}_assisted_human_effort_share"));
        assert!((0.0..=1.0).contains(&share), "{p}: {share}");
    }
    // The robot does more of the work the more impaired the patient.
    assert!(
        metric(&s, "severe_assisted_human_effort_share")
            < metric(&s, "healthy_assisted_human_effort_share")
    );
}

fn column(csv: &Path, name: &str) -> Vec<f64> {
    let (_, cols) = cosim::metrics::read_columns(csv, &[name]).unwrap();
    cols.into_iter().next().unwrap()
}

#[test]
fn the_stretch_test_separates_spastic_from_healthy() {
    let (dir, s) = run("patient-stretch.toml");
    let v = ["0p5", "1p0", "2p0", "4p0"];
    let torque = |p: &str| -> Vec<f64> {
        v.iter()
            .map(|v| metric(&s, &format!("{p}_v{v}_resisting_torque_nm")))
            .collect()
    };
    let (healthy, moderate, severe) = (torque("healthy"), torque("moderate"), torque("severe"));
    // Healthy: passive tissue only, nearly flat; the relaxed healthy patient sends no
    // reflex at all.
    let spread = |x: &[f64]| {
        x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(&healthy) < 0.5, "{healthy:?}");
    for v in v {
        let csv = dir.path().join(format!("healthy_v{v}.csv"));
        for m in ["BIClong", "BRA"] {
            let r = column(&csv, &format!("patient.reflex_excitation.{m}"));
            assert!(r.iter().all(|&x| x == 0.0), "healthy reflex in {m} at {v}");
        }
    }
    // Spastic: rising with velocity, well above the healthy.
    for x in [&moderate, &severe] {
        assert!(x.windows(2).all(|w| w[0] < w[1]), "{x:?}");
        assert!(x[3] - x[0] > 3.0 * spread(&healthy), "{x:?} vs {healthy:?}");
        assert!(x[0] > 2.0 * healthy[0], "{x:?} vs {healthy:?}");
    }
}

/// `orchestrator run` (the binary) of patient.toml's `healthy_assisted` run alone,
/// 2 s long, with the patient's motor noise and seed given; returns its folder and the
/// bytes of the run's CSV.
fn noisy_run(noise: f64, seed: i64) -> (tempfile::TempDir, Vec<u8>) {
    let base_path = paper::paper_scenario()
        .parent()
        .unwrap()
        .join("patient.toml");
    {
        let _guard = run_lock();
        paper::ensure_fmus(&Scenario::load(&base_path).unwrap(), true).unwrap();
    }
    let mut r = common::run_table(&base_path, "healthy_assisted");
    let mut params = toml::Table::new();
    params.insert("patient.noise".into(), noise.into());
    params.insert("patient.seed".into(), seed.into());
    r.insert("parameters".into(), params.into());
    let dir = tempfile::tempdir().unwrap();
    let file = common::shortened(&base_path, vec![r], 2.0, dir.path(), "noisy.toml");
    let out = dir.path().join("out");
    common::run_binary(&file, &out);
    let csv = std::fs::read(out.join("healthy_assisted.csv")).unwrap();
    (dir, csv)
}

#[test]
fn motor_noise_with_a_seed_repeats_bit_for_bit_through_the_binary() {
    let (_a, first) = noisy_run(0.1, 7);
    let (_b, again) = noisy_run(0.1, 7);
    let (_c, other) = noisy_run(0.1, 8);
    let (_d, quiet) = noisy_run(0.0, 7);
    assert!(first.len() > 1000, "a CSV of {} bytes", first.len());
    assert!(first == again, "the same seed gave two different CSVs");
    // The noise acts, and the seed chooses it.
    assert!(first != quiet, "noise 0.1 gave the noise-free run");
    assert!(first != other, "seeds 7 and 8 gave the same run");
}
