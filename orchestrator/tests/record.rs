//! The CSV recorder, whose formatting and writing happen on a writer thread: every
//! complete row reaches the file exactly (through many recycled chunks), nothing
//! recorded is lost when the recorder is dropped without a flush (as after an FMU
//! failed mid-run), a row in progress is not written half, and a write error names
//! the file; chunks the recording thread formats while the writer is behind reach the
//! file in order; and an FMU failing mid-run after many chunks were written keeps
//! every completed row.

mod common;

use std::path::Path;

use cosim::record::Recorder;

fn columns(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("c{i}")).collect()
}

/// Reals that exercise the formatter: exponents, subnormals, signed zero, specials.
fn real(k: u64) -> f64 {
    match k % 7 {
        0 => k as f64 * 0.001,
        1 => (k as f64 * 0.37).sin(),
        2 => -1.0e-300 / (k as f64 + 1.0),
        3 => 5.0e-324 * (k % 11) as f64,
        4 => 1.0e22 * k as f64,
        5 => -0.0,
        _ => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][(k / 7 % 3) as usize],
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn rows_of_every_type_through_many_chunks_read_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.csv");
    let n = 100_000u64;
    let mut rec = Recorder::create(&path, &columns(4)).unwrap();
    for k in 0..n {
        rec.real(k as f64 * 0.5).unwrap();
        rec.real(real(k)).unwrap();
        rec.integer(i32::MIN + k as i32).unwrap();
        rec.boolean(k % 3 == 0).unwrap();
        let s = match k % 4 {
            0 => String::new(),
            1 => format!("plain{k}"),
            2 => format!("a, \"quoted\" {k}"),
            _ => format!("line\nbreak{k}"),
        };
        rec.string(s.as_bytes()).unwrap();
        rec.end_row().unwrap();
    }
    assert_eq!(rec.rows(), n);
    rec.flush().unwrap();
    drop(rec);

    let mut r = csv::Reader::from_path(&path).unwrap();
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        ["time", "c0", "c1", "c2", "c3"]
    );
    let mut k = 0u64;
    for row in r.records() {
        let row = row.unwrap();
        assert_eq!(row.len(), 5, "row {k}");
        assert_eq!(row[0].parse::<f64>().unwrap(), k as f64 * 0.5, "row {k}");
        let x: f64 = row[1].parse().unwrap();
        assert!(same(x, real(k)), "row {k}: {} read back as {x}", real(k));
        assert_eq!(row[2].parse::<i32>().unwrap(), i32::MIN + k as i32);
        assert_eq!(&row[3], if k % 3 == 0 { "1" } else { "0" });
        let s = match k % 4 {
            0 => String::new(),
            1 => format!("plain{k}"),
            2 => format!("a, \"quoted\" {k}"),
            _ => format!("line\nbreak{k}"),
        };
        assert_eq!(&row[4], s, "row {k}");
        k += 1;
    }
    assert_eq!(k, n);
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_owned)
        .collect()
}

#[test]
fn dropping_without_flush_keeps_every_complete_row_and_no_half_row() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.csv");
    let mut rec = Recorder::create(&path, &columns(2)).unwrap();
    // More rows than one chunk holds, so some were handed over before the drop.
    for k in 0..10_001 {
        rec.real(k as f64).unwrap();
        rec.real(-(k as f64)).unwrap();
        rec.real(0.25).unwrap();
        rec.end_row().unwrap();
    }
    // A row in progress when the run stops (not possible from the master, which
    // records whole rows, but the recorder must not write it half).
    rec.real(1.0e9).unwrap();
    drop(rec);
    let l = lines(&path);
    assert_eq!(l.len(), 1 + 10_001);
    assert_eq!(l[1], "0.0,-0.0,0.25");
    assert_eq!(l[10_001], "10000.0,-10000.0,0.25");
}

#[test]
fn flush_writes_complete_rows_and_a_row_in_progress_continues() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.csv");
    let mut rec = Recorder::create(&path, &columns(1)).unwrap();
    rec.real(1.0).unwrap();
    rec.string(b"x,y").unwrap();
    rec.end_row().unwrap();
    rec.real(2.0).unwrap();
    rec.flush().unwrap();
    // The file holds the complete row now, while the recorder is still open.
    assert_eq!(lines(&path), ["time,c0", "1.0,\"x,y\""]);
    rec.string(b"z").unwrap();
    rec.end_row().unwrap();
    rec.flush().unwrap();
    assert_eq!(lines(&path), ["time,c0", "1.0,\"x,y\"", "2.0,z"]);
    assert_eq!(rec.rows(), 2);
}

