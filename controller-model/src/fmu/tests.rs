use super::*;
use fmi2_slave::{Logger, Variables};

#[test]
fn table_obeys_the_standard_and_names_gains_structurally() {
    let table = ControllerVars::table();
    assert_eq!(table.check(), Ok(()));
    for name in [
        "F0[1]", "F0[2]", "F1[1]", "F1[2]", "L0[1,1]", "L0[5,2]", "L1[3,2]",
    ] {
        let v = table.by_name(name).unwrap();
        assert_eq!(v.causality, fmi2_slave::Causality::CalculatedParameter);
        let user = name.replacen('[', "_user[", 1);
        let u = table
            .by_name(&user)
            .unwrap_or_else(|| panic!("{user} missing"));
        assert_eq!(u.causality, fmi2_slave::Causality::Parameter);
        assert_eq!(
            u.get(&ControllerVars::default()),
            fmi2_slave::Value::Real(0.0)
        );
    }
    for name in [
        "controller_decay_certified",
        "observer_decay_certified",
        "max_certified_step",
    ] {
        let v = table.by_name(name).unwrap();
        assert_eq!(v.causality, fmi2_slave::Causality::CalculatedParameter);
    }
}

#[test]
fn start_values_ask_for_a_synthesis_for_the_paper_scenario() {
    let v = ControllerVars::default();
    assert!(v.synthesize_gains);
    // The design defaults are the lmi crate's (paper patient, 30 and 15 1/s).
    let d = elbow_lmi::elbow::ElbowDesign::default();
    assert_eq!(v.design_request().elbow(), d);
    assert_eq!(v.observer_decay_rate, 15.0);
    // The paper's gains are not a default anywhere.
    assert_eq!(
        v.user_gains(),
        Gains::from_arrays([[0.0; 2]; 2], [[[0.0; 2]; 5]; 2])
    );
    assert_ne!(v.gains_in_use(), Gains::published());
    let p = v.params();
    assert_eq!(p.model.mass, 1.53);
    assert_eq!(p.bounds.z_min, -0.217);
    assert!(!p.reference_from_inputs);
}

fn paper_user_gains(v: &mut ControllerVars) {
    let g = Gains::published();
    v.synthesize_gains = false;
    [v.f0_user_1, v.f0_user_2] = g.f[0];
    [v.f1_user_1, v.f1_user_2] = g.f[1];
    v.l0_user = crate::gains::PUBLISHED_L[0];
    v.l1_user = crate::gains::PUBLISHED_L[1];
}

#[test]
fn exit_initialization_synthesizes_certified_gains() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    let m = init(&mut vars, &logger);
    let direct = vars.design_request().synthesize().unwrap();
    assert_eq!(vars.gains_in_use(), direct.gains);
    assert!(vars.controller_decay_certified >= 30.0 * 0.999);
    assert!(vars.observer_decay_certified >= 15.0 * 0.999);
    assert!(vars.max_certified_step > 1e-3);
    assert_eq!(m.max_certified_step, vars.max_certified_step);
    assert!(m.pending.is_none());
    assert_eq!(m.controller.unwrap().params().gains, direct.gains);
}

#[test]
fn initialization_mode_gets_see_the_gains_and_exit_reuses_them() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    let mut m = ControllerFmu::new(&vars);
    let ctx = Context::new(0.0, Mode::Initialization, &logger);
    m.calculate_values(&mut vars, &ctx).unwrap();
    let seen = vars.gains_in_use();
    assert_ne!(seen.f, [[0.0; 2]; 2]);
    let first = m.pending.clone().unwrap();
    // Another get with nothing changed reuses the design (same elapsed time).
    m.calculate_values(&mut vars, &ctx).unwrap();
    assert_eq!(m.pending.as_ref().unwrap(), &first);
    // A changed design parameter redesigns.
    vars.observer_decay_rate = 20.0;
    m.calculate_values(&mut vars, &ctx).unwrap();
    assert!(vars.observer_decay_certified >= 20.0 * 0.999);
    assert_ne!(vars.gains_in_use(), seen);
    m.exit_initialization(&mut vars, &ctx).unwrap();
    assert!(vars.observer_decay_certified >= 20.0 * 0.999);
}

