//! The robust elbow design through the `lmi` file formats: `lmi design` of
//! `examples/robust-elbow.toml`, then `lmi check` of the gains it gives (and of the
//! nominal gains, which the check must refuse over the same ranges).

use elbow_lmi::elbow::ElbowDesign;
use elbow_lmi::problem::{parse, run_check, run_design, CheckFile, DesignFile};
use lmi::LmiError;

fn example() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/robust-elbow.toml");
    std::fs::read_to_string(path).unwrap()
}

/// The check file for gains `f` (1 x 2 rows) over the example's ranges.
fn check_file(f: &[Vec<Vec<f64>>], hinf_gamma: f64, initial_errors: [f64; 2]) -> CheckFile {
    let mut t: toml::Table = toml::from_str(&example()).unwrap();
    t.insert("F".into(), toml::Value::try_from(f).unwrap());
    t.insert("hinf_gamma".into(), hinf_gamma.into());
    t.insert(
        "initial_errors".into(),
        toml::Value::try_from(initial_errors.to_vec()).unwrap(),
    );
    parse("check.toml", &toml::to_string(&t).unwrap()).unwrap()
}

#[test]
fn the_robust_design_is_certified_by_the_check_and_the_nominal_one_is_not() {
    let design: DesignFile = parse("robust-elbow.toml", &example()).unwrap();
    let out = run_design(&design).unwrap();
    let (f, gamma, region) = (out.f.unwrap(), out.gamma.unwrap(), out.region.unwrap());
    assert!(out.controller_decay.unwrap() >= 30.0 * (1.0 - 1e-6));
    assert!(region.box_scale >= 1.0 - 1e-6, "{region:?}");
    // the check searches its own P for each property: at least as good as the design's
    let certs = run_check(&check_file(&f, gamma * 1.001, [0.05, 0.5]));
    let names: Vec<&str> = certs.iter().map(|(w, _)| w.as_str()).collect();
    assert_eq!(
        names,
        ["robust controller", "robust L2 gain", "robust input bound"]
    );
    let decay = certs[0].1.as_ref().unwrap();
    assert!(
        decay.decay >= 30.0 && decay.conditions.len() == 12,
        "{decay:?}"
    );
    let g = certs[1].1.as_ref().unwrap().gamma.unwrap();
    assert!(g <= gamma * (1.0 + 1e-6), "check {g} vs design {gamma}");
    let r = certs[2].1.as_ref().unwrap().region.clone().unwrap();
    assert!(r.box_scale >= 1.0, "{r:?}");
    println!(
        "robust gains {f:?}: design gamma {gamma:.4e}, check gamma {g:.4e}, box scale {:.4}",
        r.box_scale
    );
    // each certificate can fail: a gamma below the certified one, a box too large
    let strict = run_check(&check_file(&f, g * 0.5, [0.05 * 2.0, 0.5 * 2.0]));
    assert!(strict[0].1.is_ok());
    match &strict[1].1 {
        Err(LmiError::Infeasible { achievable, .. }) => {
            assert!(achievable.as_deref().unwrap().contains("certify"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(&strict[2].1, Err(LmiError::Infeasible { .. })));

    // the nominal gains (designed for m = 1.53, l = 0.21) over the same ranges
    let nominal = ElbowDesign::default()
        .controller_problem()
        .unwrap()
        .solve()
        .unwrap();
    let fnom: Vec<Vec<Vec<f64>>> = nominal
        .gains
        .iter()
        .map(|x| vec![vec![x[(0, 0)], x[(0, 1)]]])
        .collect();
    let certs = run_check(&check_file(&fnom, gamma * 1.001, [0.05, 0.5]));
    match &certs[0].1 {
        Err(LmiError::Infeasible { asked, achievable }) => {
            assert!(asked.contains("30 rad/s"), "{asked}");
            println!("nominal gains over the ranges: {achievable:?}");
        }
        other => panic!("nominal gains certified over the ranges: {other:?}"),
    }
    assert!(certs[1].1.is_err(), "{:?}", certs[1].1);
}
