//! The step loop does not allocate: counted with a global allocator (in every thread,
//! so the CSV writer thread is counted too) around `Simulation::step`, on two test
//! FMUs exchanging every FMI type, with the rows written to CSV and kept in memory.

mod common;
use common::*;

use std::sync::Arc;

#[global_allocator]
static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;

#[test]
fn the_step_loop_does_not_allocate() {
    for in_memory in [false, true] {
        step_loop_allocations(in_memory);
    }
}

fn step_loop_allocations(in_memory: bool) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_test_fmu(dir.path(), "t", &[]);
    let text = format!(
        r#"
[experiment]
stop = 20.0
step = 0.001
[fmu.a]
path = "{p}"
[fmu.b]
path = "{p}"
[[run]]
name = "r"
connections = ["a.y -> b.u", "a.iy -> b.iu", "a.by -> b.bu", "a.sy -> b.su"]
record = ["a.y", "b.y", "b.x", "b.iy", "b.by", "b.sy", "a.u", "ref"]
[[run.source]]
target = "a.u"
kind = "sine"
amplitude = 1.0
frequency = 0.5
derivative = 1
[[run.source]]
target = "a.su"
kind = "constant"
value = "text"
[[run.signal]]
name = "ref"
kind = "sine"
amplitude = 2.0
angular_frequency = 1.0
"#,
        p = fmu.display()
    );
    let path = write_scenario(dir.path(), &text);
    let scenario = cosim::scenario::Scenario::load(&path).unwrap();
    let run = &scenario.run[0];
    let mut fmus = cosim::runner::open_fmus(&scenario, run).unwrap();
    let mds: Vec<_> = fmus.iter().map(|f| &f.model_description).collect();
    let plan = cosim::plan::plan_run(&scenario, run, &mds).unwrap();
    let log = Arc::new(cosim::log::LogSink::new(None, true).unwrap());
    let csv = dir.path().join("r.csv");
    let to = if in_memory {
        cosim::record::Destination::Memory("r")
    } else {
        cosim::record::Destination::Csv(&csv)
    };
    let mut sim = cosim::master::Simulation::new(&plan, &mut fmus, log, to).unwrap();
    sim.initialize().unwrap();
    // Warm-up: buffers reach their steady capacity. The CSV recorder's ring of chunks
    // is filled once each (10 000 rows of 11 cells is more than the ring holds), so
    // their string arenas have grown to hold a chunk's strings.
    for _ in 0..10_000 {
        assert!(sim.step().unwrap());
    }
    // The counter sees allocations (so a zero below means something).
    let before = testkit::alloc::total();
    drop(std::hint::black_box(Box::new(1u64)));
    assert_eq!(testkit::alloc::total() - before, 1);

    // The CSV writer polls the call record every 20 ms while the step thread is inside
    // an FMU call; that poll must not allocate either (it once cloned the instance's
    // name each time, which a loaded machine caught as a stray allocation). Checked
    // directly here, since whether a poll falls in the window below depends on timing.
    let slot = fmi2_host::current_call::register("polled");
    let holder = fmi2_host::current_call::hold();
    let call = holder.enter(slot, 1);
    let mut poller = cosim::guard::Poller::for_this_thread();
    let before = testkit::alloc::total();
    for _ in 0..100 {
        assert!(matches!(poller.poll(), cosim::guard::Action::None));
    }
    let n = testkit::alloc::total() - before;
    call.leave();
    drop(holder);
    fmi2_host::current_call::unregister(slot);
    assert_eq!(n, 0, "{n} allocations in 100 polls during an FMU call");

    let before = testkit::alloc::total();
    let mut steps = 0;
    for _ in 0..5000 {
        assert!(sim.step().unwrap());
        steps += 1;
    }
    let n = testkit::alloc::total() - before;
    assert_eq!(steps, 5000);
    assert_eq!(
        n, 0,
        "{n} allocations in {steps} steps (in memory: {in_memory})"
    );
    let stats = sim.finish().unwrap();
    assert_eq!(stats.steps, 15_000);
    assert_eq!(stats.table.map(|t| t.rows()), in_memory.then_some(15_001));
    assert_eq!(csv.is_file(), !in_memory);
}
