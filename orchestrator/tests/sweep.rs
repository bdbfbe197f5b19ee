//! `orchestrator sweep` through the real binary on the C test FMU: one table whatever
//! the number of threads, sharded and merged, killed with SIGKILL and resumed; failed
//! cases are rows; bad sweep files are refused naming the key.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::build_test_fmu;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_orchestrator"))
}

/// A scenario of the test FMU (y = gain x + offset, x' = u = 1) with `stop`, `step`.
fn base(dir: &Path, stop: f64, step: f64) {
    build_test_fmu(dir, "t", &[]);
    std::fs::write(
        dir.join("base.toml"),
        format!(
            "[experiment]\nstart = 0.0\nstop = {stop}\nstep = {step}\n\
             [fmu.a]\npath = \"t\"\nparameters = {{ gain = 1.0 }}\n\
             [[run]]\nname = \"r\"\ninstances = [\"a\"]\nrecord = [\"a.y\", \"a.x\"]\n\
             [[run.source]]\ntarget = \"a.u\"\nkind = \"constant\"\nvalue = 1.0\n\
             [[run.metric]]\nname = \"y_final\"\nkind = \"final\"\nsignal = \"a.y\"\n\
             [[run.metric]]\nname = \"y_rms\"\nkind = \"rms\"\nsignal = \"a.y\"\n\
             [[run.metric]]\nname = \"x_final\"\nkind = \"final\"\nsignal = \"a.x\"\n"
        ),
    )
    .unwrap();
}

/// A grid (gain) × 4 Latin hypercube draws (offset), a derived value, and a
/// fail_time axis that makes half the cases fail at t = 0.5.
const SWEEP: &str = r#"extends = "base.toml"
[sweep]
seed = 3
samples = 4
sampling = "latin_hypercube"
[[sweep.axis]]
name = "a.gain"
values = [1.0, 2.0, 3.0]
[[sweep.axis]]
name = "a.offset"
distribution = "truncated_normal"
mean = 0.0
sd = 1.0
low = -1.5
high = 2.0
[[sweep.axis]]
name = "a.fail_time"
values = [0.5, 1e300]
[[sweep.derived]]
name = "experiment.stop"
expr = "1 + 0 * a.gain"
"#;

