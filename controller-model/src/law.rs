//! The computed-torque law (eq. 24) with PDC feedback (eq. 5).
//!
//! `tau_r = m l^2 th_d'' - u + m g l sin(th_d) - tau_h_hat`,
//! `u = sum_k w_k(z) F_k [e, e']`, `e = th_d - th`, `z = sin(th)/th`.
//!
//! Sign check. Substituting the law into the plant `m l^2 th'' = tau_r + tau_h - m g l
//! sin(th)` gives
//! `m l^2 e'' = u - m g l (sin th_d - sin th) - (tau_h - tau_h_hat)`,
//! so with `u = F [e, e']` the error obeys `e'' = (F1 e + F2 e')/(m l^2) + ...`: the
//! published gains, both negative, make it a damped oscillator (for F0 on the nominal
//! model: natural frequency 73 rad/s, damping ratio 1.4). The `- u` in eq. 24 is
//! therefore right as printed; the tests below close the loop on the nominal plant.

use crate::nominal::NominalModel;
use crate::premise::{Memberships, PremiseBounds};
use crate::reference::ReferenceSample;

/// What the law computed at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawOutput {
    /// Robot torque `tau_r`, N.m.
    pub tau_robot: f64,
    /// PDC feedback `u`, N.m.
    pub u: f64,
    /// Memberships of the premise used.
    pub memberships: Memberships,
}

/// The computed-torque PDC controller of the paper, for one elbow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLaw {
    /// The model the law inverts.
    pub model: NominalModel,
    /// Premise sector bounds.
    pub bounds: PremiseBounds,
    /// `F_k` per vertex, acting on `[e, e']`.
    pub f: [[f64; 2]; 2],
}

impl ControlLaw {
    /// PDC feedback `u = sum_k w_k F_k [e, e']`.
    pub fn feedback(&self, w: &Memberships, e: f64, e_dot: f64) -> f64 {
        w.w.iter()
            .zip(self.f.iter())
            .map(|(wk, fk)| wk * (fk[0] * e + fk[1] * e_dot))
            .sum()
    }