#[test]
fn infeasible_design_fails_exit_initialization_with_the_solvers_message() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        observer_decay_rate: 1e5,
        ..Default::default()
    };
    let mut m = ControllerFmu::new(&vars);
    let ctx = Context::new(0.0, Mode::Initialization, &logger);
    let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
    assert_eq!(err.severity, fmi2_slave::Severity::Error);
    assert!(err.message.contains("100000"), "{}", err.message);
    assert!(
        err.message.contains("largest feasible decay rate"),
        "{}",
        err.message
    );
    assert!(m.controller.is_none());
}

#[test]
fn the_papers_gains_set_by_the_user_are_used_and_certified() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    paper_user_gains(&mut vars);
    let m = init(&mut vars, &logger);
    assert_eq!(vars.gains_in_use(), Gains::published());
    assert_eq!(m.controller.unwrap().params().gains, Gains::published());
    assert!(vars.controller_decay_certified > 30.0);
    assert!(vars.observer_decay_certified >= 15.0 * 0.99);
    assert!(vars.max_certified_step > 1e-3);
}

#[test]
fn a_step_beyond_the_certified_one_is_warned_once() {
    let logger = Logger::silent("test");
    // Default design: certified up to about 25 ms.
    let mut vars = ControllerVars::default();
    let mut m = init(&mut vars, &logger);
    let h_max = vars.max_certified_step;
    let ctx = Context::new(0.0, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(!m.step_warned);
    let ctx = Context::new(1e-3, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, h_max * 1.2).unwrap();
    assert!(m.step_warned);
    // Wide premise bounds: certified below 1 ms only, warned at the first 1 ms step.
    let mut vars = ControllerVars {
        z_min: -1e5,
        z_max: 1e5,
        ..Default::default()
    };
    let mut m = init(&mut vars, &logger);
    assert!(
        vars.max_certified_step < 1e-3,
        "{}",
        vars.max_certified_step
    );
    let ctx = Context::new(0.0, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(m.step_warned);
}

fn init(vars: &mut ControllerVars, logger: &Logger) -> ControllerFmu {
    let mut m = ControllerFmu::new(vars);
    let ctx = Context::new(0.0, Mode::Initialization, logger);
    m.exit_initialization(vars, &ctx).unwrap();
    m
}

#[test]
fn the_angle_only_observer_never_reads_the_velocity_input() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        observer_output: 2,
        theta: 0.15,
        ..Default::default()
    };
    let mut m = init(&mut vars, &logger);
    // Gains: the velocity column is zero, the certificates hold.
    for l in [&vars.l0, &vars.l1] {
        assert!(l.iter().all(|row| row[1] == 0.0), "{l:?}");
        assert!(l.iter().any(|row| row[0] != 0.0), "{l:?}");
    }
    assert!(vars.observer_decay_certified >= 15.0 * 0.999);
    assert!(vars.controller_decay_certified >= 30.0 * 0.999);
    assert!(vars.max_certified_step > 1e-3);
    // Two copies stepped with the same angles and different velocity inputs give
    // the same outputs, bit for bit.
    let mut other_vars = vars.clone();
    let mut other = m.clone();
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        let ctx = Context::new(t, Mode::Step, &logger);
        let theta = 0.15 + 0.3 * (2.0 * t).sin();
        (vars.theta, vars.theta_dot) = (theta, 0.0);
        (other_vars.theta, other_vars.theta_dot) = (theta, 1e3 * (k as f64).cos());
        m.calculate_values(&mut vars, &ctx).unwrap();
        other.calculate_values(&mut other_vars, &ctx).unwrap();
        assert_eq!(
            vars.tau_robot.to_bits(),
            other_vars.tau_robot.to_bits(),
            "t = {t}"
        );
        assert_eq!(
            vars.tau_human_hat.to_bits(),
            other_vars.tau_human_hat.to_bits()
        );
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        other.do_step(&mut other_vars, &ctx, 1e-3).unwrap();
    }
    // With angle and velocity measured, the velocity input matters.
    let mut both = ControllerVars {
        theta: 0.15,
        ..Default::default()
    };
    let mut mb = init(&mut both, &logger);
    let ctx = Context::new(0.0, Mode::Step, &logger);
    mb.calculate_values(&mut both, &ctx).unwrap();
    let at_rest = both.tau_robot;
    both.theta_dot = 1.0;
    mb.calculate_values(&mut both, &ctx).unwrap();
    assert_ne!(at_rest, both.tau_robot);
}

