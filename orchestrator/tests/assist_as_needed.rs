//! Assist-as-needed (issue 15, point 5) on the patient FMU, end to end through the
//! orchestrator binary and the project's FMUs (built with `cargo fmu` when missing or
//! stale, as tests/patient.rs does): shortened versions of
//! scenarios/assist-as-needed.toml, each test its own file that `extends` the scenario and
//! keeps the runs it needs, with a shorter stop time.
//!
//! What the targets rest on. The literature gives the direction and the form of each
//! criterion, not numbers for this elbow: an assist-as-needed robot with a forgetting
//! factor bounds the kinematic error while reducing its help when the errors are small
//! (Emken, Benitez, Reinkensmeyer, J NeuroEng Rehabil 4:8, 2007), and the error stays
//! within an adjustable ultimate bound (Pehlivan, Losey, O'Malley, IEEE T-RO 32:113,
//! 2016; the "virtual tunnel" of Banala, Kim, Agrawal, Scholz, IEEE TNSRE 17:2, 2009);
//! a patient left to a robot that always completes the movement slacks, letting the
//! robot do the work, and assist-as-needed restores participation (Emken, Benitez,
//! Sideris, Bobrow, Reinkensmeyer, J Neurophysiol 97:3997, 2007, whose effort
//! adaptation the patient FMU implements; observed with stroke patients by Wolbrecht,
//! Chan, Reinkensmeyer, Bobrow, IEEE TNSRE 16:286, 2008). The thresholds are set from
//! what the model gives (stated beside each, from the full scenario at 1 ms) with a
//! margin that a controller not doing what the issue asks would not meet: each is
//! crossed by a wrong behaviour (full assistance, a level that never adapts, a band that
//! does not hold), not by noise.
//!
//! The adaptation settles in about five cycles (lambda_{i+1} - lambda* shrinks by the
//! forgetting factor 0.6 per cycle of 2 pi s; 0.6^10 < 0.01): the "settled" windows
//! below start at 60 s, nearly ten cycles in.

use std::path::{Path, PathBuf};

mod common;

use cosim::scenario::Scenario;
use elbow_experiment::paper;

/// The controller's error band (FMU default `error_band`, which the scenario keeps), rad.
const BAND: f64 = 0.2;
/// The smallest assistance level (FMU default `lambda_min`, kept by the scenario).
const LAMBDA_MIN: f64 = 0.1;
/// Start of the settled window, s.
const SETTLED: f64 = 60.0;

fn scenario_path() -> PathBuf {
    paper::paper_scenario()
        .parent()
        .unwrap()
        .join("assist-as-needed.toml")
}

/// Builds the FMUs when missing or stale (once at a time across the tests).
fn ensure_fmus() {
    static BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = BUILD.lock().unwrap_or_else(|p| p.into_inner());
    let scenario = Scenario::load(&scenario_path()).unwrap();
    paper::ensure_fmus(&scenario, true).unwrap();
}

/// A run of the scenario to keep: its name there, its name here, parameters added.
struct Pick<'a> {
    from: &'a str,
    name: &'a str,
    parameters: &'a [(&'a str, toml::Value)],
}

