//! Medians of the elbow syntheses, as one JSON line (used by `scripts/bench-lmi.sh`; the
//! criterion bench `benches/synthesis.rs` measures the same calls with statistics).

use std::time::Instant;

use lmi::elbow::{ElbowDesign, ObserverOutput};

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
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let d = ElbowDesign::default();
    let ctrl = d.controller_problem().expect("controller problem");
    let obs = d
        .observer_problem(ObserverOutput::AngleAndVelocity)
        .expect("observer problem");
    let c = time(reps, || {
        ctrl.solve().expect("controller synthesis");
    });
    let o = time(reps, || {
        obs.solve().expect("observer synthesis");
    });
    let both = time(reps, || {
        d.synthesize().expect("synthesis");
    });
    println!("{{\"controller\": {c}, \"observer\": {o}, \"both\": {both}}}");
}
