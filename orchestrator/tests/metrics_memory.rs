//! The metrics' memory does not grow with the run's length: the peak RSS of
//! `orchestrator run` over 100 times as many steps stays within 10 % (issue 19, point 7).
//! Measured with GNU time (`/usr/bin/time`, installed by .ci/run).

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

/// Every kind of metric, some starting at a settling time, some needing max |r| first,
/// the percentiles needing passes of their own.
const METRICS: &str = r#"
[[run.metric]]
name = "settle"
kind = "settle_time"
signal = "a.x"
reference = "a.y"
band = 5.0
[[run.metric]]
name = "settle_fraction"
kind = "settle_time"
signal = "a.x"
reference = "a.y"
band_fraction = 0.9
outside_jumps = true
jump_threshold = 0.001
jump_window = 0.01
after = "settle"
[[run.metric]]
name = "rms_error"
kind = "rms_error"
signal = "a.x"
reference = "a.y"
after = "settle"
[[run.metric]]
name = "max_abs_error"
kind = "max_abs_error"
signal = "a.x"
reference = "a.y"
[[run.metric]]
name = "nrmse"
kind = "nrmse"
signal = "a.x"
reference = "a.y"
after = ["settle", 0.5]
[[run.metric]]
name = "nrmse_outside_jumps"
kind = "nrmse_outside_jumps"
signal = "a.x"
reference = "a.y"
jump_threshold = 0.001
[[run.metric]]
name = "jumps"
kind = "jump_count"
signal = "a.x"
reference = "a.y"
jump_threshold = 0.001
[[run.metric]]
name = "p50"
kind = "rel_err_percentile"
signal = "a.x"
reference = "a.y"
percentile = 50
after = "settle"
[[run.metric]]
name = "p95"
kind = "rel_err_percentile"
signal = "a.x"
reference = "a.y"
percentile = 95
min_fraction = 0.05
[[run.metric]]
name = "rms"
kind = "rms"
signal = "a.x"
[[run.metric]]
name = "max_abs"
kind = "max_abs"
signal = "a.y"
[[run.metric]]
name = "final"
kind = "final"
signal = "a.x"
"#;

/// Runs `steps` steps of 1 ms through the binary under GNU time; returns the peak
/// RSS in KiB and the summary.
fn peak_rss_kib(dir: &Path, fmu: &Path, steps: u64, rep: usize) -> (u64, serde_json::Value) {
    let run_dir = dir.join(format!("steps{steps}-{rep}"));
    std::fs::create_dir_all(&run_dir).unwrap();
    // u = 1.5 sin(3 t): x = 0.5 (1 - cos 3t), y = 2 u + 1 crosses zero (the
    // percentiles' min_fraction matters) and x follows it loosely.
    let s = write_scenario(
        &run_dir,
        &format!(
            "[experiment]\nstop = {}\nstep = 0.001\n[fmu.a]\npath = \"{}\"\nparameters = {{ gain = 2.0, offset = 1.0 }}\n[[run]]\nname = \"r\"\nrecord = [\"a.x\", \"a.y\", \"a.u\"]\n[[run.source]]\ntarget = \"a.u\"\nkind = \"sine\"\namplitude = 1.5\nangular_frequency = 3.0\n{METRICS}",
            steps as f64 * 0.001,
            fmu.display()
        ),
    );
    let rss = run_dir.join("rss");
    let out = Command::new("/usr/bin/time")
        .arg("-f")
        .arg("%M")
        .arg("-o")
        .arg(&rss)
        .arg(env!("CARGO_BIN_EXE_orchestrator"))
        .args(["--quiet", "run"])
        .arg(&s)
        .arg("--out")
        .arg(run_dir.join("out"))
        .output()
        .expect("GNU time at /usr/bin/time (apt-get install time)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let kib = std::fs::read_to_string(&rss)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("out/summary.json")).unwrap())
            .unwrap();
    (kib, summary)
}

#[test]
fn peak_memory_is_flat_in_the_run_length() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    // The peak RSS of one process varies by some per cent from run to run (which
    // pages the allocator's arenas and the recorder thread touch): the median of three
    // runs of each length, interleaved, is compared.
    let (mut shorts, mut longs) = (Vec::new(), Vec::new());
    let (mut s_sum, mut l_sum) = (serde_json::Value::Null, serde_json::Value::Null);
    for rep in 0..3 {
        let (kib, sum) = peak_rss_kib(d.path(), &fmu, 4_000, rep);
        shorts.push(kib);
        s_sum = sum;
        let (kib, sum) = peak_rss_kib(d.path(), &fmu, 400_000, rep);
        longs.push(kib);
        l_sum = sum;
    }
    eprintln!("peak RSS of each run: {shorts:?} KiB for 4 s, {longs:?} KiB for 400 s");
    shorts.sort_unstable();
    longs.sort_unstable();
    let (short, long) = (shorts[1], longs[1]);
    // Every metric is defined in both (the percentiles over 10^5 values and more in
    // the long run, so their passes do reach the histograms).
    for k in [
        "settle",
        "settle_fraction",
        "rms_error",
        "max_abs_error",
        "nrmse",
        "nrmse_outside_jumps",
        "jumps",
        "p50",
        "p95",
        "rms",
        "max_abs",
        "final",
    ] {
        assert!(s_sum[k].is_f64(), "{k} in the short run: {s_sum}");
        assert!(l_sum[k].is_f64(), "{k} in the long run: {l_sum}");
    }
    eprintln!("median peak RSS: {short} KiB for 4 s, {long} KiB for 400 s");
    assert!(
        long as f64 <= 1.10 * short as f64,
        "median peak RSS {long} KiB for 400 s against {short} KiB for 4 s"
    );
}
