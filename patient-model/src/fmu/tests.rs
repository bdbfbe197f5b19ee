use super::*;
use crate::MUSCLES;
use fmi2_slave::{Logger, Variables};

#[test]
fn table_obeys_the_standard_and_names_every_muscle_variable() {
    let table = PatientVars::table();
    assert_eq!(table.check(), Ok(()));
    for m in MUSCLES {
        for q in [
            "excitation",
            "reflex_excitation",
            "fiber_length",
            "fiber_velocity",
        ] {
            assert!(table.by_name(&format!("{q}.{m}")).is_some(), "{q}.{m}");
        }
    }
    for n in [
        "theta",
        "theta_dot",
        "theta_d",
        "theta_d_dot",
        "voluntary_torque",
        "effort",
    ] {
        assert!(table.by_name(n).is_some(), "{n}");
    }
}

#[test]
fn every_parameter_and_its_default_is_documented() {
    // The documentation is where a parameter's default value gets its source (or
    // is said to be chosen): each one must appear there by name.
    let table = PatientVars::table();
    let params: Vec<_> = table
        .variables()
        .iter()
        .filter(|v| v.causality == fmi2_slave::Causality::Parameter)
        .map(|v| v.name.as_str())
        .collect();
    assert!(params.len() >= 20, "{params:?}");
    let missing: Vec<_> = params
        .iter()
        .filter(|n| !EQUATIONS_HTML.contains(&format!("<code>{n}</code>")))
        .collect();
    assert!(missing.is_empty(), "undocumented parameters: {missing:?}");
}

/// Inputs of a moving arm at time t (a smooth stand-in for the arm FMU's outputs).
fn sensed_at(t: f64) -> Sensed {
    let theta = 1.0 + 0.6 * (1.3 * t).sin();
    let theta_dot = 0.78 * (1.3 * t).cos();
    Sensed {
        theta,
        theta_dot,
        theta_d: 1.0 + 0.8 * t.sin(),
        theta_d_dot: 0.8 * t.cos(),
        fiber_length: std::array::from_fn(|i| {
            0.1 + 0.01 * (i as f64) + 0.02 * (1.3 * t + i as f64).sin()
        }),
        fiber_velocity: std::array::from_fn(|i| 0.026 * (1.3 * t + i as f64).cos()),
    }
}

fn busy_patient() -> PatientVars {
    PatientVars {
        spasticity: 0.7,
        voluntary_drive: 0.4,
        fatigue_rate: 0.05,
        slacking_rate: 0.5,
        noise: 0.2,
        seed: 42,
        ..PatientVars::default()
    }
}

fn steps(
    m: &mut PatientFmu,
    v: &mut PatientVars,
    logger: &Logger,
    k0: usize,
    n: usize,
    h: f64,
) -> Vec<PatientVars> {
    let mut out = Vec::new();
    for k in k0..k0 + n {
        let t = k as f64 * h;
        v.set_sensed(&sensed_at(t));
        m.do_step(v, &Context::new(t, Mode::Step, logger), h)
            .unwrap();
        m.calculate_values(v, &Context::new(t + h, Mode::Step, logger))
            .unwrap();
        out.push(v.clone());
    }
    out
}

#[test]
fn a_saved_state_continues_bit_for_bit_and_a_seed_repeats_the_run() {
    let logger = Logger::silent("test");
    let h = 1e-3;
    let mut v = busy_patient();
    v.set_sensed(&sensed_at(0.0));
    let mut m = PatientFmu::new(&v);
    m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    steps(&mut m, &mut v, &logger, 0, 300, h);
    let mut w = StateWriter::new();
    m.save_state(&mut w);
    let bytes = w.into_bytes();
    let mut back = PatientFmu::new(&PatientVars::default());
    let mut r = StateReader::new(&bytes);
    back.restore_state(&mut r).unwrap();
    r.finish().unwrap();
    let mut v2 = v.clone();
    let a = steps(&mut m, &mut v, &logger, 300, 400, h);
    let b = steps(&mut back, &mut v2, &logger, 300, 400, h);
    assert!(a == b, "the restored copy continues differently");
    // The run did something: noise, reflex, fatigue and slacking all moved.
    let last = a.last().unwrap();
    assert!(last.effort < 1.0, "effort {}", last.effort);
    assert!(a
        .iter()
        .any(|x| x.reflex_excitation[1] > 0.0 && x.reflex_excitation[5] > 0.0));
    // Truncated state: an error, not a panic.
    let mut r = StateReader::new(&bytes[..bytes.len() - 3]);
    assert!(PatientFmu::new(&v).restore_state(&mut r).is_err());

    // The same seed again from the start: the same numbers; another seed: others.
    let run = |seed: i32| {
        let mut v = PatientVars {
            seed,
            ..busy_patient()
        };
        v.set_sensed(&sensed_at(0.0));
        let mut m = PatientFmu::new(&v);
        m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        steps(&mut m, &mut v, &logger, 0, 700, h)
    };
    let first = run(42);
    assert_eq!(first, run(42));
    assert_ne!(first, run(43));
    assert_eq!(
        first[699], a[399],
        "the saved-and-restored run is the same run"
    );
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let logger = Logger::silent("test");
    for (v, name) in [
        (
            PatientVars {
                voluntary_drive: 1.5,
                ..Default::default()
            },
            "voluntary_drive",
        ),
        (
            PatientVars {
                spasticity: -0.1,
                ..Default::default()
            },
            "spasticity",
        ),
        (
            PatientVars {
                feedback_delay: f64::NAN,
                ..Default::default()
            },
            "feedback_delay",
        ),
        (
            PatientVars {
                noise: -1.0,
                ..Default::default()
            },
            "noise",
        ),
    ] {
        let mut v = v;
        let err = PatientFmu::new(&v)
            .exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap_err();
        assert!(err.message.contains(name), "{}", err.message);
    }
}

#[test]
fn delays_that_are_whole_steps_are_exact_at_any_such_step() {
    // A delay of 0.1 s seen at 1 ms and at 10 ms: the feedback term at the same
    // communication time uses the same sample, so the voluntary torque agrees.
    let logger = Logger::silent("test");
    let at = |h: f64, n: usize| {
        let mut v = PatientVars::default();
        v.set_sensed(&sensed_at(0.0));
        let mut m = PatientFmu::new(&v);
        m.exit_initialization(&mut v, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        steps(&mut m, &mut v, &logger, 0, n, h);
        let p = m.patient().unwrap();
        let fb = p.state().history.at(p.state().time - 0.1);
        ((), fb)
    };
    let (_, fine) = at(1e-3, 500);
    let (_, coarse) = at(1e-2, 50);
    // The sample of t = 0.4 s exactly as it was given, in both (no interpolation).
    assert_eq!(fine, sensed_at(400.0 * 1e-3).to_array_for_test());
    assert_eq!(coarse, sensed_at(40.0 * 1e-2).to_array_for_test());
}
