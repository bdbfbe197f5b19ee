//! A smooth parametric human torque: a sum of two sines,
//! `tau_h(t) = a1 sin(w1 t + p1) + a2 sin(w2 t + p2)` (default
//! `1.2 sin(0.9 t + 0.4) + 0.6 sin(2.3 t)` N.m).
//!
//! It stands in for the muscles until the arm26 plant lands; its third derivative is not
//! zero, so it also exercises the observer's `tau_h''' = 0` assumption.

use crate::error::ArmError;

/// One sine term `amplitude sin(omega t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SineTerm {
    /// Amplitude, N.m.
    pub amplitude: f64,
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Phase, rad.
    pub phase: f64,
}

/// Human torque profile: the sum of two [`SineTerm`]s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HumanTorqueProfile {
    /// The two terms.
    pub terms: [SineTerm; 2],
}

impl HumanTorqueProfile {
    /// Torque at time `t`, N.m.
    pub fn at(&self, t: f64) -> f64 {
        self.terms
            .iter()
            .map(|s| s.amplitude * (s.omega * t + s.phase).sin())
            .sum()
    }

    /// Checks that every coefficient is finite, naming the first bad one.
    pub fn validate(&self) -> Result<(), ArmError> {
        for (i, s) in self.terms.iter().enumerate() {
            for (what, v) in [
                ("amplitude", s.amplitude),
                ("angular frequency", s.omega),
                ("phase", s.phase),
            ] {
                if !v.is_finite() {
                    return Err(ArmError::Parameter(format!(
                        "human torque term {} {what} must be finite, got {v}",
                        i + 1
                    )));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sum_of_two_sines() {
        let p = HumanTorqueProfile {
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
        for t in [0.0_f64, 0.7, 13.0] {
            let expected = 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
            assert!((p.at(t) - expected).abs() < 1e-15);
        }
        assert!(p.validate().is_ok());
        let mut bad = p;
        bad.terms[1].phase = f64::NAN;
        assert_eq!(
            bad.validate().unwrap_err(),
            ArmError::Parameter("human torque term 2 phase must be finite, got NaN".into())
        );
    }
}
