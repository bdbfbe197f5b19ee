//! The desired elbow trajectory `th_d(t)` and its first two derivatives.
//!
//! By default a sine, `th_d(t) = A sin(w t + phi) + c` (the paper uses
//! `1.57 sin(t + 1.5 pi) + 1.5`); a master may instead feed the trajectory through inputs.

use crate::error::ControllerError;

/// Desired angle and its derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample {
    /// `th_d`, rad.
    pub theta: f64,
    /// `th_d'`, rad/s.
    pub theta_dot: f64,
    /// `th_d''`, rad/s2.
    pub theta_ddot: f64,
}

/// Sinusoidal reference `th_d(t) = amplitude sin(omega t + phase) + offset`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SineReference {
    /// Amplitude `A`, rad.
    pub amplitude: f64,
    /// Angular frequency `w`, rad/s.
    pub omega: f64,
    /// Phase `phi`, rad.
    pub phase: f64,
    /// Offset `c`, rad.
    pub offset: f64,
}

impl SineReference {
    /// Desired angle, velocity and acceleration at time `t` (s), differentiated exactly.
    pub fn at(&self, t: f64) -> ReferenceSample {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        ReferenceSample {
            theta: self.amplitude * s + self.offset,
            theta_dot: self.amplitude * self.omega * c,
            theta_ddot: -self.amplitude * self.omega * self.omega * s,
        }
    }

    /// Checks that every coefficient is finite.
    pub fn validate(&self) -> Result<(), ControllerError> {
        for (name, v) in [
            ("reference amplitude", self.amplitude),
            ("reference angular frequency", self.omega),
            ("reference phase", self.phase),
            ("reference offset", self.offset),
        ] {
            if !v.is_finite() {
                return Err(ControllerError::Parameter(format!(
                    "{name} must be finite, got {v}"
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn paper_trajectory_values() {
        // th_d = 1.57 sin(t + 1.5 pi) + 1.5 = 1.5 - 1.57 cos(t).
        let r = SineReference {
            amplitude: 1.57,
            omega: 1.0,
            phase: 1.5 * PI,
            offset: 1.5,
        };
        for t in [0.0, 0.3, 1.0, PI, 7.7] {
            let s = r.at(t);
            assert!((s.theta - (1.5 - 1.57 * t.cos())).abs() < 1e-12);
            assert!((s.theta_dot - 1.57 * t.sin()).abs() < 1e-12);
            assert!((s.theta_ddot - 1.57 * t.cos()).abs() < 1e-12);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let r = SineReference {
            amplitude: 0.8,
            omega: 2.3,
            phase: 0.4,
            offset: -0.2,
        };
        let h = 1e-5;
        for t in [0.0, 0.5, 3.0] {
            let (a, b, c) = (r.at(t - h), r.at(t), r.at(t + h));
            assert!(((c.theta - a.theta) / (2.0 * h) - b.theta_dot).abs() < 1e-8);
            assert!(((c.theta_dot - a.theta_dot) / (2.0 * h) - b.theta_ddot).abs() < 1e-7);
        }
    }

    #[test]
    fn rejects_non_finite() {
        let r = SineReference {
            amplitude: f64::INFINITY,
            omega: 1.0,
            phase: 0.0,
            offset: 0.0,
        };
        assert!(r.validate().unwrap_err().to_string().contains("amplitude"));
    }
}
