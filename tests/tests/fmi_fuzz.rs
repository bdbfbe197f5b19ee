//! Property tests with arbitrary input through both FMU binaries (issue 19, point 6, FMU
//! half): (a) fmi2DeSerializeFMUstate of random bytes and of random mutations of valid
//! states with the checksum fixed up; (b) random sequences of the API's calls with random
//! arguments, freed components and invented FMU states included. Never a crash, a hang
//! or a NaN output: every call answers a defined status, every OK fmi2GetReal finite
//! values.
//!
//! A seeded generator of our own (xorshift), so a failure is reproduced by its seed:
//! `FUZZ_SEED` (default fixed) and `FUZZ_CASES` (default: a bounded CI run of a few
//! seconds) choose the run; `scripts/fuzz-fmu.sh` runs many more. Failing state inputs
//! are written to `tests/fuzz-corpus/` when `FUZZ_SAVE=1`, and every file there is
//! replayed by [`corpus_states_replay`] as a regression test.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use fmi2_sys::*;
use tests::binaries::{workspace_root, Fmu};
use tests::slave::Slave;
use tests::state_bytes::fix_checksum;
use tests::target::Target;

/// xorshift64*: small, seedable, good enough to pick mutations.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
    /// A value a hostile master would try.
    fn real(&mut self) -> f64 {
        use tests::hostile::REALS;
        match self.below(3) {
            0 => REALS[self.below(REALS.len())],
            1 => f64::from_bits(self.next()),
            _ => {
                (self.next() as f64 / u64::MAX as f64 - 0.5) * 10f64.powi(self.below(12) as i32 - 4)
            }
        }
    }
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Runs `f` on a thread; a hang (no return in `secs`) fails the test naming `what`.
fn returns<T: Send + 'static>(what: &str, secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(v) => v,
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: no return within {secs} s (hang)"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{what}: failed (message above)"),
    }
}

fn defined(s: fmi2Status) -> bool {
    (0..=5).contains(&s.0)
}

fn corpus_dir(fmu: Fmu) -> PathBuf {
    workspace_root()
        .join("tests/fuzz-corpus")
        .join(format!("fmu-state-{}", fmu.name()))
}

/// Valid serialized states of `s` at a few times.
fn valid_states(s: &Slave) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    s.initialize();
    for k in 0..30 {
        if k % 10 == 0 {
            let (_, h) = s.get_state();
            out.push(s.serialize(h).1);
        }
        assert_eq!(
            s.do_step(k as f64 * 1e-3, 1e-3),
            fmi2Status::OK,
            "{}",
            s.log.dump()
        );
    }
    out
}

/// One state input: deserialized, and if accepted, restored, stepped and read. Returns
/// why it is wrong, if it is.
fn try_state(t: &Target, bytes: &[u8]) -> Result<(), String> {
    let s = Slave::new(t.lib(), "fuzz", &t.guid).ok_or("instantiate refused")?;
    s.initialize();
    let (st, h) = s.deserialize(bytes);
    if !defined(st) {
        return Err(format!("deserialize status {}", st.0));
    }
    if st != fmi2Status::OK {
        return Ok(());
    }
    let set = s.set_state(h);
    if set != fmi2Status::OK {
        return Err(format!("an accepted state cannot be set: {}", s.log.dump()));
    }
    let (_, now) = s.real_status(fmi2StatusKind::LastSuccessfulTime);
    for k in 0..3 {
        let st = s.do_step(now + k as f64 * 1e-3, 1e-3);
        if !defined(st) {
            return Err(format!("step status {}", st.0));
        }
        if st != fmi2Status::OK {
            return Ok(());
        }
        let (st, v) = s.get_real(&t.outputs);
        if st == fmi2Status::OK && v.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "non-finite output after an accepted state: {v:?}\n{}",
                s.log.dump()
            ));
        }
    }
    Ok(())
}

