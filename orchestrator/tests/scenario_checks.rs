//! What `orchestrator check` and `orchestrator run` refuse in a scenario, through the
//! real binary: `check` refuses everything `run` would refuse later, both with a message
//! naming the key and the value, and `run` writes nothing when it refuses.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs the binary; returns (success, stdout, stderr).
fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `orchestrator check <scenario>`: (success, stdout + stderr).
fn check(s: &Path) -> (bool, String) {
    let (ok, o, e) = cli(&["check", s.to_str().unwrap()]);
    (ok, o + &e)
}

/// `orchestrator run <scenario> --out <out> --quiet`: (success, stdout + stderr).
fn run_cli(s: &Path, out: &Path) -> (bool, String) {
    let (ok, o, e) = cli(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    (ok, o + &e)
}

/// Asserts that both `check` and `run` refuse `s` with a message containing every
/// part of `want`, and that `run` created no output folder.
fn refused(s: &Path, want: &[&str]) -> String {
    let (ok, e) = check(s);
    assert!(!ok, "check accepted it: {e}");
    for w in want {
        assert!(e.contains(w), "check: want {w:?} in: {e}");
    }
    let out = s.parent().unwrap().join("out-refused");
    let (ok, e) = run_cli(s, &out);
    assert!(!ok, "run accepted it: {e}");
    for w in want {
        assert!(e.contains(w), "run: want {w:?} in: {e}");
    }
    assert!(
        !out.exists(),
        "run created {} before refusing",
        out.display()
    );
    e
}

/// A one-instance scenario of the test FMU with `extra` appended (in TOML, after
/// `[fmu.a]`), and the run given by `run`.
fn one_fmu(dir: &Path, fmu: &Path, run: &str, extra: &str) -> PathBuf {
    write_scenario(
        dir,
        &format!(
            "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"{}\"\n{extra}\n{run}",
            fmu.display()
        ),
    )
}

#[test]
fn names_that_become_file_names_are_checked() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let long = "n".repeat(200);
    let nested = d.path().join("a/b");
    std::fs::create_dir_all(&nested).unwrap();
    for (name, why) in [
        ("../../x", "start with '.'"),
        ("a/../../x", "'/'"),
        ("sub/x", "'/'"),
        ("back\\\\slash", "'\\\\'"),
        ("", "empty name"),
        (".hidden", "start with '.'"),
        ("..", "start with '.'"),
        ("nul\\u0000byte", "'\\0'"),
        (long.as_str(), "200 bytes long"),
    ] {
        // As a run name, and as a figure name.
        let s = one_fmu(
            &nested,
            &fmu,
            &format!("[[run]]\nname = \"{name}\"\nrecord = [\"a.y\"]\n"),
            "",
        );
        let shown = format!(
            "run name = {:?}",
            toml::from_str::<toml::Value>(&format!("v = \"{name}\"")).unwrap()["v"]
                .as_str()
                .unwrap()
        );
        refused(&s, &[&shown, why]);
        let s = one_fmu(
            &nested,
            &fmu,
            &format!(
                "[[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n[[figure]]\nname = \"{name}\"\ntitle = \"t\"\ny_label = \"y\"\nseries = [{{ run = \"r\", signal = \"a.y\", label = \"y\" }}]\n"
            ),
            "",
        );
        refused(&s, &["figure name", why]);
    }
    // Nothing was written beside or above the scenario's folder.
    for p in [
        d.path().join("x.csv"),
        d.path().join("a/x.csv"),
        d.path().join("x.svg"),
        d.path().join("a/x.svg"),
    ] {
        assert!(!p.exists(), "{}", p.display());
    }
    // Two figures of one name would overwrite each other.
    let fig = "[[figure]]\nname = \"f\"\ntitle = \"t\"\ny_label = \"y\"\nseries = [{ run = \"r\", signal = \"a.y\", label = \"y\" }]\n";
    let s = one_fmu(
        &nested,
        &fmu,
        &format!("[[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n{fig}{fig}"),
        "",
    );
    refused(&s, &["figure name = \"f\"", "two figures"]);
    // A good name still runs.
    let s = one_fmu(
        &nested,
        &fmu,
        &format!(
            "[[run]]\nname = \"r 1_é\"\nrecord = [\"a.y\"]\n{}",
            fig.replace("run = \"r\"", "run = \"r 1_é\"")
        ),
        "",
    );
    let (ok, e) = run_cli(&s, &d.path().join("o"));
    assert!(ok, "{e}");
    assert!(d.path().join("o/r 1_é.csv").exists() && d.path().join("o/f.svg").exists());
}

