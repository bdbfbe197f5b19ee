//! Objectives, constraints and error messages of the generic syntheses, on the elbow
//! models (small, with known behaviour).

use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};
use elbow_lmi::problem::{parse, run_check, run_design, CheckFile, DesignFile};
use lmi::check::{certify, controller_conditions};
use lmi::controller::{ControllerProblem, Objective};
use lmi::pdc::{Disk, Pairing};
use lmi::LmiError;

fn problem(decay: f64) -> ControllerProblem {
    ControllerProblem {
        decay,
        ..ElbowDesign::default().controller_problem().unwrap()
    }
}

#[test]
fn max_decay_objective_reaches_its_cap_for_the_fully_actuated_elbow() {
    // (A_i, B) is controllable with one common B: any decay is feasible; the bisection
    // must stop at the cap and the certificate must meet it
    let p = ControllerProblem {
        objective: Objective::MaxDecay { max_decay: 80.0 },
        ..problem(10.0)
    };
    let d = p.solve().unwrap();
    assert!(
        d.design_decay >= 79.9 && d.certified_decay >= d.design_decay * 0.999,
        "{d:?}"
    );
}

#[test]
fn gain_bound_limits_the_decay_and_the_error_says_what_is_achievable() {
    let bounded = |decay| ControllerProblem {
        gain_bound: Some(60.0),
        ..problem(decay)
    };
    let ok = bounded(5.0).solve().unwrap();
    for f in &ok.gains {
        assert!(f.norm() <= 60.0 * (1.0 + 1e-6), "{f}");
    }
    match bounded(200.0).solve() {
        Err(LmiError::Infeasible {
            asked,
            achievable: Some(a),
        }) => {
            assert!(
                asked.contains("decay rate 200") && asked.contains("gain norm <= 60"),
                "{asked}"
            );
            assert!(a.contains("largest feasible decay rate"), "{a}");
            // the achievable rate it names is indeed feasible
            let rate: f64 = a.split_whitespace().find_map(|w| w.parse().ok()).unwrap();
            assert!(rate > 5.0 && rate < 200.0);
            assert!(bounded(rate * 0.99).solve().is_ok());
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn min_gain_norm_is_smaller_than_the_feasibility_gains_and_bounds_them() {
    let feas = problem(10.0).solve().unwrap();
    let min = ControllerProblem {
        objective: Objective::MinGainNorm,
        ..problem(10.0)
    }
    .solve()
    .unwrap();
    let bound = min.gain_norm_bound.unwrap();
    let largest = |d: &lmi::controller::ControllerDesign| {
        d.gains.iter().map(|f| f.norm()).fold(0.0, f64::max)
    };
    assert!(largest(&min) <= bound * (1.0 + 1e-6));
    assert!(
        largest(&min) <= largest(&feas) * (1.0 + 1e-6),
        "{} vs {}",
        largest(&min),
        largest(&feas)
    );
    assert!(min.certified_decay >= 10.0);
}

#[test]
fn disk_region_places_every_vertex_pole_inside() {
    let disk = Disk {
        center: -40.0,
        radius: 25.0,
    };
    let d = ControllerProblem {
        disk: Some(disk),
        ..problem(5.0)
    }
    .solve()
    .unwrap();
    for eig in &d.vertex_eigenvalues {
        for z in eig {
            assert!(
                (z - nalgebra::Complex::new(disk.center, 0.0)).norm() < disk.radius,
                "{z}"
            );
        }
    }
    // a disk in the right half plane is rejected with a message
    let bad = ControllerProblem {
        disk: Some(Disk {
            center: 1.0,
            radius: 0.5,
        }),
        ..problem(5.0)
    };
    assert!(matches!(bad.solve(), Err(LmiError::InvalidInput(m)) if m.contains("left half plane")));
}

#[test]
fn angle_only_observer_is_feasible_with_larger_gains() {
    let d = ElbowDesign::default();
    let both = d
        .observer_problem(ObserverOutput::AngleAndVelocity)
        .unwrap()
        .solve()
        .unwrap();
    let angle = d
        .observer_problem(ObserverOutput::AngleOnly)
        .unwrap()
        .solve()
        .unwrap();
    assert!(angle.certified_decay >= 15.0);
    assert_eq!(angle.gains[0].ncols(), 1);
    let big = |g: &[nalgebra::DMatrix<f64>]| g.iter().map(|x| x.amax()).fold(0.0, f64::max);
    assert!(
        big(&angle.gains) > big(&both.gains),
        "{} vs {}",
        big(&angle.gains),
        big(&both.gains)
    );
}

#[test]
fn unstabilizable_model_is_reported_not_solved() {
    // B = 0: nothing can move the unstable vertex (z = -0.217 gives +10 on the diagonal
    // block), so even decay 0 is infeasible
    let mut p = problem(1.0);
    for b in p.model.b.iter_mut() {
        b.fill(0.0);
    }
    match p.solve() {
        Err(LmiError::Infeasible {
            achievable: Some(a),
            ..
        }) => assert!(a.contains("not even plain stability"), "{a}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn checker_names_the_failing_condition() {
    let m = ElbowDesign::default().controller_model().unwrap();
    // F_0 stabilizes, F_1 = 0 leaves vertex 1 (z = 1) marginally stable: A_1 + B F_1
    // has eigenvalues +-6.8i
    let f = vec![
        nalgebra::DMatrix::from_row_slice(1, 2, &[-358.19, -13.40]),
        nalgebra::DMatrix::zeros(1, 2),
    ];
    match certify(&controller_conditions(&m.a, &m.b, &f, Pairing::Tanaka)) {
        Err(LmiError::Infeasible {
            achievable: Some(a),
            ..
        }) => assert!(
            a.contains("A_1 + B_1 F_1") && a.contains("not Hurwitz"),
            "{a}"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn example_files_run_through_the_cli_layer() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/");
    for name in ["elbow.toml", "elbow-angle-only.toml", "controller.json"] {
        let path = format!("{dir}{name}");
        let file: DesignFile = parse(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let out = run_design(&file).unwrap();
        assert!(out.f.is_some() || out.l.is_some());
    }
    let load = |name: &str| -> CheckFile {
        let path = format!("{dir}{name}");
        parse(&path, &std::fs::read_to_string(&path).unwrap()).unwrap()
    };
    let ok = run_check(&load("paper-gains.toml"));
    assert!(ok.iter().all(|(_, r)| r.is_ok()));
    let typo = run_check(&load("paper-gains-typo.toml"));
    assert!(typo[0].1.is_ok());
    assert!(matches!(&typo[1].1, Err(LmiError::Infeasible { .. })));
    assert!(parse::<DesignFile>("x.yaml", "").is_err());
}

#[test]
fn absurd_premise_bounds_never_yield_unstable_certified_gains() {
    // z in [-1e7, 1e7]: the synthesis must either fail with an error or return gains
    // whose vertex closed loops are really stable with the certified rate
    let d = ElbowDesign {
        z_min: -1e7,
        z_max: 1e7,
        ..ElbowDesign::default()
    };
    if let Ok(o) = d
        .observer_problem(ObserverOutput::AngleAndVelocity)
        .unwrap()
        .solve()
    {
        for eig in &o.vertex_eigenvalues {
            for z in eig {
                assert!(
                    z.re <= -o.certified_decay * (1.0 - 1e-6),
                    "{z} vs {}",
                    o.certified_decay
                );
            }
        }
    }
    if let Ok(c) = d.controller_problem().unwrap().solve() {
        for eig in &c.vertex_eigenvalues {
            for z in eig {
                assert!(
                    z.re <= -c.certified_decay * (1.0 - 1e-6),
                    "{z} vs {}",
                    c.certified_decay
                );
            }
        }
    }
}

/// The sampled-data step map against a direct integration of the model it states, for
/// both observer outputs: with the angle only, the law feeds back the observer's
/// velocity, `F_i (e_bar + E e_o)(t_k)` (lmi::sampled's `estimated_velocity`).
#[test]
fn the_sampled_step_map_is_the_integral_of_its_model() {
    use nalgebra::DMatrix;
    let d = ElbowDesign::default();
    for output in [ObserverOutput::AngleAndVelocity, ObserverOutput::AngleOnly] {
        let g = d.synthesize_with(output).unwrap();
        let lp = d.sampled_loop(&g.f, &g.l, output).unwrap();
        let (n, no) = (2, 5);
        let h = 4e-3;
        let z0 = DMatrix::from_fn(n + no, 1, |r, _| ((r as f64 + 1.0) * 0.7).sin() * 1e-2);
        for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            // The held control: F_i (e_bar + E e_o)(t_k) + e_tau(t_k).
            let (eb0, eo0) = (z0.rows(0, n).clone_owned(), z0.rows(n, no).clone_owned());
            let mut fb = eb0.clone();
            if output == ObserverOutput::AngleOnly {
                fb[1] += eo0[1];
            }
            let u = (&lp.f[i] * &fb)[0] + eo0[lp.tau_index];
            let aol = &lp.ao[j] - &lp.l[j] * &lp.c;
            let rhs = |z: &DMatrix<f64>| {
                let eb = z.rows(0, n).clone_owned();
                let eo = z.rows(n, no).clone_owned();
                let deb = &lp.a[i] * &eb + &lp.b[i] * u;
                let deo = &aol * &eo - &lp.l[j] * (&lp.s * (&eb - &eb0));
                let mut out = DMatrix::zeros(n + no, 1);
                out.rows_mut(0, n).copy_from(&deb);
                out.rows_mut(n, no).copy_from(&deo);
                out
            };
            // Classical RK4, 4000 substeps: far below the tolerance asked.
            let mut z = z0.clone();
            let k = 4000;
            let dt = h / k as f64;
            for _ in 0..k {
                let k1 = rhs(&z);
                let k2 = rhs(&(&z + &k1 * (dt / 2.0)));
                let k3 = rhs(&(&z + &k2 * (dt / 2.0)));
                let k4 = rhs(&(&z + &k3 * dt));
                z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            }
            let mapped = lp.step_map(i, j, h) * &z0;
            let err = (&mapped - &z).amax() / z.amax();
            assert!(
                err < 1e-9,
                "{output:?} vertices {i},{j}: relative error {err}"
            );
        }
    }
}
