//! The paper's published gains (test fixtures, never defaults) against our checker, and
//! our own synthesized gains against their requested decay rates.

use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};
use lmi::check::{certify, controller_conditions, observer_conditions};
use lmi::pdc::Pairing;
use nalgebra::{DMatrix, SMatrix};

/// The paper's controller gains F0, F1.
const PAPER_F: [[f64; 2]; 2] = [[-358.19, -13.40], [-399.66, -13.87]];

fn paper_f() -> Vec<DMatrix<f64>> {
    PAPER_F
        .iter()
        .map(|r| DMatrix::from_row_slice(1, 2, r))
        .collect()
}

fn paper_l() -> Vec<DMatrix<f64>> {
    vec![
        DMatrix::from_row_slice(
            5,
            2,
            &[
                15.50, 14.52, -23.89, 175.71, -165.98, 942.79, -4540.56, 25778.87, -41922.10,
                237940.50,
            ],
        ),
        DMatrix::from_row_slice(
            5,
            2,
            &[
                15.49, -64.53, 117.67, 175.71, 804.13, 942.79, 21997.70, 25778.87, 203100.27,
                237940.50,
            ],
        ),
    ]
}

/// The paper's observer gains as the fixed-size matrices [`ElbowDesign::sampled_loop`]
/// takes.
fn paper_l_fixed() -> [SMatrix<f64, 5, 2>; 2] {
    let pl = paper_l();
    [0, 1].map(|k| SMatrix::from_fn(|i, j| pl[k][(i, j)]))
}

/// The elbow with arm26's forearm: mass 1.534315 kg, centre of mass 0.181479 m, gravity
/// 9.8066.
fn arm26_design() -> ElbowDesign {
    ElbowDesign {
        m: 1.534315,
        l: 0.181479,
        g: 9.8066,
        ..ElbowDesign::default()
    }
}

/// The observer's error matrices `A_i - L_i C` at both vertices (angle and velocity
/// measured), for one explicit-Euler observer step per communication step.
fn observer_loops(d: &ElbowDesign, l: &[DMatrix<f64>]) -> Vec<DMatrix<f64>> {
    let ao = d.observer_vertices_with(d.inv_inertia());
    let c = ElbowDesign::output_matrix(ObserverOutput::AngleAndVelocity);
    (0..2).map(|i| &ao[i] - &l[i] * &c).collect()
}

/// Synthesized observer gains as dynamic matrices.
fn dynamic(l: &[SMatrix<f64, 5, 2>; 2]) -> Vec<DMatrix<f64>> {
    l.iter()
        .map(|x| DMatrix::from_fn(5, 2, |i, j| x[(i, j)]))
        .collect()
}

#[test]
fn paper_controller_gains_have_a_common_lyapunov_matrix_for_all_four_pairs() {
    let d = ElbowDesign::default();
    let model = d.controller_model().unwrap();
    // all four vertex pairs (i, k) individually, plus Tanaka's combination
    let conds = controller_conditions(&model.a, &model.b, &paper_f(), Pairing::Tanaka);
    let cert = certify(&conds).unwrap();
    assert!(cert.decay > 0.0);
    let mut all4 = conds.clone();
    all4.push(lmi::check::Condition {
        label: "A_0 + B_0 F_1".into(),
        h: &model.a[0] + &model.b[0] * &paper_f()[1],
    });
    all4.push(lmi::check::Condition {
        label: "A_1 + B_1 F_0".into(),
        h: &model.a[1] + &model.b[1] * &paper_f()[0],
    });
    let cert4 = certify(&all4).unwrap();
    eprintln!(
        "paper F: certified decay {} (Tanaka), {} (all four pairs)",
        cert.decay, cert4.decay
    );
    assert!(cert4.decay > 0.0);
    assert!(cert4.lyapunov.clone().cholesky().is_some());
}

#[test]
fn paper_observer_gains_certify_15_with_the_model_and_not_with_the_typo() {
    let d = ElbowDesign::default();
    let c = ElbowDesign::output_matrix(ObserverOutput::AngleAndVelocity);
    let model = observer_conditions(&d.observer_vertices_with(d.inv_inertia()), &c, &paper_l());
    let cert = certify(&model).unwrap();
    eprintln!("paper L, 1/(m l^2): certified decay {}", cert.decay);
    assert!(cert.decay >= 15.0, "{}", cert.decay);
    let typo = observer_conditions(&d.observer_vertices_with(d.g / d.l), &c, &paper_l());
    let decay_typo = certify(&typo).map(|c| c.decay).unwrap_or(f64::NEG_INFINITY);
    eprintln!("paper L, g/l: certified decay {decay_typo}");
    assert!(decay_typo < 15.0);
}

