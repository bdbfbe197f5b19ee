//! What each parser a user feeds must do with any input, shared by the seeded property
//! tests (`tests/fuzz_parsers.rs`, run in CI) and the coverage-guided AFL targets
//! (`fuzz/`, run by `scripts/fuzz-afl.sh`): answer Ok or an error with a message, never
//! panic, and what it accepts must hold the invariants the master relies on.

use std::path::Path;

use cosim::plan::{effective_run, plan_run, run_instances};
use cosim::scenario::{Interpolation, Scenario, SignalKind};
use cosim::signal::{read_table, Signal};
use fmi2_schema::model_description::ModelDescription;

/// Parses `text` as a scenario in `dir`; if it parses, plans every run with the test
/// FMU's model description for each instance. Errors must have a message.
pub fn scenario_case(text: &str, dir: &Path, md: &ModelDescription) {
    match Scenario::parse(text, &dir.join("scenario.toml")) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(s) => {
            for run in &s.run {
                let Ok(run) = effective_run(&s, run, None) else {
                    continue;
                };
                let Ok(names) = run_instances(&s, &run) else {
                    continue;
                };
                let mds: Vec<&ModelDescription> = names.iter().map(|_| md).collect();
                match plan_run(&s, &run, &mds) {
                    Err(e) => assert!(!e.to_string().is_empty()),
                    Ok(p) => {
                        assert!(p.steps >= 1 && p.steps <= cosim::plan::MAX_STEPS);
                        assert!(p.step > 0.0 && p.step.is_finite() && p.start.is_finite());
                        assert_eq!(p.order.len(), p.instances.len());
                    }
                }
            }
        }
    }
}

/// Parses `text`; if it parses, every query the master makes answers.
pub fn model_description_case(text: &str) {
    match ModelDescription::parse(text, "fuzz") {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(md) => {
            let n = md.variables.len();
            for (o, deps) in &md.output_dependencies {
                assert!(*o < n);
                assert!(deps.iter().flatten().all(|&d| d < n));
            }
            for (i, v) in md.variables.iter().enumerate().take(50) {
                assert_eq!(
                    md.index_of(&v.name).map(|j| md.variables[j].name == v.name),
                    Some(true)
                );
                let _ = md.closest_names(&v.name);
                let _ = v.out_of_range(1.0);
                for j in 0..n.min(50) {
                    let _ = md.output_depends_on(i, j);
                }
            }
        }
    }
}

/// Reads `bytes` as a table file; what it accepts is a usable signal.
pub fn table_case(bytes: &[u8], path: &Path) {
    std::fs::write(path, bytes).unwrap();
    for column in ["u", "time", "v", "BIClong", ""] {
        match read_table(path, column) {
            Err(e) => assert!(!e.to_string().is_empty()),
            Ok((times, values)) => {
                assert!(!times.is_empty() && times.len() == values.len());
                assert!(times.iter().chain(&values).all(|x| x.is_finite()));
                assert!(times.windows(2).all(|w| w[0] < w[1]));
                for interpolation in [Interpolation::Linear, Interpolation::Step] {
                    let kind = SignalKind::Table {
                        file: path.file_name().unwrap().to_string_lossy().into_owned(),
                        column: column.to_owned(),
                        interpolation,
                    };
                    let mut s = Signal::build(
                        &kind,
                        fmi2_schema::model_description::VarType::Real,
                        path.parent().unwrap(),
                    )
                    .unwrap();
                    let (t0, t1) = (times[0], times[times.len() - 1]);
                    for k in 0..=20 {
                        let t = t0 - 1.0 + (t1 - t0 + 2.0) * k as f64 / 20.0;
                        let v = s.real_at(t);
                        assert!(v.is_finite() || !t.is_finite(), "{t} -> {v}");
                    }
                }
            }
        }
    }
}
