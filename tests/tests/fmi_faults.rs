//! Faults the FMUs must answer with a defined status, through both binaries: a
//! communication step longer than the FMU's documented maximum, and corrupt FMU states
//! whose checksum was fixed up. Before, a controller step of 500 s and a step after
//! restoring a state with one value -1e308 never returned; the watchdog in [`returns`]
//! turns such a hang into a failure naming the call.

use std::sync::mpsc;
use std::time::Duration;

use fmi2_sys::*;
use tests::binaries::Fmu;
use tests::slave::Slave;
use tests::target::Target;

const E: fmi2Status = fmi2Status::Error;

/// Runs `f` on a thread and fails the test if it has not returned after a minute (a
/// hang detector, not a speed test: each call here takes milliseconds).
fn returns<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(60))
        .unwrap_or_else(|_| panic!("{what} did not return within 60 s (hang)"))
}

fn max_step(fmu: Fmu) -> f64 {
    match fmu {
        Fmu::Controller => controller_model::fmu::MAX_STEP,
        Fmu::Arm => arm_model::fmu::MAX_STEP,
        Fmu::Patient => patient_model::fmu::MAX_STEP,
    }
}

#[test]
fn steps_beyond_the_documented_maximum_are_refused_naming_it() {
    for fmu in Fmu::ALL {
        let max = max_step(fmu);
        for h in [max * (1.0 + 1e-9), 500.0, 1e6, 1e300] {
            let (st, log) = returns(&format!("{} fmi2DoStep(h = {h})", fmu.name()), move || {
                let t = Target::load(fmu);
                let s = Slave::new(t.lib(), "big", &t.guid).expect("instantiate");
                s.initialize();
                let st = s.do_step(0.0, h);
                (st, s.log.dump())
            });
            assert_eq!(st, E, "{} h = {h}: {log}", fmu.name());
            assert!(
                log.contains(&format!("exceeds this FMU's maximum step of {max} s")),
                "{} h = {h}: {log}",
                fmu.name()
            );
        }
        // The maximum itself is taken, and returns.
        let (st, log) = returns(
            &format!("{} fmi2DoStep(h = {max})", fmu.name()),
            move || {
                let t = Target::load(fmu);
                let s = Slave::new(t.lib(), "max", &t.guid).expect("instantiate");
                s.initialize();
                let st = s.do_step(0.0, max);
                (st, s.log.dump())
            },
        );
        assert_ne!(st, E, "{} h = {max}: {log}", fmu.name());
        assert_ne!(st, fmi2Status::Fatal, "{} h = {max}: {log}", fmu.name());
    }
}

/// A serialized state of `fmu` after 20 steps of 1 ms, and the slave that made it.
fn stepped_state(t: &Target) -> (Slave<'_>, Vec<u8>) {
    let s = Slave::new(t.lib(), "corrupt", &t.guid).expect("instantiate");
    s.initialize();
    for k in 0..20 {
        assert_eq!(
            s.do_step(k as f64 * 1e-3, 1e-3),
            fmi2Status::OK,
            "{}",
            s.log.dump()
        );
    }
    let (_, h) = s.get_state();
    let (st, bytes) = s.serialize(h);
    assert_eq!(st, fmi2Status::OK);
    (s, bytes)
}