#[test]
fn observer_output_is_checked_and_its_limits_named() {
    let logger = Logger::silent("test");
    for (vars, needle) in [
        (
            ControllerVars {
                observer_output: 3,
                ..Default::default()
            },
            "observer_output must be 1 (angle and velocity) or 2 (angle only), got 3",
        ),
        (
            ControllerVars {
                observer_output: 2,
                synthesize_gains: false,
                ..Default::default()
            },
            "not available with synthesize_gains = false",
        ),
        (
            ControllerVars {
                observer_output: 2,
                assistance_mode: 1,
                ..Default::default()
            },
            "not available with assistance_mode = 1",
        ),
        (
            ControllerVars {
                observer_output: 2,
                tau_max: 50.0,
                ..Default::default()
            },
            "not available with the robust design",
        ),
    ] {
        let mut vars = vars;
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let e = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert!(e.message.contains(needle), "{}", e.message);
    }
}

#[test]
fn hooks_compute_outputs_and_step() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        theta: 0.1,
        ..Default::default()
    };
    let mut m = init(&mut vars, &logger);
    let ctx = Context::new(0.0, Mode::Step, &logger);
    m.calculate_values(&mut vars, &ctx).unwrap();
    let mut direct = Controller::new(vars.params()).unwrap();
    assert_eq!(
        vars.tau_robot,
        direct.outputs(0.0, &vars.inputs()).tau_robot
    );
    assert!((vars.theta_d - (1.5 - 1.57)).abs() < 1e-12);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    direct.step(0.0, 1e-3, &vars.inputs()).unwrap();
    let ctx = Context::new(1e-3, Mode::Step, &logger);
    m.calculate_values(&mut vars, &ctx).unwrap();
    let expected = direct.outputs(1e-3, &vars.inputs());
    assert_eq!(vars.theta_hat, expected.theta_hat);
    assert_eq!(vars.tau_human_hat, expected.tau_human_hat);
    assert_ne!(vars.theta_hat, 0.0, "the observer did not move");
}

#[test]
fn a_step_holds_the_outputs_of_the_get_before_it_only_at_the_same_time_and_inputs() {
    // The step reuses the outputs calculated for the master's get before it (the FMU's
    // cache) when time and inputs are those of that get, and computes them otherwise:
    // the controller after each step is the same, bit for bit, as without the cache.
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    let fresh = init(&mut vars, &logger);
    let (mut got, mut plain, mut stale) = (fresh.clone(), fresh.clone(), fresh);
    let (mut vg, mut vp, mut vs) = (vars.clone(), vars.clone(), vars);
    let h = 1e-3;
    for k in 0..300 {
        let t = k as f64 * h;
        let ctx = Context::new(t, Mode::Step, &logger);
        let theta = 0.4 * (3.0 * t).sin();
        for v in [&mut vg, &mut vp, &mut vs] {
            v.theta = theta;
            v.theta_dot = 1.2 * (3.0 * t).cos();
        }
        // A get at these inputs, then the step: the cached outputs are taken.
        got.calculate_values(&mut vg, &ctx).unwrap();
        let cached = got
            .calculated
            .0
            .expect("a get in step mode caches its outputs");
        assert!(
            cached.at(t, &vg.inputs()).is_some(),
            "the step will use them"
        );
        got.do_step(&mut vg, &ctx, h).unwrap();
        assert!(got.calculated.0.is_none(), "the step dropped the cache");
        // No get: the step computes the outputs.
        plain.do_step(&mut vp, &ctx, h).unwrap();
        // A get at other inputs, then these set: the cache is not used (each input in
        // turn: the angle, the velocity, a reference input).
        let these = vs.clone();
        match k % 3 {
            0 => vs.theta += 0.05,
            1 => vs.theta_dot += 0.05,
            _ => vs.theta_d_in += 0.05,
        }
        stale.calculate_values(&mut vs, &ctx).unwrap();
        vs = these;
        assert!(stale.calculated.0.unwrap().at(t, &vs.inputs()).is_none());
        stale.do_step(&mut vs, &ctx, h).unwrap();
        assert_eq!(got.controller, plain.controller, "step {k}");
        assert_eq!(stale.controller, plain.controller, "step {k}");
    }
    // And at another time with the same inputs the cache is not used either.
    let mut later = plain.clone();
    let t = 300.0 * h;
    later
        .calculate_values(&mut vp, &Context::new(t + h, Mode::Step, &logger))
        .unwrap();
    later
        .do_step(&mut vp, &Context::new(t, Mode::Step, &logger), h)
        .unwrap();
    plain
        .do_step(&mut vp, &Context::new(t, Mode::Step, &logger), h)
        .unwrap();
    assert_eq!(later.controller, plain.controller);
    assert_ne!(plain.controller, got.controller, "the observer moved");
}

