//! Medians of the elbow syntheses, as one JSON line (used by `scripts/bench-lmi.sh`; the
//! criterion bench `benches/synthesis.rs` measures the same calls with statistics).
//!
//! * `bench [REPS]`: medians (seconds) of `ControllerProblem::solve`,
//!   `ObserverProblem::solve` and `ElbowDesign::synthesize` (both), and Clarabel's
//!   iteration counts. Each timed call includes the re-verification of the returned gains
//!   by the checker (`lmi::check::decay_with` on every vertex condition, and the vertex
//!   eigenvalues), exactly as the controller FMU uses it.
//! * `bench run WHAT N`: run `WHAT` (`controller`, `observer` or `both`) `N` times and
//!   nothing else, for instruction counts under `valgrind --tool=callgrind` (the
//!   difference between two `N` removes start-up costs).

use std::time::Instant;

use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};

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
    println!(
        "{{\"controller\": {c}, \"observer\": {o}, \"both\": {both}, \
         \"controller_iterations\": {ci}, \"observer_iterations\": {oi}}}"
    );
}