#[test]
fn synthesized_gains_meet_their_requested_decay_rates() {
    let d = ElbowDesign::default();
    let g = d.design().unwrap();
    eprintln!("{g:?}");
    assert!(g.controller_decay >= d.controller_decay);
    assert!(g.observer_decay >= d.observer_decay);
    // independent check with the generic certifier
    let model = d.controller_model().unwrap();
    let f: Vec<_> =
        g.f.iter()
            .map(|r| DMatrix::from_row_slice(1, 2, r))
            .collect();
    let cert = certify(&controller_conditions(
        &model.a,
        &model.b,
        &f,
        Pairing::Tanaka,
    ))
    .unwrap();
    assert!(cert.decay >= d.controller_decay * 0.999);
    let l = dynamic(&g.l);
    let c = ElbowDesign::output_matrix(ObserverOutput::AngleAndVelocity);
    let cert = certify(&observer_conditions(
        &d.observer_vertices_with(d.inv_inertia()),
        &c,
        &l,
    ))
    .unwrap();
    assert!(cert.decay >= d.observer_decay * 0.999);
}

#[test]
fn sampled_data_arm26_observer_decay_15_limits() {
    let d = arm26_design();
    let g = d.synthesize().unwrap();
    let lp = d
        .sampled_loop(&g.f, &g.l, ObserverOutput::AngleAndVelocity)
        .unwrap();
    let r1 = lp.spectral_radius(1e-3);
    let r10 = lp.spectral_radius(1e-2);
    let hmax = lmi::sampled::max_stable_step(&lp, 1e-5, 1.0);
    eprintln!("arm26: rho(1 ms) = {r1}, rho(10 ms) = {r10}, max step {hmax:?}");
    // exact integration of the observer within the step: stable at 1 ms and at 10 ms
    assert!(r1 < 1.0);
    assert!(hmax.unwrap() > 1e-3);
    // one forward-Euler observer step per communication step: stable at 1 ms as well
    // (the issue's "unstable at 10 ms" is not reproduced by either model for these gains)
    let h_euler = lmi::sampled::forward_euler_max_step(&observer_loops(&d, &dynamic(&g.l)));
    eprintln!("arm26: forward-Euler observer limit {h_euler} s, rho(10 ms) exact {r10}");
    assert!(h_euler > 1e-3, "{h_euler}");
    // even beyond 10 ms (smaller gains than the paper's, see below)
    assert!(h_euler > 1e-2, "{h_euler}");
}

#[test]
fn sampled_data_paper_gains() {
    let d = ElbowDesign::default();
    let lp = d
        .sampled_loop(&PAPER_F, &paper_l_fixed(), ObserverOutput::AngleAndVelocity)
        .unwrap();
    let r1 = lp.spectral_radius(1e-3);
    let hmax = lmi::sampled::max_stable_step(&lp, 1e-5, 1.0).unwrap();
    eprintln!("paper gains: rho(1 ms) = {r1}, max step {hmax}");
    assert!(r1 < 1.0);
    assert!(lp.spectral_radius(hmax * 1.01) >= 1.0 || lp.spectral_radius(hmax * 1.002) >= 1.0);
}

#[test]
fn issue_10_ms_claim_holds_for_a_forward_euler_observer_with_the_paper_gains_only() {
    // Issue 4 item 5 says an observer designed for decay 15 is stable at 1 ms and
    // unstable at 10 ms with arm26's parameters. What holds, for the paper's gains:
    let d = arm26_design();
    // one explicit-Euler observer step per communication step: stable at 1 ms, unstable
    // at 10 ms
    let h_euler = lmi::sampled::forward_euler_max_step(&observer_loops(&d, &paper_l()));
    // the controller FMU integrates its observer exactly over the held step: the
    // coupled plant + controller + observer loop is still stable at 10 ms, barely
    let lp = d
        .sampled_loop(&PAPER_F, &paper_l_fixed(), ObserverOutput::AngleAndVelocity)
        .unwrap();
    let r10 = lp.spectral_radius(1e-2);
    let hmax = lmi::sampled::max_stable_step(&lp, 1e-5, 1.0).unwrap();
    eprintln!(
        "paper gains, arm26: forward-Euler observer limit {h_euler} s; exact observer: \
         rho(10 ms) = {r10}, max step {hmax} s"
    );
    assert!(h_euler > 1e-3 && h_euler < 1e-2, "{h_euler}");
    assert!(lp.spectral_radius(1e-3) < 1.0);
    assert!(r10 < 1.0 && r10 > 0.95, "{r10}");
    assert!(hmax > 1e-2 && hmax < 1.1e-2, "{hmax}");
    // (our synthesized gains keep even a forward-Euler observer stable beyond 10 ms:
    // sampled_data_arm26_observer_decay_15_limits)
}
