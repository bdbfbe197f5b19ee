//! TS observer synthesis, LMI (19) of the paper with a decay rate.
//!
//! For `x_o' = sum_i w_i(z) (A_i x_o + B_i u)`, `y = C x_o` with premises measured, the
//! observer `x^' = sum_i w_i (A_i x^ + B_i u + L_i (y - C x^))` (eq. 17-18) has error
//! dynamics `e' = sum_i w_i (A_i - L_i C) e` (eq. 21). With `N_i = P L_i`:
//!
//! ```text
//! P A_i - N_i C + A_i^T P - C^T N_i^T + 2 alpha P < 0,    P > 0          (19)
//! ```
//!
//! This is the controller LMI of the dual system `(A_i^T, C^T)` with matched pairs
//! (`X = P`, `M_i = -N_i^T`, `L_i = -F~_i^T`), so it is solved by the same code, in
//! balanced coordinates ([`crate::scaling`]): the paper's gains reach `2e5`. When the
//! vertices differ only in columns the output measures (`A_i - A_0 = K_i C`, the paper's
//! elbow: the premise multiplies the measured angle), `L_i = L_0 + K_i` makes every
//! `A_i - L_i C` the same matrix and one LMI (19) decides feasibility instead of one per
//! vertex: the bisections for the largest feasible decay use that; the gains returned
//! come from the full problem, whose regularised optimum that form would restrict (see
//! [`crate::pdc`]).
//!
//! The returned gains are re-verified: `P` is checked by eigenvalues against
//! `A_i - L_i C` built from the returned `L_i` ([`crate::check::decay_with`]).

use nalgebra::DMatrix;

use crate::check::{decay_with, observer_conditions};
use crate::error::{check_finite, LmiError};
use crate::pdc::{
    first_settled, largest_feasible, synthesize, Accuracy, CoreFailure, Pairing, Spec, ATTEMPTS,
};

/// An observer synthesis problem.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverProblem {
    /// Vertex matrices `A_oi` (one per vertex of the observer's premises).
    pub a: Vec<DMatrix<f64>>,
    /// Output matrix `C` (`p x n`).
    pub c: DMatrix<f64>,
    /// Requested decay rate `alpha >= 0` (rad/s); the paper uses 15.
    pub decay: f64,
}

/// Synthesized observer gains with their certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverDesign {
    /// `L_i` (`n x p`), one per vertex.
    pub gains: Vec<DMatrix<f64>>,
    /// Common Lyapunov matrix `P` of the error dynamics.
    pub lyapunov: DMatrix<f64>,
    /// Decay rate `P` certifies for every `A_i - L_i C` (>= the request).
    pub certified_decay: f64,
    /// Eigenvalues of `A_i - L_i C` per vertex.
    pub vertex_eigenvalues: Vec<Vec<nalgebra::Complex<f64>>>,
    /// Clarabel's interior-point iterations for the SDP these gains come from.
    pub solver_iterations: u32,
}

impl ObserverProblem {
    fn what(&self, decay: f64) -> String {
        format!(
            "TS observer ({} states, {} outputs) with decay rate {decay} rad/s",
            self.c.ncols(),
            self.c.nrows()
        )
    }

