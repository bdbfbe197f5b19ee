//! The arm's step loop allocates nothing, for both plants. Checked with a counting global
//! allocator (this test binary only) that counts the test's own thread (the harness's
//! threads allocate too), with a self-check that it does count.

use arm_model::{ArmFmu, ArmVars, MODEL_POINT_MASS};
use fmi2_slave::sys::{fmi2Status, fmi2Type};
use fmi2_slave::{Context, Instance, Logger, Mode, Model, Variables};

#[global_allocator]
static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;

/// Initializes, then counts the allocations of 2000 steps of 1 ms (calculate_values and
/// do_step each step); returns them with the range of theta seen.
fn step_loop(mut vars: ArmVars, excite: bool) -> (usize, f64, f64) {
    let logger = Logger::silent("no_alloc");
    let mut model = ArmFmu::new(&vars);
    model
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    let h = 1e-3;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let n = testkit::alloc::on_this_thread(|| {
        for k in 0..2000 {
            let t = k as f64 * h;
            let ctx = Context::new(t, Mode::Step, &logger);
            model.calculate_values(&mut vars, &ctx).unwrap();
            // A PD robot torque about a slow swing keeps the elbow moving within range.
            let theta_d = 1.0 + 0.4 * (2.0 * t).sin();
            vars.tau_robot = 30.0 * (theta_d - vars.theta) - 3.0 * vars.theta_dot;
            if excite {
                let u = 0.1 + 0.1 * (t * 2.0).sin();
                vars.excitation = [u, u, u, 0.2 - u, 0.2 - u, 0.2 - u];
            }
            model.do_step(&mut vars, &ctx, h).unwrap();
            lo = lo.min(vars.theta);
            hi = hi.max(vars.theta);
        }
    });
    assert!(vars.theta.is_finite());
    (n, lo, hi)
}

#[test]
fn the_counter_counts() {
    assert!(testkit::alloc::on_this_thread(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);
}

#[test]
fn calculate_values_and_do_step_do_not_allocate() {
    let point_mass = ArmVars {
        model: MODEL_POINT_MASS,
        theta_start: 1.0,
        ..Default::default()
    };
    let (n, lo, hi) = step_loop(point_mass, false);
    assert_eq!(n, 0, "point mass: {n} allocations in 2000 steps");
    assert!(hi - lo > 0.01, "the point mass moved");
    // arm26, excitations changing every step, the elbow inside its nominal range
    // (leaving it logs a warning, whose message is formatted once per excursion).
    let arm26 = ArmVars {
        theta_start: 1.0,
        ..Default::default()
    };
    let (n, lo, hi) = step_loop(arm26, true);
    assert_eq!(
        n, 0,
        "arm26: {n} allocations in 2000 steps, theta in [{lo}, {hi}]"
    );
    assert!(
        hi - lo > 0.01 && lo > 0.0 && hi < 2.269,
        "theta in [{lo}, {hi}]"
    );
}

/// Through the FMI layer too: per step, fmi2SetReal of the seven inputs, fmi2DoStep and
/// fmi2GetReal of three outputs, as a master does them, allocate nothing (the layer
/// checks and dispatches value references without collecting them).
#[test]
fn fmi_set_step_get_do_not_allocate() {
    let vr = |name: &str| ArmVars::table().by_name(name).unwrap().vr;
    let mut i = Instance::<ArmFmu>::new(
        "arm",
        fmi2Type::CoSimulation,
        &fmi2_slave::guid::<ArmFmu>(),
        Logger::silent("arm"),
    )
    .unwrap();
    assert_eq!(i.set_real(&[vr("theta_start")], &[1.0]), fmi2Status::OK);
    assert_eq!(i.setup_experiment(None, 0.0, None), fmi2Status::OK);
    assert_eq!(i.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(i.exit_initialization_mode(), fmi2Status::OK);
    let inputs = [
        vr("tau_robot"),
        vr("excitation.TRIlong"),
        vr("excitation.TRIlat"),
        vr("excitation.TRImed"),
        vr("excitation.BIClong"),
        vr("excitation.BICshort"),
        vr("excitation.BRA"),
    ];
    let outputs = [vr("theta"), vr("theta_dot"), vr("tau_human")];
    let mut out = [0.0; 3];
    assert_eq!(i.get_real(&outputs, &mut out), fmi2Status::OK);
    let h = 1e-3;
    let mut status = Vec::with_capacity(3 * 2000);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let n = testkit::alloc::on_this_thread(|| {
        for k in 0..2000 {
            let t = k as f64 * h;
            let theta_d = 1.0 + 0.4 * (2.0 * t).sin();
            let tau = 30.0 * (theta_d - out[0]) - 3.0 * out[1];
            let u = 0.1 + 0.1 * (t * 2.0).sin();
            status.push(i.set_real(&inputs, &[tau, u, u, u, 0.2 - u, 0.2 - u, 0.2 - u]));
            status.push(i.do_step(t, h));
            status.push(i.get_real(&outputs, &mut out));
            lo = lo.min(out[0]);
            hi = hi.max(out[0]);
        }
    });
    assert!(status.iter().all(|&s| s == fmi2Status::OK), "a call failed");
    assert!(
        hi - lo > 0.01 && lo > 0.0 && hi < 2.269,
        "theta in [{lo}, {hi}]"
    );
    assert_eq!(n, 0, "{n} allocations in 2000 set/step/get rounds");
}