#[test]
fn bad_parameter_is_refused_at_exit_initialization() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        l: -0.2,
        ..Default::default()
    };
    let mut m = ControllerFmu::new(&vars);
    let ctx = Context::new(0.0, Mode::Initialization, &logger);
    let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
    assert!(err.message.contains("l must be"), "{}", err.message);
}

#[test]
fn saved_state_restores_the_observer_and_parameters() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        theta: 0.3,
        ..Default::default()
    };
    paper_user_gains(&mut vars);
    vars.f1_user_1 = -401.0;
    let mut m = init(&mut vars, &logger);
    assert_eq!(vars.f1_1, -401.0);
    let ctx = Context::new(0.0, Mode::Step, &logger);
    for _ in 0..10 {
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    }
    let mut w = StateWriter::new();
    m.save_state(&mut w);
    let bytes = w.into_bytes();
    let mut restored = ControllerFmu::new(&ControllerVars::default());
    let mut r = StateReader::new(&bytes);
    restored.restore_state(&mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(restored, m);
    // Truncated data is an error, not a panic.
    let mut r = StateReader::new(&bytes[..bytes.len() - 3]);
    assert!(ControllerFmu::new(&vars).restore_state(&mut r).is_err());
}

#[test]
fn declared_input_dependencies_cover_the_observed_ones() {
    // Perturb each input at a communication point and see which outputs move; each
    // move must be declared in ModelStructure (depends_on), and the estimates must
    // not move at all (no direct feedthrough).
    let logger = Logger::silent("test");
    let base = ControllerVars {
        theta: 0.2,
        theta_dot: -0.1,
        reference_from_inputs: true,
        theta_d_in: 0.5,
        ..Default::default()
    };
    let mut vars = base.clone();
    let mut m = init(&mut vars, &logger);
    let ctx = Context::new(0.0, Mode::Step, &logger);
    let outputs = |v: &mut ControllerVars, m: &mut ControllerFmu| {
        m.calculate_values(v, &ctx).unwrap();
        [
            ("tau_robot", v.tau_robot),
            ("tau_human_hat", v.tau_human_hat),
            ("theta_d", v.theta_d),
            ("theta_hat", v.theta_hat),
            ("theta_dot_hat", v.theta_dot_hat),
        ]
    };
    let reference = outputs(&mut vars, &mut m);
    let table = ControllerVars::table();
    for input in table
        .variables()
        .iter()
        .filter(|v| v.causality == fmi2_slave::Causality::Input)
    {
        let mut v = base.clone();
        let old = match input.get(&v) {
            fmi2_slave::Value::Real(x) => x,
            other => panic!("{other:?}"),
        };
        assert!(input.set(&mut v, fmi2_slave::Value::Real(old + 0.01)));
        for ((name, before), (_, after)) in reference.iter().zip(outputs(&mut v, &mut m)) {
            if after != *before {
                let output = table.by_name(name).unwrap();
                assert!(
                    output.depends_on_variable(input) == Some(true),
                    "{name} depends on {} but does not declare it",
                    input.name
                );
            }
        }
    }
}

