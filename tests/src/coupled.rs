//! A minimal fixed-step master coupling the two FMU binaries (controller and arm) the way
//! the paper's experiment does, used by the thread and roll-back tests and the valgrind
//! harness. Not the orchestrator: just enough loop to drive the C ABI realistically.

use fmi2_slave::Variables;
use fmi2_sys::fmi2Status;

use crate::slave::Slave;

/// Value references of the coupled signals, taken from the model tables by name.
#[derive(Clone, Copy, Debug)]
pub struct Wiring {
    /// Controller input `theta`.
    pub ctrl_theta: u32,
    /// Controller input `theta_dot`.
    pub ctrl_theta_dot: u32,
    /// Controller output `tau_robot`.
    pub ctrl_tau: u32,
    /// Controller output `tau_human_hat`.
    pub ctrl_tau_hat: u32,
    /// Arm input `tau_robot`.
    pub arm_tau: u32,
    /// Arm output `theta`.
    pub arm_theta: u32,
    /// Arm output `theta_dot`.
    pub arm_theta_dot: u32,
    /// Arm parameter `theta_start`.
    pub arm_theta_start: u32,
}

fn vr<V: Variables>(name: &str) -> u32 {
    V::table()
        .by_name(name)
        .unwrap_or_else(|| panic!("no variable {name:?} in the model table"))
        .vr
}

impl Wiring {
    /// The wiring of the paper's loop.
    pub fn new() -> Wiring {
        use arm_model::ArmVars as A;
        use controller_model::ControllerVars as C;
        Wiring {
            ctrl_theta: vr::<C>("theta"),
            ctrl_theta_dot: vr::<C>("theta_dot"),
            ctrl_tau: vr::<C>("tau_robot"),
            ctrl_tau_hat: vr::<C>("tau_human_hat"),
            arm_tau: vr::<A>("tau_robot"),
            arm_theta: vr::<A>("theta"),
            arm_theta_dot: vr::<A>("theta_dot"),
            arm_theta_start: vr::<A>("theta_start"),
        }
    }
}

impl Default for Wiring {
    fn default() -> Self {
        Self::new()
    }
}

fn ok(s: fmi2Status, what: &str, slave: &Slave) -> Result<(), String> {
    if s == fmi2Status::OK {
        Ok(())
    } else {
        Err(format!("{what}: {}\n{}", s.name(), slave.log.dump()))
    }
}

/// Initializes both (the arm with `theta_start`), in the standard's order.
pub fn initialize(w: &Wiring, ctrl: &Slave, arm: &Slave, theta_start: f64) -> Result<(), String> {
    for s in [ctrl, arm] {
        ok(s.setup(0.0), "fmi2SetupExperiment", s)?;
    }
    ok(
        arm.set_real(&[w.arm_theta_start], &[theta_start]),
        "set theta_start",
        arm,
    )?;
    for s in [ctrl, arm] {
        ok(s.enter_init(), "fmi2EnterInitializationMode", s)?;
    }
    for s in [ctrl, arm] {
        ok(s.exit_init(), "fmi2ExitInitializationMode", s)?;
    }
    Ok(())
}

/// One communication step at `t`: arm outputs -> controller inputs, controller output ->
/// arm input, then both step. Returns (theta, tau_robot, tau_human_hat) at `t`.
pub fn step(w: &Wiring, ctrl: &Slave, arm: &Slave, t: f64, h: f64) -> Result<[f64; 3], String> {
    let (s, y) = arm.get_real(&[w.arm_theta, w.arm_theta_dot]);
    ok(s, "arm fmi2GetReal", arm)?;
    ok(
        ctrl.set_real(&[w.ctrl_theta, w.ctrl_theta_dot], &y),
        "controller fmi2SetReal",
        ctrl,
    )?;
    let (s, u) = ctrl.get_real(&[w.ctrl_tau, w.ctrl_tau_hat]);
    ok(s, "controller fmi2GetReal", ctrl)?;
    ok(arm.set_real(&[w.arm_tau], &u[..1]), "arm fmi2SetReal", arm)?;
    ok(ctrl.do_step(t, h), "controller fmi2DoStep", ctrl)?;
    ok(arm.do_step(t, h), "arm fmi2DoStep", arm)?;
    Ok([y[0], u[0], u[1]])
}

/// Steps from `t0` for `n` steps of `h`; returns every sample.
pub fn run(
    w: &Wiring,
    ctrl: &Slave,
    arm: &Slave,
    t0: f64,
    h: f64,
    n: usize,
) -> Result<Vec<[f64; 3]>, String> {
    // The master computes t = t0 + k h, as fmpy does; the FMUs accept it within their
    // relative tolerance.
    (0..n)
        .map(|k| step(w, ctrl, arm, t0 + k as f64 * h, h))
        .collect()
}
