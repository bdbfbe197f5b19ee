//! The paper's scenario end to end on the project's FMUs (built with `cargo fmu` when
//! missing or stale): the "done when" criteria of the orchestrator issue.

use std::process::Command;

use orchestrator::paper;
use orchestrator::runner::{check, run_scenario, Options};
use orchestrator::scenario::Scenario;

#[test]
fn paper_scenario_reproduces_the_papers_claims() {
    let scenario = Scenario::load(&paper::paper_scenario()).unwrap();
    paper::ensure_fmus(&scenario, true).unwrap();
    let plans = check(&scenario).unwrap();
    assert_eq!(plans.len(), 2);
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
    assert!(num("tracking_rms_rad") < 0.01, "{summary}");
    assert!(num("human_alone_tracking_rms_rad") > 0.1, "{summary}");
    for k in [
        "tracking_max_abs_rad",
        "settle_time_s",
        "torque_estimate_nrmse",
        "torque_estimate_rel_err_p50",
        "torque_estimate_rel_err_p95",
        "wall_time_s",
    ] {
        assert!(num(k).is_finite(), "{k}");
    }
    assert_eq!(summary["steps"].as_u64(), Some(40_000));
    for f in [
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
    assert_eq!(rep.runs.len(), 2);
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