fn pick<'a>(from: &'a str, name: &'a str, parameters: &'a [(&'a str, toml::Value)]) -> Pick<'a> {
    Pick {
        from,
        name,
        parameters,
    }
}

/// Writes the shortened scenario (the picked runs, `stop` seconds, no figures) and runs
/// it with the orchestrator binary; returns the output folder and its summary.json.
fn run(picks: &[Pick], stop: f64) -> (tempfile::TempDir, serde_json::Value) {
    ensure_fmus();
    let base_path = scenario_path();
    let mut kept = Vec::new();
    for p in picks {
        let mut r = common::run_table(&base_path, p.from);
        r.insert("name".into(), p.name.into());
        let params = r
            .entry("parameters")
            .or_insert_with(|| toml::Table::new().into())
            .as_table_mut()
            .unwrap();
        for (k, v) in p.parameters {
            params.insert((*k).into(), v.clone());
        }
        // Metric names carry the run's name: renamed with it.
        for m in r.get_mut("metric").unwrap().as_array_mut().unwrap() {
            let m = m.as_table_mut().unwrap();
            let n = m["name"].as_str().unwrap().replacen(p.from, p.name, 1);
            m.insert("name".into(), n.into());
        }
        kept.push(r);
    }
    let dir = tempfile::tempdir().unwrap();
    let file = common::shortened(&base_path, kept, stop, dir.path(), "assist-short.toml");
    let summary = common::run_binary(&file, &dir.path().join("out"));
    (dir, summary)
}

fn out_dir(dir: &tempfile::TempDir) -> PathBuf {
    dir.path().join("out")
}

/// A metric of any run, by name.
fn metric(summary: &serde_json::Value, name: &str) -> f64 {
    summary["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find_map(|r| r["metrics"][name].as_f64())
        .unwrap_or_else(|| panic!("no metric {name} in {summary}"))
}

/// Recorded columns of a run's CSV and its time column.
struct Columns {
    time: Vec<f64>,
    cols: Vec<Vec<f64>>,
}

fn columns(csv: &Path, names: &[&str]) -> Columns {
    let (time, cols) = cosim::metrics::read_columns(csv, names).unwrap();
    Columns { time, cols }
}

impl Columns {
    /// Indices of the samples at `t >= from`.
    fn from(&self, from: f64) -> std::ops::Range<usize> {
        let i = self.time.partition_point(|&t| t < from);
        i..self.time.len()
    }

    /// The value of column `c` at the first sample at or after `t`.
    fn at(&self, c: usize, t: f64) -> f64 {
        let i = self.time.partition_point(|&x| x < t);
        self.cols[c][i.min(self.time.len() - 1)]
    }
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for v in x {
        s += v * v;
        n += 1.0;
    }
    (s / n).sqrt()
}

/// The columns every test reads.
const COLS: [&str; 5] = [
    "arm.theta",
    "controller.theta_d",
    "controller.tau_robot",
    "arm.tau_human",
    "controller.assistance_level",
];
const THETA: usize = 0;
const THETA_D: usize = 1;
const TAU_ROBOT: usize = 2;
const TAU_HUMAN: usize = 3;
const LAMBDA: usize = 4;

/// Over the settled window: (robot torque RMS, tracking RMS, time fraction inside the
/// band, human share of the work sum |tau_h| / (sum |tau_h| + sum |tau_robot|)).
fn settled(c: &Columns) -> (f64, f64, f64, f64) {
    let w = c.from(SETTLED);
    let e = |i: usize| c.cols[THETA_D][i] - c.cols[THETA][i];
    let robot = rms(w.clone().map(|i| c.cols[TAU_ROBOT][i]));
    let tracking = rms(w.clone().map(e));
    let inside = w.clone().filter(|&i| e(i).abs() <= BAND).count() as f64 / w.len() as f64;
    let h: f64 = w.clone().map(|i| c.cols[TAU_HUMAN][i].abs()).sum();
    let r: f64 = w.clone().map(|i| c.cols[TAU_ROBOT][i].abs()).sum();
    (robot, tracking, inside, h / (h + r))
}

/// Mode 0 is the paper's law bit for bit: a run that sets `assistance_mode = 0` gives the
/// same CSV, byte for byte, as the run that leaves the parameter at its default (for a
/// healthy and a spastic patient), and the published patient result still holds
/// (README, "A patient in the loop": healthy, assisted, tracking RMS 0.00038 rad over
/// 20 s). That the parameter reaches the FMU at all is shown by mode 1 differing.
#[test]
fn mode_0_reproduces_the_papers_law_to_the_bit() {
    let zero = [("controller.assistance_mode", toml::Value::Integer(0))];
    let (dir, s) = run(
        &[
            pick("healthy_full", "healthy_default", &[]),
            pick("healthy_full", "healthy_mode0", &zero),
            pick("severe_full", "severe_default", &[]),
            pick("severe_full", "severe_mode0", &zero),
            pick("healthy_aan", "healthy_mode1", &[]),
        ],
        20.0,
    );
    let out = out_dir(&dir);
    let bytes = |n: &str| std::fs::read(out.join(format!("{n}.csv"))).unwrap();
    for p in ["healthy", "severe"] {
        let (a, b) = (bytes(&format!("{p}_default")), bytes(&format!("{p}_mode0")));
        assert!(a.len() > 1_000_000, "{p}: {} bytes", a.len());
        assert!(a == b, "{p}: assistance_mode = 0 changed the CSV");
    }
    assert!(
        bytes("healthy_default") != bytes("healthy_mode1"),
        "assistance_mode = 1 changed nothing: the parameter does not reach the FMU"
    );
    let rms = metric(&s, "healthy_default_tracking_rms_rad");
    println!("mode 0: CSVs identical with and without assistance_mode = 0; healthy tracking RMS {rms:.6} rad over 20 s");
    assert!(
        (rms - 0.00038).abs() <= 0.000005,
        "healthy, paper's law, 20 s: tracking RMS {rms} (README: 0.00038)"
    );
    let level = metric(&s, "healthy_mode0_final_assistance_level");
    assert_eq!(level, 1.0, "the paper's law is full assistance");
}

/// Healthy preset: the robot's torque RMS under assist-as-needed is a small fraction of
/// that under full assistance while the error stays inside the band most of the time.
/// The model (180 s scenario): robot torque RMS 0.35 N.m full, 0.099 as-needed over the
/// run (the first cycles start at full help) and 0.055 once settled (16 %); time inside
/// the band 0.97 over the run, 0.985 settled; largest error 0.203 rad (the robot pulls
/// back at the band's edge); the level at its floor lambda_min after five cycles.
/// Targets: settled robot RMS at most a quarter of full assistance's, inside the band at
/// least 90 % of the run and 95 % once settled, the error never more than 10 % of the
/// band beyond it (Pehlivan et al.'s bounded error), the level at lambda_min.
#[test]
fn healthy_the_robot_steps_back_and_the_error_stays_in_the_band() {
    let (dir, s) = run(
        &[
            pick("healthy_full", "healthy_full", &[]),
            pick("healthy_aan", "healthy_aan", &[]),
        ],
        90.0,
    );
    let out = out_dir(&dir);
    let full = columns(&out.join("healthy_full.csv"), &COLS);
    let aan = columns(&out.join("healthy_aan.csv"), &COLS);
    let (robot_full, track_full, _, share_full) = settled(&full);
    let (robot_aan, track_aan, inside_aan, share_aan) = settled(&aan);
    println!(
        "healthy settled: robot RMS full {robot_full:.4} / as-needed {robot_aan:.4} N.m \
         ({:.1} %), tracking RMS {track_full:.5} / {track_aan:.4} rad, inside the band \
         {inside_aan:.3}, human share {share_full:.3} / {share_aan:.3}",
        100.0 * robot_aan / robot_full
    );
    assert!(
        robot_aan <= 0.25 * robot_full,
        "robot torque RMS as-needed {robot_aan} vs full {robot_full}"
    );
    let band_run = metric(&s, "healthy_aan_band_fraction");
    assert!(band_run >= 0.9, "inside the band over the run {band_run}");
    assert!(
        inside_aan >= 0.95,
        "inside the band once settled {inside_aan}"
    );
    let worst = metric(&s, "healthy_aan_max_abs_error_rad");
    assert!(worst <= 1.1 * BAND, "largest error {worst} rad");
    let level = metric(&s, "healthy_aan_final_assistance_level");
    assert!(
        (level - LAMBDA_MIN).abs() < 1e-9,
        "final level {level}: a healthy patient needs the least help"
    );
    // The human does more of the work than under full assistance (0.99 against 0.85).
    assert!(share_aan > share_full, "{share_aan} vs {share_full}");
}

/// Severe preset, started at the least help (lambda_start = lambda_min, the scenario's
/// run severe_aan_low_start): the assistance rises and the movement is kept. The model:
/// the estimate shows no capacity (the spastic reflexes oppose the motion, so the
/// patient's share of the needed torque clamps to 0), the level climbs 0.1 -> 1 (over
/// 0.9 within four cycles), and once settled the tracking RMS is 0.16 rad with the elbow
/// still sweeping the whole 2 rad of the desired motion (the severe patient alone:
/// 0.70 rad RMS, README). Targets: the level above 0.5 after the first cycle and at
/// least 0.95 from the settled window on; settled tracking RMS inside the band (0.2 rad)
/// and under a third of the patient's alone; the elbow's range at least 90 % of the
/// desired one, and the error once settled never more than half a band beyond the
/// band.
#[test]
fn severe_the_assistance_rises_and_the_movement_is_kept() {
    let (dir, s) = run(
        &[pick("severe_aan_low_start", "severe_low_start", &[])],
        90.0,
    );
    let c = columns(&out_dir(&dir).join("severe_low_start.csv"), &COLS);
    let cycle = std::f64::consts::TAU;
    let first = c.at(LAMBDA, 1.0);
    let after_one = c.at(LAMBDA, cycle + 0.01);
    let w = c.from(SETTLED);
    let lowest_settled = w
        .clone()
        .map(|i| c.cols[LAMBDA][i])
        .fold(f64::INFINITY, f64::min);
    let (_, tracking, inside, _) = settled(&c);
    let range = |k: usize| {
        let x = w.clone().map(|i| c.cols[k][i]);
        x.clone().fold(f64::MIN, f64::max) - x.fold(f64::MAX, f64::min)
    };
    let (range, range_d) = (range(THETA), range(THETA_D));
    let worst = w
        .clone()
        .map(|i| (c.cols[THETA_D][i] - c.cols[THETA][i]).abs())
        .fold(0.0, f64::max);
    println!(
        "severe from lambda_min: level {first} -> {after_one:.3} after a cycle, \
         >= {lowest_settled:.3} settled; tracking RMS {tracking:.4} rad, inside the band \
         {inside:.3}, largest error {worst:.3} rad, range {range:.3} of {range_d:.3} rad"
    );
    assert!((first - LAMBDA_MIN).abs() < 1e-12, "started at {first}");
    assert!(after_one > 0.5, "after one cycle {after_one}");
    assert!(lowest_settled >= 0.95, "settled level {lowest_settled}");
    assert!(
        metric(&s, "severe_low_start_final_assistance_level") >= 0.95,
        "final level"
    );
    assert!(tracking < BAND, "settled tracking RMS {tracking} rad");
    assert!(tracking < 0.70 / 3.0, "settled tracking RMS {tracking} rad");
    assert!(range >= 0.9 * range_d, "range {range} of {range_d} rad");
    // Bounded error (Pehlivan et al.'s ultimate bound): inside the band the feedback
    // yields and the spastic arm swings past the desired motion (the range above exceeds
    // it: 2.42 of 2 rad), but the robot pulls it back within half a band beyond it
    // (the model: 0.26 rad once settled).
    assert!(worst <= 1.5 * BAND, "settled largest error {worst} rad");
}

/// Slacking patient (healthy preset, slacking_rate 0.05 1/s): the human's share of the
/// work stays well above its share under full assistance. Under full assistance the
/// error is a fraction of a milliradian, so the effort adapts away (Emken et al. 2007's
/// slacking): the model's share falls to 0.19 over 180 s (0.14 settled) and the effort
/// towards 0; under assist-as-needed the band leaves it an error to answer and the
/// share stays at 0.96 with the effort at 0.93. Targets: as-needed share at least 0.8
/// over the run and once settled, full assistance's at most 0.4 over the run and 0.3
/// settled; the patient's effort at the end at least 0.8 as-needed, under 0.2 full.
#[test]
fn slacking_the_patient_keeps_working_under_assist_as_needed() {
    let (dir, s) = run(
        &[
            pick("slacking_full", "slacking_full", &[]),
            pick("slacking_aan", "slacking_aan", &[]),
        ],
        90.0,
    );
    let out = out_dir(&dir);
    let mut cols = COLS.to_vec();
    cols.push("patient.effort");
    let full = columns(&out.join("slacking_full.csv"), &cols);
    let aan = columns(&out.join("slacking_aan.csv"), &cols);
    let (_, _, _, settled_full) = settled(&full);
    let (_, _, _, settled_aan) = settled(&aan);
    let run_full = metric(&s, "slacking_full_human_effort_share");
    let run_aan = metric(&s, "slacking_aan_human_effort_share");
    let effort = |c: &Columns| *c.cols[5].last().unwrap();
    let (effort_full, effort_aan) = (effort(&full), effort(&aan));
    println!(
        "slacking: human share over the run full {run_full:.3} / as-needed {run_aan:.3}, \
         settled {settled_full:.3} / {settled_aan:.3}; effort at the end {effort_full:.3} / \
         {effort_aan:.3}"
    );
    assert!(
        run_aan >= 0.8 && settled_aan >= 0.8,
        "{run_aan} {settled_aan}"
    );
    assert!(
        run_full <= 0.4 && settled_full <= 0.3,
        "{run_full} {settled_full}"
    );
    assert!(effort_aan >= 0.8, "effort as-needed {effort_aan}");
    assert!(effort_full < 0.2, "effort full {effort_full}");
}

/// Fatiguing patient (mild preset, fatigue_rate 0.3 1/s): assistance rises as the
/// therapy goes on. The model: rested, the patient supplies the movement and the level
/// settles at lambda_min by the sixth cycle; once fatigue caps the voluntary excitation
/// below what the movement asks (about the tenth cycle) the estimated capacity falls
/// towards 0 and the level climbs to 1 by the sixteenth (100 s). Targets: the level at
/// lambda_min at some point in the first 60 s, then at least 0.8 at the end (110 s);
/// the estimated capacity at the end under half of its rested value.
#[test]
fn fatiguing_the_patient_gets_more_help_as_the_therapy_goes_on() {
    let (dir, s) = run(&[pick("fatiguing_aan", "fatiguing_aan", &[])], 110.0);
    let mut cols = COLS.to_vec();
    cols.push("controller.patient_capacity");
    let c = columns(&out_dir(&dir).join("fatiguing_aan.csv"), &cols);
    let early = 0..c.from(SETTLED).start;
    let lowest_early = early
        .clone()
        .map(|i| c.cols[LAMBDA][i])
        .fold(f64::INFINITY, f64::min);
    let rested = early
        .map(|i| c.cols[5][i])
        .fold(f64::NEG_INFINITY, f64::max);
    let last = metric(&s, "fatiguing_aan_final_assistance_level");
    let capacity_end = *c.cols[5].last().unwrap();
    println!(
        "fatiguing: level {lowest_early:.3} at its lowest in the first {SETTLED} s, \
         {last:.3} at the end; estimated capacity {rested:.3} rested, {capacity_end:.3} at \
         the end"
    );
    assert!(
        (lowest_early - LAMBDA_MIN).abs() < 0.02,
        "lowest level {lowest_early}"
    );
    assert!(last >= 0.8, "final level {last}");
    assert!(capacity_end < 0.5 * rested, "{capacity_end} vs {rested}");
}
