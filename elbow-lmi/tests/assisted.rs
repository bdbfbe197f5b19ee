//! The assist-as-needed controller's LMIs: the assistance level `lambda` scales the
//! robot's torque, so the controller is designed and certified on the polytope premise
//! x `{lambda_min, 1}` (`ControllerProblem::with_input_scaling`).

use elbow_lmi::elbow::ElbowDesign;
use elbow_lmi::problem::{parse, run_check, CheckFile};
use lmi::check::{certify, spectral_abscissa};
use lmi::error::LmiError;
use nalgebra::DMatrix;

#[test]
fn input_scaling_doubles_the_vertices_and_composes() {
    let p = ElbowDesign::default().controller_problem().unwrap();
    let s = p.with_input_scaling("lambda", 0.25, 1.0).unwrap();
    assert_eq!(s.model.nvertices(), 4);
    assert_eq!(s.model.premises[1].name, "lambda");
    for i in 0..2 {
        // The new premise is the most significant bit: 0..2 at min, 2..4 at max.
        assert_eq!(s.model.a[i], p.model.a[i]);
        assert_eq!(s.model.a[i + 2], p.model.a[i]);
        assert_eq!(s.model.b[i], &p.model.b[i] * 0.25);
        assert_eq!(s.model.b[i + 2], p.model.b[i]);
    }
    assert_eq!((s.decay, s.objective), (p.decay, p.objective));
    // A second variable multiplies again.
    let t = s.with_input_scaling("other", 0.5, 2.0).unwrap();
    assert_eq!(t.model.nvertices(), 8);
    assert_eq!(t.model.b[1], &p.model.b[1] * 0.125);
    assert_eq!(t.model.b[7], &p.model.b[1] * 2.0);
    // Bad bounds are refused by the premise check.
    assert!(p.with_input_scaling("lambda", 1.0, 1.0).is_err());
}

/// `A_i + lambda B F(z_i, lambda)` for a level inside the range, gains blended as the
/// controller blends them.
fn blended(
    d: &ElbowDesign,
    f: &[[[f64; 2]; 2]; 2],
    lambda_min: f64,
    lambda: f64,
    i: usize,
) -> DMatrix<f64> {
    let m = d.controller_model().unwrap();
    let v1 = (lambda - lambda_min) / (1.0 - lambda_min);
    let g: Vec<f64> = (0..2)
        .map(|k| (1.0 - v1) * f[0][i][k] + v1 * f[1][i][k])
        .collect();
    &m.a[i] + &m.b[i] * lambda * DMatrix::from_row_slice(1, 2, &g)
}

#[test]
fn the_assisted_design_certifies_its_decay_rate_over_the_whole_range() {
    let d = ElbowDesign::default();
    let g = d.synthesize_assisted(0.1).unwrap();
    assert!(
        g.controller_decay >= 30.0 * (1.0 - 1e-6),
        "{}",
        g.controller_decay
    );
    // The independent checker agrees on the four-vertex model with the four gains.
    let p = d.assisted_controller_problem(0.1).unwrap();
    let f: Vec<DMatrix<f64>> = (0..4)
        .map(|v| DMatrix::from_row_slice(1, 2, &g.f[v / 2][v % 2]))
        .collect();
    let conds =
        lmi::check::controller_conditions(&p.model.a, &p.model.b, &f, lmi::pdc::Pairing::Tanaka);
    let c = certify(&conds).unwrap();
    assert!(c.decay >= 30.0 * 0.999, "{}", c.decay);
    // Frozen levels inside the range: every vertex loop decays at least at 30 1/s.
    for lambda in [0.1, 0.17, 0.4, 0.75, 1.0] {
        for i in 0..2 {
            let h = blended(&d, &g.f, 0.1, lambda, i);
            assert!(
                spectral_abscissa(&h) <= -30.0 * 0.999,
                "lambda {lambda}, vertex {i}: {h}"
            );
        }
    }
    // lambda_min = 1 is the plain design.
    let plain = d.synthesize_assisted(1.0).unwrap();
    assert_eq!(plain.f[0], plain.f[1]);
    assert!(plain.controller_decay >= 30.0 * (1.0 - 1e-6));
}