    /// Robot torque for reference `r`, measured `theta`, `theta_dot`, and the current
    /// human-torque estimate `tau_human_hat` (eq. 24).
    pub fn torque(
        &self,
        r: &ReferenceSample,
        theta: f64,
        theta_dot: f64,
        tau_human_hat: f64,
    ) -> LawOutput {
        let memberships = self.bounds.memberships_of_angle(theta);
        let u = self.feedback(&memberships, r.theta - theta, r.theta_dot - theta_dot);
        let tau_robot = self.model.inertia() * r.theta_ddot - u
            + self.model.gravity_torque() * r.theta.sin()
            - tau_human_hat;
        LawOutput {
            tau_robot,
            u,
            memberships,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gains::Gains;
    use crate::reference::SineReference;
    use nalgebra::Matrix2;
    use std::f64::consts::PI;

    fn paper_law() -> ControlLaw {
        ControlLaw {
            model: NominalModel {
                mass: 1.53,
                length: 0.21,
                gravity: 9.81,
            },
            bounds: PremiseBounds {
                z_min: -0.217,
                z_max: 1.0,
            },
            f: Gains::published().f,
        }
    }

    #[test]
    fn torque_at_zero_error_is_the_inverse_model() {
        let law = paper_law();
        let r = ReferenceSample {
            theta: 0.7,
            theta_dot: -0.3,
            theta_ddot: 2.0,
        };
        let out = law.torque(&r, r.theta, r.theta_dot, 0.25);
        assert_eq!(out.u, 0.0);
        let m = law.model;
        let expected = m.inertia() * 2.0 + m.gravity_torque() * 0.7_f64.sin() - 0.25;
        assert!((out.tau_robot - expected).abs() < 1e-14);
    }

    #[test]
    fn lagging_elbow_gets_positive_torque() {
        // th < th_d: e > 0, F < 0, so -u > 0 pushes the elbow forward.
        let law = paper_law();
        let r = ReferenceSample::default();
        let ahead = law.torque(&r, -0.1, 0.0, 0.0);
        assert!(ahead.u < 0.0 && ahead.tau_robot > 0.0);
        assert!(
            (ahead.tau_robot
                - 0.1 * (ahead.memberships.w[0] * 358.19 + ahead.memberships.w[1] * 399.66)
                - law.model.gravity_torque() * 0.0)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn vertex_closed_loops_are_hurwitz() {
        // A_i + B F_k with A_i = [[0, 1], [-(g/l) z_i, 0]], B = [0, 1/(m l^2)], all pairs.
        let law = paper_law();
        let m = law.model;
        for z in law.bounds.vertices() {
            for f in law.f {
                let a = Matrix2::new(
                    0.0,
                    1.0,
                    -m.gravity_over_length() * z + f[0] / m.inertia(),
                    f[1] / m.inertia(),
                );
                // 2x2 Hurwitz iff trace < 0 and det > 0.
                assert!(a.trace() < 0.0 && a.determinant() > 0.0, "{a}");
            }
        }
    }

    /// Nominal plant driven by the law with a perfect human-torque estimate, RK4 at 0.1 ms
    /// with the law evaluated at every stage (continuous-time loop).
    fn track(law: &ControlLaw, th0: f64, thd0: f64, t_end: f64) -> Vec<(f64, f64)> {
        let reference = SineReference {
            amplitude: 1.57,
            omega: 1.0,
            phase: 1.5 * PI,
            offset: 1.5,
        };
        let tau_h = |t: f64| 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
        let m = law.model;
        let f = |t: f64, x: [f64; 2]| {
            let r = reference.at(t);
            let tau_r = law.torque(&r, x[0], x[1], tau_h(t)).tau_robot;
            [
                x[1],
                (tau_r + tau_h(t) - m.gravity_torque() * x[0].sin()) / m.inertia(),
            ]
        };
        let dt = 1e-4;
        let n = (t_end / dt).round() as usize;
        let mut x = [th0, thd0];
        let mut errors = Vec::with_capacity(n);
        for i in 0..n {
            let t = i as f64 * dt;
            let k1 = f(t, x);
            let k2 = f(
                t + dt / 2.0,
                [x[0] + dt / 2.0 * k1[0], x[1] + dt / 2.0 * k1[1]],
            );
            let k3 = f(
                t + dt / 2.0,
                [x[0] + dt / 2.0 * k2[0], x[1] + dt / 2.0 * k2[1]],
            );
            let k4 = f(t + dt, [x[0] + dt * k3[0], x[1] + dt * k3[1]]);
            for j in 0..2 {
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            if !x[0].is_finite() || x[0].abs() > 1e3 {
                errors.push((t + dt, f64::INFINITY));
                break;
            }
            errors.push((t + dt, reference.at(t + dt).theta - x[0]));
        }
        errors
    }

    #[test]
    fn nominal_closed_loop_tracks_the_reference() {
        // Start 0.5 rad away from th_d(0) = -0.07: the error must decay to nothing.
        let errors = track(&paper_law(), 0.43, 0.0, 5.0);
        let late = errors.iter().filter(|(t, _)| *t > 1.0);
        let max_late = late.map(|(_, e)| e.abs()).fold(0.0, f64::max);
        assert!(max_late < 1e-6, "max |e| after 1 s = {max_late}");
        // And it really started off the trajectory.
        assert!(errors[0].1.abs() > 0.4);
    }

    #[test]
    fn flipped_gain_signs_destabilise() {
        // The check above can fail: with +F the loop must run away.
        let mut law = paper_law();
        for f in law.f.iter_mut() {
            f[0] = -f[0];
            f[1] = -f[1];
        }
        let errors = track(&law, 0.43, 0.0, 2.0);
        let last = errors.last().unwrap().1.abs();
        assert!(last > 1.0, "|e| = {last}");
    }
}
