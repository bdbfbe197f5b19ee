//! The misuse suite: both FMU binaries called through their C ABI the way a careless or
//! hostile master would. Every case must answer fmi2Error (or a refused instantiate)
//! with a message in the log, and never crash.

use std::ffi::CString;

use fmi2_sys::*;
use testkit::Log;
use tests::slave::Slave;
use tests::target::Target;

const E: fmi2Status = fmi2Status::Error;
const OK: fmi2Status = fmi2Status::OK;

/// Asserts the status and that the log has an error containing `needle`.
fn expect_error(t: &Target, s: &Slave, status: fmi2Status, needle: &str) {
    assert_eq!(
        status,
        E,
        "{}: expected fmi2Error; log:\n{}",
        t.fmu.name(),
        s.log.dump()
    );
    assert!(
        s.log.has(E, needle),
        "{}: no error message containing {needle:?}; log:\n{}",
        t.fmu.name(),
        s.log.dump()
    );
}

fn slave<'a>(t: &'a Target, name: &str) -> Slave<'a> {
    Slave::new(t.lib(), name, &t.guid)
        .unwrap_or_else(|| panic!("{}: instantiate refused a valid call", t.fmu.name()))
}

#[test]
fn wrong_call_order_is_refused_naming_function_and_state() {
    for t in Target::all() {
        let s = slave(&t, "order");
        expect_error(
            &t,
            &s,
            s.do_step(0.0, 1e-3),
            "fmi2DoStep: not allowed in state instantiated",
        );
        // Error state now: only get/reset/free/FMU state; a step is still refused.
        expect_error(
            &t,
            &s,
            s.do_step(0.0, 1e-3),
            "fmi2DoStep: not allowed in state error",
        );
        assert_eq!(s.reset(), OK, "{}", s.log.dump());
        expect_error(
            &t,
            &s,
            s.exit_init(),
            "fmi2ExitInitializationMode: not allowed in state instantiated",
        );
        s.reset();
        let (st, _) = s.get_real(&t.outputs[..1]);
        expect_error(&t, &s, st, "fmi2GetReal: not allowed in state instantiated");
        s.reset();
        expect_error(
            &t,
            &s,
            s.terminate(),
            "fmi2Terminate: not allowed in state instantiated",
        );
        s.reset();
        assert_eq!(s.enter_init(), OK);
        expect_error(
            &t,
            &s,
            s.enter_init(),
            "fmi2EnterInitializationMode: not allowed in state initializationMode",
        );
        s.reset();
        s.initialize();
        expect_error(
            &t,
            &s,
            s.setup(0.0),
            "fmi2SetupExperiment: not allowed in state stepComplete",
        );
        s.reset();
        s.initialize();
        assert_eq!(s.terminate(), OK);
        expect_error(
            &t,
            &s,
            s.do_step(0.0, 1e-3),
            "fmi2DoStep: not allowed in state terminated",
        );
        // SAFETY: live instance.
        let st = unsafe { (t.lib().cancel_step)(s.c) };
        expect_error(&t, &s, st, "fmi2CancelStep: not allowed in state error");
    }
}

#[test]
fn unknown_value_reference_is_named() {
    for t in Target::all() {
        let s = slave(&t, "vr");
        s.initialize();
        let bad = t.unknown_vr;
        let (st, _) = s.get_real(&[t.outputs[0], bad]);
        expect_error(&t, &s, st, &format!("unknown value reference {bad}"));
        s.reset();
        expect_error(
            &t,
            &s,
            s.set_real(&[bad], &[1.0]),
            &format!("unknown value reference {bad}"),
        );
        s.reset();
        // A Real variable through the Integer and Boolean functions.
        let vr = t.inputs[0];
        let msg = format!("value reference {vr} ({}) is a Real, not a", t.name(vr));
        expect_error(&t, &s, s.set_integer(&[vr], &[1]), &msg);
        s.reset();
        expect_error(&t, &s, s.set_boolean(&[vr], &[1]), &msg);
        s.reset();
        expect_error(&t, &s, s.get_boolean(&[vr]).0, &msg);
    }
}