#[test]
fn assist_as_needed_synthesizes_over_the_levels_and_its_state_round_trips() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        assistance_mode: 1,
        theta: 0.5,
        ..Default::default()
    };
    let mut m = init(&mut vars, &logger);
    assert!(vars.controller_decay_certified >= 30.0 * 0.999);
    assert_ne!(
        vars.f_lambda_min,
        [[vars.f0_1, vars.f0_2], [vars.f1_1, vars.f1_2]]
    );
    assert!(
        vars.max_certified_step > 1e-3,
        "{}",
        vars.max_certified_step
    );
    // Run past the first cycle (2 pi s at reference_omega = 1): the level adapts.
    let ctx = Context::new(0.0, Mode::Step, &logger);
    let h = 1e-2;
    for k in 0..700 {
        let ctx = Context::new(k as f64 * h, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        vars.theta = vars.theta_d - 0.3; // outside the band
        m.do_step(&mut vars, &ctx, h).unwrap();
    }
    m.calculate_values(&mut vars, &Context::new(7.0, Mode::Step, &logger))
        .unwrap();
    assert_eq!(
        vars.assistance_level, 1.0,
        "error outside the band: full help"
    );
    assert!(vars.band_time_fraction == 0.0 && vars.cycle_tracking_rms > 0.29);
    let mut w = StateWriter::new();
    m.save_state(&mut w);
    let bytes = w.into_bytes();
    let mut restored = ControllerFmu::new(&ControllerVars::default());
    let mut r = StateReader::new(&bytes);
    restored.restore_state(&mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(restored, m);
    let _ = ctx;
    // A level, or a scale, of 2 is refused naming the entry.
    let assist = m.controller.as_ref().unwrap().assist_state().unwrap();
    let at = bytes
        .windows(8)
        .rposition(|b| b == assist.lambda.to_le_bytes())
        .unwrap();
    let mut bad = bytes.clone();
    bad[at..at + 8].copy_from_slice(&2.0f64.to_le_bytes());
    let e = ControllerFmu::new(&vars)
        .restore_state(&mut StateReader::new(&bad))
        .unwrap_err();
    assert!(
        e.0.contains("assist ") && e.0.contains("outside its range"),
        "{}",
        e.0
    );
}

#[test]
fn bad_assistance_switches_are_refused_by_name() {
    let logger = Logger::silent("test");
    for (vars, name) in [
        (
            ControllerVars {
                assistance_mode: 2,
                ..Default::default()
            },
            "assistance_mode",
        ),
        (
            ControllerVars {
                assistance_mode: 1,
                assistance_source: 5,
                ..Default::default()
            },
            "assistance_source",
        ),
        (
            ControllerVars {
                assistance_mode: 1,
                lambda_min: 0.0,
                ..Default::default()
            },
            "lambda_min",
        ),
    ] {
        let mut vars = vars;
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert!(err.message.contains(name), "{}", err.message);
    }
}

#[test]
fn mode_zero_is_the_papers_law_bit_for_bit() {
    // The same default variables with and without the mode set explicitly to 0 give
    // the same torque as the law computed directly.
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        theta: 0.3,
        theta_dot: 0.1,
        ..Default::default()
    };
    let mut m = init(&mut vars, &logger);
    let ctx = Context::new(0.25, Mode::Step, &logger);
    m.calculate_values(&mut vars, &ctx).unwrap();
    let p = vars.params();
    assert!(p.assist.is_none());
    let law = crate::law::ControlLaw {
        model: p.model,
        bounds: p.bounds,
        f: p.gains.f,
    };
    let direct = law.torque(&p.reference.at(0.25), 0.3, 0.1, 0.0);
    assert_eq!(vars.tau_robot.to_bits(), direct.tau_robot.to_bits());
    assert_eq!(vars.assistance_level, 1.0);
}

fn plus_minus_30_percent(v: &mut ControllerVars) {
    let r = elbow_lmi::robust::ParameterRanges::around(v.m, v.l, 0.3);
    (v.m_min, v.m_max, v.l_min, v.l_max) = (r.m_min, r.m_max, r.l_min, r.l_max);
}

#[test]
fn default_ranges_are_the_nominal_design_to_the_bit() {
    let logger = Logger::silent("test");
    let nominal = DesignRequest::synthesize(&ControllerVars::default().design_request())
        .unwrap()
        .gains;
    let bits = |g: &Gains| {
        let mut b: Vec<u64> = g.f.iter().flatten().map(|x| x.to_bits()).collect();
        b.extend(g.l.iter().flat_map(|l| l.iter().map(|x| x.to_bits())));
        b
    };
    // the defaults (0: the point value) and the point values written out
    let mut explicit = ControllerVars::default();
    (explicit.m_min, explicit.m_max) = (explicit.m, explicit.m);
    (explicit.l_min, explicit.l_max) = (explicit.l, explicit.l);
    for mut vars in [ControllerVars::default(), explicit] {
        assert!(!vars.is_robust());
        let mut m = init(&mut vars, &logger);
        assert_eq!(bits(&vars.gains_in_use()), bits(&nominal));
        assert_eq!(vars.gamma_certified, 0.0);
        // every output of a closed loop equals the nominal controller's, to the bit
        let mut direct = Controller::new(ControllerParams {
            gains: nominal,
            ..vars.params()
        })
        .unwrap();
        let (mut th, mut w) = (0.1_f64, 0.0_f64);
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            let ctx = Context::new(t, Mode::Step, &logger);
            (vars.theta, vars.theta_dot) = (th, w);
            m.calculate_values(&mut vars, &ctx).unwrap();
            let d = direct.outputs(t, &vars.inputs());
            for (a, b) in [
                (vars.tau_robot, d.tau_robot),
                (vars.tau_human_hat, d.tau_human_hat),
                (vars.theta_hat, d.theta_hat),
                (vars.theta_dot_hat, d.theta_dot_hat),
                (vars.theta_d, d.theta_d),
            ] {
                assert_eq!(a.to_bits(), b.to_bits(), "t = {t}");
            }
            let acc = (vars.tau_robot + 1.0 - 2.727 * th.sin()) / 0.0706;
            m.do_step(&mut vars, &ctx, 1e-3).unwrap();
            direct.step(t, 1e-3, &vars.inputs()).unwrap();
            (th, w) = (th + 1e-3 * w, w + 1e-3 * acc);
        }
    }
    // the robust path with point ranges is another design: the test can tell them apart
    let mut bounded = ControllerVars {
        hinf_gamma: 1e-3,
        ..Default::default()
    };
    assert!(bounded.is_robust());
    init(&mut bounded, &logger);
    assert_ne!(bits(&bounded.gains_in_use()), bits(&nominal));
    assert!(bounded.gamma_certified > 0.0 && bounded.gamma_certified <= 1e-3 * (1.0 + 1e-6));
}