#[test]
fn time_grids_that_overflow_or_make_no_sense_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let grid = |exp: &str| {
        write_scenario(
            d.path(),
            &format!(
                "[experiment]\n{exp}\n[fmu.a]\npath = \"{}\"\n[[run]]\nname = \"r\"\n",
                fmu.display()
            ),
        )
    };
    for (exp, want) in [
        // Saturated to 18446744073709551615 steps before.
        (
            "stop = 1e30\nstep = 1.0",
            &["1e30", "more than the 1000000000 allowed"][..],
        ),
        (
            "stop = 2e9\nstep = 1.0",
            &["2e9 steps", "1000000000 allowed"],
        ),
        (
            "start = -1e308\nstop = 1e308\nstep = 1.0",
            &["1000000000 allowed"],
        ),
        (
            "stop = 1.0\nstep = nan",
            &["step = NaN", "finite and positive"],
        ),
        (
            "stop = 1.0\nstep = inf",
            &["step = inf", "finite and positive"],
        ),
        (
            "stop = 1.0\nstep = 0.0",
            &["step = 0", "finite and positive"],
        ),
        (
            "stop = 1.0\nstep = -0.1",
            &["step = -0.1", "finite and positive"],
        ),
        (
            "stop = 1.0\nstart = 2.0\nstep = 0.1",
            &["stop = 1 must be after start = 2"],
        ),
        (
            "stop = 1.0\nstart = nan\nstep = 0.1",
            &["start = NaN is not a finite time"],
        ),
        (
            "stop = inf\nstep = 0.1",
            &["stop = inf is not a finite time"],
        ),
        (
            "stop = 1.0\nstep = 0.3",
            &["not a whole number of steps of 0.3"],
        ),
    ] {
        let mut want = want.to_vec();
        want.push("run \"r\": experiment");
        refused(&grid(exp), &want);
    }
    let (ok, out) = check(&grid("stop = 1e3\nstep = 1e-6"));
    assert!(ok && out.contains("1000000000 steps"), "{out}");
}

#[test]
fn an_instance_listed_twice_in_a_run_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let s = write_scenario(
        d.path(),
        &format!(
            "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.arm]\npath = \"{p}\"\n[fmu.controller]\npath = \"{p}\"\n\
             [[run]]\nname = \"r\"\ninstances = [\"arm\", \"arm\", \"controller\"]\n",
            p = fmu.display()
        ),
    );
    // Before: a ghost third instance ("3 instances").
    refused(&s, &["run \"r\": instances", "\"arm\" is listed twice"]);
}