#[test]
fn gains_not_scheduled_on_the_level_lose_the_decay_rate_at_low_assistance() {
    // The plain design's gains, used at every level: lambda scales the feedback, so the
    // decay rate falls with lambda; the certificate over [0.1, 1] says so, and the
    // bisection finds the smallest level that still certifies 30 1/s.
    let d = ElbowDesign::default();
    let g = d.synthesize().unwrap();
    // Over [0.1, 1] each frozen vertex loop is stable (slowest 3 1/s), but no common
    // Lyapunov matrix exists: not even stability is certified.
    let low = certify(&d.assisted_conditions(&g.f, 0.1).unwrap()).unwrap_err();
    assert!(low.to_string().contains("no common P"), "{low}");
    let stable = d.smallest_certifiable_assistance(&g.f, 0.1, 0.0).unwrap();
    let full = d.smallest_certifiable_assistance(&g.f, 0.1, 30.0).unwrap();
    let half = d.smallest_certifiable_assistance(&g.f, 0.1, 15.0).unwrap();
    eprintln!("plain gains: stable from lambda_min = {stable}, 15 1/s from {half}, 30 from {full}");
    // Designed for 30 1/s at full assistance, they keep it at full assistance only.
    assert!(full > 0.99, "{full}");
    assert!(
        stable > 0.1 && stable < half && half < full,
        "{stable} {half} {full}"
    );
    let at = |x: f64| certify(&d.assisted_conditions(&g.f, x).unwrap()).map_or(-1.0, |c| c.decay);
    assert!(at(half) >= 15.0 * (1.0 - 1e-3), "{}", at(half));
    assert!(at(half * 0.97) < 15.0 * (1.0 - 1e-3), "{}", at(half * 0.97));
    assert!(at(stable * 0.97) < 0.0, "{}", at(stable * 0.97));
}

#[test]
fn a_level_of_zero_or_more_than_one_is_refused() {
    let d = ElbowDesign::default();
    for bad in [0.0, -0.1, 1.5, f64::NAN] {
        let e = d.synthesize_assisted(bad).unwrap_err();
        assert!(matches!(e, LmiError::InvalidInput(_)), "{e}");
        assert!(e.to_string().contains("assistance level"), "{e}");
    }
}

#[test]
fn lmi_check_certifies_the_assisted_fixture_and_names_the_smallest_level_otherwise() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/assisted-gains.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let file: CheckFile = parse(path, &text).unwrap();
    let out = run_check(&file);
    let (what, ctrl) = &out[0];
    assert_eq!(what, "controller");
    let c = ctrl.as_ref().unwrap();
    assert!(c.what.contains("[0.1, 1]"), "{}", c.what);
    assert!(c.decay >= 29.9, "{}", c.decay);
    assert_eq!(c.conditions.len(), 10, "4 vertices: 4 + 6 Tanaka pairs");
    assert!(out[1].1.is_ok());
    // The same check with the plain design's two gains: refused, with the level.
    let g = ElbowDesign::default().synthesize().unwrap();
    let two = text
        .lines()
        .filter(|l| !l.starts_with("F ="))
        .collect::<Vec<_>>()
        .join("\n")
        + &format!(
            "\nF = [[[{}, {}]], [[{}, {}]]]\n",
            g.f[0][0], g.f[0][1], g.f[1][0], g.f[1][1]
        );
    let file: CheckFile = parse("two.toml", &two).unwrap();
    let e = run_check(&file).remove(0).1.unwrap_err().to_string();
    assert!(e.contains("smallest assistance level"), "{e}");
}

#[test]
#[ignore = "prints the fixture's gains: cargo test -p elbow-lmi --test assisted -- --ignored --nocapture"]
fn print_the_fixture_gains() {
    let g = ElbowDesign::default().synthesize_assisted(0.1).unwrap();
    let f: Vec<String> = (0..4)
        .map(|v| {
            format!(
                "[[{:.4}, {:.4}]]",
                g.f[v / 2][v % 2][0],
                g.f[v / 2][v % 2][1]
            )
        })
        .collect();
    println!("F = [{}]  # certified {}", f.join(", "), g.controller_decay);
}
