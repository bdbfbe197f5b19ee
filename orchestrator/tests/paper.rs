//! The paper's scenario end to end on the project's FMUs (built with `cargo fmu` when
//! missing or stale): the "done when" criteria of the orchestrator issue, and the
//! targets of the end-to-end experiment (identified parameters, estimation error
//! outside the muscle path jumps); and its anatomical variant.

use std::process::Command;

use cosim::runner::{check, run_scenario, Options};
use cosim::scenario::Scenario;
use elbow_experiment::paper;

/// The two tests run in parallel threads; building the FMUs is done by one at a time
/// (two concurrent `cargo fmu` would race on the packaged files).
fn ensure_fmus(scenario: &Scenario) {
    static BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = BUILD.lock().unwrap_or_else(|p| p.into_inner());
    paper::ensure_fmus(scenario, true).unwrap();
}

#[test]
fn paper_scenario_reproduces_the_papers_claims() {
    let scenario = Scenario::load(&paper::paper_scenario()).unwrap();
    ensure_fmus(&scenario);
    let plans = check(&scenario, &elbow_experiment::methods()).unwrap();
    let names: Vec<&str> = plans.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "human_alone",
            "assisted",
            "identification",
            "assisted_identified"
        ]
    );
    let assisted = plans.iter().find(|p| p.name == "assisted").unwrap();
    // Derived from the connections and the FMUs' ModelStructure: the arm's outputs do
    // not depend on tau_robot at the same instant, the controller's do on theta.
    let order: Vec<&str> = assisted
        .order
        .iter()
        .map(|&i| assisted.instances[i].name.as_str())
        .collect();
    assert_eq!(order, ["arm", "controller"]);
    assert_eq!(assisted.steps, 20_000);

    let dir = tempfile::tempdir().unwrap();
    let rep = run_scenario(
        &scenario,
        &Options {
            out: dir.path().to_owned(),
            quiet: true,
            methods: elbow_experiment::methods(),
            in_memory: false,
        },
    )
    .unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let num = |k: &str| {
        summary[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {summary}"))
    };
    // Issue 3's criteria, and issue 6's targets for the paper scenario (at 1 ms,
    // with the identified parameters): the headline metrics are the identified run's.
    assert!(num("tracking_rms_rad") < 0.01, "{summary}");
    assert!(num("tracking_rms_rad_paper_params") < 0.01, "{summary}");
    assert!(num("human_alone_tracking_rms_rad") > 0.1, "{summary}");
    assert!(
        num("torque_estimate_nrmse_outside_jumps") < 0.01,
        "{summary}"
    );
    assert!(num("torque_estimate_rel_err_p50") < 0.005, "{summary}");
    // The paper's trajectory crosses the path jumps (about -0.034 and 2.534 rad)
    // each twice per period of 2 pi s (going and coming back): four per period, about
    // a dozen after 0.5 s of 20 s.
    let jumps = num("torque_jumps");
    assert!((8.0..=14.0).contains(&jumps), "{summary}");
    for k in [
        "tracking_max_abs_rad",
        "settle_time_s",
        "torque_estimate_nrmse",
        "torque_estimate_rel_err_p95",
        "torque_estimate_nrmse_paper_params",
        "torque_estimate_rel_err_p50_paper_params",
        "wall_time_s",
    ] {
        assert!(num(k).is_finite(), "{k}");
    }
    // The identification recovers arm26's forearm: the arm FMU declares its inertia
    // and gravity torque (from the osim file) as start values of the point-mass
    // parameters, to 3 or 4 digits.
    let arm = &plans[0].instances[0].path;
    let fmu = fmi2_host::Fmu::open(arm).unwrap();
    let md = &fmu.model_description;
    let start = |n: &str| {
        md.variables
            .iter()
            .find(|v| v.name == n)
            .and_then(|v| match v.start {
                Some(fmi2_schema::model_description::StartValue::Real(x)) => Some(x),
                _ => None,
            })
            .unwrap_or_else(|| panic!("{n}: no start value"))
    };
    let id = &summary["identified"]["forearm"];
    let (i, g) = (
        id["inertia"].as_f64().unwrap(),
        id["gravity_torque"].as_f64().unwrap(),
    );
    assert!((i / start("inertia") - 1.0).abs() < 2e-3, "{id}");
    assert!((g / start("gravity_torque") - 1.0).abs() < 2e-3, "{id}");
    assert!(summary["identified"]["forearm_robot_torque_only"]["inertia"].is_f64());
    assert_eq!(summary["steps"].as_u64(), Some(68_000));
    for f in [
        "fig3_excitations",
        "identification",
        "fig4_human_alone",
        "fig5_assisted",
        "fig6_torque_relative_error",
        "torque_estimate",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.path().join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{p:?}"
            );
        }
    }
    assert_eq!(rep.runs.len(), 4);
    // Streamed CSV: time plus every recorded column, one row per step and t0.
    let csv = std::fs::read_to_string(dir.path().join("assisted.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 20_001);

    // `info` works on both FMUs.
    for p in &plans[1].instances {
        let out = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
            .arg("info")
            .arg(&p.path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("co-simulation") && text.contains("theta"),
            "{text}"
        );
    }
    let out = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .arg("check")
        .arg(paper::paper_scenario())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn anatomical_scenario_meets_its_targets() {
    let path = paper::workspace_root()
        .join("scenarios")
        .join("anatomical.toml");
    let scenario = Scenario::load(&path).unwrap();
    ensure_fmus(&scenario);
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
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let num = |k: &str| {
        summary[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {summary}"))
    };
    assert_eq!(summary["scenario"], "anatomical");
    assert!(num("tracking_rms_rad") < 0.01, "{summary}");
    assert!(num("tracking_rms_rad_paper_params") < 0.01, "{summary}");
    assert!(num("human_alone_tracking_rms_rad") > 0.1, "{summary}");
    // Inside 0.15..2.15 rad no muscle path leaves its cylinder: no jumps, and the
    // full NRMSE is the estimator's.
    assert_eq!(num("torque_jumps"), 0.0, "{summary}");
    assert!(num("torque_estimate_nrmse") < 0.01, "{summary}");
    // The trajectory really is the anatomical one.
    let (_, cols) = cosim::metrics::read_columns(
        &dir.path().join("assisted_identified.csv"),
        &["controller.theta_d"],
    )
    .unwrap();
    let (lo, hi) = cols[0]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    assert!(lo >= 0.1 && hi <= 2.2, "theta_d in [{lo}, {hi}]");
}