fn sweep(dir: &Path, file: &str, args: &[&str]) -> Output {
    bin()
        .arg("--quiet")
        .arg("sweep")
        .arg(dir.join(file))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The rows of a cases.csv by index, every cell but the wall time (the one column
/// that measures the machine), and the header.
fn table(path: &Path) -> (Vec<String>, BTreeMap<u64, Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    assert_eq!(header.last().map(String::as_str), Some("wall_time_s"));
    let mut rows = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.unwrap();
        let cells: Vec<String> = rec.iter().map(str::to_owned).collect();
        let index: u64 = cells[0].parse().unwrap();
        assert!(cells.last().unwrap().parse::<f64>().unwrap() >= 0.0);
        assert!(
            rows.insert(index, cells[..cells.len() - 1].to_vec())
                .is_none(),
            "index {index} twice"
        );
    }
    (header, rows)
}

#[test]
fn one_table_for_any_jobs_and_for_shards_merged() {
    let d = tempfile::tempdir().unwrap();
    base(d.path(), 1.0, 0.001);
    std::fs::write(d.path().join("sweep.toml"), SWEEP).unwrap();
    ok(&sweep(
        d.path(),
        "sweep.toml",
        &["--out", "j1", "--jobs", "1"],
    ));
    ok(&sweep(
        d.path(),
        "sweep.toml",
        &["--out", "j2", "--jobs", "2", "--no-figures"],
    ));
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let out = format!("s{i}");
        ok(&sweep(
            d.path(),
            "sweep.toml",
            &["--out", &out, "--shard", &shard, "--no-figures"],
        ));
    }
    ok(&sweep(
        d.path(),
        "sweep.toml",
        &["--merge", "s1", "s2", "s3", "--out", "m", "--no-figures"],
    ));
    let (header, j1) = table(&d.path().join("j1/cases.csv"));
    assert_eq!(
        header,
        [
            "index",
            "a.gain",
            "a.offset",
            "a.fail_time",
            "experiment.stop",
            "y_final",
            "y_rms",
            "x_final",
            "status",
            "error",
            "wall_time_s"
        ]
    );
    assert_eq!(j1.len(), 24);
    assert_eq!(
        j1.keys().copied().collect::<Vec<_>>(),
        (0..24).collect::<Vec<_>>()
    );
    for other in ["j2", "m"] {
        let (h, rows) = table(&d.path().join(other).join("cases.csv"));
        assert_eq!(h, header);
        assert_eq!(rows, j1, "{other}");
    }
    // A shard holds its own cases only: index = i - 1 modulo 3.
    let (_, s2) = table(&d.path().join("s2/cases.csv"));
    assert!(s2.keys().all(|k| k % 3 == 1) && s2.len() == 8);
    // Rows in index order in the file itself, and the same in cases.jsonl.
    let text = std::fs::read_to_string(d.path().join("j2/cases.csv")).unwrap();
    let first: Vec<u64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(first, (0..24).collect::<Vec<_>>());
    let jsonl = std::fs::read_to_string(d.path().join("j1/cases.jsonl")).unwrap();
    assert_eq!(jsonl.lines().count(), 24);
    // The draws: each grid point's 4 offsets fall one per quarter of the truncated
    // normal's probability (Latin hypercube), inside [low, high].
    let offsets: Vec<f64> = j1.values().map(|r| r[2].parse().unwrap()).collect();
    assert!(offsets.iter().all(|o| (-1.5..=2.0).contains(o)));
    let cdf = |x: f64| cosim::sweep::sample::normal_cdf(x);
    let (pa, pb) = (cdf(-1.5), cdf(2.0));
    for g in 0..6 {
        let mut strata: Vec<usize> = (0..4)
            .map(|s| (((cdf(offsets[g * 4 + s]) - pa) / (pb - pa)) * 4.0) as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, [0, 1, 2, 3], "grid point {g}");
    }
    // Failed cases are rows with their error; the others have metrics.
    for r in j1.values() {
        let failing = r[3] == "0.5";
        assert_eq!(r[8], if failing { "failed" } else { "ok" }, "{r:?}");
        if failing {
            assert!(
                r[9].contains("fmi2DoStep") && r[9].contains("t = 0.5"),
                "{r:?}"
            );
            assert!(r[5].is_empty() && r[6].is_empty() && r[7].is_empty());
        } else {
            // y = gain u + offset, u = 1; x(1) = 1.
            let (gain, offset, y): (f64, f64, f64) = (
                r[1].parse().unwrap(),
                r[2].parse().unwrap(),
                r[5].parse().unwrap(),
            );
            assert!((y - (gain + offset)).abs() < 1e-9, "{r:?}");
            assert!((r[7].parse::<f64>().unwrap() - 1.0).abs() < 1e-9, "{r:?}");
        }
    }
    // The summary and the figures.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("j1/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["cases"], 24);
    assert_eq!(summary["failed"], 12);
    assert_eq!(summary["metrics"]["y_final"]["n"], 12);
    let worst = &summary["metrics"]["y_final"]["worst"][0];
    let best_ok = j1
        .values()
        .filter_map(|r| r[5].parse::<f64>().ok())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(worst["value"].as_f64().unwrap(), best_ok);
    for f in [
        "y_final_vs_a.gain.png",
        "y_rms_histogram.svg",
        "summary.txt",
    ] {
        assert!(d.path().join("j1").join(f).is_file(), "{f}");
    }
    // Merging without every shard names the missing cases.
    let o = sweep(
        d.path(),
        "sweep.toml",
        &["--merge", "s1", "s3", "--out", "m2"],
    );
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("8 of 24 cases") && e.contains("cases 1, 4, 7"),
        "{e}"
    );
}

fn journal_lines(out: &Path) -> usize {
    std::fs::read_to_string(out.join("journal.jsonl"))
        .map(|t| t.matches('\n').count())
        .unwrap_or(0)
}