#[test]
fn a_base_in_another_folder_keeps_its_relative_data_files() {
    let d = tempfile::tempdir().unwrap();
    build_test_fmu(d.path(), "t", &[]);
    let (base, child) = (d.path().join("base"), d.path().join("child"));
    std::fs::create_dir_all(&base).unwrap();
    std::fs::create_dir_all(&child).unwrap();
    // Two tables of one name: the base's drives u = 7, the child's u = -3.
    std::fs::write(base.join("u.csv"), "time,u\n0,7\n1,7\n").unwrap();
    std::fs::write(child.join("u.csv"), "time,u\n0,-3\n1,-3\n").unwrap();
    std::fs::write(
        base.join("base.toml"),
        "[experiment]\nstop = 1.0\nstep = 0.5\n[fmu.a]\npath = \"../t\"\n\
         [[source]]\ntarget = \"a.u\"\nkind = \"table\"\nfile = \"u.csv\"\ncolumn = \"u\"\n\
         [[run]]\nname = \"r\"\nrecord = [\"a.y\", \"s\"]\n\
         [[run.source]]\ntarget = \"a.iu\"\nkind = \"constant\"\nvalue = 1\n\
         [[run.signal]]\nname = \"s\"\nkind = \"table\"\nfile = \"u.csv\"\ncolumn = \"u\"\n",
    )
    .unwrap();
    // The child changes the stop time only.
    let s = child.join("child.toml");
    std::fs::write(
        &s,
        "extends = \"../base/base.toml\"\n[experiment]\nstop = 2.0\n",
    )
    .unwrap();
    let out = d.path().join("o");
    let (ok, e) = run_cli(&s, &out);
    assert!(ok, "{e}");
    let (h, rows) = read_csv(&out.join("r.csv"));
    let y = h.iter().position(|c| c == "a.y").unwrap();
    let sig = h.iter().position(|c| c == "s").unwrap();
    assert_eq!(rows.len(), 5);
    for r in &rows {
        assert_eq!((r[y], r[sig]), (7.0, 7.0), "{h:?} {r:?}");
    }
    // A run of the child's own uses the child's folder: its u.csv.
    std::fs::write(
        &s,
        "extends = \"../base/base.toml\"\n[[run]]\nname = \"own\"\nrecord = [\"s\"]\n\
         [[run.signal]]\nname = \"s\"\nkind = \"table\"\nfile = \"u.csv\"\ncolumn = \"u\"\n",
    )
    .unwrap();
    let (ok, e) = run_cli(&s, &out);
    assert!(ok, "{e}");
    let (_, rows) = read_csv(&out.join("own.csv"));
    assert!(rows.iter().all(|r| r[1] == -3.0), "{rows:?}");
}

#[test]
fn initialization_settings_are_checked_and_a_diverging_loop_names_its_connections() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let text = |exp: &str| {
        write_scenario(
            d.path(),
            &format!(
                "[experiment]\nstop = 1.0\nstep = 0.1\norder = [\"a\", \"b\", \"c\"]\n{exp}\n\
                 [fmu.a]\npath = \"{p}\"\nparameters = {{ gain = 2.0, offset = 1.0 }}\n\
                 [fmu.b]\npath = \"{p}\"\nparameters = {{ gain = 2.0 }}\n[fmu.c]\npath = \"{p}\"\n\
                 [[run]]\nname = \"r\"\n\
                 connections = [\"a.iy -> c.iu\", \"a.y -> b.u\", \"b.y -> a.u\"]\n",
                p = fmu.display()
            ),
        )
    };
    // Before: "did not converge in 1 iterations; still changing:" and nothing after.
    refused(
        &text("init_max_iterations = 0"),
        &["init_max_iterations = 0", "at least 2 exchanges"],
    );
    refused(
        &text("init_max_iterations = 1"),
        &["init_max_iterations = 1"],
    );
    refused(&text("init_tolerance = nan"), &["init_tolerance = NaN"]);
    refused(
        &text("init_tolerance = -1e-9"),
        &["init_tolerance = -0.000000001"],
    );
    refused(
        &text("tolerance = 0.0"),
        &["tolerance = 0", "fmi2SetupExperiment"],
    );
    // Gain 2 around the loop diverges: the message names the connections that move,
    // not a.iy -> c.iu (the first connection of instance a, constant here).
    let s = text("init_max_iterations = 5");
    assert!(check(&s).0);
    let (ok, e) = run_cli(&s, &d.path().join("o"));
    assert!(!ok, "{e}");
    assert!(
        e.contains("did not converge in 5 iterations")
            && e.contains("a.y -> b.u (now")
            && e.contains("b.y -> a.u (now")
            && !e.contains("a.iy -> c.iu"),
        "{e}"
    );
}