/// A random input from the valid states: random bytes, or a mutation with the checksum
/// fixed up (so the value checks, not the checksum, must refuse it).
fn mutate(rng: &mut Rng, valid: &[Vec<u8>]) -> Vec<u8> {
    let mut b = valid[rng.below(valid.len())].clone();
    match rng.below(6) {
        0 => {
            let n = rng.below(2 * b.len());
            return (0..n).map(|_| rng.next() as u8).collect();
        }
        1 => {
            for _ in 0..1 + rng.below(4) {
                let k = rng.below(b.len());
                b[k] ^= 1 << rng.below(8);
            }
        }
        2 | 3 => {
            for _ in 0..1 + rng.below(2) {
                let k = 8 + rng.below(b.len() - 24);
                b[k..k + 8].copy_from_slice(&rng.real().to_le_bytes());
            }
        }
        4 => {
            let k = rng.below(b.len());
            b.truncate(k.max(8));
        }
        _ => {
            let k = 8 + rng.below(b.len() - 16);
            let extra: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
            b.splice(k..k, extra);
        }
    }
    fix_checksum(&mut b);
    b
}

#[test]
fn random_and_mutated_states_give_a_defined_status_and_finite_outputs() {
    let cases = env_u64("FUZZ_CASES", 400);
    let seed = env_u64("FUZZ_SEED", 19);
    let save = std::env::var_os("FUZZ_SAVE").is_some();
    for fmu in Fmu::ALL {
        let ran = returns(
            &format!("{} state fuzz", fmu.name()),
            60 + cases / 10,
            move || {
                let t = Target::load(fmu);
                let s = Slave::new(t.lib(), "valid", &t.guid).expect("instantiate");
                let valid = valid_states(&s);
                let mut rng = Rng::new(seed ^ fmu as u64);
                for case in 0..cases {
                    let input = mutate(&mut rng, &valid);
                    if let Err(why) = try_state(&t, &input) {
                        if save {
                            let dir = corpus_dir(fmu);
                            let _ = std::fs::create_dir_all(&dir);
                            let _ = std::fs::write(
                                dir.join(format!("seed{seed}-case{case}.bin")),
                                &input,
                            );
                        }
                        panic!("{} seed {seed} case {case}: {why}", fmu.name());
                    }
                }
                cases
            },
        );
        println!("{}: {ran} state inputs (seed {seed})", fmu.name());
    }
}

#[test]
fn corpus_states_replay() {
    for fmu in Fmu::ALL {
        let t = Target::load(fmu);
        let Ok(dir) = std::fs::read_dir(corpus_dir(fmu)) else {
            continue;
        };
        let mut n = 0;
        for entry in dir.flatten() {
            let bytes = std::fs::read(entry.path()).expect("read corpus file");
            if let Err(why) = try_state(&t, &bytes) {
                panic!("{}: {}", entry.path().display(), why);
            }
            n += 1;
        }
        println!("{}: {n} corpus states replayed", fmu.name());
    }
}

