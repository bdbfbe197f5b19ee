//! The coupled-loop examples through the CLI layer: `lmi design` of
//! `examples/coupled-observer.toml` gives observer gains whose loop decays at the
//! requested rate over the ranges; `lmi check` certifies the gains stored in
//! `coupled-observer-check.toml` and refuses the paper design's in
//! `coupled-elbow-check.toml`, naming the unstable loop.

use elbow_lmi::problem::{parse, run_check, run_design, CheckFile, DesignFile};
use lmi::error::LmiError;

fn load<T: serde::de::DeserializeOwned>(name: &str) -> T {
    let path = format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"));
    parse(&path, &std::fs::read_to_string(&path).unwrap()).unwrap()
}

#[test]
fn coupled_observer_gains_are_designed_and_certified_and_the_papers_are_refused() {
    let out = run_design(&load::<DesignFile>("coupled-observer.toml")).unwrap();
    assert!(out.loop_decay.unwrap() >= 5.0 * (1.0 - 1e-6), "{out:?}");
    assert!(out.f.is_none() && out.observer_decay.is_none());
    let l = out.l.unwrap();
    assert_eq!((l.len(), l[0].len(), l[0][0].len()), (2, 5, 2));

    let ok = run_check(&load::<CheckFile>("coupled-observer-check.toml"));
    assert_eq!(ok.len(), 1);
    let cert = ok[0].1.as_ref().unwrap();
    assert!(
        cert.decay >= 5.0 && cert.decay <= cert.decay_upper_bound,
        "{cert:?}"
    );

    let paper = run_check(&load::<CheckFile>("coupled-elbow-check.toml"));
    match &paper[0].1 {
        Err(LmiError::Infeasible {
            achievable: Some(a),
            ..
        }) => assert!(
            a.contains("parameter vertex 0") && a.contains("not Hurwitz"),
            "{a}"
        ),
        other => panic!("expected the paper's gains refused, got {other:?}"),
    }
}

#[test]
fn a_coupled_file_with_gains_of_the_wrong_shape_is_refused_naming_them() {
    let mut text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/coupled-observer.toml"
    ))
    .unwrap();
    text = text
        .replace("F = [[[", "F = [[[1.0, ")
        .replace("]], [[", "]], [[1.0, ");
    let file: DesignFile = parse("x.toml", &text).unwrap();
    let e = run_design(&file).unwrap_err().to_string();
    assert!(e.contains("F_0 is (1, 3), expected (1, 2)"), "{e}");
}