/// The test FMU with its modelDescription.xml changed by `edit`.
fn edited_fmu(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let fmu = build_test_fmu(dir, name, &[]);
    let md = fmu.join("modelDescription.xml");
    std::fs::write(&md, edit(std::fs::read_to_string(&md).unwrap())).unwrap();
    fmu
}

#[test]
fn invalid_value_references_and_model_structures_are_named() {
    let d = tempfile::tempdir().unwrap();
    // A second Real input on the value reference of u: both would be driven.
    let fmu = edited_fmu(d.path(), "alias", |t| {
        t.replace(
            "  </ModelVariables>",
            "    <ScalarVariable name=\"u2\" valueReference=\"0\" causality=\"input\"><Real start=\"0\"/></ScalarVariable>\n  </ModelVariables>",
        )
    });
    let run = "[[run]]\nname = \"r\"\n[[run.source]]\ntarget = \"a.u2\"\nkind = \"constant\"\nvalue = 1.0\n";
    let s = one_fmu(d.path(), &fmu, run, "");
    refused(
        &s,
        &[
            "invalid modelDescription.xml",
            "inputs \"u\" and \"u2\" share the valueReference 0 of type Real",
        ],
    );
    let (ok, _, e) = cli(&["info", fmu.to_str().unwrap()]);
    assert!(!ok && e.contains("\"u2\""), "{e}");
    // Aliases that are not two inputs stay allowed (a Real parameter without start on the vr of gain).
    let fmu = edited_fmu(d.path(), "local_alias", |t| {
        t.replace(
            "  </ModelVariables>",
            "    <ScalarVariable name=\"gain_alias\" valueReference=\"3\" causality=\"parameter\" variability=\"fixed\"><Real/></ScalarVariable>\n  </ModelVariables>",
        )
    });
    let s = one_fmu(
        d.path(),
        &fmu,
        "[[run]]\nname = \"r\"\nrecord = [\"a.gain_alias\"]\n",
        "parameters = { gain = 2.5 }",
    );
    let (ok, e) = run_cli(&s, &d.path().join("o"));
    assert!(ok, "{e}");
    let (_, rows) = read_csv(&d.path().join("o/r.csv"));
    assert!(rows.iter().all(|r| r[1] == 2.5), "{rows:?}");
    // Setting both names of one alias would give it two values.
    let s = one_fmu(
        d.path(),
        &fmu,
        "[[run]]\nname = \"r\"\nparameters = { \"a.gain_alias\" = 3.0 }\n",
        "parameters = { gain = 2.5 }",
    );
    refused(
        &s,
        &["a.gain_alias and a.gain are aliases (valueReference 3 of type Real)"],
    );
    // An input listed as an output: before, a false "algebraic loop".
    let fmu = edited_fmu(d.path(), "input_as_output", |t| {
        t.replace(
            "    <Outputs>\n",
            "    <Outputs>\n      <Unknown index=\"1\" dependencies=\"1\"/>\n",
        )
    });
    let s = write_scenario(
        d.path(),
        &format!(
            "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"{p}\"\n[fmu.b]\npath = \"{p}\"\n\
             [[run]]\nname = \"r\"\nconnections = [\"a.y -> b.u\"]\n",
            p = fmu.display()
        ),
    );
    let e = refused(
        &s,
        &[
            "invalid modelDescription.xml",
            "<Outputs> lists \"u\" (index 1), which is input, not an output",
        ],
    );
    assert!(!e.contains("algebraic loop"), "{e}");
}