#[test]
fn outputs_and_late_fixed_parameters_cannot_be_set() {
    for t in Target::all() {
        let s = slave(&t, "rules");
        let out = t.outputs[0];
        expect_error(
            &t,
            &s,
            s.set_real(&[out], &[1.0]),
            &format!(
                "value reference {out} ({}) has causality output and cannot be set",
                t.name(out)
            ),
        );
        s.reset();
        let p = t.fixed_parameter;
        s.initialize();
        expect_error(
            &t,
            &s,
            s.set_real(&[p], &[1.0]),
            &format!("value reference {p} ({}) is a fixed parameter", t.name(p)),
        );
        s.reset();
        // Inputs can be set in step mode.
        s.initialize();
        assert_eq!(s.set_real(&t.inputs[..1], &[0.1]), OK, "{}", s.log.dump());
    }
}

#[test]
fn nan_and_infinite_inputs_are_refused() {
    for t in Target::all() {
        let s = slave(&t, "nan");
        s.initialize();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            s.log.clear();
            let vr = t.inputs[0];
            expect_error(&t, &s, s.set_real(&[vr], &[bad]), "is not finite");
            assert!(s.log.has(E, t.name(vr)), "{}", s.log.dump());
            s.reset();
            s.initialize();
        }
        // Nothing was written: the input still has its start value after a refused set
        // of two values where only the second is bad.
        let vr = t.inputs[0];
        let (_, before) = s.get_real(&[vr]);
        let st = s.set_real(&[vr, vr], &[before[0] + 1.0, f64::NAN]);
        assert_eq!(st, E);
        let (_, after) = s.get_real(&[vr]);
        assert_eq!(before, after, "refused set must not write anything");
        // A parameter too, before initialization.
        s.reset();
        expect_error(
            &t,
            &s,
            s.set_real(&[t.fixed_parameter], &[f64::NAN]),
            "is not finite",
        );
    }
}

#[test]
fn bad_steps_are_refused() {
    for t in Target::all() {
        let s = slave(&t, "step");
        for (h, needle) in [
            (
                -1e-3,
                "communicationStepSize must be positive and finite, got -0.001",
            ),
            (
                0.0,
                "communicationStepSize must be positive and finite, got 0",
            ),
            (
                f64::NAN,
                "communicationStepSize must be positive and finite, got NaN",
            ),
            (
                f64::INFINITY,
                "communicationStepSize must be positive and finite, got inf",
            ),
        ] {
            s.initialize();
            expect_error(&t, &s, s.do_step(0.0, h), needle);
            s.reset();
        }
        s.initialize();
        assert_eq!(s.do_step(0.0, 1e-3), OK, "{}", s.log.dump());
        // Skipping ahead, or repeating a step without restoring a state.
        expect_error(
            &t,
            &s,
            s.do_step(0.5, 1e-3),
            "currentCommunicationPoint 0.5 does not match the instance's time 0.001",
        );
        s.reset();
        s.initialize();
        assert_eq!(s.do_step(0.0, 1e-3), OK);
        expect_error(
            &t,
            &s,
            s.do_step(0.0, 1e-3),
            "does not match the instance's time",
        );
    }
}