#[test]
fn a_slow_writer_gets_chunks_formatted_by_the_recording_thread_in_order() {
    // The CSV is a FIFO whose reader waits before reading: the writer thread blocks in
    // `write` with the pipe full, every chunk fills up, and the recording thread formats
    // queued chunks itself instead of waiting. The text must still arrive whole and in
    // the order recorded.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fifo.csv");
    let made = std::process::Command::new("mkfifo").arg(&path).status();
    if !matches!(made, Ok(s) if s.success()) {
        eprintln!("no mkfifo on this system; skipped");
        return;
    }
    let reader = {
        let path = path.clone();
        std::thread::spawn(move || {
            let mut f = std::fs::File::open(&path).unwrap();
            std::thread::sleep(std::time::Duration::from_millis(300));
            let mut text = String::new();
            std::io::Read::read_to_string(&mut f, &mut text).unwrap();
            text
        })
    };
    let n = 60_000u64;
    let mut rec = Recorder::create(&path, &columns(2)).unwrap();
    for k in 0..n {
        rec.real(k as f64 * 0.001).unwrap();
        rec.integer(k as i32).unwrap();
        rec.string(format!("s{k}").as_bytes()).unwrap();
        rec.end_row().unwrap();
    }
    rec.flush().unwrap();
    let here = rec.chunks_formatted_here();
    drop(rec);
    let text = reader.join().unwrap();
    assert!(here > 0, "the recording thread formatted no chunk");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,c0,c1"));
    let mut k = 0u64;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 3, "row {k}: {line}");
        assert_eq!(f[0].parse::<f64>().unwrap(), k as f64 * 0.001, "row {k}");
        assert_eq!(f[1], k.to_string(), "row {k}");
        assert_eq!(f[2], format!("s{k}"), "row {k}");
        k += 1;
    }
    assert_eq!(k, n);
}

#[test]
fn a_full_disk_is_an_error_naming_the_file() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full on this system; skipped");
        return;
    }
    // Through end_row: the writer fails on the first chunk; a later hand-over reports it.
    let mut rec = Recorder::create(full, &columns(3)).unwrap();
    let mut err = None;
    for k in 0..1_000_000 {
        for _ in 0..4 {
            rec.real(k as f64).unwrap();
        }
        if let Err(e) = rec.end_row() {
            err = Some(e);
            break;
        }
    }
    let e = err
        .expect("a write error is reported while rows are recorded")
        .to_string();
    assert!(
        e.contains("/dev/full") && e.contains("No space left"),
        "{e}"
    );
    // Every later call keeps failing, naming the file.
    let e = rec.flush().unwrap_err().to_string();
    assert!(e.contains("/dev/full") && e.contains("failed"), "{e}");
    drop(rec);

    // Through flush, with fewer rows than a chunk.
    let mut rec = Recorder::create(full, &columns(1)).unwrap();
    rec.real(0.0).unwrap();
    rec.real(1.0).unwrap();
    rec.end_row().unwrap();
    let e = rec.flush().unwrap_err().to_string();
    assert!(
        e.contains("/dev/full") && e.contains("No space left"),
        "{e}"
    );
}

#[test]
fn an_fmu_failing_after_many_chunks_keeps_every_completed_row() {
    // 12 346 rows of 5 cells: several chunks were formatted and written by the writer
    // thread before fmi2DoStep fails at t = 12.345 (the row of 12.345 is complete, the
    // step from it fails).
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::build_test_fmu(dir.path(), "t", &[]);
    let s = common::write_scenario(
        dir.path(),
        &format!(
            r#"
[experiment]
stop = 20.0
step = 0.001
[fmu.a]
path = "{p}"
parameters = {{ fail_time = 12.3449, fail_status = 3, fail_where = 0 }}
[fmu.b]
path = "{p}"
[[run]]
name = "r"
connections = ["a.y -> b.u"]
record = ["a.y", "b.y", "b.x", "a.u"]
[[run.source]]
target = "a.u"
kind = "sine"
amplitude = 1.0
frequency = 0.5
"#,
            p = fmu.display()
        ),
    );
    let e = common::run(&s, dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("fmi2DoStep answered fmi2Error at t = 12.345"),
        "{e}"
    );
    let (h, rows) = common::read_csv(&dir.path().join("out/r.csv"));
    assert_eq!(h, ["time", "a.y", "b.y", "b.x", "a.u"]);
    assert_eq!(rows.len(), 12_346);
    for (k, row) in rows.iter().enumerate() {
        // Every row whole and in order: t_k on the grid, a.u the sine at t_k.
        let t = k as f64 * 0.001;
        assert_eq!(row[0], t, "row {k}");
        assert_eq!(row[4], (std::f64::consts::PI * t).sin(), "row {k}");
    }
}

#[test]
fn a_full_disk_mid_run_stops_the_simulation_with_an_error_naming_the_file() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full on this system; skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::build_test_fmu(dir.path(), "t", &[]);
    let s = common::write_scenario(
        dir.path(),
        &format!(
            "[experiment]\nstop = 100.0\nstep = 0.001\n[fmu.a]\npath = \"{}\"\n[[run]]\nname = \"r\"\nrecord = [\"a.x\", \"a.y\"]\n",
            fmu.display()
        ),
    );
    let scenario = cosim::scenario::Scenario::load(&s).unwrap();
    let run = &scenario.run[0];
    let mut fmus = cosim::runner::open_fmus(&scenario, run).unwrap();
    let mds: Vec<_> = fmus.iter().map(|f| &f.model_description).collect();
    let plan = cosim::plan::plan_run(&scenario, run, &mds).unwrap();
    let log = std::sync::Arc::new(cosim::log::LogSink::new(None, true).unwrap());
    let mut sim = cosim::master::Simulation::new(&plan, &mut fmus, log, full).unwrap();
    sim.initialize().unwrap();
    let e = loop {
        match sim.step() {
            Ok(true) => {}
            Ok(false) => panic!("the run ended without reporting the write error"),
            Err(e) => break e.to_string(),
        }
    };
    // Reported while running, a few chunks after the first failed write.
    assert!(sim.steps_done() < 20_000, "{}", sim.steps_done());
    assert!(
        e.contains("/dev/full") && e.contains("No space left"),
        "{e}"
    );
}