    fn validate(&self) -> Result<(), LmiError> {
        if self.a.is_empty() || !self.a.len().is_power_of_two() {
            return Err(LmiError::InvalidInput(format!(
                "an observer needs 2^p vertex matrices, got {}",
                self.a.len()
            )));
        }
        let n = self.a[0].nrows();
        for (i, a) in self.a.iter().enumerate() {
            if a.shape() != (n, n) {
                return Err(LmiError::InvalidInput(format!(
                    "A_o{i} is {:?}, expected ({n}, {n})",
                    a.shape()
                )));
            }
            check_finite(&format!("A_o{i}"), a)?;
        }
        if self.c.ncols() != n || self.c.nrows() == 0 {
            return Err(LmiError::InvalidInput(format!(
                "C is {:?}, expected (outputs, {n})",
                self.c.shape()
            )));
        }
        check_finite("C", &self.c)?;
        if !(self.decay.is_finite() && self.decay >= 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "observer decay rate must be finite and >= 0, got {}",
                self.decay
            )));
        }
        Ok(())
    }

    /// Solve once at `decay`, re-verify, or explain (`Err(None)`: infeasible). A fast
    /// solve comes first; if it fails numerically or its gains do not pass the
    /// verification, the problem is solved again to the tight tolerance.
    fn attempt(&self, decay: f64) -> Result<ObserverDesign, Option<LmiError>> {
        self.attempt_each(decay, &ATTEMPTS, false)
    }

    /// Whether `decay` is feasible (the gains found on the way are not the design's: the
    /// probe may solve the one-LMI reduction, see [`crate::pdc`]).
    fn feasible(&self, decay: f64) -> bool {
        self.attempt_each(decay, &ATTEMPTS, true).is_ok()
    }

    /// [`Self::attempt`] with the given accuracies, tried in turn while the solve fails
    /// numerically or its gains fail the verification (the last error is returned).
    fn attempt_each(
        &self,
        decay: f64,
        attempts: &[Accuracy],
        feasibility_only: bool,
    ) -> Result<ObserverDesign, Option<LmiError>> {
        first_settled(attempts, |accuracy| {
            self.attempt_with(decay, accuracy, feasibility_only)
        })
    }

    fn attempt_with(
        &self,
        decay: f64,
        accuracy: Accuracy,
        feasibility_only: bool,
    ) -> Result<ObserverDesign, Option<LmiError>> {
        let at: Vec<_> = self.a.iter().map(|a| a.transpose()).collect();
        let ct = vec![self.c.transpose(); self.a.len()];
        let spec = Spec {
            decay,
            disk: None,
            gain_bound: None,
            min_gain_norm: false,
            accuracy,
            feasibility_only,
        };
        let sol = match synthesize(&at, &ct, Pairing::Matched, &spec) {
            Ok(s) => s,
            Err(CoreFailure::Infeasible) => return Err(None),
            Err(CoreFailure::Failed(d)) => {
                return Err(Some(LmiError::Numerical {
                    asked: self.what(decay),
                    detail: d,
                }))
            }
        };
        let gains: Vec<DMatrix<f64>> = sol.gains.iter().map(|f| -f.transpose()).collect();
        let p = (&sol.x + sol.x.transpose()) * 0.5;
        let conds = observer_conditions(&self.a, &self.c, &gains);
        let certified = decay_with(&conds, &p);
        if certified.is_nan() || certified < decay * (1.0 - 1e-6) - 1e-9 {
            return Err(Some(LmiError::Numerical {
                asked: self.what(decay),
                detail: format!(
                    "verification of the returned gains certifies only decay {certified:.6}"
                ),
            }));
        }
        let vertex_eigenvalues = conds
            .iter()
            .map(|c| c.h.complex_eigenvalues().iter().copied().collect())
            .collect();
        Ok(ObserverDesign {
            gains,
            lyapunov: p,
            certified_decay: certified,
            vertex_eigenvalues,
            solver_iterations: sol.iterations,
        })
    }

    /// Solve the problem; on infeasibility the error gives the largest feasible decay.
    pub fn solve(&self) -> Result<ObserverDesign, LmiError> {
        self.validate()?;
        match self.attempt(self.decay) {
            Ok(d) => Ok(d),
            Err(Some(e)) => Err(e),
            Err(None) => {
                let achievable = if self.feasible(0.0) {
                    let lo = largest_feasible(0.0, self.decay, |d| self.feasible(d));
                    format!("largest feasible decay rate is about {lo:.4} rad/s")
                } else {
                    "the pair (A_i, C) admits no common quadratic observer even for decay 0 \
                     (is every vertex detectable?)"
                        .to_string()
                };
                Err(LmiError::Infeasible {
                    asked: self.what(self.decay),
                    achievable: Some(achievable),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::pendulum_observer;
    use crate::pdc::{FAST, TIGHT};

    /// The paper's observer problem (angle and velocity measured).
    fn elbow_observer() -> ObserverProblem {
        pendulum_observer(15.0)
    }

    #[test]
    fn loose_solves_that_fail_verification_fall_back_to_a_tight_solve() {
        let p = elbow_observer();
        // at 1e-2 Clarabel stops early and the checker rejects the gains (14.9992 < 15)
        let loose = Accuracy {
            feasibility: 1e-2,
            gap: 1e-2,
            decay_margin: 0.0,
        };
        assert!(matches!(
            p.attempt_with(15.0, loose, false),
            Err(Some(LmiError::Numerical { .. }))
        ));
        let tight = p.attempt_with(15.0, TIGHT, false).unwrap();
        let fallback = p.attempt_each(15.0, &[loose, TIGHT], false).unwrap();
        assert_eq!(fallback, tight);
        assert!(fallback.certified_decay >= 15.0 * (1.0 - 1e-6));
        // the default pair: the fast solve passes on its own here, in fewer iterations
        let fast = p.attempt_with(15.0, FAST, false).unwrap();
        assert!(fast.certified_decay >= 15.0 * (1.0 - 1e-6));
        assert!(fast.solver_iterations < tight.solver_iterations);
        assert_eq!(p.solve().unwrap(), fast);
    }

    #[test]
    fn the_fast_solve_needs_its_decay_margin() {
        let p = elbow_observer();
        // stopped as early as the fast solve stops, without the margin the iterate
        // misses the requested rate and the verification says so
        let no_margin = Accuracy {
            decay_margin: 0.0,
            ..FAST
        };
        match p.attempt_with(15.0, no_margin, false) {
            Err(Some(LmiError::Numerical { detail, .. })) => {
                assert!(detail.contains("certifies only decay 14.99"), "{detail}")
            }
            other => panic!("expected a failed verification, got {other:?}"),
        }
        // with it, the certificate covers the request with room to spare
        let fast = p.attempt_with(15.0, FAST, false).unwrap();
        assert!(fast.certified_decay > 15.0 * (1.0 + 0.5 * FAST.decay_margin));
    }
}
