use super::*;
use crate::muscle_plant::MUSCLES;
use fmi2_slave::{Logger, Variables};

fn point_mass() -> ArmVars {
    ArmVars {
        model: MODEL_POINT_MASS,
        ..Default::default()
    }
}

fn initialized(vars: &mut ArmVars, logger: &Logger) -> ArmFmu {
    let mut m = ArmFmu::new(vars);
    m.exit_initialization(vars, &Context::new(0.0, Mode::Initialization, logger))
        .unwrap();
    m
}

#[test]
fn table_obeys_the_standard() {
    let table = ArmVars::table();
    assert_eq!(table.check(), Ok(()));
    assert_eq!(table.by_vr(31).unwrap().name, "human_amplitude[2]");
    assert!(table.by_name("tau_robot").is_some());
    for m in MUSCLES {
        for q in [
            "excitation",
            "activation",
            "fiber_length",
            "tendon_force",
            "moment_arm",
        ] {
            assert!(table.by_name(&format!("{q}.{m}")).is_some(), "{q}.{m}");
        }
    }
    assert_eq!(ArmVars::default().model, MODEL_ARM26);
}

#[test]
fn every_output_an_input_moves_at_initialization_declares_it() {
    // The per-muscle declarations (`depends_on: [excitation[i]]`) are checked here
    // against the model: moving one muscle's excitation before initialization may
    // only move outputs that declare that excitation (or all of them).
    let logger = Logger::silent("test");
    let table = ArmVars::table();
    let real = |v: &fmi2_slave::Variable<ArmVars>, vars: &ArmVars| match v.get(vars) {
        fmi2_slave::Value::Real(x) => x,
        other => panic!("{other:?}"),
    };
    let outputs: Vec<_> = table
        .variables()
        .iter()
        .filter(|v| v.causality == fmi2_slave::Causality::Output)
        .filter(|v| v.var_type == fmi2_slave::VarType::Real)
        .collect();
    let mut base = ArmVars::default();
    initialized(&mut base, &logger);
    let mut moved = 0;
    for input in table
        .variables()
        .iter()
        .filter(|v| v.causality == fmi2_slave::Causality::Input)
    {
        let mut vars = ArmVars::default();
        let old = real(input, &vars);
        assert!(input.set(&mut vars, fmi2_slave::Value::Real(old + 0.05)));
        initialized(&mut vars, &logger);
        for out in &outputs {
            if real(out, &vars) != real(out, &base) {
                moved += 1;
                assert_ne!(
                    out.depends_on_variable(input),
                    Some(false),
                    "{} moves with {} but does not declare it",
                    out.name,
                    input.name
                );
            }
        }
    }
    // The check saw dependencies at all (each excitation moves its own activation).
    assert!(moved >= MUSCLES.len(), "{moved}");
    // And one muscle's output does not declare another muscle's input.
    let activation = table.by_name("activation.TRIlong").unwrap();
    assert_eq!(
        activation.depends_on_variable(table.by_name("excitation.TRIlong").unwrap()),
        Some(true)
    );
    assert_eq!(
        activation.depends_on_variable(table.by_name("excitation.BRA").unwrap()),
        Some(false)
    );
}

#[test]
fn start_values_give_the_issue_profile() {
    let p = ArmVars::default().point_mass_params();
    for t in [0.0_f64, 1.3, 7.0] {
        let expected = 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
        assert!((p.human.at(t) - expected).abs() < 1e-15);
    }
    assert_eq!((p.inertia, p.gravity_torque), (0.0705, 2.727));
    assert_eq!(ArmVars::default().excitation, DEFAULT_EXCITATION);
}