#[test]
fn values_outside_min_max_or_the_enumeration_are_refused_by_check() {
    let d = tempfile::tempdir().unwrap();
    // gain in [0, 10] (on the variable); fail_status an enumeration of the fmi2Status
    // values, whose type also bounds it to [0, 4].
    let fmu = edited_fmu(d.path(), "bounded", |t| {
        t.replace(
            "<Real start=\"1\"/></ScalarVariable>",
            "<Real start=\"1\" min=\"0\" max=\"10\"/></ScalarVariable>",
        )
        .replace(
            "  </TypeDefinitions>",
            "    <SimpleType name=\"Status\"><Enumeration min=\"0\" max=\"4\"><Item name=\"OK\" value=\"0\"/>\
             <Item name=\"Warning\" value=\"1\"/><Item name=\"Discard\" value=\"2\"/><Item name=\"Error\" value=\"3\"/>\
             <Item name=\"Fatal\" value=\"4\"/></Enumeration></SimpleType>\n    \
             <SimpleType name=\"Odd\"><Enumeration><Item name=\"one\" value=\"1\"/><Item name=\"three\" value=\"3\"/></Enumeration></SimpleType>\n  </TypeDefinitions>",
        )
        .replace(
            "<Integer start=\"3\"/>",
            "<Enumeration declaredType=\"Status\" start=\"3\"/>",
        )
        .replace(
            "name=\"fail_where\" valueReference=\"3\" causality=\"parameter\" variability=\"fixed\"><Integer start=\"0\"/>",
            "name=\"fail_where\" valueReference=\"3\" causality=\"parameter\" variability=\"fixed\"><Enumeration declaredType=\"Odd\" start=\"1\"/>",
        )
    });
    let with = |params: &str| {
        one_fmu(
            d.path(),
            &fmu,
            "[[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n",
            &format!("parameters = {{ {params} }}"),
        )
    };
    refused(
        &with("gain = 11.0"),
        &["fmu.a.parameters", "a.gain = 11.0", "above its max = 10"],
    );
    refused(
        &with("gain = -0.5"),
        &["a.gain = -0.5", "below its min = 0"],
    );
    refused(
        &with("fail_status = 5"),
        &["a.fail_status = 5", "above its max = 4"],
    );
    refused(
        &with("fail_where = 2"),
        &[
            "a.fail_where = 2",
            "not an item of its enumeration Odd: 1 (one), 3 (three)",
        ],
    );
    // Inside: accepted and run.
    let s = with("gain = 10.0, fail_status = 4, fail_where = 3");
    assert!(check(&s).0);
    let (ok, e) = run_cli(&s, &d.path().join("o"));
    assert!(ok, "{e}");
}

#[test]
fn variables_with_an_exact_or_approx_initial_value_can_be_set() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    // x is an output with initial="exact": FMI 2.0 lets the master set its start.
    let s = one_fmu(
        d.path(),
        &fmu,
        "[[run]]\nname = \"r\"\nrecord = [\"a.x\"]\n",
        "parameters = { x = 1.5 }",
    );
    let (ok, e) = run_cli(&s, &d.path().join("o"));
    assert!(ok, "{e}");
    let (_, rows) = read_csv(&d.path().join("o/r.csv"));
    assert!(
        rows.len() == 11 && rows.iter().all(|r| r[1] == 1.5),
        "{rows:?}"
    );
    // y, an output with the default initial (calculated), still cannot be set.
    let s = one_fmu(
        d.path(),
        &fmu,
        "[[run]]\nname = \"r\"\n",
        "parameters = { y = 1.5 }",
    );
    refused(
        &s,
        &["a.y is output; only parameters and inputs can be set"],
    );
}

