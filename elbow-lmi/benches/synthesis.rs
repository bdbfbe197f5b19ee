//! Controller and observer synthesis for the paper's elbow problem (the work the
//! controller FMU does at initialization). `scripts/bench-lmi.sh` runs this and the same
//! problems in cvxpy + Clarabel, and prints both medians and their ratio.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};

fn bench(c: &mut Criterion) {
    let d = ElbowDesign::default();
    let ctrl = d.controller_problem().unwrap();
    let obs = d
        .observer_problem(ObserverOutput::AngleAndVelocity)
        .unwrap();
    c.bench_function("elbow_controller", |b| {
        b.iter(|| black_box(ctrl.solve().unwrap()))
    });
    c.bench_function("elbow_observer", |b| {
        b.iter(|| black_box(obs.solve().unwrap()))
    });
    c.bench_function("elbow_both", |b| {
        b.iter(|| black_box(d.synthesize().unwrap()))
    });
    c.bench_function("elbow_both_and_max_step", |b| {
        b.iter(|| black_box(d.design().unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