#[test]
fn null_pointers_are_refused() {
    for t in Target::all() {
        let s = slave(&t, "null");
        s.initialize();
        let vr = [t.outputs[0]];
        let mut out = [0.0];
        // SAFETY (all calls below): a live instance and deliberately null arrays with a
        // non-zero count, which the FMU must refuse without reading them.
        let st = unsafe { (t.lib().get_real)(s.c, std::ptr::null(), 1, out.as_mut_ptr()) };
        expect_error(&t, &s, st, "vr is a null pointer but its count is 1");
        s.reset();
        s.initialize();
        let st = unsafe { (t.lib().get_real)(s.c, vr.as_ptr(), 1, std::ptr::null_mut()) };
        expect_error(&t, &s, st, "value is a null pointer but its count is 1");
        s.reset();
        let st = unsafe { (t.lib().set_real)(s.c, t.inputs.as_ptr(), 1, std::ptr::null()) };
        expect_error(&t, &s, st, "value is a null pointer");
        s.reset();
        // nvr = 0 with null arrays is a valid empty call.
        s.initialize();
        let st = unsafe { (t.lib().get_real)(s.c, std::ptr::null(), 0, std::ptr::null_mut()) };
        assert_eq!(st, OK, "{}", s.log.dump());
        let st = unsafe { (t.lib().set_debug_logging)(s.c, fmi2True, 2, std::ptr::null()) };
        expect_error(&t, &s, st, "categories is a null pointer");
        s.reset();
        let st = unsafe { (t.lib().get_fmu_state)(s.c, std::ptr::null_mut()) };
        expect_error(&t, &s, st, "FMUstate is a null pointer");
        s.reset();
        let st = unsafe { (t.lib().set_fmu_state)(s.c, std::ptr::null_mut()) };
        expect_error(&t, &s, st, "FMUstate is a null pointer");
        s.reset();
        let (_, state) = s.get_state();
        let st = unsafe { (t.lib().serialized_fmu_state_size)(s.c, state, std::ptr::null_mut()) };
        expect_error(&t, &s, st, "size is a null pointer");
        s.reset();
        let st = unsafe { (t.lib().serialize_fmu_state)(s.c, state, std::ptr::null_mut(), 100000) };
        expect_error(&t, &s, st, "serializedState is a null pointer");
        s.reset();
        let st = unsafe {
            (t.lib().deserialize_fmu_state)(s.c, std::ptr::null(), 10, std::ptr::null_mut())
        };
        expect_error(
            &t,
            &s,
            st,
            "serializedState is a null pointer but its count is 10",
        );
        s.reset();
        let mut x = 0.0;
        let st = unsafe {
            (t.lib().get_real_status)(
                s.c,
                fmi2StatusKind::LastSuccessfulTime,
                std::ptr::null_mut(),
            )
        };
        let _ = &mut x;
        assert_eq!(st, E);
        // A null component: nothing to log to, but an fmi2Error and no crash.
        unsafe {
            assert_eq!(
                (t.lib().do_step)(std::ptr::null_mut(), 0.0, 1e-3, fmi2False),
                E
            );
            assert_eq!(
                (t.lib().get_real)(std::ptr::null_mut(), vr.as_ptr(), 1, out.as_mut_ptr()),
                E
            );
            assert_eq!((t.lib().reset)(std::ptr::null_mut()), E);
            assert_eq!((t.lib().enter_initialization_mode)(std::ptr::null_mut()), E);
            (t.lib().free_instance)(std::ptr::null_mut());
        }
    }
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_message() {
    for t in Target::all() {
        let log = Log::new();
        let callbacks = log.callbacks("inst");
        let cb = *callbacks.functions();
        let name = CString::new("inst").unwrap();
        let guid = CString::new(t.guid.clone()).unwrap();
        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let inst = |name: *const i8,
                    ty: fmi2Type,
                    guid: *const i8,
                    cb: *const fmi2CallbackFunctions| {
            // SAFETY: every pointer is null or valid; refusing is what is tested.
            unsafe {
                (t.lib().instantiate)(name, ty, guid, std::ptr::null(), cb, fmi2False, fmi2False)
            }
        };
        assert!(inst(name.as_ptr(), fmi2Type::CoSimulation, wrong.as_ptr(), &cb).is_null());
        assert!(
            log.has(
                E,
                "GUID \"{00000000-0000-0000-0000-000000000000}\" does not match"
            ),
            "{}",
            log.dump()
        );
        log.clear();
        assert!(inst(name.as_ptr(), fmi2Type::ModelExchange, guid.as_ptr(), &cb).is_null());
        assert!(
            log.has(E, "fmuType fmi2ModelExchange is not supported"),
            "{}",
            log.dump()
        );
        log.clear();
        assert!(inst(name.as_ptr(), fmi2Type(7), guid.as_ptr(), &cb).is_null());
        assert!(
            log.has(E, "fmuType fmi2Type(7) is not supported"),
            "{}",
            log.dump()
        );
        log.clear();
        assert!(inst(std::ptr::null(), fmi2Type::CoSimulation, guid.as_ptr(), &cb).is_null());
        assert!(
            log.has(E, "instanceName is a null pointer"),
            "{}",
            log.dump()
        );
        log.clear();
        assert!(inst(name.as_ptr(), fmi2Type::CoSimulation, std::ptr::null(), &cb).is_null());
        assert!(log.has(E, "fmuGUID is a null pointer"), "{}", log.dump());
        // No callbacks at all: refused (nobody to tell).
        assert!(inst(
            name.as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            std::ptr::null()
        )
        .is_null());
        // A null logger inside the callbacks is tolerated: the instance works, silently.
        let silent = fmi2CallbackFunctions { logger: None, ..cb };
        let c = inst(
            name.as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            &silent,
        );
        assert!(!c.is_null());
        // SAFETY: live instance; errors with no logger must not crash.
        unsafe {
            assert_eq!((t.lib().do_step)(c, 0.0, 1e-3, fmi2False), E);
            (t.lib().free_instance)(c);
        }
    }
}

#[test]
fn fmu_state_misuse_and_double_free() {
    for t in Target::all() {
        let s = slave(&t, "state");
        s.initialize();
        let (st, mut state) = s.get_state();
        assert_eq!(st, OK);
        let copy = state;
        assert_eq!(s.free_state(&mut state), OK);
        assert!(state.is_null(), "freed handle is nulled");
        // Freeing the nulled handle again is a harmless no-op.
        assert_eq!(s.free_state(&mut state), OK);
        // Freeing or using a copy of the freed handle is detected.
        let mut again = copy;
        expect_error(
            &t,
            &s,
            s.free_state(&mut again),
            "is not a live state of this instance",
        );
        s.reset();
        expect_error(
            &t,
            &s,
            s.set_state(copy),
            "is not a live state of this instance",
        );
        s.reset();
        // A made-up handle.
        let made_up = 0xdead_beef_usize as fmi2FMUstate;
        expect_error(
            &t,
            &s,
            s.set_state(made_up),
            "is not a live state of this instance",
        );
        s.reset();
        // A state of another instance.
        let other = slave(&t, "other");
        let (_, foreign) = other.get_state();
        let (_, mine) = s.get_state();
        assert_ne!(mine, foreign);
        let never = 1_000_000usize as fmi2FMUstate;
        expect_error(
            &t,
            &s,
            s.set_state(never),
            "is not a live state of this instance",
        );
        // Handles are unique across instances and checked against their owner.
        s.reset();
        s.log.clear();
        expect_error(
            &t,
            &s,
            s.set_state(foreign),
            "it belongs to another instance of this FMU",
        );
        s.reset();
        let mut f2 = foreign;
        expect_error(
            &t,
            &s,
            s.free_state(&mut f2),
            "it belongs to another instance of this FMU",
        );
        assert_eq!(f2, foreign, "a refused free leaves the handle alone");
        s.reset();
        expect_error(
            &t,
            &s,
            s.serialize(foreign).0,
            "it belongs to another instance of this FMU",
        );
        // Small integers are never handles, even when the instance holds states.
        for invented in [1usize, 2, 3] {
            s.reset();
            expect_error(
                &t,
                &s,
                s.set_state(invented as fmi2FMUstate),
                "this FMU never issued it",
            );
        }
        // The foreign state still works for its owner.
        assert_eq!(other.set_state(foreign), OK, "{}", other.log.dump());
        // States still held are freed with their instances (valgrind checks no leak).
    }
}

#[test]
fn garbage_serialized_states_are_refused() {
    for t in Target::all() {
        let s = slave(&t, "serial");
        s.initialize();
        let (_, state) = s.get_state();
        let (st, good) = s.serialize(state);
        assert_eq!(st, OK);
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (Vec::new(), "too few for a serialized FMU state"),
            (b"hello world, not a state".to_vec(), "bad magic bytes"),
            (good[..good.len() - 1].to_vec(), "checksum mismatch"),
            (
                {
                    let mut b = good.clone();
                    b[8] = 99; // format version
                    b
                },
                "serialized state format version 99",
            ),
            (
                {
                    let mut b = good.clone();
                    let k = b.len() / 2;
                    b[k] ^= 0x55;
                    b
                },
                "checksum mismatch",
            ),
            ([good.clone(), vec![0]].concat(), "checksum mismatch"),
        ];
        for (bytes, needle) in cases {
            s.log.clear();
            let (st, h) = s.deserialize(&bytes);
            expect_error(&t, &s, st, needle);
            assert!(h.is_null(), "no state created from garbage");
            s.reset();
            s.initialize();
        }
        // A state serialized by the other FMU.
        let other_fmu = Target::all().into_iter().find(|o| o.fmu != t.fmu).unwrap();
        let o = slave(&other_fmu, "other");
        o.initialize();
        let (_, os) = o.get_state();
        let (_, foreign) = o.serialize(os);
        let (st, _) = s.deserialize(&foreign);
        expect_error(&t, &s, st, "state of another FMU");
        // A buffer too small for fmi2SerializeFMUstate.
        s.reset();
        let (_, state) = s.get_state();
        let mut buf = [0u8; 4];
        // SAFETY: live instance, buffer of 4 bytes declared as 4.
        let st = unsafe {
            (t.lib().serialize_fmu_state)(s.c, state, buf.as_mut_ptr() as *mut fmi2Byte, 4)
        };
        expect_error(
            &t,
            &s,
            st,
            "buffer of 4 bytes is smaller than the serialized state",
        );
    }
}

