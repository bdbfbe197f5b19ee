//! The framework's instance logic through its safe API (no FFI): state machine, set
//! rules, lazy outputs, steps, status queries, FMU states and serialization.

mod common;

use common::{logger, Faulty, Log};
use fmi2_slave::example::{Oscillator, OscillatorVars};
use fmi2_slave::instance::InstantiateError;
use fmi2_slave::state::State;
use fmi2_slave::sys::{fmi2Status, fmi2StatusKind, fmi2Type};
use fmi2_slave::{Instance, Variables};

const OK: fmi2Status = fmi2Status::OK;
const E: fmi2Status = fmi2Status::Error;

fn vr(name: &str) -> u32 {
    OscillatorVars::table().by_name(name).unwrap().vr
}

fn osc(records: &Log) -> Instance<Oscillator> {
    Instance::new(
        "osc",
        fmi2Type::CoSimulation,
        &fmi2_slave::guid::<Oscillator>(),
        logger(records, "osc"),
    )
    .unwrap()
}

fn init(i: &mut Instance<Oscillator>) {
    assert_eq!(i.setup_experiment(None, 0.0, None), OK);
    assert_eq!(i.enter_initialization_mode(), OK);
    assert_eq!(i.exit_initialization_mode(), OK);
}

#[test]
fn outputs_are_computed_lazily_in_initialization_mode_from_current_values() {
    let r = Log::new();
    let mut i = osc(&r);
    assert_eq!(i.set_real(&[vr("x0")], &[2.0]), OK);
    assert_eq!(i.enter_initialization_mode(), OK);
    let mut out = [0.0; 2];
    assert_eq!(i.get_real(&[vr("body.x"), vr("body.a")], &mut out), OK);
    // a = (force - k x) / m = (0 - 4 * 2) / 1
    assert_eq!(out, [2.0, -8.0]);
    // A new input value is reflected at once (direct feedthrough).
    assert_eq!(i.set_real(&[vr("force")], &[3.0]), OK);
    assert_eq!(i.get_real(&[vr("body.a")], &mut out[..1]), OK);
    assert_eq!(out[0], -5.0);
    let mut omega = [0.0];
    assert_eq!(i.get_real(&[vr("omega")], &mut omega), OK);
    assert_eq!(omega[0], 2.0);
}

#[test]
fn set_rules_follow_causality_and_variability() {
    let r = Log::new();
    let mut i = osc(&r);
    init(&mut i);
    // Tunable parameters and inputs in step mode: yes.
    assert_eq!(
        i.set_real(&[vr("d"), vr("K[2]"), vr("force")], &[0.1, 1.0, 2.0]),
        OK
    );
    assert_eq!(i.variables().feedback, [0.0, 1.0]);
    assert_eq!(i.set_boolean(&[vr("damped")], &[0]), OK);
    assert!(!i.variables().damped);
    // A fixed parameter: no, naming it.
    assert_eq!(i.set_real(&[vr("k")], &[1.0]), E);
    assert!(r.has(E, "value reference 1 (k) is a fixed parameter"));
    assert_eq!(i.state(), State::ERROR);
    assert_eq!(i.reset(), OK);
    // Calculated parameter and local: never.
    assert_eq!(i.set_real(&[vr("omega")], &[1.0]), E);
    assert!(r.has(
        E,
        "(omega) has causality calculatedParameter and cannot be set"
    ));
    i.reset();
    assert_eq!(i.set_string(&[vr("status")], &[Some("x".into())]), E);
    assert!(r.has(E, "(status) has causality local"));
    i.reset();
    assert_eq!(i.set_string(&[vr("status")], &[None]), E);
    assert!(r.has(E, "value[0] (value reference 13) is a null pointer"));
    // Fixed parameters are fine before exiting initialization.
    i.reset();
    assert_eq!(i.set_real(&[vr("k")], &[9.0]), OK);
    assert_eq!(i.enter_initialization_mode(), OK);
    assert_eq!(i.set_real(&[vr("m")], &[2.0]), OK);
    assert_eq!(i.exit_initialization_mode(), OK);
    let mut w = [0.0];
    assert_eq!(i.get_real(&[vr("omega")], &mut w), OK);
    assert!((w[0] - 4.5f64.sqrt()).abs() < 1e-12, "{}", w[0]); // sqrt(k / m)
}

