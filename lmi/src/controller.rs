//! PDC controller synthesis, LMIs (6)-(7) of the paper with Tanaka's relaxation.
//!
//! For the TS model `x' = sum_i w_i (A_i x + B_i u)` and the PDC law
//! `u = sum_k w_k F_k x` (eq. 5), find `X = P^-1 > 0` and `M_k = F_k X` with
//!
//! ```text
//! A_i X + B_i M_k + X A_i^T + M_k^T B_i^T + 2 alpha X  < 0   (i = k)
//! (Y_ik + Y_ki) <= 0                                          (i < k)
//! ```
//!
//! (see [`crate::pdc`] for the full list, the optional disk region and gain bound).
//! The closed loop is `x' = sum_i sum_k w_i w_k (A_i + B_i F_k) x`: note the sign
//! convention `u = +F x` (the paper's gains are negative).
//!
//! Every returned design has been re-verified: its Lyapunov matrix `P = X^-1` is checked
//! by eigenvalues against the closed-loop conditions built from the returned gains
//! ([`crate::check::decay_with`]); the certified rate must meet the request.

use nalgebra::DMatrix;

use crate::check::{controller_conditions, decay_with, spectral_abscissa};
use crate::error::LmiError;
use crate::pdc::{
    first_settled, largest_feasible, synthesize, Accuracy, CoreFailure, Disk, Pairing, Spec,
    ATTEMPTS,
};
use crate::ts::{Premise, TsModel};

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Any gains meeting the constraints (regularised to keep them moderate).
    Feasibility,
    /// The largest decay rate, by bisection, up to `max_decay`.
    MaxDecay {
        /// Upper end of the search (rad/s).
        max_decay: f64,
    },
    /// The smallest proven bound on `||F_k||` (spectral norm) at the requested decay.
    MinGainNorm,
}

/// A controller synthesis problem.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerProblem {
    /// The TS model of the tracking error (eq. 12).
    pub model: TsModel,
    /// Requested decay rate `alpha >= 0` (rad/s).
    pub decay: f64,
    /// Optional bound on every `||F_k||`.
    pub gain_bound: Option<f64>,
    /// Optional disk pole region.
    pub disk: Option<Disk>,
    /// Objective.
    pub objective: Objective,
}

/// Synthesized PDC gains with their certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerDesign {
    /// `F_k` (`m x n`), one per vertex.
    pub gains: Vec<DMatrix<f64>>,
    /// Common Lyapunov matrix `P` (`V = x^T P x`).
    pub lyapunov: DMatrix<f64>,
    /// Decay rate `P` certifies for every vertex pair (>= the request).
    pub certified_decay: f64,
    /// The decay rate the LMIs were solved for (the request, or the bisection result).
    pub design_decay: f64,
    /// Proven bound on `||F_k||` (gain-bounded or min-norm problems).
    pub gain_norm_bound: Option<f64>,
    /// Eigenvalues of `A_i + B_i F_i` per vertex.
    pub vertex_eigenvalues: Vec<Vec<nalgebra::Complex<f64>>>,
    /// Clarabel's interior-point iterations for the SDP these gains come from (the last
    /// one of a bisection).
    pub solver_iterations: u32,
}