#[test]
fn unknown_log_category_and_unsupported_functions() {
    for t in Target::all() {
        let s = slave(&t, "log");
        assert_eq!(
            s.set_debug_logging(true, &["logEvents", "logStatusError"]),
            OK
        );
        assert_eq!(s.set_debug_logging(false, &[]), OK);
        assert_eq!(s.set_debug_logging(true, &["logAll"]), OK);
        expect_error(
            &t,
            &s,
            s.set_debug_logging(true, &["logEverythingPlease"]),
            "unknown log category \"logEverythingPlease\"",
        );
        s.reset();
        s.initialize();
        let vr = [t.outputs[0]];
        let mut dv = [0.0];
        // SAFETY: live instance and valid arrays.
        let st = unsafe {
            (t.lib().get_directional_derivative)(
                s.c,
                vr.as_ptr(),
                1,
                t.inputs.as_ptr(),
                1,
                dv.as_ptr(),
                dv.as_mut_ptr(),
            )
        };
        expect_error(&t, &s, st, "fmi2GetDirectionalDerivative: not supported");
        s.reset();
        s.initialize();
        let order = [1];
        // SAFETY: live instance and valid arrays.
        let st = unsafe {
            (t.lib().set_real_input_derivatives)(
                s.c,
                t.inputs.as_ptr(),
                1,
                order.as_ptr(),
                dv.as_ptr(),
            )
        };
        expect_error(&t, &s, st, "fmi2SetRealInputDerivatives: not supported");
        s.reset();
        s.initialize();
        // SAFETY: live instance and valid arrays.
        let st = unsafe {
            (t.lib().get_real_output_derivatives)(
                s.c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                dv.as_mut_ptr(),
            )
        };
        expect_error(&t, &s, st, "fmi2GetRealOutputDerivatives: not supported");
    }
}

#[test]
fn error_messages_reach_the_logger_even_with_logging_off() {
    for t in Target::all() {
        let s = slave(&t, "quiet");
        assert_eq!(s.set_debug_logging(false, &[]), OK);
        s.log.clear();
        expect_error(
            &t,
            &s,
            s.do_step(0.0, 1e-3),
            "fmi2DoStep: not allowed in state instantiated",
        );
        // And the message is passed through "%s": the instance name and category are set.
        let r = s.log.records();
        assert_eq!(r[0].instance, "quiet");
        assert_eq!(r[0].category, "logStatusError");
    }
}