/// One random call on `s` (which may have been freed: `freed`); the status must be
/// defined and an OK fmi2GetReal finite.
fn random_call(
    rng: &mut Rng,
    t: &Target,
    s: &Slave,
    states: &mut Vec<fmi2FMUstate>,
    time: &mut f64,
) -> Result<(), String> {
    let vr = |rng: &mut Rng| -> u32 {
        if rng.chance(90) {
            t.names[rng.below(t.names.len())].0
        } else {
            rng.next() as u32
        }
    };
    let state = |rng: &mut Rng, states: &Vec<fmi2FMUstate>| -> fmi2FMUstate {
        if !states.is_empty() && rng.chance(80) {
            states[rng.below(states.len())]
        } else {
            rng.next() as usize as fmi2FMUstate
        }
    };
    let (name, st) = match rng.below(17) {
        0 => (
            "setup",
            s.setup(if rng.chance(80) { 0.0 } else { rng.real() }),
        ),
        1 => ("enter", s.enter_init()),
        2 => ("exit", s.exit_init()),
        3 => ("terminate", s.terminate()),
        4 => {
            *time = 0.0;
            ("reset", s.reset())
        }
        5 | 6 => {
            let n = rng.below(4);
            let vrs: Vec<u32> = (0..n).map(|_| vr(rng)).collect();
            let (st, v) = s.get_real(&vrs);
            if st == fmi2Status::OK && v.iter().any(|x| !x.is_finite()) {
                return Err(format!("fmi2GetReal {vrs:?} gave {v:?}"));
            }
            ("get_real", st)
        }
        7 => {
            let n = rng.below(4);
            let vrs: Vec<u32> = (0..n).map(|_| vr(rng)).collect();
            let vals: Vec<f64> = (0..n).map(|_| rng.real()).collect();
            ("set_real", s.set_real(&vrs, &vals))
        }
        8 => (
            "set_integer",
            s.set_integer(&[vr(rng)], &[rng.next() as i32]),
        ),
        9 | 10 => {
            let h = if rng.chance(85) {
                1e-3 * (1 + rng.below(20)) as f64
            } else {
                rng.real()
            };
            let t0 = if rng.chance(90) { *time } else { rng.real() };
            let st = s.do_step(t0, h);
            if st == fmi2Status::OK {
                *time = t0 + h;
            }
            ("do_step", st)
        }
        11 => {
            let (st, h) = s.get_state();
            if st == fmi2Status::OK {
                states.push(h);
            }
            ("get_state", st)
        }
        12 => ("set_state", s.set_state(state(rng, states))),
        13 => {
            let mut h = state(rng, states);
            ("free_state", s.free_state(&mut h))
        }
        14 => {
            let (st, bytes) = s.serialize(state(rng, states));
            if st == fmi2Status::OK {
                let (st2, h) = s.deserialize(&bytes);
                if st2 == fmi2Status::OK {
                    states.push(h);
                }
            }
            ("serialize", st)
        }
        15 => (
            "debug_logging",
            s.set_debug_logging(rng.chance(50), &["logAll"]),
        ),
        _ => (
            "real_status",
            s.real_status(fmi2StatusKind::LastSuccessfulTime).0,
        ),
    };
    if defined(st) {
        Ok(())
    } else {
        Err(format!("{name}: undefined status {}", st.0))
    }
}

#[test]
fn random_call_sequences_give_defined_statuses() {
    let cases = env_u64("FUZZ_CASES", 400);
    let seed = env_u64("FUZZ_SEED", 19);
    for fmu in Fmu::ALL {
        let ran = returns(
            &format!("{} call fuzz", fmu.name()),
            60 + cases / 10,
            move || {
                let t = Target::load(fmu);
                let mut rng = Rng::new(seed ^ 0x5e9 ^ fmu as u64);
                for case in 0..cases {
                    let s = Slave::new(t.lib(), "seq", &t.guid).expect("instantiate");
                    let mut states = Vec::new();
                    let mut time = 0.0;
                    let free_at = if rng.chance(30) {
                        rng.below(30)
                    } else {
                        usize::MAX
                    };
                    for k in 0..30 {
                        if k == free_at {
                            // SAFETY: what is tested: later calls (and the drop) use a freed
                            // component, which the FMU must refuse.
                            unsafe { (t.lib().free_instance)(s.c) };
                        }
                        if let Err(why) = random_call(&mut rng, &t, &s, &mut states, &mut time) {
                            panic!(
                                "{} seed {seed} case {case} call {k}: {why}\n{}",
                                fmu.name(),
                                s.log.dump()
                            );
                        }
                    }
                }
                cases
            },
        );
        println!(
            "{}: {ran} call sequences of 30 calls (seed {seed})",
            fmu.name()
        );
    }
}

#[test]
fn minus_1e308_at_every_offset_of_a_state_gives_a_defined_status() {
    // The case of the issue: one value -1e308 and the checksum fixed up. Every byte
    // offset of a stepped state of each FMU, so no field is left out.
    for fmu in Fmu::ALL {
        let n = returns(&format!("{} -1e308 sweep", fmu.name()), 300, move || {
            let t = Target::load(fmu);
            let s = Slave::new(t.lib(), "valid", &t.guid).expect("instantiate");
            let good = valid_states(&s).pop().expect("a state");
            let offsets = 12..good.len() - 16;
            for k in offsets.clone() {
                let bad = tests::state_bytes::with_f64(&good, k, -1e308);
                if let Err(why) = try_state(&t, &bad) {
                    panic!("{} offset {k} of {}: {why}", fmu.name(), good.len());
                }
            }
            offsets.len()
        });
        println!("{}: -1e308 at {n} offsets", fmu.name());
    }
}