#[test]
fn a_plus_minus_30_percent_design_certifies_over_the_range() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    plus_minus_30_percent(&mut vars);
    let nominal = vars.design_request().synthesize().unwrap().gains;
    init(&mut vars, &logger);
    let robust = vars.gains_in_use();
    assert_ne!(robust.f, nominal.f);
    assert_eq!(robust.l, nominal.l, "the observer is the nominal one");
    assert!(vars.controller_decay_certified >= 30.0 * (1.0 - 1e-6));
    // lmi's checker, with its own Lyapunov matrices, over the 4 corners x 3 pairs
    let model =
        elbow_lmi::robust::elbow_model(&vars.design_request().elbow(), &vars.ranges()).unwrap();
    assert_eq!(model.vertices.len(), 4);
    let f = |g: &Gains| -> Vec<nalgebra::DMatrix<f64>> {
        g.f.iter()
            .map(|r| nalgebra::DMatrix::from_row_slice(1, 2, r))
            .collect()
    };
    let cert = lmi::robust::certify_robust(&model, &f(&robust), None);
    let decay = cert.decay.unwrap().decay;
    assert!(decay >= 30.0 * 0.999, "{decay}");
    let (gamma, _) = cert.gamma.unwrap();
    assert!(vars.gamma_certified > 0.0);
    assert!(
        gamma <= vars.gamma_certified * (1.0 + 1e-6),
        "checker {gamma} vs design {}",
        vars.gamma_certified
    );
    // the nominal gains do not certify 30 1/s over the same range
    let nominal_decay = lmi::robust::certify_robust(&model, &f(&nominal), None)
        .decay
        .unwrap()
        .decay;
    eprintln!(
        "+-30 %: decay certified over the range: robust {decay:.3} 1/s, nominal \
         {nominal_decay:.3} 1/s; L2 gain robust {:.4e} (checker {gamma:.4e}); F \
         robust {:?}, nominal {:?}",
        vars.gamma_certified, robust.f, nominal.f
    );
    assert!(nominal_decay < 30.0 * 0.99, "{nominal_decay}");
}

