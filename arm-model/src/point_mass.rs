//! The paper's elbow plant, eq. 23: `I th'' = tau_robot + tau_human(t) - G sin(th)`,
//! with `I` the forearm's inertia about the elbow and `G` its peak gravity torque.
//!
//! Integration inside a communication step `[t, t + h]`: classical RK4 with `n =
//! ceil(h / 1 ms)` equal substeps, so the last substep lands exactly on `t + h`. The
//! robot torque is held over the step (it is an input set at `t`); the human torque is
//! evaluated at every RK4 stage time, so it is not held. The tests check energy
//! conservation and that 1 ms, 10 ms and single 2 s communication steps agree to
//! 1e-10 rad.

use crate::error::ArmError;
use crate::human_torque::HumanTorqueProfile;

/// Longest internal RK4 substep, s.
pub const MAX_SUBSTEP: f64 = 1e-3;

/// Parameters of the point-mass elbow.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointMassParams {
    /// Inertia about the elbow `I`, kg.m2 (arm26's forearm: 0.0705).
    pub inertia: f64,
    /// Peak gravity torque `G = m g d`, N.m (arm26's forearm: 2.727).
    pub gravity_torque: f64,
    /// Angle at the start time, rad.
    pub theta_start: f64,
    /// Velocity at the start time, rad/s.
    pub theta_dot_start: f64,
    /// The human's torque.
    pub human: HumanTorqueProfile,
}

impl PointMassParams {
    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), ArmError> {
        if !(self.inertia.is_finite() && self.inertia > 0.0) {
            return Err(ArmError::Parameter(format!(
                "inertia must be finite and > 0 kg.m2, got {}",
                self.inertia
            )));
        }
        for (name, v) in [
            ("gravity_torque", self.gravity_torque),
            ("theta_start", self.theta_start),
            ("theta_dot_start", self.theta_dot_start),
        ] {
            if !v.is_finite() {
                return Err(ArmError::Parameter(format!(
                    "{name} must be finite, got {v}"
                )));
            }
        }
        self.human.validate()
    }
}

/// The point-mass elbow: parameters and state `(th, th')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassArm {
    params: PointMassParams,
    state: [f64; 2],
}

