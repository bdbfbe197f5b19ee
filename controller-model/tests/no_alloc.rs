//! The step loop of the controller allocates nothing: fixed-size nalgebra throughout.
//! Checked with a counting global allocator (this test binary only).

use controller_model::{ControllerFmu, ControllerVars};
use fmi2_slave::{Context, Logger, Mode, Model};

#[global_allocator]
static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;

#[test]
fn calculate_values_and_do_step_do_not_allocate() {
    let logger = Logger::silent("no_alloc");
    let mut vars = ControllerVars::default();
    let mut model = ControllerFmu::new(&vars);
    model
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    let h = 1e-3;
    let mut sum = 0.0;
    let allocations = testkit::alloc::on_this_thread(|| {
        for k in 0..2000 {
            let t = k as f64 * h;
            let ctx = Context::new(t, Mode::Step, &logger);
            // A moving measured elbow, well inside the premise sector.
            vars.theta = 0.5 * (t * 1.3).sin();
            vars.theta_dot = 0.65 * (t * 1.3).cos();
            model.calculate_values(&mut vars, &ctx).unwrap();
            sum += vars.tau_robot;
            model.do_step(&mut vars, &ctx, h).unwrap();
        }
    });
    assert!(sum.is_finite());
    assert_eq!(allocations, 0, "{allocations} allocations in 2000 steps");
}