#[test]
fn a_sweep_killed_with_sigkill_resumes_to_the_same_table_and_one_folder_has_one_sweep() {
    let d = tempfile::tempdir().unwrap();
    // Cases of about 0.05 s each (100,000 steps).
    base(d.path(), 10.0, 0.0001);
    std::fs::write(
        d.path().join("slow.toml"),
        "extends = \"base.toml\"\n[sweep]\n[[sweep.axis]]\nname = \"a.gain\"\n\
         range = { start = 1.0, stop = 2.0, count = 24 }\n",
    )
    .unwrap();
    let out = d.path().join("killed");
    let mut child = bin()
        .args(["--quiet", "sweep"])
        .arg(d.path().join("slow.toml"))
        .args(["--out", "killed", "--jobs", "2", "--no-figures"])
        .current_dir(d.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while journal_lines(&out) < 4 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no case ended in 60 s"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // While it runs, a second sweep into the same folder is refused.
    let second = sweep(d.path(), "slow.toml", &["--out", "killed", "--no-figures"]);
    let e = String::from_utf8_lossy(&second.stderr);
    assert!(
        !second.status.success() && e.contains("in use by another orchestrator run"),
        "{e}"
    );
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let done = journal_lines(&out) - 1;
    assert!(
        done < 24,
        "the sweep had finished ({done} cases) before the kill"
    );
    assert!(!out.join("cases.csv").exists());
    // A torn last line, as a kill in the middle of a write leaves it.
    use std::io::Write;
    std::fs::OpenOptions::new()
        .append(true)
        .open(out.join("journal.jsonl"))
        .unwrap()
        .write_all(b"{\"error\":\"\",\"index\":23,\"metr")
        .unwrap();
    ok(&sweep(
        d.path(),
        "slow.toml",
        &["--out", "killed", "--no-figures"],
    ));
    let (h, resumed) = table(&out.join("cases.csv"));
    ok(&sweep(
        d.path(),
        "slow.toml",
        &["--out", "whole", "--no-figures"],
    ));
    let (h2, whole) = table(&d.path().join("whole/cases.csv"));
    assert_eq!((h, resumed), (h2, whole));
    // Each case once in the journal: the ones done before the kill were not run again.
    let text = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let mut idx: Vec<u64> = text
        .lines()
        .skip(1)
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["index"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(idx.len(), 24);
    idx.sort();
    assert_eq!(idx, (0..24).collect::<Vec<_>>());
    // The folder's journal is this sweep's: another sweep is refused there.
    std::fs::write(
        d.path().join("other.toml"),
        "extends = \"base.toml\"\n[sweep]\n[[sweep.axis]]\nname = \"a.gain\"\nvalues = [5.0]\n",
    )
    .unwrap();
    let o = sweep(d.path(), "other.toml", &["--out", "killed"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("journal of another sweep"),
        "{e}"
    );
}

#[test]
fn bad_sweep_files_are_refused_naming_the_key() {
    let d = tempfile::tempdir().unwrap();
    base(d.path(), 1.0, 0.001);
    let axis = "[[sweep.axis]]\nname = \"a.gain\"\nvalues = [1.0]\n";
    for (body, want) in [
        ("[sweep]\nsampels = 3\n".to_owned(), vec!["line 3", "unknown field `sampels`"]),
        ("".to_owned(), vec!["a sweep file needs a [sweep] table"]),
        ("[sweep]\n".to_owned(), vec!["sweep.axis", "at least one"]),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"b.gain\"\nvalues = [1.0]\n".to_owned(),
            vec!["sweep.axis[0].name", "\"b\" is no FMU instance", "instances: a"],
        ),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"a.gainn\"\nvalues = [1.0]\n".to_owned(),
            vec!["case 0", "gainn", "gain"],
        ),
        (
            "[sweep]\nseed = 1\nsamples = 2\n[[sweep.axis]]\nname = \"a.gain\"\ndistribution = \"normal\"\nmean = 1.0\n".to_owned(),
            vec!["sweep.axis[0]", "sd", "normal needs mean, sd"],
        ),
        (
            "[sweep]\nsamples = 2\n[[sweep.axis]]\nname = \"a.gain\"\ndistribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n".to_owned(),
            vec!["sweep.seed", "need a seed"],
        ),
        (
            "[sweep]\nseed = 1\nsamples = 2\n[[sweep.axis]]\nname = \"a.gain\"\ndistribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\nsd = 3.0\n".to_owned(),
            vec!["sweep.axis[0]", "uniform takes low, high, not sd"],
        ),
        (
            "[sweep]\nseed = 1\nsamples = 2\n[[sweep.axis]]\nname = \"a.gain\"\ndistribution = \"weibull\"\n".to_owned(),
            vec!["distribution", "\"weibull\" is not one of"],
        ),
        (format!("[sweep]\nsamples = 3\n{axis}"), vec!["sweep.samples", "no axis has a distribution"]),
        (
            format!("[sweep]\nfigures = [\"y_final\", \"y_fianl\"]\n{axis}"),
            vec!["sweep.figures", "no metric \"y_fianl\"", "metrics: y_final, y_rms, x_final"],
        ),
        (
            format!("[sweep]\n{axis}[[sweep.derived]]\nname = \"a.offset\"\nexpr = \"2 * a.mass\"\n"),
            vec!["sweep.derived[0]", "expr", "\"a.mass\" is not an axis", "known: a.gain"],
        ),
        (
            format!("[sweep]\n{axis}[[sweep.derived]]\nname = \"a.offset\"\nexpr = \"2 * (a.gain\"\n"),
            vec!["sweep.derived[0]", "missing ')'"],
        ),
        (
            format!("[sweep]\n{axis}[[sweep.derived]]\nname = \"a.offset\"\nof = \"a.gain\"\nx = [2.0, 3.0]\ny = [0.0, 1.0]\n"),
            vec!["sweep.derived \"a.offset\", case 0", "outside the table's x range [2, 3]"],
        ),
        (
            format!("[sweep]\n{axis}{axis}"),
            vec!["sweep.axis[1].name", "swept twice"],
        ),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"a.gain\"\nrange = { start = 0.0, stop = 1.0, step = 0.3 }\n".to_owned(),
            vec!["range.step", "does not divide"],
        ),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"experiment.algorithm\"\nvalues = [\"jacobi\"]\n".to_owned(),
            vec!["sweep.axis[0].name", "experiment.algorithm cannot be swept"],
        ),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"run.nope.experiment.step\"\nvalues = [0.1]\n".to_owned(),
            vec!["sweep.axis[0].name", "no run \"nope\" (runs: r)"],
        ),
        (
            "[sweep]\n[[sweep.axis]]\nname = \"a.gain\"\nvalues = [1.0]\n[[sweep.axis]]\nname = \"fmu.a.parameters.gain\"\nvalues = [2.0]\n".to_owned(),
            vec!["sweep.axis[1].name", "sets the same value as another axis"],
        ),
    ] {
        let text = format!("extends = \"base.toml\"\n{body}");
        std::fs::write(d.path().join("bad.toml"), &text).unwrap();
        let o = sweep(d.path(), "bad.toml", &["--out", "bad"]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "accepted:\n{text}");
        for w in want {
            assert!(e.contains(w), "{text}\n---\n{e}\nmissing {w:?}");
        }
        // Nothing was run or written.
        assert!(!d.path().join("bad/cases.csv").exists());
    }
}