#[test]
fn corrupt_states_with_a_right_checksum_are_refused_naming_the_field() {
    use tests::state_bytes::{tail_f64, with_f64};
    // The arm26 record, then its subject (its derived record: strength.<m> and the hand
    // load, 7 more f64 slots), its path_geometry (an i32), then the sensor: its
    // parameters (encoder counts 4 bytes, noise and filter 16, seed 4), generator (8),
    // time and last reading (8 + 24).
    let n_arm = arm_model::muscle_plant::SAVED_LEN + 7;
    const SENSOR_BYTES: usize = 4 + 16 + 4 + 8 + 32;
    const PATHS_BYTES: usize = 4;
    let arm = |good: &[u8], k: usize| tail_f64(good, n_arm, k) - PATHS_BYTES - SENSOR_BYTES;
    for fmu in Fmu::ALL {
        let t = Target::load(fmu);
        let (s, good) = stepped_state(&t);
        // (offset, value, message)
        let cases: Vec<(usize, f64, &str)> = match fmu {
            Fmu::Controller => vec![
                (
                    tail_f64(&good, 5, 0),
                    -1e308,
                    "observer theta_hat = -1e308 is outside its range",
                ),
                (
                    tail_f64(&good, 5, 1),
                    f64::NAN,
                    "observer theta_dot_hat = NaN is not finite",
                ),
                (
                    tail_f64(&good, 5, 4),
                    1e300,
                    "observer tau_human_hat'' = 1e300 is outside",
                ),
            ],
            Fmu::Arm => vec![
                (arm(&good, 1), -1e308, "theta = -1e308 is outside its range"),
                (
                    arm(&good, 3),
                    1.5,
                    "activation[0] = 1.5 is outside its range [0.0, 1.0]",
                ),
                (
                    arm(&good, 3 + 6 + 2),
                    -0.01,
                    "fiber_length[2] = -0.01 is outside",
                ),
                (
                    arm(&good, 3 + 6 + 5),
                    f64::INFINITY,
                    "fiber_length[5] = inf is not finite",
                ),
                (
                    tail_f64(&good, 3, 1),
                    -1e308,
                    "theta_measured = -1e308 is outside",
                ),
                (
                    tail_f64(&good, 3, 0),
                    f64::NAN,
                    "sensor reading time = NaN is not finite",
                ),
            ],
            Fmu::Patient => {
                // The patient's record starts at its tag: tag (4), present (1), its
                // derived parameter record (20 f64 and the seed: 160 + 8), then time,
                // effort, the generator (8), the noise draws (8 + 48), the previous
                // excitations (8 + 48), the fatigue compartments (derived: 24 per
                // muscle).
                let tag = 0x5041_5431u32.to_le_bytes();
                let p = good
                    .windows(4)
                    .position(|w| w == tag)
                    .expect("the patient's state tag");
                let time = p + 5 + 160 + 8;
                vec![
                    (
                        time + 8,
                        1.5,
                        "effort = 1.5 is outside its range [0.0, 1.0]",
                    ),
                    (time, f64::NAN, "time = NaN is not finite"),
                    (
                        time + 8 + 8 + 8 + 56 + 8 + 2 * 8,
                        -0.5,
                        "previous excitation[2] = -0.5 is outside",
                    ),
                    (
                        time + 8 + 8 + 8 + 56 + 56,
                        -1e308,
                        "fatigue compartment[0] = -1e308 is outside",
                    ),
                ]
            }
        };
        for (offset, x, needle) in cases {
            s.log.clear();
            let bad = with_f64(&good, offset, x);
            let (st, h) = returns("fmi2DeSerializeFMUstate", {
                let (lib_fmu, bad) = (fmu, bad.clone());
                move || {
                    let t = Target::load(lib_fmu);
                    let s = Slave::new(t.lib(), "d", &t.guid).expect("instantiate");
                    s.initialize();
                    let (st, h) = s.deserialize(&bad);
                    let stepped = if st == fmi2Status::OK {
                        assert_eq!(s.set_state(h), fmi2Status::OK);
                        Some(s.do_step(0.02, 1e-3))
                    } else {
                        None
                    };
                    ((st, stepped), s.log.dump())
                }
            });
            let ((st, stepped), log) = (st, h);
            assert_eq!(
                st,
                E,
                "{}: {needle}: accepted, then step {stepped:?}; {log}",
                fmu.name()
            );
            assert!(
                log.contains(needle),
                "{}: no {needle:?} in {log}",
                fmu.name()
            );
        }
        if let Fmu::Arm = fmu {
            // The plant's path_geometry, checked as the parameter is.
            let mut bad = good.clone();
            let at = good.len() - 8 - SENSOR_BYTES - PATHS_BYTES;
            assert_eq!(
                bad[at..at + 4],
                2i32.to_le_bytes(),
                "the saved path_geometry"
            );
            bad[at..at + 4].copy_from_slice(&7i32.to_le_bytes());
            tests::state_bytes::fix_checksum(&mut bad);
            s.log.clear();
            let (st, _) = s.deserialize(&bad);
            assert_eq!(st, E);
            assert!(s.log.has(E, "path_geometry = 7"), "{}", s.log.dump());
        }
        // A variable and the instance time, checked by the framework from the table.
        let (st, _) = s.deserialize(&with_f64(&good, 8 + 4 + 8 + t.guid.len(), f64::NAN));
        assert_eq!(st, E);
        assert!(s.log.has(E, "time = NaN is not finite"), "{}", s.log.dump());
    }
}