#[test]
fn a_missing_experiment_is_taken_from_the_fmus_default_experiment() {
    let d = tempfile::tempdir().unwrap();
    // The test FMU declares startTime="0" stopTime="1" and no stepSize.
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let with_step = edited_fmu(d.path(), "stepped", |t| {
        t.replace("stopTime=\"1\"/>", "stopTime=\"1\" stepSize=\"0.25\"/>")
    });
    let longer = edited_fmu(d.path(), "longer", |t| {
        t.replace("stopTime=\"1\"", "stopTime=\"2\"")
    });
    let scenario = |exp: &str, a: &Path, b: &Path| {
        write_scenario(
            d.path(),
            &format!(
                "{exp}\n[fmu.a]\npath = \"{}\"\n[fmu.b]\npath = \"{}\"\n[[run]]\nname = \"r\"\n",
                a.display(),
                b.display()
            ),
        )
    };
    // No [experiment] at all: both FMUs agree on start, stop and step.
    let s = scenario("", &with_step, &with_step);
    let (ok, out) = check(&s);
    assert!(ok, "{out}");
    assert!(
        out.contains("4 steps of 0.25 s")
            && out.contains("experiment.stop = 1 from the DefaultExperiment stopTime of a, b")
            && out.contains("experiment.step = 0.25 from the DefaultExperiment stepSize of a, b"),
        "{out}"
    );
    let (ok, out) = run_cli(&s, &d.path().join("o"));
    assert!(ok, "{out}");
    assert_eq!(read_csv(&d.path().join("o/r.csv")).1.len(), 5);
    let log = std::fs::read_to_string(d.path().join("o/fmu.log")).unwrap();
    assert!(
        log.contains("experiment.stop = 1 from the DefaultExperiment"),
        "{log}"
    );
    // Only one FMU declares stepSize: it is used, and said so.
    let (ok, out) = check(&scenario("", &fmu, &with_step));
    assert!(
        ok && out.contains("experiment.step = 0.25 from the DefaultExperiment stepSize of b"),
        "{out}"
    );
    // No stepSize anywhere: the step is missing, and the message says where it looked.
    refused(
        &scenario("", &fmu, &fmu),
        &[
            "no communication step",
            "no FMU declares a DefaultExperiment stepSize",
        ],
    );
    // The FMUs disagree on stopTime: refused with both values.
    refused(
        &scenario("[experiment]\nstep = 0.5", &fmu, &longer),
        &[
            "no stop in the scenario",
            "a has stopTime = 1, b has stopTime = 2",
            "set experiment.stop",
        ],
    );
    // The scenario's own value wins over the FMUs'.
    let (ok, out) = check(&scenario(
        "[experiment]\nstop = 3.0\nstep = 0.5",
        &fmu,
        &longer,
    ));
    assert!(
        ok && out.contains("6 steps of 0.5 s") && !out.contains("experiment.stop ="),
        "{out}"
    );
}

#[test]
fn a_missing_fmu_says_what_was_resolved_and_from_where() {
    let d = tempfile::tempdir().unwrap();
    std::env::set_var("EXO_SC_TEST_FMUS", "fmus");
    let s = write_scenario(
        d.path(),
        "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"${EXO_SC_TEST_FMUS}/nothing.fmu\"\n[[run]]\nname = \"r\"\n",
    );
    let folder = d.path().canonicalize().unwrap();
    let want = [
        "fmu.a: the FMU".to_owned(),
        "fmus/nothing.fmu does not exist".to_owned(),
        "path = \"${EXO_SC_TEST_FMUS}/nothing.fmu\", expanded to \"fmus/nothing.fmu\"".to_owned(),
        format!(
            "relative to the folder of the scenario file {}: {}",
            s.display(),
            folder.display()
        ),
    ];
    let want: Vec<&str> = want.iter().map(String::as_str).collect();
    // The child inherits the variable (set above, before spawning).
    refused(&s, &want);
    // An absolute path is absolute: no folder to speak of.
    let s = write_scenario(
        d.path(),
        "[experiment]\nstop = 1.0\nstep = 0.1\n[fmu.a]\npath = \"/nonexistent/x.fmu\"\n[[run]]\nname = \"r\"\n",
    );
    let e = refused(
        &s,
        &["the FMU /nonexistent/x.fmu does not exist (path = \"/nonexistent/x.fmu\")"],
    );
    assert!(!e.contains("relative to"), "{e}");
}