#[test]
fn a_coupled_observer_makes_the_loop_decay_at_every_corner_and_needs_the_ranges() {
    let logger = Logger::silent("test");
    let mut robust = ControllerVars::default();
    plus_minus_30_percent(&mut robust);
    init(&mut robust, &logger);
    let mut vars = ControllerVars {
        coupled_observer_decay: 10.0,
        ..Default::default()
    };
    plus_minus_30_percent(&mut vars);
    init(&mut vars, &logger);
    let coupled = vars.gains_in_use();
    // the same robust controller, other observer gains
    assert_eq!(coupled.f, robust.gains_in_use().f);
    assert_ne!(coupled.l, robust.gains_in_use().l);
    assert!(vars.observer_decay_certified >= 10.0 * (1.0 - 1e-6));
    // lmi's checker, with a full Lyapunov matrix of its own, over the 4 corners x 3
    // pairs of the loop; the nominal observer's gains on the same loop certify less
    let f: Vec<nalgebra::DMatrix<f64>> = coupled
        .f
        .iter()
        .map(|r| nalgebra::DMatrix::from_row_slice(1, 2, r))
        .collect();
    let l = |g: &Gains| -> Vec<nalgebra::DMatrix<f64>> {
        g.l.iter()
            .map(|m| nalgebra::DMatrix::from_fn(5, 2, |i, j| m[(i, j)]))
            .collect()
    };
    let model = elbow_lmi::coupled::coupled_loop(
        &vars.design_request().elbow(),
        &vars.ranges(),
        &f,
        elbow_lmi::elbow::ObserverOutput::AngleAndVelocity,
    )
    .unwrap();
    let cert = lmi::coupled::certify_coupled(&model, &l(&coupled)).unwrap();
    assert!(cert.decay >= 10.0 * 0.999, "{cert:?}");
    match lmi::coupled::certify_coupled(&model, &l(&robust.gains_in_use())) {
        Ok(c) => assert!(c.decay < 10.0, "{c:?}"),
        Err(lmi::error::LmiError::Infeasible { .. }) => {}
        Err(e) => panic!("the nominal observer's loop could not be checked: {e}"),
    }
    // without ranges there is nothing to couple over: refused, naming the parameter
    let mut point = ControllerVars {
        coupled_observer_decay: 10.0,
        ..Default::default()
    };
    let mut m = ControllerFmu::new(&point);
    let ctx = Context::new(0.0, Mode::Initialization, &logger);
    let e = m.exit_initialization(&mut point, &ctx).unwrap_err();
    assert!(
        e.message.contains("coupled_observer_decay = 10") && e.message.contains("m_min"),
        "{}",
        e.message
    );
    // a rate the loop cannot reach is refused with the one it can
    let mut fast = ControllerVars {
        coupled_observer_decay: 1000.0,
        ..Default::default()
    };
    plus_minus_30_percent(&mut fast);
    let mut m = ControllerFmu::new(&fast);
    let e = m.exit_initialization(&mut fast, &ctx).unwrap_err();
    assert!(
        e.message.contains("coupled_observer_decay = 1000")
            && e.message.contains("largest feasible decay rate"),
        "{}",
        e.message
    );
}

#[test]
fn tau_max_bounds_the_design_saturates_and_warns_once() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars {
        tau_max: 60.0,
        ..Default::default()
    };
    plus_minus_30_percent(&mut vars);
    let request = vars.robust_request().unwrap();
    let ff = crate::design::feedforward_peak(&vars.params().model, &vars.params().reference);
    assert_eq!(request.feedback_max, Some(60.0 - ff));
    let direct = vars.design_request().synthesize_robust(&request).unwrap();
    eprintln!(
        "tau_max 60 N.m, +-30 %: feedback bound {:.4} N.m, min gamma {:.4e}, box scale \
         {:.4}, decay {:.3} 1/s, F {:?}, synthesis {:.1} ms",
        request.feedback_max.unwrap(),
        direct.gamma.unwrap(),
        direct.region.as_ref().unwrap().box_scale,
        direct.controller_decay,
        direct.gains.f,
        direct.elapsed.as_secs_f64() * 1e3
    );
    let mut m = init(&mut vars, &logger);
    assert_eq!(vars.gains_in_use(), direct.gains);
    let region = direct.region.clone().unwrap();
    assert!(region.box_scale >= 1.0 - 1e-6, "{region:?}");
    // lmi's checker confirms the region for these gains
    let model =
        elbow_lmi::robust::elbow_model(&vars.design_request().elbow(), &vars.ranges()).unwrap();
    let f: Vec<_> = vars
        .gains_in_use()
        .f
        .iter()
        .map(|r| nalgebra::DMatrix::from_row_slice(1, 2, r))
        .collect();
    let checked = lmi::robust::certify_region(&model, &f, &request.input_bound().unwrap()).unwrap();
    assert!(checked.box_scale >= 1.0 - 1e-6, "{checked:?}");
    // the minimised gamma (hinf_gamma = 0 with an input bound)
    assert!(vars.gamma_certified > 0.0);
    // a large error: the law asks for more than tau_max, the torque is held at it
    let ctx = Context::new(0.0, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(!m.saturation_warned);
    vars.theta = 1.0;
    let ctx = Context::new(1e-3, Mode::Step, &logger);
    m.calculate_values(&mut vars, &ctx).unwrap();
    assert_eq!(vars.tau_robot.abs(), 60.0);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(m.saturation_warned);
    // the flag travels with the FMU state
    let mut w = StateWriter::new();
    m.save_state(&mut w);
    let bytes = w.into_bytes();
    let mut restored = ControllerFmu::new(&ControllerVars::default());
    restored
        .restore_state(&mut StateReader::new(&bytes))
        .unwrap();
    assert_eq!(restored, m);
    assert_eq!(restored.controller.unwrap().params().tau_max, 60.0);
}

