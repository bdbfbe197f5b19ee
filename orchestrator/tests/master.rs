//! The master's algorithm on the C test FMU: time grid, Gauss-Seidel against Jacobi,
//! exchange of every type, loading from an archive, logging through the C shim.

mod common;
use common::*;

fn two(dir: &std::path::Path, algorithm: &str) -> std::path::PathBuf {
    let fmu = build_test_fmu(dir, "t", &[]);
    write_scenario(
        dir,
        &format!(
            r#"
[experiment]
start = 0.5
stop = 1.5
step = 0.1
algorithm = "{algorithm}"

[fmu.a]
path = "{p}"
parameters = {{ gain = 2.0, offset = 1.0 }}
[fmu.b]
path = "{p}"
parameters = {{ gain = 3.0 }}

[[run]]
name = "r"
connections = ["a.y -> b.u", "a.iy -> b.iu", "a.by -> b.bu", "a.sy -> b.su"]
record = ["a.u", "a.y", "b.u", "b.y", "b.x", "b.iy", "b.by", "b.sy"]
[[run.source]]
target = "a.u"
kind = "sine"
amplitude = 1.0
angular_frequency = 2.0
[[run.source]]
target = "a.iu"
kind = "constant"
value = 41
[[run.source]]
target = "a.bu"
kind = "constant"
value = true
[[run.source]]
target = "a.su"
kind = "constant"
value = "hi, \"you\""
"#,
            p = fmu.display()
        ),
    )
}

#[test]
fn gauss_seidel_resolves_feedthrough_at_each_instant_on_an_integer_grid() {
    let dir = tempfile::tempdir().unwrap();
    let s = two(dir.path(), "gauss-seidel");
    let rep = run(&s, dir.path()).unwrap();
    assert_eq!(rep.runs[0].steps, 10);
    assert_eq!(rep.runs[0].order, ["a", "b"]);
    let text = std::fs::read_to_string(dir.path().join("out/r.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,a.u,a.y,b.u,b.y,b.x,b.iy,b.by,b.sy"
    );
    let mut x = 0.0;
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.splitn(8, ',').collect();
        let t: f64 = f[0].parse().unwrap();
        // Time from the integer grid, bit for bit.
        assert_eq!(t, 0.5 + k as f64 * 0.1, "row {k}");
        let u = (2.0 * t).sin();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        assert_eq!(num(1), u);
        assert_eq!(num(2), 2.0 * u + 1.0);
        // Same instant: b sees a's output at t, not at the previous point.
        assert_eq!(num(3), 2.0 * u + 1.0);
        assert_eq!(num(4), 3.0 * (2.0 * u + 1.0));
        // b.x integrates b.u with explicit Euler over the grid.
        assert!((num(5) - x).abs() < 1e-12, "row {k}: {} vs {x}", num(5));
        x += 0.1 * (2.0 * u + 1.0);
        // Integer 41 -> a.iy 42 -> b.iy 43; Boolean true -> false -> true; strings.
        assert_eq!(f[6], "43");
        assert_eq!(f[7], "1,\"hi, \"\"you\"\"!!\"");
    }
}

#[test]
fn jacobi_delays_feedthrough_by_one_step() {
    let dir = tempfile::tempdir().unwrap();
    let s = two(dir.path(), "jacobi");
    run(&s, dir.path()).unwrap();
    let (h, rows) = read_csv(&dir.path().join("out/r.csv"));
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    for k in 1..rows.len() {
        // b.u at t_k is a.y read before a's input was updated: a.y of t_{k-1}.
        let t_prev = rows[k - 1][0];
        assert_eq!(
            rows[k][col("b.u")],
            2.0 * (2.0 * t_prev).sin() + 1.0,
            "row {k}"
        );
    }
}

#[test]
fn loads_archives_and_removes_the_unpacked_copy() {
    let dir = tempfile::tempdir().unwrap();
    let folder = build_test_fmu(dir.path(), "t", &[]);
    let archive = dir.path().join("t.fmu");
    zip_fmu(&folder, &archive);
    let before: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("exo-cosim-fmu-")
        })
        .map(|e| e.path())
        .collect();
    let fmu = fmi2_host::Fmu::open(&archive).unwrap();
    let root = fmu.root.clone();
    assert!(root.join("binaries/linux64/testfmu.so").is_file());
    assert!(!before.contains(&root));
    let info = cosim::info::describe(&fmu);
    assert!(
        info.contains("fail_time") && info.contains("N.m") && info.contains("parameter"),
        "{info}"
    );
    drop(fmu);
    assert!(!root.exists(), "temporary folder {root:?} left behind");
}

#[test]
fn fmu_messages_are_formatted_by_the_variadic_shim_and_logged_to_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(dir.path(), "t", &[]);
    // Fail at t = 0.3 with fmi2Discard: the message has %d, %g and %s arguments.
    let s = write_scenario(
        dir.path(),
        &format!(
            "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"{}\"\nparameters = {{ fail_time = 0.3, fail_status = 2 }}\n[[run]]\nname = \"r\"\n",
            fmu.display()
        ),
    );
    let e = run(&s, dir.path()).unwrap_err().to_string();
    let log = std::fs::read_to_string(dir.path().join("out/fmu.log")).unwrap();
    let expected = "simulated failure in call 0 at t=0.3 (status 2, as configured)";
    assert!(
        log.contains(&format!("[a] fmi2Discard [logStatusError] {expected}")),
        "{log}"
    );
    assert!(e.contains(expected), "{e}");
}
