//! The C-ABI layer called in process (the functions `export_fmu!` forwards to): panics
//! are caught and logged, instances in several threads are independent, FMU-state
//! handles are opaque.

mod common;

use std::ffi::CString;

use common::{Faulty, Log};
use fmi2_slave::example::Oscillator;
use fmi2_slave::ffi;
use fmi2_slave::sys::*;

fn instantiate<M: fmi2_slave::Model>(r: &Log, name: &str) -> fmi2Component {
    // The instance keeps the environment pointer: `logger_for` keeps what it points to
    // alive as long as `r`.
    let (logger, environment) = r.logger_for(name);
    let cb = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: environment,
    };
    let name = CString::new(name).unwrap();
    let guid = CString::new(fmi2_slave::guid::<M>()).unwrap();
    // SAFETY: valid strings and callbacks for the duration of the call (copied inside).
    unsafe {
        ffi::instantiate::<M>(
            name.as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            fmi2False,
            fmi2True,
        )
    }
}

#[test]
fn a_panic_in_a_hook_is_caught_logged_and_leaves_the_error_state() {
    let r = Log::new();
    let c = instantiate::<Faulty>(&r, "panicky");
    assert!(!c.is_null());
    // SAFETY: c is a live instance of Faulty until freed at the end.
    unsafe {
        assert_eq!(ffi::enter_initialization_mode::<Faulty>(c), fmi2Status::OK);
        assert_eq!(ffi::exit_initialization_mode::<Faulty>(c), fmi2Status::OK);
        let vr = [0u32];
        assert_eq!(
            ffi::set_integer::<Faulty>(c, vr.as_ptr(), 1, [1].as_ptr()),
            fmi2Status::OK
        );
        assert_eq!(
            ffi::do_step::<Faulty>(c, 0.0, 0.1, fmi2False),
            fmi2Status::Error
        );
        assert!(r.has(
            fmi2Status::Error,
            "fmi2DoStep: internal error (panic caught): the faulty model panics on purpose"
        ));
        // Error state: a step is refused, a get and a reset work.
        assert_eq!(
            ffi::do_step::<Faulty>(c, 0.0, 0.1, fmi2False),
            fmi2Status::Error
        );
        assert!(r.has(fmi2Status::Error, "fmi2DoStep: not allowed in state error"));
        let mut y = [f64::NAN];
        assert_eq!(
            ffi::get_real::<Faulty>(c, [1u32].as_ptr(), 1, y.as_mut_ptr()),
            fmi2Status::OK
        );
        assert_eq!(ffi::reset::<Faulty>(c), fmi2Status::OK);
        assert_eq!(ffi::enter_initialization_mode::<Faulty>(c), fmi2Status::OK);
        ffi::free_instance::<Faulty>(c);
    }
}

#[test]
fn instances_in_threads_are_independent() {
    let results: Vec<f64> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..6)
            .map(|k| {
                s.spawn(move || {
                    let r = Log::new();
                    let c = instantiate::<Oscillator>(&r, &format!("t{k}"));
                    // SAFETY: c is live in this thread only, freed at the end.
                    unsafe {
                        let x0 = [1.0 + k as f64];
                        assert_eq!(
                            ffi::set_real::<Oscillator>(c, [5u32].as_ptr(), 1, x0.as_ptr()),
                            fmi2Status::OK
                        );
                        ffi::setup_experiment::<Oscillator>(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
                        ffi::enter_initialization_mode::<Oscillator>(c);
                        ffi::exit_initialization_mode::<Oscillator>(c);
                        for n in 0..500 {
                            assert_eq!(
                                ffi::do_step::<Oscillator>(c, n as f64 * 0.01, 0.01, fmi2False),
                                fmi2Status::OK
                            );
                        }
                        let mut x = [0.0];
                        ffi::get_real::<Oscillator>(c, [8u32].as_ptr(), 1, x.as_mut_ptr());
                        ffi::free_instance::<Oscillator>(c);
                        x[0]
                    }
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // The oscillator is linear: x(t) scales with x0 exactly (to rounding).
    for (k, x) in results.iter().enumerate() {
        let expected = results[0] * (1.0 + k as f64);
        assert!(
            (x - expected).abs() < 1e-12 * expected.abs().max(1.0),
            "thread {k}: {x} vs {expected}"
        );
    }
    assert!(results[0].abs() > 1e-6);
}

#[test]
fn strings_and_debug_logging_through_the_c_abi() {
    let r = Log::new();
    let c = instantiate::<Oscillator>(&r, "strings");
    // SAFETY: c is live until freed at the end; arrays sized as declared.
    unsafe {
        ffi::enter_initialization_mode::<Oscillator>(c);
        let mut p: [fmi2String; 1] = [std::ptr::null()];
        assert_eq!(
            ffi::get_string::<Oscillator>(c, [13u32].as_ptr(), 1, p.as_mut_ptr()),
            fmi2Status::OK
        );
        assert_eq!(std::ffi::CStr::from_ptr(p[0]).to_str().unwrap(), "0 steps");
        let cats = [c"logEvents".as_ptr(), c"logNope".as_ptr()];
        assert_eq!(
            ffi::set_debug_logging::<Oscillator>(c, fmi2True, 2, cats.as_ptr()),
            fmi2Status::Error
        );
        assert!(r.has(fmi2Status::Error, "unknown log category \"logNope\""));
        assert_eq!(
            std::ffi::CStr::from_ptr(ffi::get_version())
                .to_str()
                .unwrap(),
            "2.0"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr(ffi::get_types_platform())
                .to_str()
                .unwrap(),
            "default"
        );
        ffi::free_instance::<Oscillator>(c);
    }
}
