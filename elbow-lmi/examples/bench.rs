//! Medians of the elbow syntheses, as one JSON line (used by `scripts/bench-lmi.sh`; the
//! criterion bench `benches/synthesis.rs` measures the same calls with statistics).
//!
//! * `bench [REPS]`: medians (seconds) of `ControllerProblem::solve`,
//!   `ObserverProblem::solve` and `ElbowDesign::synthesize` (both), and Clarabel's
//!   iteration counts. Each timed call includes the re-verification of the returned gains
//!   by the checker (`lmi::check::decay_with` on every vertex condition, and the vertex
//!   eigenvalues), exactly as the controller FMU uses it.
//! * then the robust designs of `examples/robust-elbow.toml` (`lmi::robust`: m, l within
//!   +-30 % of the paper's, decay 30): robust decay alone, with the input bound, with an
//!   L2-gain bound, and the smallest L2 gain (its two stages, `RobustControllerProblem::
//!   solve`), each including its re-verification from `P`; `scripts/bench-lmi.py` solves
//!   the same problems with cvxpy.
//! * `bench run WHAT N`: run `WHAT` (`controller`, `observer` or `both`) `N` times and
//!   nothing else, for instruction counts under `valgrind --tool=callgrind` (the
//!   difference between two `N` removes start-up costs).

use std::time::Instant;

use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};
use elbow_lmi::robust::{elbow_model, ParameterRanges};
use lmi::robust::{Attenuation, InputBound, RobustControllerProblem};

/// The L2-gain bound of the one-SDP robust problem (as `ROBUST_GAMMA_BOUND` in
/// `scripts/bench-lmi.py`): about 1.2 times the smallest gain the design reaches.
const ROBUST_GAMMA_BOUND: f64 = 3e-3;

/// `examples/robust-elbow.toml`'s problem with `attenuation`, with or without its input
/// bound (|u| <= 50 N m on |e| <= 0.05 rad, |e'| <= 0.5 rad/s).
fn robust(
    d: &ElbowDesign,
    attenuation: Option<Attenuation>,
    bound: bool,
) -> RobustControllerProblem {
    RobustControllerProblem {
        model: elbow_model(d, &ParameterRanges::around(d.m, d.l, 0.3)).expect("robust model"),
        decay: d.controller_decay,
        attenuation,
        input_bound: bound.then(|| InputBound {
            u_max: 50.0,
            initial_errors: vec![0.05, 0.5],
        }),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    v[v.len() / 2]
}

fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let d = ElbowDesign::default();
    let ctrl = d.controller_problem().expect("controller problem");
    let obs = d
        .observer_problem(ObserverOutput::AngleAndVelocity)
        .expect("observer problem");
    if args.first().map(String::as_str) == Some("run") {
        let what = args.get(1).map_or("both", String::as_str);
        let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
        for _ in 0..n {
            match what {
                "controller" => {
                    std::hint::black_box(ctrl.solve().expect("controller synthesis"));
                }
                "observer" => {
                    std::hint::black_box(obs.solve().expect("observer synthesis"));
                }
                "both" => {
                    std::hint::black_box(d.synthesize().expect("synthesis"));
                }
                other => {
                    eprintln!("bench run: unknown design {other:?} (controller, observer, both)");
                    std::process::exit(2);
                }
            }
        }
        return;
    }
    let reps: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(200);
    let c = time(reps, || {
        ctrl.solve().expect("controller synthesis");
    });
    let o = time(reps, || {
        obs.solve().expect("observer synthesis");
    });
    let both = time(reps, || {
        d.synthesize().expect("synthesis");
    });
    let ci = ctrl
        .solve()
        .expect("controller synthesis")
        .solver_iterations;
    let oi = obs.solve().expect("observer synthesis").solver_iterations;
    let mut robust_json = String::new();
    let robust_reps = (reps / 10).max(3);
    for (name, problem) in [
        ("robust_decay", robust(&d, None, false)),
        ("robust_bound", robust(&d, None, true)),
        (
            "robust_gamma",
            robust(&d, Some(Attenuation::Bound(ROBUST_GAMMA_BOUND)), true),
        ),
        (
            "robust_min_gamma",
            robust(&d, Some(Attenuation::Minimise), true),
        ),
    ] {
        let t = time(robust_reps, || {
            problem.solve().expect("robust synthesis");
        });
        let design = problem.solve().expect("robust synthesis");
        robust_json += &format!(
            ", \"{name}\": {t}, \"{name}_iterations\": {}, \"{name}_gamma\": {}",
            design.solver_iterations,
            design.gamma.map_or("null".into(), |g| g.to_string())
        );
    }
    println!(
        "{{\"controller\": {c}, \"observer\": {o}, \"both\": {both}, \
         \"controller_iterations\": {ci}, \"observer_iterations\": {oi}{robust_json}}}"
    );
}
