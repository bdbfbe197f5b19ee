//! Master overhead per communication step per FMU: `Simulation::step` on two
//! instances of the C test FMU (whose own work per step is a few flops), connected
//! Real, Integer, Boolean and String, with recording to CSV. See also
//! `scripts/bench-orchestrator.sh`, which compares with fmpy's Python master.

#[path = "../tests/common/mod.rs"]
mod common;

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::build_test_fmu(dir.path(), "t", &[]);
    let text = format!(
        r#"
[experiment]
stop = 1.0e6
step = 0.001
[fmu.a]
path = "{p}"
[fmu.b]
path = "{p}"
[[run]]
name = "r"
connections = ["a.y -> b.u", "a.iy -> b.iu", "a.by -> b.bu"]
record = ["a.y", "b.y", "b.x"]
[[run.source]]
target = "a.u"
kind = "sine"
amplitude = 1.0
frequency = 0.5
"#,
        p = fmu.display()
    );
    let path = common::write_scenario(dir.path(), &text);
    let scenario = cosim::scenario::Scenario::load(&path).unwrap();
    let run = &scenario.run[0];
    let mut fmus = cosim::runner::open_fmus(&scenario, run).unwrap();
    let mds: Vec<_> = fmus.iter().map(|f| &f.model_description).collect();
    let plan = cosim::plan::plan_run(&scenario, run, &mds).unwrap();
    let log = Arc::new(cosim::log::LogSink::new(None, true).unwrap());
    let mut sim =
        cosim::master::Simulation::new(&plan, &mut fmus, log, &dir.path().join("r.csv")).unwrap();
    sim.initialize().unwrap();
    let mut g = c.benchmark_group("master");
    // One element = one FMU-step: the reported time per element is per step per FMU.
    g.throughput(Throughput::Elements(2));
    g.bench_function("step_two_fmus", |b| b.iter(|| assert!(sim.step().unwrap())));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