#[test]
fn run_values_and_experiment_values_can_be_swept_and_csvs_kept() {
    let d = tempfile::tempdir().unwrap();
    base(d.path(), 1.0, 0.001);
    std::fs::write(
        d.path().join("s.toml"),
        "extends = \"base.toml\"\n[sweep]\n\
         [[sweep.axis]]\nname = \"experiment.stop\"\nvalues = [1.0, 2.0]\n\
         [[sweep.axis]]\nname = \"run.r.parameters.a.offset\"\nvalues = [0.0, 10.0]\n",
    )
    .unwrap();
    ok(&sweep(
        d.path(),
        "s.toml",
        &["--out", "o", "--keep-csv", "0", "--keep-worst", "2:x_final"],
    ));
    let (_, rows) = table(&d.path().join("o/cases.csv"));
    let column = |c: usize| -> Vec<f64> { rows.values().map(|r| r[c].parse().unwrap()).collect() };
    // The grid's last axis fastest: x(stop) = stop, y = u + offset.
    assert_eq!(column(5), [1.0, 1.0, 2.0, 2.0]);
    assert_eq!(column(3), [1.0, 11.0, 1.0, 11.0]);
    let mut kept: Vec<String> = std::fs::read_dir(d.path().join("o/cases"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    kept.sort();
    assert_eq!(kept, ["0", "2", "3"]); // asked for, and the 2 largest x_final
    assert!(d.path().join("o/cases/3/r.csv").is_file());
    assert!(!d.path().join("o/.work").exists());
    // A 2-axis grid has heat maps.
    assert!(d.path().join("o/y_final_map.png").is_file());
}

/// The header of a cases.csv and its rows as column name -> cell (every cell but the
/// wall time).
fn by_name(path: &Path) -> (Vec<String>, Vec<BTreeMap<String, String>>) {
    let (header, rows) = table(path);
    let rows = rows
        .into_values()
        .map(|cells| header.iter().cloned().zip(cells).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_sweep_extending_a_sweep_keeps_its_sweep_table_and_overrides_it_by_name() {
    let d = tempfile::tempdir().unwrap();
    base(d.path(), 1.0, 0.001);
    // The base sweep: a grid of gains, 2 draws of the offset, a derived stop time.
    std::fs::write(
        d.path().join("parent.toml"),
        "extends = \"base.toml\"\n[sweep]\nseed = 3\nsamples = 2\nworst = 1\n\
         [[sweep.axis]]\nname = \"a.gain\"\nvalues = [1.0, 2.0]\n\
         [[sweep.axis]]\nname = \"a.offset\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0\n\
         [[sweep.derived]]\nname = \"experiment.stop\"\nexpr = \"1 + 0 * a.gain\"\n",
    )
    .unwrap();
    // Nothing but extends: the base's sweep, whole.
    std::fs::write(d.path().join("same.toml"), "extends = \"parent.toml\"\n").unwrap();
    // Replaces the gain axis (in its place) and the derived stop, adds a step axis,
    // raises samples; the seed is the base's.
    std::fs::write(
        d.path().join("child.toml"),
        "extends = \"parent.toml\"\n[sweep]\nsamples = 3\n\
         [[sweep.axis]]\nname = \"experiment.step\"\nvalues = [0.001, 0.01]\n\
         [[sweep.axis]]\nname = \"a.gain\"\nvalues = [5.0]\n\
         [[sweep.derived]]\nname = \"experiment.stop\"\nexpr = \"2 + 0 * a.gain\"\n",
    )
    .unwrap();
    // The random offset held fixed: the base's samples and seed are then unused.
    std::fs::write(
        d.path().join("fixed.toml"),
        "extends = \"child.toml\"\n[sweep]\n\
         [[sweep.axis]]\nname = \"a.offset\"\nvalues = [0.5]\n",
    )
    .unwrap();
    for f in ["parent", "same", "child", "fixed"] {
        ok(&sweep(
            d.path(),
            &format!("{f}.toml"),
            &["--out", f, "--no-figures"],
        ));
    }
    let (ph, parent) = by_name(&d.path().join("parent/cases.csv"));
    assert_eq!(parent.len(), 4);
    assert_eq!(
        table(&d.path().join("same/cases.csv")),
        table(&d.path().join("parent/cases.csv"))
    );

    let (ch, child) = by_name(&d.path().join("child/cases.csv"));
    assert_eq!(
        ch[..5],
        [
            "index",
            "a.gain",
            "a.offset",
            "experiment.step",
            "experiment.stop"
        ]
    );
    assert_eq!(ph[..4], ["index", "a.gain", "a.offset", "experiment.stop"]);
    // 1 gain x 2 steps x 3 draws.
    assert_eq!(child.len(), 6);
    for (k, r) in child.iter().enumerate() {
        let num = |c: &str| r[c].parse::<f64>().unwrap();
        assert_eq!(r["status"], "ok", "{r:?}");
        assert_eq!(num("a.gain"), 5.0);
        assert_eq!(num("experiment.step"), if k < 3 { 0.001 } else { 0.01 });
        // The child's stop: x' = 1 from 0 reaches 2.
        assert!((num("x_final") - 2.0).abs() < 1e-9, "{r:?}");
        assert!(
            (num("y_final") - (5.0 + num("a.offset"))).abs() < 1e-9,
            "{r:?}"
        );
        // Draw k of the offset comes from (seed, axis, k): the base's seed, so the
        // base's first cases drew the same offsets.
        if k < parent.len() {
            assert_eq!(r["a.offset"], parent[k]["a.offset"], "case {k}");
        }
    }
    let (fh, fixed) = by_name(&d.path().join("fixed/cases.csv"));
    assert_eq!(fh[..5], ch[..5]);
    assert_eq!(fixed.len(), 2);
    assert!(fixed.iter().all(
        |r| r["a.offset"] == "0.5" && (r["y_final"].parse::<f64>().unwrap() - 5.5).abs() < 1e-9
    ));

    // A mistake in the base is reported in the base's file.
    std::fs::write(
        d.path().join("bad_parent.toml"),
        "extends = \"base.toml\"\n[sweep]\n[[sweep.axis]]\nname = \"b.gain\"\nvalues = [1.0]\n",
    )
    .unwrap();
    std::fs::write(
        d.path().join("bad_child.toml"),
        "extends = \"bad_parent.toml\"\n",
    )
    .unwrap();
    std::fs::write(
        d.path().join("typo_parent.toml"),
        "extends = \"base.toml\"\n[sweep]\nsampels = 2\n",
    )
    .unwrap();
    std::fs::write(
        d.path().join("typo_child.toml"),
        "extends = \"typo_parent.toml\"\n[sweep]\n",
    )
    .unwrap();
    // The same name twice in one file is still refused, not merged.
    std::fs::write(
        d.path().join("twice.toml"),
        "extends = \"parent.toml\"\n[sweep]\n\
         [[sweep.axis]]\nname = \"a.gain\"\nvalues = [3.0]\n\
         [[sweep.axis]]\nname = \"a.gain\"\nvalues = [4.0]\n",
    )
    .unwrap();
    for (file, want) in [
        (
            "bad_child.toml",
            vec![
                "bad_parent.toml: sweep.axis[0].name",
                "\"b\" is no FMU instance",
            ],
        ),
        (
            "typo_child.toml",
            vec!["typo_parent.toml", "line 3", "unknown field `sampels`"],
        ),
        (
            "twice.toml",
            vec!["twice.toml: sweep.axis[1].name", "swept twice"],
        ),
    ] {
        let o = sweep(d.path(), file, &["--out", "bad"]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{file} accepted");
        for w in want {
            assert!(e.contains(w), "{file}: {e}\nmissing {w:?}");
        }
    }
}

/// Builds the project's FMUs when missing or older than their sources (as tests/paper.rs).
fn ensure_fmus() {
    let scenario =
        cosim::scenario::Scenario::load(&elbow_experiment::paper::paper_scenario()).unwrap();
    elbow_experiment::paper::ensure_fmus(&scenario, true).unwrap();
}

/// scenarios/gain-step.toml on a small grid (a sweep file extending it, replacing its
/// axes): the paper's assisted run on arm26, the controller's decay rate 30 1/s, the
/// observer's 15 or 60 1/s, three steps. A step well below the certified step
/// (`max_certified_step`, which the controller FMU computes for its gains) tracks as at
/// 1 ms; one well above it diverges (a failed row, or an error past 1 rad).
#[test]
fn gain_step_tracks_below_the_certified_step_and_diverges_well_above_it() {
    ensure_fmus();
    let d = tempfile::tempdir().unwrap();
    let gain_step = elbow_experiment::paper::workspace_root().join("scenarios/gain-step.toml");
    std::fs::write(
        d.path().join("small.toml"),
        format!(
            "extends = {:?}\n[sweep]\n\
             [[sweep.axis]]\nname = \"controller.controller_decay_rate\"\nvalues = [30.0]\n\
             [[sweep.axis]]\nname = \"experiment.step\"\nvalues = [0.002, 0.008, 0.025]\n\
             [[sweep.axis]]\nname = \"controller.observer_decay_rate\"\nvalues = [15.0, 60.0]\n",
            gain_step.display().to_string()
        ),
    )
    .unwrap();
    ok(&sweep(
        d.path(),
        "small.toml",
        &["--out", "o", "--jobs", "2", "--no-figures"],
    ));
    let (header, rows) = by_name(&d.path().join("o/cases.csv"));
    // The axes in gain-step.toml's order, whatever the order they are replaced in.
    assert_eq!(
        header[1..4],
        [
            "controller.controller_decay_rate",
            "controller.observer_decay_rate",
            "experiment.step"
        ]
    );
    assert_eq!(rows.len(), 6);
    let num = |r: &BTreeMap<String, String>, c: &str| r[c].parse::<f64>().ok();
    // The certified step of each observer rate, from its cases that ran (the step does
    // not enter the design, so they agree).
    let certified = |observer: f64| -> f64 {
        let hs: Vec<f64> = rows
            .iter()
            .filter(|r| num(r, "controller.observer_decay_rate") == Some(observer))
            .filter_map(|r| num(r, "max_certified_step_s"))
            .collect();
        assert!(!hs.is_empty(), "no case of observer {observer} ran");
        assert!(hs.iter().all(|h| *h == hs[0] && *h > 0.0), "{hs:?}");
        hs[0]
    };
    let (h15, h60) = (certified(15.0), certified(60.0));
    // A faster observer leaves less room for a held input.
    assert!(
        h60 < h15,
        "certified steps {h60} s (60 1/s) and {h15} s (15 1/s)"
    );
    let (mut tracked, mut diverged) = (0, 0);
    for r in &rows {
        let step = num(r, "experiment.step").unwrap();
        let h = match num(r, "controller.observer_decay_rate").unwrap() {
            15.0 => h15,
            _ => h60,
        };
        let max_abs = num(r, "tracking_max_abs_rad");
        if step <= 0.6 * h {
            // As at the paper's 1 ms: 0.026 rad at 30/15, 0.0056 at 30/60.
            assert_eq!(r["status"], "ok", "step {step} s, certified {h} s: {r:?}");
            assert!(
                max_abs.unwrap() < 0.05 && num(r, "tracking_rms_rad").unwrap() < 0.01,
                "step {step} s, certified {h} s: {r:?}"
            );
            tracked += 1;
        } else if step >= 1.5 * h {
            assert!(
                r["status"] == "failed" && !r["error"].is_empty()
                    || max_abs.is_some_and(|e| e > 1.0),
                "step {step} s, certified {h} s, yet stable: {r:?}"
            );
            diverged += 1;
        }
    }
    // Both sides of the bound were seen (the design gave a bound inside the grid).
    assert!(
        tracked >= 2 && diverged >= 2,
        "{tracked} cases well below the certified step, {diverged} well above \
         (certified {h15} s and {h60} s)"
    );
}

/// A case whose CSVs nobody keeps holds its rows in memory; its metrics and its
/// identification must be those of the same case written to CSV and read back, bit for
/// bit. The paper's scenario has every kind of metric it uses (settling times that
/// start later metrics, percentiles, jumps) and the identification whose fit the last
/// run uses; two patients, its runs shortened to 3 s (the identification run keeps its
/// own 8 s).
#[test]
fn cases_held_in_memory_give_the_table_of_cases_written_to_csv() {
    ensure_fmus();
    let d = tempfile::tempdir().unwrap();
    let paper = elbow_experiment::paper::paper_scenario();
    std::fs::write(
        d.path().join("two.toml"),
        format!(
            "extends = {:?}\n[sweep]\n\
             [[sweep.axis]]\nname = \"experiment.stop\"\nvalues = [3.0]\n\
             [[sweep.axis]]\nname = \"arm.hand_load_mass\"\nvalues = [0.0, 0.5]\n",
            paper.display().to_string()
        ),
    )
    .unwrap();
    ok(&sweep(
        d.path(),
        "two.toml",
        &["--out", "mem", "--no-figures"],
    ));
    ok(&sweep(
        d.path(),
        "two.toml",
        &["--out", "csv", "--no-figures", "--keep-csv", "0,1"],
    ));
    let (h_mem, mem) = table(&d.path().join("mem/cases.csv"));
    let (h_csv, csv) = table(&d.path().join("csv/cases.csv"));
    assert_eq!(h_mem, h_csv);
    assert_eq!(mem, csv);
    let col = |name: &str| h_mem.iter().position(|h| h == name).unwrap();
    for row in mem.values() {
        assert_eq!(row[col("status")], "ok", "{row:?}");
        // The identification ran, and a metric after a settling time is a number.
        for c in ["forearm.inertia", "tracking_rms_rad"] {
            assert!(row[col(c)].parse::<f64>().is_ok(), "{c}: {row:?}");
        }
    }
    assert!(d
        .path()
        .join("csv/cases/1/assisted_identified.csv")
        .is_file());
    assert!(!d.path().join("mem/cases").exists());
    // The same case through the library, in a folder that stays: held in memory it
    // writes no CSV (only the FMUs' log), kept it writes one per run; same metrics.
    let sweep = cosim::sweep::Sweep::load(&d.path().join("two.toml")).unwrap();
    let methods = elbow_experiment::methods();
    let metrics = cosim::sweep::exec::metric_columns(&sweep, &methods).unwrap();
    let case = |dir: &str, keep: bool| {
        let dir = d.path().join(dir);
        let case = &sweep.cases[0];
        let r = cosim::sweep::exec::run_case(&sweep, case, &metrics, &dir, keep, &methods);
        let mut csvs: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".csv"))
            .collect();
        csvs.sort();
        (r.unwrap().metrics, csvs, dir.join("fmu.log").is_file())
    };
    let (in_memory, none, log) = case("case_mem", false);
    let (written, four, _) = case("case_csv", true);
    assert!(none.is_empty() && log, "{none:?}");
    assert_eq!(four.len(), 4, "{four:?}");
    assert_eq!(in_memory, written);
}

/// Peak RSS (KiB, GNU time) of a sweep of `cases` cases of 10 steps each of `fmu` (the
/// test FMU as an archive), into `dir/<cases>`.
fn sweep_peak_rss_kib(dir: &Path, fmu: &Path, cases: u64) -> u64 {
    let name = format!("mem{cases}.toml");
    std::fs::write(
        dir.join(&name),
        format!(
            "[experiment]\nstart = 0.0\nstop = 0.01\nstep = 0.001\n\
             [fmu.a]\npath = {:?}\n\
             [[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n\
             [[run.metric]]\nname = \"y_final\"\nkind = \"final\"\nsignal = \"a.y\"\n\
             [sweep]\n[[sweep.axis]]\nname = \"a.gain\"\n\
             range = {{ start = 1.0, stop = 2.0, count = {cases} }}\n",
            fmu.display().to_string()
        ),
    )
    .unwrap();
    let rss = dir.join(format!("rss{cases}"));
    let o = Command::new("/usr/bin/time")
        .arg("-f")
        .arg("%M")
        .arg("-o")
        .arg(&rss)
        .arg(env!("CARGO_BIN_EXE_orchestrator"))
        .args(["--quiet", "sweep"])
        .arg(dir.join(&name))
        .args(["--out", &cases.to_string(), "--jobs", "2"])
        .current_dir(dir)
        .output()
        .expect("GNU time at /usr/bin/time (apt-get install time)");
    ok(&o);
    let (_, rows) = table(&dir.join(format!("{cases}/cases.csv")));
    assert_eq!(rows.len() as u64, cases);
    assert!(rows.values().all(|r| r[r.len() - 2] == "ok"));
    std::fs::read_to_string(&rss)
        .unwrap()
        .trim()
        .parse()
        .unwrap()
}

/// A sweep's peak memory does not grow with its case count (issue 17), with an FMU
/// binary that cannot be unloaded (linked with `-z nodelete`, as this project's FMUs
/// are): unpacked into a new folder per case, each case would map another copy of it for
/// the rest of the process.
#[test]
fn a_sweeps_peak_memory_is_flat_in_its_case_count() {
    let d = tempfile::tempdir().unwrap();
    let root = build_test_fmu(d.path(), "t", &["-Wl,-z,nodelete"]);
    let fmu = d.path().join("t.fmu");
    common::zip_fmu(&root, &fmu);
    let few = sweep_peak_rss_kib(d.path(), &fmu, 50);
    let many = sweep_peak_rss_kib(d.path(), &fmu, 2000);
    eprintln!("peak RSS: {few} KiB for 50 cases, {many} KiB for 2000");
    assert!(
        many as f64 <= 1.2 * few as f64,
        "peak RSS {many} KiB for 2000 cases against {few} KiB for 50"
    );
}

/// A run held in memory records, and gets from its FMUs, only the columns its metrics
/// and identifications read; a run whose CSV is written records every column it names.
/// The test FMU's run names three and its metric reads one.
#[test]
fn runs_held_in_memory_record_only_the_columns_they_are_read_for() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "testfmu", &[]);
    let file = d.path().join("r.toml");
    std::fs::write(
        &file,
        format!(
            "[experiment]\nstart = 0.0\nstop = 0.1\nstep = 0.001\n\
             [fmu.a]\npath = {:?}\n\
             [[run]]\nname = \"r\"\nrecord = [\"a.y\", \"a.x\", \"a.iy\"]\n\
             [[run.metric]]\nname = \"y_final\"\nkind = \"final\"\nsignal = \"a.y\"\n",
            fmu.display().to_string()
        ),
    )
    .unwrap();
    let scenario = cosim::scenario::Scenario::load(&file).unwrap();
    let methods = cosim::identification::Methods::default();
    let opts = |in_memory: bool| cosim::runner::Options {
        out: d.path().to_path_buf(),
        quiet: true,
        methods: methods.clone(),
        in_memory,
    };
    let log = std::sync::Arc::new(
        cosim::log::LogSink::new(Some(&d.path().join("fmu.log")), true).unwrap(),
    );
    let run = &scenario.run[0];
    let read = cosim::runner::columns_read(&scenario, run, &methods).unwrap();
    assert_eq!(read.into_iter().collect::<Vec<_>>(), ["a.y"]);
    let held = cosim::runner::execute_run(&scenario, run, &opts(true), log.clone()).unwrap();
    let table = held.table.as_deref().expect("rows held in memory");
    assert_eq!(table.columns(), ["time", "a.y"]);
    assert!(!held.csv.exists());
    let written = cosim::runner::execute_run(&scenario, run, &opts(false), log).unwrap();
    let csv = std::fs::read_to_string(&written.csv).unwrap();
    assert_eq!(csv.lines().next(), Some("time,a.y,a.x,a.iy"));
    assert_eq!(held.metrics, written.metrics);
    assert!(held.metrics["y_final"].is_some_and(f64::is_finite));
}