#[test]
fn hooks_step_the_plant_and_report_human_torque_at_the_current_time() {
    let logger = Logger::silent("test");
    let mut vars = ArmVars {
        theta_start: 0.4,
        ..point_mass()
    };
    let mut m = initialized(&mut vars, &logger);
    vars.tau_robot = 1.0;
    m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.01)
        .unwrap();
    m.calculate_values(&mut vars, &Context::new(0.01, Mode::Step, &logger))
        .unwrap();
    let mut direct = PointMassArm::new(vars.point_mass_params()).unwrap();
    direct.step(0.0, 0.01, 1.0);
    assert_eq!([vars.theta, vars.theta_dot], direct.state());
    assert_eq!(vars.tau_human, direct.tau_human(0.01));
    assert_ne!(vars.theta, 0.4);
    assert_eq!(vars.tendon_force[3], 0.0);
}

#[test]
fn arm26_hooks_match_the_physics_stepped_directly() {
    // The default: the path table (the same model as the FMU's, shared).
    assert_eq!(ArmVars::default().path_geometry, PATHS_TABLE);
    hooks_match_the_physics(PATHS_TABLE);
    hooks_match_the_physics(PATHS_EXACT);
}

/// The arm FMU with `path_geometry = paths` steps as arm26 on the same paths does.
fn hooks_match_the_physics(paths: i32) {
    let logger = Logger::silent("test");
    let mut vars = ArmVars {
        theta_start: 1.2,
        theta_dot_start: 0.3,
        path_geometry: paths,
        ..Default::default()
    };
    vars.excitation = [0.02, 0.03, 0.04, 0.2, 0.25, 0.3];
    // In initialization mode the outputs are those of the equilibrated start state.
    let mut m = ArmFmu::new(&vars);
    m.calculate_values(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    let model = muscle_plant::build_model()
        .unwrap()
        .with_path_table((paths == PATHS_TABLE).then(|| muscle_plant::path_table().unwrap()));
    let mut s = model
        .equilibrate(1.2, 0.3, &[0.02, 0.03, 0.04, 0.2, 0.25, 0.3])
        .unwrap();
    let o = model.outputs(&s, &vars.arm26_inputs());
    assert_eq!((vars.theta, vars.theta_dot), (1.2, 0.3));
    assert_eq!(vars.tau_human, o.tau_human);
    assert_eq!(vars.fiber_length[5], o.fiber_length[5]);
    assert_eq!(vars.activation[2], 0.04);
    m.exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    let h = 2e-3;
    for k in 0..100 {
        let t = k as f64 * h;
        vars.tau_robot = (3.0 * t).sin();
        let ctx = Context::new(t, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, h).unwrap();
        let mut u = vars.arm26_inputs();
        u.excitation = [0.02, 0.03, 0.04, 0.2, 0.25, 0.3];
        s.time = t;
        model.advance(&mut s, h, &u).unwrap();
    }
    m.calculate_values(&mut vars, &Context::new(0.2, Mode::Step, &logger))
        .unwrap();
    let o = model.outputs(&s, &vars.arm26_inputs());
    assert_eq!((vars.theta, vars.theta_dot), (s.theta, s.theta_dot));
    assert_eq!(vars.tau_human, o.tau_human);
    let names_ok = o.tendon_force[3] == vars.tendon_force[3]
        && o.moment_arm[0] == vars.moment_arm[0]
        && o.activation[4] == vars.activation[4];
    assert!(names_ok, "per-muscle outputs go to their own variables");
    assert!(
        (vars.tau_human
            - o.moment_arm
                .iter()
                .zip(o.tendon_force)
                .map(|(r, f)| r * f)
                .sum::<f64>())
        .abs()
            < 1e-12
    );
    assert!((vars.theta - 1.2).abs() > 1e-3, "the arm moved");
}

#[test]
fn saved_state_round_trips_and_truncation_is_an_error() {
    let logger = Logger::silent("test");
    let subject = ArmVars {
        strength: [1.0, 1.0, 1.0, 0.7, 1.0, 1.0],
        hand_load_mass: 1.0,
        ..Default::default()
    };
    for base in [point_mass(), ArmVars::default(), subject] {
        let mut vars = ArmVars {
            inertia: 0.05,
            theta_start: 0.7,
            ..base
        };
        let mut m = initialized(&mut vars, &logger);
        m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.1)
            .unwrap();
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut back = ArmFmu::new(&ArmVars::default());
        let mut r = StateReader::new(&bytes);
        back.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        // Both continue identically.
        let (mut v1, mut v2) = (vars.clone(), vars.clone());
        for k in 1..20 {
            let ctx = Context::new(0.1 + (k - 1) as f64 * 0.01, Mode::Step, &logger);
            m.do_step(&mut v1, &ctx, 0.01).unwrap();
            back.do_step(&mut v2, &ctx, 0.01).unwrap();
            let c = Context::new(0.1 + k as f64 * 0.01, Mode::Step, &logger);
            m.calculate_values(&mut v1, &c).unwrap();
            back.calculate_values(&mut v2, &c).unwrap();
            assert_eq!(v1, v2, "model {}", vars.model);
        }
        let mut r = StateReader::new(&bytes[..bytes.len() - 1]);
        assert!(ArmFmu::new(&vars).restore_state(&mut r).is_err());
    }
}

