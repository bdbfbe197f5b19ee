//! Times one 1 ms co-simulation step of the arm26 plant (`Arm26Model::advance`) over a
//! 10 s run with the fidelity tests' excitation profiles and PD robot torque, prints
//! the median / mean / p90 step time, the number of integrator steps, and counts heap
//! allocations made during the steps (a counting global allocator): it must be zero.
//!
//! With `table` after the seconds, the path geometry comes from the plant's
//! [`arm26::path_table::PathTable`] (built before the timing; its build time is
//! printed) instead of the exact paths.
//!
//! `cargo run --release -p arm26 --example bench_step [-- SECONDS [table]]`

use arm26::{Arm26Model, Inputs};
use std::time::Instant;

#[global_allocator]
static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;

fn excitation(t: f64) -> [f64; 6] {
    let s = 0.5 - 0.5 * t.cos();
    let flex = 0.02 + 0.12 * s;
    let ext = 0.01 + 0.02 * (1.0 - s);
    [ext, ext, ext, flex, flex, flex]
}

fn main() {
    let secs: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10.0);
    let table = std::env::args().nth(2).is_some_and(|a| a == "table");
    let mut model = Arm26Model::default();
    let mode = if table {
        let t0 = Instant::now();
        let t = arm26::path_table::PathTable::build(&model);
        println!(
            "arm26 rust: path table built in {:.2} ms",
            t0.elapsed().as_secs_f64() * 1e3
        );
        model = model.with_path_table(Some(std::sync::Arc::new(t)));
        "path table"
    } else {
        "exact paths"
    };
    let mut s = model.equilibrate(0.2, 0.0, &excitation(0.0)).unwrap();
    let dt = 1e-3;
    let n = (secs / dt).round() as usize;
    let mut times = Vec::with_capacity(n);
    let before = testkit::alloc::total();
    for k in 0..n {
        let t = k as f64 * dt;
        let w = t + 1.5 * std::f64::consts::PI;
        let (thd, thd_dot) = (1.57 * w.sin() + 1.5, 1.57 * w.cos());
        let u = Inputs {
            tau_robot: 60.0 * (thd - s.theta) + 6.0 * (thd_dot - s.theta_dot),
            excitation: excitation(t),
        };
        let t0 = Instant::now();
        let out = model.advance(&mut s, dt, &u).unwrap();
        times.push(t0.elapsed().as_secs_f64());
        std::hint::black_box(out);
    }
    let allocs = testkit::alloc::total() - before;
    // `times` was allocated up front with capacity n: pushes do not allocate.
    let mean = times.iter().sum::<f64>() / n as f64;
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let med = times[n / 2];
    let p90 = times[n * 9 / 10];
    println!(
        "arm26 rust ({mode}): {n} steps of 1 ms: median {:.2} us, mean {:.2} us, p90 {:.2} us",
        med * 1e6,
        mean * 1e6,
        p90 * 1e6
    );
    println!("arm26 rust: heap allocations during the steps: {allocs}");
    println!(
        "arm26 rust: integrator steps accepted {} rejected {}",
        s.stats.accepted, s.stats.rejected
    );
    println!("arm26 rust: final theta {:.6} rad", s.theta);
    println!("RUST_MEDIAN_US={:.4}", med * 1e6);
    println!("RUST_ALLOCS={allocs}");
}
