//! Voluntary control: an internal model of the own arm gives the torque the desired
//! motion needs (feedforward), delayed feedback of the angle and velocity errors
//! corrects it (transcortical loop), and the torque is shared among the muscles by
//! what each can give at the current state.
//!
//! ```text
//! tau_v = E [ I_m theta_d'' + G_m sin(theta_d) + K_p (theta_d - theta)(t - D) + K_d (theta_d' - theta')(t - D) ]
//! c_m   = |r_m(theta)| F_iso,m f_L(l_M,m / l_o,m)          (capacity: moment arm times force)
//! C_f   = sum of c_m over the flexors (r_m > 0),  C_e over the extensors
//! tau_cc = cocontraction min(C_f, C_e)
//! u_m   = (max(tau_v, 0) + tau_cc) / C_f  for a flexor,  (max(-tau_v, 0) + tau_cc) / C_e  for an extensor
//! ```
//!
//! Every muscle of a group gets the same excitation, so each gives torque in
//! proportion to its capacity; the co-contraction adds the same torque to both groups,
//! which cancels. The internal model (I_m, G_m: the gravity torque at the horizontal,
//! arm26 hanging at theta = 0) does not know of a load in the hand or of atrophy: the
//! feedback absorbs what it misses, as far as its delay allows.

use arm26::{Arm26Model, N_MUSCLES};

use crate::patient::Sensed;

/// Voluntary control parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VoluntaryParams {
    /// Internal model: forearm inertia about the elbow I_m (kg m^2).
    pub inertia: f64,
    /// Internal model: gravity torque at the horizontal G_m (N m).
    pub gravity_torque: f64,
    /// Feedback gain on the delayed angle error K_p (N m/rad).
    pub stiffness: f64,
    /// Feedback gain on the delayed velocity error K_d (N m s/rad).
    pub damping: f64,
}

impl VoluntaryParams {
    /// The torque demand before effort: feedforward of the desired motion (`theta_d`,
    /// acceleration `accel`) plus feedback of the delayed errors in `fb`.
    pub fn torque(&self, theta_d: f64, accel: f64, fb: &Sensed) -> f64 {
        self.inertia * accel
            + self.gravity_torque * theta_d.sin()
            + self.stiffness * (fb.theta_d - fb.theta)
            + self.damping * (fb.theta_d_dot - fb.theta_dot)
    }
}

/// The patient's knowledge of its muscles: arm26's paths and Thelen parameters, and
/// each fibre's length range over the elbow's anatomical range.
#[derive(Debug, Clone)]
pub struct MuscleModel {
    arm: Arm26Model,
    /// Shortest and longest normalized fibre length l_M / l_o over the range.
    range: [[f64; 2]; N_MUSCLES],
}

/// Angles at which the fibre-length range is sampled.
const RANGE_SAMPLES: usize = 64;