impl PointMassArm {
    /// A plant at its start state, after checking `params`.
    pub fn new(params: PointMassParams) -> Result<Self, ArmError> {
        params.validate()?;
        Ok(PointMassArm {
            params,
            state: [params.theta_start, params.theta_dot_start],
        })
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &PointMassParams {
        &self.params
    }

    /// `(th, th')`.
    pub fn state(&self) -> [f64; 2] {
        self.state
    }

    /// Replaces `(th, th')` (FMU state restore).
    pub fn set_state(&mut self, state: [f64; 2]) {
        self.state = state;
    }

    /// Human torque at time `t`, N.m.
    pub fn tau_human(&self, t: f64) -> f64 {
        self.params.human.at(t)
    }

    /// `(th', th'')` at time `t`, state `x`, robot torque `tau_robot`.
    pub fn derivative(&self, t: f64, x: [f64; 2], tau_robot: f64) -> [f64; 2] {
        let p = &self.params;
        [
            x[1],
            (tau_robot + p.human.at(t) - p.gravity_torque * x[0].sin()) / p.inertia,
        ]
    }

    /// Advances from `t` to `t + h` (`h > 0`) with `tau_robot` held, by RK4 substeps
    /// of at most [`MAX_SUBSTEP`].
    pub fn step(&mut self, t: f64, h: f64, tau_robot: f64) {
        let n = (h / MAX_SUBSTEP).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let mut x = self.state;
        for i in 0..n {
            let s = t + i as f64 * dt;
            let k1 = self.derivative(s, x, tau_robot);
            let k2 = self.derivative(s + dt / 2.0, axpy(x, dt / 2.0, k1), tau_robot);
            let k3 = self.derivative(s + dt / 2.0, axpy(x, dt / 2.0, k2), tau_robot);
            let k4 = self.derivative(s + dt, axpy(x, dt, k3), tau_robot);
            for j in 0..2 {
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        self.state = x;
    }
}

/// `x + a y`.
fn axpy(x: [f64; 2], a: f64, y: [f64; 2]) -> [f64; 2] {
    [x[0] + a * y[0], x[1] + a * y[1]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human_torque::SineTerm;

    fn quiet() -> HumanTorqueProfile {
        HumanTorqueProfile {
            terms: [SineTerm {
                amplitude: 0.0,
                omega: 0.0,
                phase: 0.0,
            }; 2],
        }
    }

    fn params(human: HumanTorqueProfile) -> PointMassParams {
        PointMassParams {
            inertia: 0.0705,
            gravity_torque: 2.727,
            theta_start: 0.0,
            theta_dot_start: 0.0,
            human,
        }
    }

    #[test]
    fn free_fall_from_horizontal_conserves_energy() {
        // No torques: E = I th'^2 / 2 - G cos(th) is conserved.
        let mut p = params(quiet());
        p.theta_start = 1.2;
        let mut arm = PointMassArm::new(p).unwrap();
        let energy = |x: [f64; 2]| 0.5 * p.inertia * x[1] * x[1] - p.gravity_torque * x[0].cos();
        let e0 = energy(arm.state());
        for k in 0..2000 {
            arm.step(k as f64 * 0.01, 0.01, 0.0);
        }
        let drift = (energy(arm.state()) - e0).abs();
        assert!(drift < 1e-9, "energy drift {drift}");
        // And it really swung.
        assert!(arm.state()[1].abs() > 0.1 || (arm.state()[0] - 1.2).abs() > 0.1);
    }

    #[test]
    fn small_oscillation_period() {
        // Linearised: th'' = -(G/I) th, period 2 pi sqrt(I/G); after one period the
        // angle is back (to the order of the amplitude squared).
        let mut p = params(quiet());
        p.theta_start = 1e-4;
        let mut arm = PointMassArm::new(p).unwrap();
        let period = 2.0 * std::f64::consts::PI * (p.inertia / p.gravity_torque).sqrt();
        arm.step(0.0, period, 0.0);
        assert!((arm.state()[0] - 1e-4).abs() < 1e-11, "{:?}", arm.state());
    }

    #[test]
    fn step_size_does_not_change_the_answer() {
        // The same 2 s with communication steps 1 ms, 10 ms and one 2 s step (RK4
        // substeps adapt to land on each point) agree, under human and robot torque.
        let human = HumanTorqueProfile {
            terms: [
                SineTerm {
                    amplitude: 1.2,
                    omega: 0.9,
                    phase: 0.4,
                },
                SineTerm {
                    amplitude: 0.6,
                    omega: 2.3,
                    phase: 0.0,
                },
            ],
        };
        let run = |h: f64| {
            let mut arm = PointMassArm::new(params(human)).unwrap();
            let n = (2.0 / h).round() as usize;
            for k in 0..n {
                arm.step(k as f64 * h, h, 0.5);
            }
            arm.state()
        };
        let (a, b, c) = (run(1e-3), run(1e-2), run(2.0));
        for i in 0..2 {
            assert!((a[i] - b[i]).abs() < 1e-10, "{a:?} vs {b:?}");
            assert!((a[i] - c[i]).abs() < 1e-10, "{a:?} vs {c:?}");
        }
    }

    #[test]
    fn held_torque_balances_gravity() {
        let mut p = params(quiet());
        p.theta_start = 0.5;
        let mut arm = PointMassArm::new(p).unwrap();
        arm.step(0.0, 3.0, p.gravity_torque * 0.5_f64.sin());
        assert!((arm.state()[0] - 0.5).abs() < 1e-12 && arm.state()[1].abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut p = params(quiet());
        p.inertia = 0.0;
        let e = PointMassArm::new(p).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.starts_with("inertia")),
            "{e}"
        );
        let mut p = params(quiet());
        p.theta_dot_start = f64::INFINITY;
        let e = PointMassArm::new(p).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.starts_with("theta_dot_start")),
            "{e}"
        );
    }
}