#[test]
fn model_errors_refuse_exit_initialization() {
    let r = Log::new();
    let mut i = osc(&r);
    assert_eq!(i.set_real(&[vr("m")], &[-1.0]), OK);
    assert_eq!(i.enter_initialization_mode(), OK);
    assert_eq!(i.exit_initialization_mode(), E);
    assert!(r.has(
        E,
        "fmi2ExitInitializationMode: parameter m must be positive, got -1"
    ));
    assert_eq!(i.state(), State::ERROR);
}

#[test]
fn steps_advance_time_and_outputs() {
    let r = Log::new();
    let mut i = osc(&r);
    init(&mut i);
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(i.do_step(t, 0.01), OK);
        t += 0.01;
    }
    assert!((i.time() - 1.0).abs() < 1e-12);
    let mut x = [0.0];
    assert_eq!(i.get_real(&[vr("body.x")], &mut x), OK);
    // Damped oscillator x'' = -4x - 0.5x', x(0)=1, x'(0)=0, at t = 1.
    let (zeta_w, wd) = (0.25f64, (4.0f64 - 0.0625).sqrt());
    let exact = (-zeta_w).exp() * (wd.cos() + zeta_w / wd * wd.sin());
    assert!((x[0] - exact).abs() < 1e-9, "{} vs {exact}", x[0]);
    let mut steps = [0];
    assert_eq!(i.get_integer(&[vr("steps")], &mut steps), OK);
    assert_eq!(steps[0], 100);
    let s = i.get_string(&[vr("status")]).unwrap();
    assert_eq!(s[0].to_str().unwrap(), "100 steps");
    assert_eq!(
        i.get_real_status(fmi2StatusKind::LastSuccessfulTime),
        Ok(i.time())
    );
    assert_eq!(i.get_boolean_status(fmi2StatusKind::Terminated), Ok(false));
    assert_eq!(
        i.get_status(fmi2StatusKind::DoStepStatus),
        Err(fmi2Status::Discard)
    );
    assert_eq!(
        i.state(),
        State::STEP_COMPLETE,
        "a discard does not change the state"
    );
}

#[test]
fn fmu_state_serialization_round_trip_and_rejection() {
    let r = Log::new();
    let mut i = osc(&r);
    init(&mut i);
    for k in 0..10 {
        i.do_step(k as f64 * 0.1, 0.1);
    }
    let h = i.get_fmu_state(None).unwrap();
    let bytes = i
        .serialize_fmu_state(fmi2_slave::state::Function::SerializeFMUstate, h)
        .unwrap();
    let mut x_then = [0.0];
    i.get_real(&[vr("body.x")], &mut x_then);
    for k in 10..20 {
        i.do_step(k as f64 * 0.1, 0.1);
    }
    // Into another instance.
    let r2 = Log::new();
    let mut j = osc(&r2);
    let h2 = j.deserialize_fmu_state(&bytes, None).unwrap();
    assert_eq!(j.set_fmu_state(h2), OK);
    assert_eq!(j.state(), State::STEP_COMPLETE);
    assert!((j.time() - 1.0).abs() < 1e-12);
    let mut x = [0.0];
    assert_eq!(j.get_real(&[vr("body.x")], &mut x), OK);
    assert_eq!(x, x_then);
    // Every single-byte corruption is refused, never accepted or crashing.
    for k in 0..bytes.len() {
        let mut b = bytes.clone();
        b[k] ^= 0xa5;
        assert!(
            j.deserialize_fmu_state(&b, None).is_err(),
            "byte {k} corrupted but accepted"
        );
        j.reset();
    }
    // Every truncation too.
    for n in 0..bytes.len() {
        assert!(j.deserialize_fmu_state(&bytes[..n], None).is_err());
        j.reset();
    }
    assert_eq!(i.saved_states(), 1);
    assert_eq!(i.free_fmu_state(h), OK);
    assert_eq!(i.free_fmu_state(h), E);
    assert!(r.has(E, "is not a live state of this instance"));
}