impl MuscleModel {
    /// The model of `arm`'s muscles. The fibre-length range is that of a rigid tendon at
    /// its slack length (l_M = l_MT - l_s) over the elbow's nominal range.
    pub fn new(arm: Arm26Model) -> Self {
        let [lo, hi] = arm.forearm.range;
        let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; N_MUSCLES];
        for k in 0..=RANGE_SAMPLES {
            let theta = lo + (hi - lo) * k as f64 / RANGE_SAMPLES as f64;
            for (m, g) in arm.path_geometry(theta).iter().enumerate() {
                let p = &arm.muscles[m].p;
                let l = (g.length - p.tendon_slack_length) / p.optimal_fiber_length;
                range[m] = [range[m][0].min(l), range[m][1].max(l)];
            }
        }
        MuscleModel { arm, range }
    }

    /// The fibre lengths (m) of the muscles at rest at `theta`: rigid tendons at their
    /// slack length.
    pub fn rest_fiber_length(&self, theta: f64) -> [f64; N_MUSCLES] {
        let g = self.arm.path_geometry(theta);
        std::array::from_fn(|m| g[m].length - self.arm.muscles[m].p.tendon_slack_length)
    }

    /// Normalized fibre-length range [shortest, longest] of muscle `m`.
    pub fn range(&self, m: usize) -> [f64; 2] {
        self.range[m]
    }

    /// The stretch of muscle `m` as a fraction of its range (0 shortest, 1 longest) and
    /// its rate (1/s), from the sensed fibre length (m) and velocity (m/s).
    pub fn stretch(&self, m: usize, fiber_length: f64, fiber_velocity: f64) -> (f64, f64) {
        let lo = self.arm.muscles[m].p.optimal_fiber_length;
        let [a, b] = self.range[m];
        (
            (fiber_length / lo - a) / (b - a),
            fiber_velocity / lo / (b - a),
        )
    }

    /// Capacity c_m = |r_m| F_iso f_L f_V of each muscle at `theta` with the sensed
    /// fibre lengths and velocities, signed by the moment arm (positive flexes). f_V is
    /// Thelen's (2003) force-velocity relation solved for the force, its velocity scale
    /// (0.25 + 0.75 a) v_max taken at the activation `activation` (the last excitation
    /// sent: the relation is steep at low activation).
    pub fn capacity(
        &self,
        theta: f64,
        fiber_length: &[f64; N_MUSCLES],
        fiber_velocity: &[f64; N_MUSCLES],
        activation: &[f64; N_MUSCLES],
    ) -> [f64; N_MUSCLES] {
        self.capacity_with(
            &self.moment_arms(theta),
            fiber_length,
            fiber_velocity,
            activation,
        )
    }

    fn capacity_with(
        &self,
        r: &[f64; N_MUSCLES],
        fiber_length: &[f64; N_MUSCLES],
        fiber_velocity: &[f64; N_MUSCLES],
        activation: &[f64; N_MUSCLES],
    ) -> [f64; N_MUSCLES] {
        std::array::from_fn(|m| {
            let p = &self.arm.muscles[m].p;
            let t = fiber_length[m] / p.optimal_fiber_length - 1.0;
            let f_l = (-t * t / p.kshape_active).exp();
            let a = activation[m].clamp(p.minimum_activation, 1.0);
            let x = fiber_velocity[m]
                / p.optimal_fiber_length
                / ((0.25 + 0.75 * a) * p.max_contraction_velocity);
            r[m] * p.max_isometric_force * f_l * force_velocity(x, p.af, p.flen)
        })
    }

    /// The passive torque of the muscles (N m) at `theta` with the sensed fibre lengths:
    /// sum of r_m F_iso,m f_PE(l_M,m / l_o,m), Thelen's passive force-length curve.
    pub fn passive_torque(&self, theta: f64, fiber_length: &[f64; N_MUSCLES]) -> f64 {
        self.passive_torque_with(&self.moment_arms(theta), fiber_length)
    }

    /// The moment arms (m) at `theta`, positive for a flexor.
    pub fn moment_arms(&self, theta: f64) -> [f64; N_MUSCLES] {
        let g = self.arm.path_geometry(theta);
        std::array::from_fn(|m| g[m].moment_arm)
    }

    fn passive_torque_with(&self, r: &[f64; N_MUSCLES], fiber_length: &[f64; N_MUSCLES]) -> f64 {
        (0..N_MUSCLES)
            .map(|m| {
                let mu = &self.arm.muscles[m];
                r[m] * mu.p.max_isometric_force
                    * mu.fpe(fiber_length[m] / mu.p.optimal_fiber_length)
            })
            .sum()
    }

    /// The excitation of each muscle that gives `torque` (N m) on top of the muscles'
    /// passive torque, with co-contraction `cocontraction`, before any cap (may exceed 1).
    pub fn distribute(
        &self,
        torque: f64,
        cocontraction: f64,
        theta: f64,
        fiber_length: &[f64; N_MUSCLES],
        fiber_velocity: &[f64; N_MUSCLES],
        activation: &[f64; N_MUSCLES],
    ) -> [f64; N_MUSCLES] {
        // One path evaluation for both (the wrapping geometry is the costly part).
        let r = self.moment_arms(theta);
        let torque = torque - self.passive_torque_with(&r, fiber_length);
        let c = self.capacity_with(&r, fiber_length, fiber_velocity, activation);
        let flex: f64 = c.iter().filter(|&&x| x > 0.0).sum();
        let ext: f64 = -c.iter().filter(|&&x| x < 0.0).sum::<f64>();
        let tau_cc = cocontraction * flex.min(ext);
        let u_flex = if flex > 0.0 {
            (torque.max(0.0) + tau_cc) / flex
        } else {
            0.0
        };
        let u_ext = if ext > 0.0 {
            ((-torque).max(0.0) + tau_cc) / ext
        } else {
            0.0
        };
        std::array::from_fn(|m| match c[m] {
            x if x > 0.0 => u_flex,
            x if x < 0.0 => u_ext,
            _ => 0.0,
        })
    }
}

/// Thelen's (2003) force-velocity relation as force over a f_L at the normalized
/// velocity x = v / ((0.25 + 0.75 a) v_max), lengthening positive: Hill's hyperbola
/// (1 + x) / (1 - x / A_f) when shortening (0 at x = -1), and
/// (1 + x k F_len) / (1 + x k), k = (2 + 2 / A_f) / (F_len - 1), when lengthening
/// (rising to F_len).
pub fn force_velocity(x: f64, af: f64, flen: f64) -> f64 {
    if x <= 0.0 {
        ((1.0 + x) / (1.0 - x / af)).max(0.0)
    } else {
        let k = (2.0 + 2.0 / af) / (flen - 1.0);
        (1.0 + x * k * flen) / (1.0 + x * k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::patient::build_muscle_model;

    #[test]
    fn the_distribution_gives_the_torque_and_cocontraction_cancels() {
        let m = build_muscle_model().unwrap();
        let theta = 1.2;
        let g = m.arm.path_geometry(theta);
        let lengths: [f64; N_MUSCLES] =
            std::array::from_fn(|i| g[i].length - m.arm.muscles[i].p.tendon_slack_length);
        let z = [0.0; N_MUSCLES];
        let c = m.capacity(theta, &lengths, &z, &z);
        // arm26: three triceps heads extend, biceps and brachialis flex.
        assert!(c[..3].iter().all(|&x| x < 0.0) && c[3..].iter().all(|&x| x > 0.0));
        for (tau, cc) in [(3.0, 0.0), (-2.0, 0.0), (1.5, 0.1), (0.0, 0.2)] {
            let u = m.distribute(tau, cc, theta, &lengths, &z, &z);
            let net: f64 = u.iter().zip(c).map(|(u, c)| u * c).sum();
            let passive = m.passive_torque(theta, &lengths);
            assert!(
                (net + passive - tau).abs() < 1e-9,
                "{tau} {cc}: {net} + {passive}"
            );
            if cc > 0.0 {
                assert!(u.iter().all(|&x| x > 0.0), "both groups active: {u:?}");
            }
        }
        for i in 0..N_MUSCLES {
            let [a, b] = m.range(i);
            assert!(0.3 < a && a < b && b < 1.6, "{i}: {a} {b}");
        }
    }
}