#[test]
fn bad_parameter_is_refused() {
    let logger = Logger::silent("test");
    let mut vars = ArmVars {
        inertia: -1.0,
        ..point_mass()
    };
    let err = ArmFmu::new(&vars)
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap_err();
    assert!(err.message.contains("inertia"), "{}", err.message);
    let mut vars = ArmVars {
        model: 7,
        ..Default::default()
    };
    let err = ArmFmu::new(&vars)
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap_err();
    assert!(err.message.contains("model = 7"), "{}", err.message);
    let mut vars = ArmVars {
        excitation: [0.05, 0.05, 0.05, 0.05, 0.05, -0.1],
        ..Default::default()
    };
    let err = ArmFmu::new(&vars)
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap_err();
    assert!(err.message.contains("excitation.BRA"), "{}", err.message);
}

#[test]
fn excitation_out_of_range_in_a_step_is_an_error() {
    let logger = Logger::silent("test");
    let mut vars = ArmVars::default();
    let mut m = initialized(&mut vars, &logger);
    vars.excitation[3] = 1.01;
    let err = m
        .do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 1e-3)
        .unwrap_err();
    assert_eq!(err.severity, fmi2_slave::Severity::Error);
    assert!(
        err.message.contains("excitation.BIClong = 1.01"),
        "{}",
        err.message
    );
}

#[test]
fn leaving_the_nominal_range_is_flagged_once_per_excursion() {
    let logger = Logger::silent("test");
    // Released below 0 with the muscles relaxed: theta < 0 from the start.
    let mut vars = ArmVars {
        theta_start: -0.05,
        ..Default::default()
    };
    let mut m = initialized(&mut vars, &logger);
    assert!(m.out_of_range);
    // Pushed back into range by the robot, then out again past full flexion.
    let mut entered = 0;
    let mut was = m.out_of_range;
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        vars.tau_robot = if t < 1.0 { 3.0 } else { 8.0 };
        m.do_step(&mut vars, &Context::new(t, Mode::Step, &logger), 1e-3)
            .unwrap();
        if m.out_of_range && !was {
            entered += 1;
        }
        was = m.out_of_range;
    }
    assert!(entered >= 1, "theta {}", m.arm26_state().unwrap().theta);
    assert!(m.arm26_state().unwrap().theta > 2.269);
}

#[test]
fn an_unknown_path_geometry_is_refused_by_name() {
    let logger = Logger::silent("test");
    let mut vars = ArmVars {
        path_geometry: 3,
        ..Default::default()
    };
    let mut m = ArmFmu::new(&vars);
    let e = m
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap_err();
    assert!(e.message.contains("path_geometry = 3"), "{}", e.message);
}
