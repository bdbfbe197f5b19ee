//! The premise variable `z = sin(x)/x` and the two convex memberships built on it
//! (eq. 2 of the paper).
//!
//! Both the controller and the observer use one premise, `z = sin(th)/th` with the
//! measured elbow angle `th` (the paper writes it `sin(e - th_d)/(e - th_d)` for the
//! controller; `e - th_d = -th` and `sin(x)/x` is even). The sector bounds
//! `[z_min, z_max]` (paper: `[-0.217, 1]`) give the memberships
//! `w0 = (z_max - z)/(z_max - z_min)`, `w1 = 1 - w0`, so that `z = w0 z_min + w1 z_max`.
//!
//! Out-of-bounds premise: `sin(x)/x` has its global minimum -0.21723 at `x = 4.4934`,
//! just below the paper's `z_min = -0.217`, and a user may choose tighter bounds. When
//! `z` leaves `[z_min, z_max]` the memberships are clamped to `[0, 1]` (the nearest
//! vertex model is used alone, so the PDC law and the observer stay a convex blend of
//! the designed gains) and [`Memberships::clamped`] is set so the caller can warn; the
//! LMI guarantee then no longer covers that state, which is what the warning says.

use crate::error::ControllerError;

/// Robust `sin(x)/x`, equal to 1 at `x = 0` and accurate near it.
pub fn sinc(x: f64) -> f64 {
    // Below 1e-4 the Taylor series 1 - x^2/6 + x^4/120 is exact to double precision,
    // and it avoids the 0/0 of the quotient.
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        x.sin() / x
    }
}

/// Sector bounds `[z_min, z_max]` of the premise variable.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PremiseBounds {
    /// Lower bound `z^0` (vertex 0), paper: -0.217.
    pub z_min: f64,
    /// Upper bound `z^1` (vertex 1), paper: 1.
    pub z_max: f64,
}

/// The two membership grades of one premise value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Memberships {
    /// `[w0, w1]`, each in `[0, 1]`, summing to 1.
    pub w: [f64; 2],
    /// True when `z` was outside `[z_min, z_max]` and the grades were clamped.
    pub clamped: bool,
}

impl PremiseBounds {
    /// Checks that the bounds are finite and `z_min < z_max`.
    pub fn validate(&self) -> Result<(), ControllerError> {
        if !(self.z_min.is_finite() && self.z_max.is_finite()) {
            return Err(ControllerError::Parameter(format!(
                "premise bounds must be finite, got z_min = {}, z_max = {}",
                self.z_min, self.z_max
            )));
        }
        if self.z_min >= self.z_max {
            return Err(ControllerError::Parameter(format!(
                "premise bounds need z_min < z_max, got z_min = {}, z_max = {}",
                self.z_min, self.z_max
            )));
        }
        Ok(())
    }

    /// Membership grades of premise value `z`, clamped to `[0, 1]` out of bounds.
    pub fn memberships(&self, z: f64) -> Memberships {
        let w0 = (self.z_max - z) / (self.z_max - self.z_min);
        let clamped = !(0.0..=1.0).contains(&w0);
        let w0 = w0.clamp(0.0, 1.0);
        Memberships {
            w: [w0, 1.0 - w0],
            clamped,
        }
    }

    /// Memberships of the elbow angle `theta`, through `z = sin(theta)/theta`.
    pub fn memberships_of_angle(&self, theta: f64) -> Memberships {
        self.memberships(sinc(theta))
    }

    /// The vertex values `[z_min, z_max]`, indexed like the memberships.
    pub fn vertices(&self) -> [f64; 2] {
        [self.z_min, self.z_max]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: PremiseBounds = PremiseBounds {
        z_min: -0.217,
        z_max: 1.0,
    };

    #[test]
    fn sinc_is_continuous_at_zero() {
        assert_eq!(sinc(0.0), 1.0);
        for x in [1e-12_f64, 1e-6, 9.9e-5, 1.01e-4, 1e-3] {
            let exact = x.sin() / x;
            assert!((sinc(x) - exact).abs() < 1e-15, "x = {x}");
            assert!((sinc(-x) - sinc(x)).abs() == 0.0);
        }
        assert!((sinc(std::f64::consts::PI)).abs() < 1e-16);
    }

    #[test]
    fn sinc_stays_within_the_papers_sector_except_near_its_minimum() {
        // Scan a wide range: min of sin(x)/x is -0.21723 at x = 4.4934.
        let mut min = f64::INFINITY;
        for i in 0..200_000 {
            let x = -50.0 + i as f64 * 5e-4;
            let z = sinc(x);
            assert!(z <= 1.0);
            min = min.min(z);
        }
        assert!((min - (-0.217_234)).abs() < 1e-5, "min = {min}");
    }

    #[test]
    fn memberships_rebuild_the_premise() {
        for x in [0.0, 0.3, 1.0, 2.0, 3.0, -2.5, 4.0] {
            let z = sinc(x);
            let m = PAPER.memberships(z);
            assert!(!m.clamped);
            assert!((m.w[0] + m.w[1] - 1.0).abs() < 1e-15);
            assert!(m.w.iter().all(|w| (0.0..=1.0).contains(w)));
            let rebuilt = m.w[0] * PAPER.z_min + m.w[1] * PAPER.z_max;
            assert!((rebuilt - z).abs() < 1e-14);
        }
        // Vertices map to pure memberships.
        assert_eq!(PAPER.memberships(PAPER.z_min).w, [1.0, 0.0]);
        assert_eq!(PAPER.memberships(PAPER.z_max).w, [0.0, 1.0]);
    }

    #[test]
    fn out_of_bounds_premise_is_clamped_and_flagged() {
        // x = 4.4934 gives z = -0.21723 < -0.217.
        let m = PAPER.memberships_of_angle(4.4934);
        assert!(m.clamped);
        assert_eq!(m.w, [1.0, 0.0]);
        let tight = PremiseBounds {
            z_min: 0.0,
            z_max: 0.5,
        };
        let m = tight.memberships(0.9);
        assert!(m.clamped);
        assert_eq!(m.w, [0.0, 1.0]);
    }

    #[test]
    fn bounds_validation() {
        assert!(PAPER.validate().is_ok());
        assert!(PremiseBounds {
            z_min: 1.0,
            z_max: 1.0
        }
        .validate()
        .is_err());
        assert!(PremiseBounds {
            z_min: f64::NAN,
            z_max: 1.0
        }
        .validate()
        .is_err());
    }
}