#[test]
fn infeasible_robust_requests_fail_naming_what_cannot_be_met() {
    let logger = Logger::silent("test");
    let fail = |vars: ControllerVars| {
        let mut vars = vars;
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert_eq!(err.severity, fmi2_slave::Severity::Error);
        assert!(m.controller.is_none());
        eprintln!("{}", err.message);
        err.message
    };
    // tau_max below the feedforward's peak: nothing left to the feedback
    let e = fail(ControllerVars {
        tau_max: 1.0,
        ..Default::default()
    });
    assert!(e.contains("tau_max = 1 N.m leaves nothing"), "{e}");
    // a box of initial errors too large for tau_max: the bound it needs
    let mut v = ControllerVars {
        tau_max: 20.0,
        initial_error_max: 0.5,
        initial_error_rate_max: 5.0,
        ..Default::default()
    };
    plus_minus_30_percent(&mut v);
    let e = fail(v);
    assert!(e.contains("infeasible") && e.contains("tau_max"), "{e}");
    assert!(e.contains("needs a feedback bound of about"), "{e}");
    // a gamma bound below the smallest certifiable one under the input bound
    let mut v = ControllerVars {
        tau_max: 60.0,
        hinf_gamma: 1e-6,
        ..Default::default()
    };
    plus_minus_30_percent(&mut v);
    let e = fail(v);
    assert!(e.contains("hinf_gamma = 0.000001"), "{e}");
    assert!(e.contains("smallest certifiable L2 gain"), "{e}");
    // bad parameters and combinations, by name
    for (v, name) in [
        (
            ControllerVars {
                m_min: 2.0,
                ..Default::default()
            },
            "[m_min, m_max]",
        ),
        (
            ControllerVars {
                l_max: -0.3,
                ..Default::default()
            },
            "l_max must be",
        ),
        (
            ControllerVars {
                tau_max: 50.0,
                reference_from_inputs: true,
                ..Default::default()
            },
            "feedforward_reserve",
        ),
        (
            ControllerVars {
                hinf_gamma: 1e-2,
                assistance_mode: 1,
                ..Default::default()
            },
            "assistance_mode = 1",
        ),
        (
            ControllerVars {
                tau_max: f64::NAN,
                ..Default::default()
            },
            "tau_max must be",
        ),
    ] {
        let e = fail(v);
        assert!(e.contains(name), "{name}: {e}");
    }
}

#[test]
fn out_of_sector_premise_is_warned_once() {
    let logger = Logger::silent("test");
    let mut vars = ControllerVars::default();
    let mut m = init(&mut vars, &logger);
    let ctx = Context::new(0.0, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(!m.premise_warned);
    // sin(x)/x = -0.21723 at x = 4.4934, below z_min = -0.217.
    vars.theta = 4.4934;
    let ctx = Context::new(1e-3, Mode::Step, &logger);
    m.do_step(&mut vars, &ctx, 1e-3).unwrap();
    assert!(m.premise_warned);
}

#[test]
fn a_second_instance_with_the_same_design_parameters_reuses_the_design() {
    let logger = Logger::silent("test");
    // Parameters no other test uses, so that no other design is in play.
    let vars = ControllerVars {
        m: 1.234_567,
        observer_decay_rate: 17.0,
        ..Default::default()
    };
    let ctx = Context::new(0.0, Mode::Initialization, &logger);
    let (mut a, mut va) = (ControllerFmu::new(&vars), vars.clone());
    a.calculate_values(&mut va, &ctx).unwrap();
    let (mut b, mut vb) = (ControllerFmu::new(&vars), vars.clone());
    b.calculate_values(&mut vb, &ctx).unwrap();
    assert!(!a.reused && b.reused);
    // Bit for bit, its elapsed time included: the same design.
    assert_eq!(a.pending, b.pending);
    assert_eq!(va.gains_in_use(), vb.gains_in_use());
    assert_eq!(
        vb.gains_in_use(),
        vars.design_request().synthesize().unwrap().gains
    );
    // Another design parameter is another design.
    let mut vc = ControllerVars {
        observer_decay_rate: 18.0,
        ..vars.clone()
    };
    let mut c = ControllerFmu::new(&vc);
    c.calculate_values(&mut vc, &ctx).unwrap();
    assert!(!c.reused);
    assert_ne!(vc.gains_in_use(), vb.gains_in_use());
}
