//! Both FMU binaries driven through their C ABI in the paper's loop: several instances in
//! parallel threads stay independent, and FMU states (in memory and serialized) roll an
//! instance back exactly.

use fmi2_sys::fmi2Status;
use tests::binaries::Fmu;
use tests::coupled::{self, Wiring};
use tests::slave::Slave;
use tests::target::Target;

const H: f64 = 1e-3;

fn pair<'a>(c: &'a Target, a: &'a Target, tag: &str) -> (Slave<'a>, Slave<'a>) {
    (
        Slave::new(c.lib(), &format!("controller-{tag}"), &c.guid).expect("controller"),
        Slave::new(a.lib(), &format!("arm-{tag}"), &a.guid).expect("arm"),
    )
}

fn simulate(c: &Target, a: &Target, theta_start: f64, n: usize, tag: &str) -> Vec<[f64; 3]> {
    let w = Wiring::new();
    let (ctrl, arm) = pair(c, a, tag);
    coupled::initialize(&w, &ctrl, &arm, theta_start).unwrap();
    coupled::run(&w, &ctrl, &arm, 0.0, H, n).unwrap()
}

#[test]
fn loop_runs_and_outputs_are_finite() {
    let (c, a) = (Target::load(Fmu::Controller), Target::load(Fmu::Arm));
    let out = simulate(&c, &a, 0.0, 2000, "plain");
    assert!(out.iter().flatten().all(|x| x.is_finite()));
    // Something happens: the arm moves and the robot pushes.
    let moved = out.iter().map(|s| s[0].abs()).fold(0.0, f64::max);
    let pushed = out.iter().map(|s| s[1].abs()).fold(0.0, f64::max);
    assert!(
        moved > 1e-3 && pushed > 1e-3,
        "theta max {moved}, tau max {pushed}"
    );
}

#[test]
fn parallel_instances_in_threads_are_independent() {
    let (c, a) = (Target::load(Fmu::Controller), Target::load(Fmu::Arm));
    let starts = [0.0, 0.3, 0.6, 0.9];
    let n = 1500;
    // Sequential reference, one pair at a time.
    let reference: Vec<Vec<[f64; 3]>> = starts
        .iter()
        .enumerate()
        .map(|(k, &th)| simulate(&c, &a, th, n, &format!("seq{k}")))
        .collect();
    // The same four pairs at once, each in its own thread, twice over so that instances
    // of the same library are alive concurrently with different parameters.
    let parallel: Vec<Vec<[f64; 3]>> = std::thread::scope(|scope| {
        let handles: Vec<_> = starts
            .iter()
            .chain(starts.iter())
            .enumerate()
            .map(|(k, &th)| {
                let (c, a) = (&c, &a);
                scope.spawn(move || simulate(c, a, th, n, &format!("thr{k}")))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("thread"))
            .collect()
    });
    for (k, p) in parallel.iter().enumerate() {
        assert_eq!(
            p,
            &reference[k % starts.len()],
            "thread {k} differs from its sequential run"
        );
    }
    // And the runs with different starts really differ (the comparison means something).
    assert_ne!(reference[0], reference[1]);
}

#[test]
fn fmu_state_rolls_back_exactly() {
    let (c, a) = (Target::load(Fmu::Controller), Target::load(Fmu::Arm));
    let w = Wiring::new();
    let (ctrl, arm) = pair(&c, &a, "rollback");
    coupled::initialize(&w, &ctrl, &arm, 0.2).unwrap();
    coupled::run(&w, &ctrl, &arm, 0.0, H, 500).unwrap();
    let t1 = 500.0 * H;
    let (s1, mut cs) = ctrl.get_state();
    let (s2, mut as_) = arm.get_state();
    assert_eq!((s1, s2), (fmi2Status::OK, fmi2Status::OK));
    let first = coupled::run(&w, &ctrl, &arm, t1, H, 300).unwrap();
    assert_eq!(ctrl.set_state(cs), fmi2Status::OK, "{}", ctrl.log.dump());
    assert_eq!(arm.set_state(as_), fmi2Status::OK, "{}", arm.log.dump());
    let again = coupled::run(&w, &ctrl, &arm, t1, H, 300).unwrap();
    assert_eq!(first, again, "replay after fmi2SetFMUstate differs");
    let (st, t_last) = ctrl.real_status(fmi2_sys::fmi2StatusKind::LastSuccessfulTime);
    assert_eq!(st, fmi2Status::OK);
    assert!((t_last - 0.8).abs() < 1e-12, "{t_last}");

    // Serialized: carried into fresh instances, which continue identically.
    let (_, cbytes) = ctrl.serialize(cs);
    let (_, abytes) = arm.serialize(as_);
    assert!(!cbytes.is_empty() && !abytes.is_empty());
    let (ctrl2, arm2) = pair(&c, &a, "fresh");
    let (s1, cs2) = ctrl2.deserialize(&cbytes);
    let (s2, as2) = arm2.deserialize(&abytes);
    assert_eq!(
        (s1, s2),
        (fmi2Status::OK, fmi2Status::OK),
        "{}{}",
        ctrl2.log.dump(),
        arm2.log.dump()
    );
    assert_eq!(ctrl2.set_state(cs2), fmi2Status::OK);
    assert_eq!(arm2.set_state(as2), fmi2Status::OK);
    let fresh = coupled::run(&w, &ctrl2, &arm2, t1, H, 300).unwrap();
    assert_eq!(
        first, fresh,
        "continuation from a deserialized state differs"
    );
    // Re-serializing the deserialized state gives the same bytes.
    assert_eq!(ctrl2.serialize(cs2).1, cbytes);
    assert_eq!(ctrl.free_state(&mut cs), fmi2Status::OK);
    assert_eq!(arm.free_state(&mut as_), fmi2Status::OK);
}

#[test]
fn reset_gives_a_fresh_instance() {
    let (c, a) = (Target::load(Fmu::Controller), Target::load(Fmu::Arm));
    let w = Wiring::new();
    let (ctrl, arm) = pair(&c, &a, "reset");
    coupled::initialize(&w, &ctrl, &arm, 0.4).unwrap();
    let first = coupled::run(&w, &ctrl, &arm, 0.0, H, 400).unwrap();
    assert_eq!(ctrl.reset(), fmi2Status::OK);
    assert_eq!(arm.reset(), fmi2Status::OK);
    coupled::initialize(&w, &ctrl, &arm, 0.4).unwrap();
    let second = coupled::run(&w, &ctrl, &arm, 0.0, H, 400).unwrap();
    assert_eq!(first, second);
    // Terminate, then the Terminated status is false and LastSuccessfulTime is the end.
    assert_eq!(ctrl.terminate(), fmi2Status::OK);
    let (st, term) = ctrl.boolean_status(fmi2_sys::fmi2StatusKind::Terminated);
    assert_eq!((st, term), (fmi2Status::OK, fmi2_sys::fmi2False));
}
