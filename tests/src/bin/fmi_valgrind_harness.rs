//! Harness run under valgrind memcheck by `tests/tests/fmi_valgrind.rs`: loads both FMU
//! binaries (paths as arguments), and many times over instantiates them, couples and steps
//! them, gets/sets/serializes/deserializes FMU states, resets, provokes error paths, and
//! frees everything (some FMU states are left for fmi2FreeInstance to free). Exits 0 if
//! every call answered as expected; valgrind decides about memory.

use std::path::Path;
use std::process::ExitCode;

use fmi2_host::{Api, Library};
use fmi2_sys::{fmi2FMUstate, fmi2Status};
use tests::coupled::{self, Wiring};
use tests::slave::Slave;

fn check(cond: bool, what: &str) -> Result<(), String> {
    if cond {
        Ok(())
    } else {
        Err(what.to_string())
    }
}

fn round(ctrl_lib: &Api, arm_lib: &Api, guids: (&str, &str), k: usize) -> Result<(), String> {
    let w = Wiring::new();
    let ctrl = Slave::new(ctrl_lib, &format!("c{k}"), guids.0).ok_or("controller refused")?;
    let arm = Slave::new(arm_lib, &format!("a{k}"), guids.1).ok_or("arm refused")?;
    coupled::initialize(&w, &ctrl, &arm, 0.1 * k as f64)?;
    let h = 1e-3;
    coupled::run(&w, &ctrl, &arm, 0.0, h, 100)?;
    let (s, mut cs) = ctrl.get_state();
    check(s == fmi2Status::OK, "get controller state")?;
    let (s, keep) = arm.get_state();
    check(s == fmi2Status::OK, "get arm state")?;
    let _ = keep; // left for fmi2FreeInstance
    coupled::run(&w, &ctrl, &arm, 100.0 * h, h, 50)?;
    check(ctrl.set_state(cs) == fmi2Status::OK, "set controller state")?;
    check(arm.set_state(keep) == fmi2Status::OK, "set arm state")?;
    let (s, bytes) = ctrl.serialize(cs);
    check(s == fmi2Status::OK && !bytes.is_empty(), "serialize")?;
    let (s, mut back) = ctrl.deserialize(&bytes);
    check(s == fmi2Status::OK, "deserialize")?;
    check(
        ctrl.set_state(back) == fmi2Status::OK,
        "set deserialized state",
    )?;
    coupled::run(&w, &ctrl, &arm, 100.0 * h, h, 50)?;
    check(ctrl.free_state(&mut back) == fmi2Status::OK, "free state")?;
    check(ctrl.free_state(&mut cs) == fmi2Status::OK, "free state 2")?;
    // Error paths allocate messages and walk the refusal code.
    let mut stale: fmi2FMUstate = bytes.len() as fmi2FMUstate;
    check(
        ctrl.free_state(&mut stale) == fmi2Status::Error,
        "stale state refused",
    )?;
    check(
        ctrl.deserialize(&bytes[..bytes.len() / 2]).0 == fmi2Status::Error,
        "garbage refused",
    )?;
    check(
        ctrl.set_real(&[u32::MAX], &[f64::NAN]) == fmi2Status::Error,
        "bad set refused",
    )?;
    check(
        ctrl.do_step(0.0, -1.0) == fmi2Status::Error,
        "bad step refused",
    )?;
    check(
        ctrl.set_debug_logging(true, &["logBogus"]) == fmi2Status::Error,
        "bad category",
    )?;
    check(ctrl.reset() == fmi2Status::OK, "reset after error")?;
    check(
        ctrl.set_debug_logging(true, &["logEvents", "logAll"]) == fmi2Status::OK,
        "categories",
    )?;
    // SAFETY: live instance; null arrays with a count must be refused without a read.
    let st = unsafe { (ctrl_lib.get_real)(ctrl.c, std::ptr::null(), 3, std::ptr::null_mut()) };
    check(st == fmi2Status::Error, "null arrays refused")?;
    // Refused instantiations (their messages are allocated and freed too).
    check(
        Slave::new(ctrl_lib, "wrong", "{not-the-guid}").is_none(),
        "wrong GUID refused",
    )?;
    check(
        Slave::new(arm_lib, "wrong", guids.0).is_none(),
        "other FMU's GUID refused",
    )?;
    // Reset both, run a little again, then leave one state held at free time.
    check(
        ctrl.reset() == fmi2Status::OK && arm.reset() == fmi2Status::OK,
        "reset",
    )?;
    coupled::initialize(&w, &ctrl, &arm, 0.0)?;
    coupled::run(&w, &ctrl, &arm, 0.0, h, 30)?;
    let (s, _held) = ctrl.get_state();
    check(s == fmi2Status::OK, "held state")?;
    check(
        ctrl.terminate() == fmi2Status::OK && arm.terminate() == fmi2Status::OK,
        "terminate",
    )?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!(
            "usage: {} <libfmu_controller.so> <libfmu_arm.so> [rounds]",
            args[0]
        );
        return ExitCode::from(2);
    }
    let rounds: usize = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(20);
    let guids = (
        fmi2_slave::guid::<controller_model::ControllerFmu>(),
        fmi2_slave::guid::<arm_model::ArmFmu>(),
    );
    for pass in 0..2 {
        // Load and unload the libraries twice: dlclose must leave nothing behind either.
        let ctrl = match Library::load(Path::new(&args[1])) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        };
        let arm = match Library::load(Path::new(&args[2])) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        };
        for k in 0..rounds {
            if let Err(e) = round(ctrl.api(), arm.api(), (&guids.0, &guids.1), k) {
                eprintln!("pass {pass} round {k}: {e}");
                return ExitCode::from(1);
            }
        }
    }
    println!("fmi_valgrind_harness: {rounds} rounds x 2 passes done");
    ExitCode::SUCCESS
}