#[test]
fn instantiate_checks() {
    let r = Log::new();
    let guid = fmi2_slave::guid::<Oscillator>();
    let refused = |name: &str, t: fmi2Type, guid: &str| {
        Instance::<Oscillator>::new(name, t, guid, logger(&r, "a")).map(|_| ())
    };
    assert_eq!(
        refused("a", fmi2Type::ModelExchange, &guid),
        Err(InstantiateError::UnsupportedType(fmi2Type::ModelExchange.0))
    );
    assert!(r.has(E, "fmuType fmi2ModelExchange is not supported"));
    assert_eq!(
        refused("a", fmi2Type(7), &guid).unwrap_err().to_string(),
        "fmi2Instantiate: fmuType fmi2Type(7) is not supported: this FMU is fmi2CoSimulation only"
    );
    assert_eq!(
        refused("a", fmi2Type::CoSimulation, "{x}"),
        Err(InstantiateError::GuidMismatch {
            given: "{x}".into(),
            expected: guid.clone()
        })
    );
    assert!(r.has(E, "GUID \"{x}\" does not match"));
    // Messages travel as the argument of a "%s" format, never as the format: printf
    // directives in them arrive verbatim (the host's shim formats like a C master).
    assert!(
        Instance::<Oscillator>::new("a", fmi2Type::CoSimulation, "%s%n%d%%", logger(&r, "a"))
            .is_err()
    );
    assert!(r.has(E, "GUID \"%s%n%d%%\" does not match"), "{}", r.dump());
    assert_eq!(
        refused("", fmi2Type::CoSimulation, &guid),
        Err(InstantiateError::EmptyName)
    );
    assert!(r.has(E, "fmi2Instantiate: instanceName is empty"));
    // The faulty model's GUID is not the oscillator's.
    assert_ne!(fmi2_slave::guid::<Faulty>(), guid);
}

#[test]
fn model_failures_map_to_status_and_state() {
    let guid = fmi2_slave::guid::<Faulty>();
    for (fault, status, state, needle) in [
        (
            2,
            fmi2Status::Discard,
            State::STEP_FAILED,
            "step rejected on purpose",
        ),
        (3, fmi2Status::Error, State::ERROR, "step failed on purpose"),
        (
            4,
            fmi2Status::Fatal,
            State::FATAL,
            "memory corrupted on purpose",
        ),
    ] {
        let r = Log::new();
        let mut i =
            Instance::<Faulty>::new("f", fmi2Type::CoSimulation, &guid, logger(&r, "f")).unwrap();
        i.setup_experiment(None, 0.0, None);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        assert_eq!(i.set_integer(&[0], &[fault]), OK);
        assert_eq!(i.do_step(0.0, 0.1), status);
        assert_eq!(i.state(), state);
        assert!(r.has(status, &format!("fmi2DoStep: {needle}")));
        if state == State::STEP_FAILED {
            // After a discard: terminate is allowed, a new step is not.
            assert_eq!(i.get_boolean_status(fmi2StatusKind::Terminated), Ok(false));
            assert_eq!(i.terminate(), OK);
        }
        if state == State::FATAL {
            assert_eq!(i.begin(fmi2_slave::state::Function::Reset), Err(E));
            assert_eq!(i.state(), State::FATAL, "fatal stays fatal");
        }
    }
}

#[test]
fn safe_api_refuses_mismatched_lengths() {
    let r = Log::new();
    let mut i = osc(&r);
    init(&mut i);
    let mut out = [0.0; 1];
    assert_eq!(i.get_real(&[vr("body.x"), vr("body.v")], &mut out), E);
    assert!(r.has(E, "fmi2GetReal: 2 value references but 1 values"));
    i.reset();
    assert_eq!(i.set_real(&[vr("force")], &[1.0, 2.0]), E);
    assert!(r.has(E, "fmi2SetReal: 1 value references but 2 values"));
}