impl ControllerProblem {
    fn validate(&self) -> Result<(), LmiError> {
        if !(self.decay.is_finite() && self.decay >= 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "controller decay rate must be finite and >= 0, got {}",
                self.decay
            )));
        }
        if let Some(mu) = self.gain_bound {
            if !(mu.is_finite() && mu > 0.0) {
                return Err(LmiError::InvalidInput(format!(
                    "gain bound must be > 0, got {mu}"
                )));
            }
        }
        if let Some(d) = self.disk {
            if !(d.radius > 0.0 && d.center.is_finite() && d.center + d.radius <= 0.0) {
                return Err(LmiError::InvalidInput(format!(
                    "disk region (center {}, radius {}) must have radius > 0 and lie in the \
                     left half plane (center + radius <= 0)",
                    d.center, d.radius
                )));
            }
        }
        Ok(())
    }

    fn spec(&self, decay: f64, accuracy: Accuracy, feasibility_only: bool) -> Spec {
        Spec {
            decay,
            disk: self.disk,
            gain_bound: self.gain_bound,
            min_gain_norm: self.objective == Objective::MinGainNorm,
            accuracy,
            feasibility_only,
        }
    }

    fn what(&self, decay: f64) -> String {
        let mut s = format!("PDC controller with decay rate {decay} rad/s");
        if let Some(mu) = self.gain_bound {
            s += &format!(", gain norm <= {mu}");
        }
        if let Some(d) = self.disk {
            s += &format!(", poles in the disk |s - ({})| < {}", d.center, d.radius);
        }
        s
    }

    /// Solve once at `decay`, re-verify, or explain (`Err(None)`: infeasible). A fast
    /// solve comes first; if it fails numerically or its gains do not pass the
    /// verification, the problem is solved again to the tight tolerance.
    fn attempt(&self, decay: f64) -> Result<ControllerDesign, Option<LmiError>> {
        self.attempt_each(decay, &ATTEMPTS, false)
    }

    /// Whether `decay` is feasible (the gains found on the way are not the design's: the
    /// probe may solve the one-LMI reduction, see [`crate::pdc`]).
    pub fn feasible(&self, decay: f64) -> bool {
        self.attempt_each(decay, &ATTEMPTS, true).is_ok()
    }

    /// [`Self::attempt`] with the given accuracies, tried in turn while the solve fails
    /// numerically or its gains fail the verification (the last error is returned).
    fn attempt_each(
        &self,
        decay: f64,
        attempts: &[Accuracy],
        feasibility_only: bool,
    ) -> Result<ControllerDesign, Option<LmiError>> {
        first_settled(attempts, |accuracy| {
            self.attempt_with(decay, accuracy, feasibility_only)
        })
    }

    fn attempt_with(
        &self,
        decay: f64,
        accuracy: Accuracy,
        feasibility_only: bool,
    ) -> Result<ControllerDesign, Option<LmiError>> {
        let m = &self.model;
        let spec = self.spec(decay, accuracy, feasibility_only);
        let sol = match synthesize(&m.a, &m.b, Pairing::Tanaka, &spec) {
            Ok(s) => s,
            Err(CoreFailure::Infeasible) => return Err(None),
            Err(CoreFailure::Failed(d)) => {
                return Err(Some(LmiError::Numerical {
                    asked: self.what(decay),
                    detail: d,
                }))
            }
        };
        let Some(p) = sol.x.clone().try_inverse() else {
            return Err(Some(LmiError::Numerical {
                asked: self.what(decay),
                detail: "the Lyapunov matrix X returned is singular".into(),
            }));
        };
        let p = (&p + p.transpose()) * 0.5;
        let conds = controller_conditions(&m.a, &m.b, &sol.gains, Pairing::Tanaka);
        let certified = decay_with(&conds, &p);
        // the LMIs were solved with a margin: the certificate must meet the request
        if certified.is_nan() || certified < decay * (1.0 - 1e-6) - 1e-9 {
            return Err(Some(LmiError::Numerical {
                asked: self.what(decay),
                detail: format!(
                    "verification of the returned gains certifies only decay {certified:.6}"
                ),
            }));
        }
        let vertex_eigenvalues = (0..m.nvertices())
            .map(|i| {
                let h = &m.a[i] + &m.b[i] * &sol.gains[i];
                debug_assert!(spectral_abscissa(&h) < 0.0);
                h.complex_eigenvalues().iter().copied().collect()
            })
            .collect();
        Ok(ControllerDesign {
            gains: sol.gains,
            lyapunov: p,
            certified_decay: certified,
            design_decay: decay,
            gain_norm_bound: sol.gain_norm_bound,
            vertex_eigenvalues,
            solver_iterations: sol.iterations,
        })
    }

    /// This problem with one more scheduling variable `p in [min, max]` that scales the
    /// input, `B(z, p) = p B(z)`: the polytope of the model times `{min, max}`, with PDC
    /// gains on every new vertex (a controller that knows `p` schedules its gains on it).
    ///
    /// The new premise is appended last, so it is the most significant bit of the vertex
    /// index ([`crate::ts`]): vertices `0 .. n` are the model's at `p = min`, `n .. 2n` at
    /// `p = max`. Exact for a closed loop `x' = sum_i w_i(z) (A_i + p B_i F(z, p)) x`:
    /// `B` is affine in `p` and the memberships of `p` multiply those of `z`, so Tanaka's
    /// pairs over the product vertices cover every blend. The decay rate, gain bound,
    /// disk and objective are kept. Calls compose (each one doubles the vertices) with
    /// any other change of the model, since only [`ControllerProblem::model`] changes.
    ///
    /// The exoskeleton's assist-as-needed law scales the robot's torque by its
    /// assistance level `lambda in [lambda_min, 1]` (the elbow's assist-as-needed design in
    /// `elbow-lmi`).
    pub fn with_input_scaling(
        &self,
        name: &str,
        min: f64,
        max: f64,
    ) -> Result<ControllerProblem, LmiError> {
        let m = &self.model;
        let mut premises = m.premises.clone();
        premises.push(Premise::new(name, min, max));
        let a = [m.a.clone(), m.a.clone()].concat();
        let b =
            m.b.iter()
                .map(|b| b * min)
                .chain(m.b.iter().map(|b| b * max))
                .collect();
        Ok(ControllerProblem {
            model: TsModel::from_vertices(premises, a, b)?,
            ..self.clone()
        })
    }

    /// Solve the problem.
    pub fn solve(&self) -> Result<ControllerDesign, LmiError> {
        self.validate()?;
        let first = match self.attempt(self.decay) {
            Ok(d) => d,
            Err(Some(e)) => return Err(e),
            Err(None) => {
                // say what is achievable: the largest feasible decay below the request
                let achievable = if self.feasible(0.0) {
                    format!(
                        "largest feasible decay rate is about {:.4} rad/s",
                        largest_feasible(0.0, self.decay, |d| self.feasible(d))
                    )
                } else {
                    "not even plain stability (decay 0) is feasible with these constraints"
                        .to_string()
                };
                return Err(LmiError::Infeasible {
                    asked: self.what(self.decay),
                    achievable: Some(achievable),
                });
            }
        };
        match self.objective {
            Objective::MaxDecay { max_decay } => {
                let mut hi = (self.decay * 2.0).max(1.0).min(max_decay);
                let mut lo = self.decay;
                // grow the bracket until infeasible or at the cap
                while self.feasible(hi) {
                    lo = hi;
                    if hi >= max_decay {
                        break;
                    }
                    hi = (hi * 2.0).min(max_decay);
                }
                let best = largest_feasible(lo, hi, |d| self.feasible(d));
                if best <= self.decay {
                    return Ok(first);
                }
                // the design itself solves the full problem at the decay found
                self.attempt(best).map_err(|e| {
                    e.unwrap_or_else(|| LmiError::Numerical {
                        asked: self.what(best),
                        detail: "feasible by the one-LMI probe, infeasible in full".into(),
                    })
                })
            }
            _ => Ok(first),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::pendulum_controller;
    use crate::pdc::TIGHT;

    #[test]
    fn the_fast_solve_is_verified_like_the_tight_one() {
        let p = pendulum_controller(30.0);
        let fast = p.attempt_with(30.0, ATTEMPTS[0], false).unwrap();
        let tight = p.attempt_with(30.0, TIGHT, false).unwrap();
        for d in [&fast, &tight] {
            assert!(d.certified_decay >= 30.0 * (1.0 - 1e-6), "{d:?}");
        }
        assert!(fast.solver_iterations <= tight.solver_iterations);
        assert_eq!(p.solve().unwrap(), fast);
    }
}