#[test]
fn jacobi_runs_an_algebraic_loop_through_direct_feedthrough() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    // a.y = 0.5 a.u + 1 and b.y = 0.5 b.u, a.u <- b.y and b.u <- a.y: y depends on u
    // at the same instant in both, a loop Gauss-Seidel cannot order.
    let s = |algorithm: &str| {
        write_scenario(
            d.path(),
            &format!(
                "[experiment]\nstop = 1.0\nstep = 0.1\nalgorithm = \"{algorithm}\"\n\
                 [fmu.a]\npath = \"{p}\"\nparameters = {{ gain = 0.5, offset = 1.0 }}\n\
                 [fmu.b]\npath = \"{p}\"\nparameters = {{ gain = 0.5 }}\n\
                 [[run]]\nname = \"r\"\nconnections = [\"a.y -> b.u\", \"b.y -> a.u\"]\nrecord = [\"a.y\", \"b.y\"]\n",
                p = fmu.display()
            ),
        )
    };
    refused(
        &s("gauss-seidel"),
        &["algebraic loop", "use algorithm = \"jacobi\""],
    );
    // Before: refused the same way, with a hint to use Jacobi even under Jacobi.
    let (ok, out) = check(&s("jacobi"));
    assert!(ok && out.contains("Jacobi, order a -> b"), "{out}");
    let (ok, out) = run_cli(&s("jacobi"), &d.path().join("o"));
    assert!(ok, "{out}");
    // The initialization fixed point: a.y = 0.5 b.y + 1, b.y = 0.5 a.y, so a.y = 4/3,
    // b.y = 2/3; with one step of delay on each link the loop stays there.
    let (h, rows) = read_csv(&d.path().join("o/r.csv"));
    assert_eq!(h, ["time", "a.y", "b.y"]);
    assert_eq!(rows.len(), 11);
    for r in &rows {
        assert!(
            (r[1] - 4.0 / 3.0).abs() < 1e-9 && (r[2] - 2.0 / 3.0).abs() < 1e-9,
            "{r:?}"
        );
    }
}

#[test]
fn a_table_with_a_nan_or_infinite_cell_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(d.path(), "t", &[]);
    let run = "[[run]]\nname = \"r\"\n[[run.source]]\ntarget = \"a.u\"\nkind = \"table\"\nfile = \"u.csv\"\ncolumn = \"u\"\n";
    let s = one_fmu(d.path(), &fmu, run, "");
    // Found by the table reader's property test: a NaN cell drove the input with NaN.
    std::fs::write(d.path().join("u.csv"), "time,u\n0,1\n0.5,nan\n1,2\n").unwrap();
    refused(
        &s,
        &["u.csv", "row 3: column \"u\" is NaN, not a finite number"],
    );
    std::fs::write(d.path().join("u.csv"), "time,u\n0,1\ninf,2\n").unwrap();
    refused(&s, &["row 3: time inf is not finite"]);
}

#[test]
fn a_sweep_file_given_to_check_or_run_says_to_use_sweep() {
    // Before: "unknown field `sweep`", which does not say what to do.
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(dir.path(), "testfmu", &[]);
    let file = dir.path().join("s.toml");
    std::fs::write(
        &file,
        format!(
            "[experiment]\nstop = 0.01\nstep = 0.001\n[fmu.a]\npath = {:?}\n\
             [[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n\
             [sweep]\n[[sweep.axis]]\nname = \"a.k\"\nvalues = [1.0, 2.0]\n",
            fmu.display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    for (ok, text) in [check(&file), run_cli(&file, &out)] {
        assert!(!ok, "{text}");
        assert!(
            text.contains("this is a sweep file") && text.contains("orchestrator sweep"),
            "{text}"
        );
    }
    assert!(
        !out.exists(),
        "run wrote into its --out although it refused"
    );
}
