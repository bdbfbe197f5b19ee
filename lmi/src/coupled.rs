//! Observer gains for a loop in which the controller and the observer are coupled by
//! model mismatch, and the certificate of such a loop.
//!
//! # Why
//!
//! An observer built on a nominal model and a controller fed its estimate are separate
//! only when the plant is the nominal model: then the estimation error obeys its own
//! equation (`e' = (A - L C) e`), whatever the controller does, and the loop is stable
//! when both parts are. When the plant's parameters differ from the model's, the
//! estimate absorbs the mismatch (an estimated disturbance, such as the human torque,
//! takes up whatever the model gets wrong), the controller cancels the estimate, and
//! the two form one loop, which can be unstable although each part is certified on its
//! own. This module treats that loop as one TS system: for the plant at each parameter
//! vertex `j`, coordinates `(x_p, eps)` (the plant state, then the observer error), and
//! the loop matrix of the premise pair `(i, k)` (plant and observer model at vertex `i`,
//! gains `F_k`, `L_k`)
//!
//! ```text
//! A_ik^j - [0; L_k C] [0, I]        (L_k acting on the observer error alone)
//! ```
//!
//! where `A_ik^j` is the loop with the observer gain set to zero (built by the caller,
//! for the elbow `elbow_lmi::coupled`). With `P = diag(P_p, P_o)` and `W_k = P_o L_k`
//! the decay conditions
//!
//! ```text
//! He(P A_ik^j) - He([0; W_k C] [0, I]) + 2 alpha P < 0
//! ```
//!
//! with Tanaka's relaxation over the pairs, at every parameter vertex with one common
//! `P`, are linear in `(P_p, P_o, W_k)` for given controller gains, so the observer gains
//! are an SDP ([`CoupledObserverProblem`]). The block-diagonal `P` is what makes them
//! linear (the general `P` gives a bilinear matrix inequality); [`certify_coupled`]
//! searches a full `P` for given gains. Both are re-verified by eigenvalues from `P`
//! ([`crate::check::decay_with`]), like every design here.
//!
//! The conditions are affine in the loop matrices, so they hold for every blend of the
//! parameter vertices (also time-varying), as in [`crate::robust`].

use nalgebra::DMatrix;

use crate::check::{certify, decay_with, Certificate, Condition};
use crate::error::{check_finite, LmiError};
use crate::linexpr::LinMat;
use crate::pdc::{add_gain_regulariser, largest_feasible, pairs, Pairing};
use crate::scaling::Scaling;
use crate::sdp::{Sdp, SdpOutcome};

/// Margin of the strict inequalities in the scaled problem (entries of order one).
const EPS: f64 = 1e-4;

/// A coupled controller-observer loop over parameter vertices, the observer gain left
/// out (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledLoop {
    /// `a[j][i][k]`: the loop matrix at parameter vertex `j` for the premise pair
    /// `(i, k)` (every ordered pair), the observer gain zero, in coordinates
    /// `(x_p, eps)`.
    pub a: Vec<Vec<Vec<DMatrix<f64>>>>,
    /// The number of plant coordinates `x_p` (the first ones); the rest is the observer
    /// error `eps`.
    pub plant_states: usize,
    /// The observer's output matrix `C` (`p x n_o`).
    pub c: DMatrix<f64>,
}

impl CoupledLoop {
    /// Checks the dimensions: every parameter vertex has the same number of premise
    /// vertices, every matrix is square of size `plant_states + C`'s columns, finite.
    pub fn new(
        a: Vec<Vec<Vec<DMatrix<f64>>>>,
        plant_states: usize,
        c: DMatrix<f64>,
    ) -> Result<Self, LmiError> {
        let n = plant_states + c.ncols();
        let nv = a.first().map_or(0, Vec::len);
        if a.is_empty() || nv == 0 {
            return Err(LmiError::InvalidInput(
                "a coupled loop needs at least one parameter vertex and one premise vertex".into(),
            ));
        }
        if plant_states == 0 || c.nrows() == 0 || c.ncols() == 0 {
            return Err(LmiError::InvalidInput(format!(
                "a coupled loop needs plant states and an observer output: got {plant_states} \
                 plant states and C of {}x{}",
                c.nrows(),
                c.ncols()
            )));
        }
        check_finite("C", &c)?;
        for (j, vertex) in a.iter().enumerate() {
            if vertex.len() != nv || vertex.iter().any(|row| row.len() != nv) {
                return Err(LmiError::InvalidInput(format!(
                    "parameter vertex {j}: every vertex needs the loop matrix of each of the \
                     {nv} x {nv} premise pairs"
                )));
            }
            for (i, row) in vertex.iter().enumerate() {
                for (k, m) in row.iter().enumerate() {
                    let label = format!("loop matrix A_{i}{k} at parameter vertex {j}");
                    if m.shape() != (n, n) {
                        return Err(LmiError::InvalidInput(format!(
                            "{label} is {}x{}, expected {n}x{n}",
                            m.nrows(),
                            m.ncols()
                        )));
                    }
                    check_finite(&label, m)?;
                }
            }
        }
        Ok(Self { a, plant_states, c })
    }

    /// State dimension `n_p + n_o`.
    pub fn nx(&self) -> usize {
        self.a[0][0][0].nrows()
    }

    /// Premise vertices.
    pub fn npremise_vertices(&self) -> usize {
        self.a[0].len()
    }

    /// The loop of pair `(i, k)` at vertex `j` with the observer gains `l`.
    fn closed(&self, j: usize, i: usize, k: usize, l: &[DMatrix<f64>]) -> DMatrix<f64> {
        let np = self.plant_states;
        let mut h = self.a[j][i][k].clone();
        let lc = &l[k] * &self.c;
        let mut block = h.view_mut((np, np), (lc.nrows(), lc.ncols()));
        block -= lc;
        h
    }

    /// The Lyapunov conditions of the loop with observer gains `l` (one per premise
    /// vertex), Tanaka pairs at every parameter vertex.
    pub fn conditions(&self, l: &[DMatrix<f64>]) -> Vec<Condition> {
        let mut out = Vec::new();
        for j in 0..self.a.len() {
            for (i, k) in pairs(self.npremise_vertices(), Pairing::Tanaka) {
                let h = if i == k {
                    self.closed(j, i, i, l)
                } else {
                    (self.closed(j, i, k, l) + self.closed(j, k, i, l)) * 0.5
                };
                let label = if i == k {
                    format!("coupled loop {i}{i} at parameter vertex {j}")
                } else {
                    format!("coupled loop ({i}{k} + {k}{i})/2 at parameter vertex {j}")
                };
                out.push(Condition { label, h });
            }
        }
        out
    }

    /// Checks the gains' count and shape (`n_o x p`, finite).
    pub fn check_gains(&self, l: &[DMatrix<f64>]) -> Result<(), LmiError> {
        let shape = (self.c.ncols(), self.c.nrows());
        if l.len() != self.npremise_vertices() {
            return Err(LmiError::InvalidInput(format!(
                "{} observer gains for {} premise vertices",
                l.len(),
                self.npremise_vertices()
            )));
        }
        for (k, lk) in l.iter().enumerate() {
            if lk.shape() != shape {
                return Err(LmiError::InvalidInput(format!(
                    "observer gain L_{k} is {}x{}, expected {}x{}",
                    lk.nrows(),
                    lk.ncols(),
                    shape.0,
                    shape.1
                )));
            }
            check_finite(&format!("L_{k}"), lk)?;
        }
        Ok(())
    }
}

/// Observer gains that make a coupled loop decay at `decay` at every parameter vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledObserverProblem {
    /// The loop, the observer gain left out.
    pub model: CoupledLoop,
    /// Requested decay rate `alpha >= 0` (rad/s) of the whole loop.
    pub decay: f64,
}

/// Observer gains for a coupled loop, with their certificate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledObserverDesign {
    /// `L_k` (`n_o x p`), one per premise vertex.
    pub gains: Vec<DMatrix<f64>>,
    /// The block-diagonal `P` of the design (physical coordinates).
    pub lyapunov: DMatrix<f64>,
    /// Decay rate `P` certifies for the loop at every parameter vertex and pair.
    pub certified_decay: f64,
    /// Clarabel's interior-point iterations.
    pub solver_iterations: u32,
}

impl CoupledObserverProblem {
    fn what(&self, decay: f64) -> String {
        format!(
            "observer gains for the coupled loop over {} parameter vertices with decay rate \
             {decay} rad/s",
            self.model.a.len()
        )
    }

    /// Solves, re-verifies from `P`, or explains (an infeasible request reports the
    /// largest feasible decay rate).
    pub fn solve(&self) -> Result<CoupledObserverDesign, LmiError> {
        if !(self.decay.is_finite() && self.decay >= 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "the coupled loop's decay rate must be finite and >= 0, got {}",
                self.decay
            )));
        }
        match self.solve_at(self.decay) {
            Ok(Some(d)) => Ok(d),
            Ok(None) => {
                let achievable = if matches!(self.solve_at(0.0), Ok(Some(_))) {
                    let lo = largest_feasible(0.0, self.decay, |d| {
                        matches!(self.solve_at(d), Ok(Some(_)))
                    });
                    format!(
                        "largest feasible decay rate is about {lo:.4} rad/s with a \
                         block-diagonal Lyapunov matrix"
                    )
                } else {
                    "no observer gains stabilise the loop at every parameter vertex with a \
                     block-diagonal Lyapunov matrix (are the controller gains robust enough \
                     for the ranges?)"
                        .to_string()
                };
                Err(LmiError::Infeasible {
                    asked: self.what(self.decay),
                    achievable: Some(achievable),
                })
            }
            Err(e) => Err(e),
        }
    }

    /// One solve at `decay`: `Ok(None)` when infeasible.
    fn solve_at(&self, decay: f64) -> Result<Option<CoupledObserverDesign>, LmiError> {
        let model = &self.model;
        let (n, np) = (model.nx(), model.plant_states);
        let (no, p) = (n - np, model.c.nrows());
        let all: Vec<DMatrix<f64>> = model.a.iter().flatten().flatten().cloned().collect();
        let s = Scaling::balance(&all, &[], decay);
        let w = s.omega;
        // C~ = C D_o^-1 (the output left unscaled), so that L~ = D_o L / omega
        let c_t = DMatrix::from_fn(p, no, |r, q| model.c[(r, q)] / s.d[np + q]);
        let alpha = decay * (1.0 + 1e-4) / w;

        let mut sdp = Sdp::new();
        let pp = sdp.sym(np);
        let po = sdp.sym(no);
        let wk: Vec<LinMat> = (0..model.npremise_vertices())
            .map(|_| sdp.full(no, p))
            .collect();
        let big_p = LinMat::block2(&pp, &LinMat::zeros(np, no), &LinMat::zeros(no, np), &po);
        let eye = |k: usize| LinMat::constant(&DMatrix::identity(k, k));
        // homogeneous in (P, W): P >= I fixes the scale
        sdp.psd(big_p.add_scaled(&eye(n), -1.0));
        let gain_part = |k: usize| {
            LinMat::block2(
                &LinMat::zeros(np, np),
                &LinMat::zeros(np, no),
                &LinMat::zeros(no, np),
                &wk[k].postmul(&c_t),
            )
        };
        for vertex in &model.a {
            let term = |i: usize, k: usize| {
                big_p
                    .postmul(&s.state_matrix(&vertex[i][k]))
                    .add_scaled(&gain_part(k), -1.0)
                    .he()
            };
            for (i, k) in pairs(model.npremise_vertices(), Pairing::Tanaka) {
                let he = if i == k {
                    term(i, i)
                } else {
                    term(i, k).add(&term(k, i)).scale(0.5)
                };
                let y = he.add_scaled(&big_p, 2.0 * alpha);
                sdp.psd(y.scale(-1.0).add_scaled(&eye(n), -EPS));
            }
        }
        // moderate gains: the smallest |W_k| (and trace P_o) among the solutions
        let wt: Vec<LinMat> = wk.iter().map(LinMat::t).collect();
        add_gain_regulariser(&mut sdp, &po, &wt, no, p);
        let (sol, iterations) = match sdp.solve() {
            SdpOutcome::Solved { x, iterations, .. } => (x, iterations),
            SdpOutcome::Infeasible => return Ok(None),
            SdpOutcome::Failed(detail) => {
                return Err(LmiError::Numerical {
                    asked: self.what(decay),
                    detail,
                })
            }
        };
        let numerical = |detail: String| LmiError::Numerical {
            asked: self.what(decay),
            detail,
        };
        let po_t = po.eval(&sol);
        let Some(po_inv) = po_t.clone().try_inverse() else {
            return Err(numerical(
                "the Lyapunov block P_o returned is singular".into(),
            ));
        };
        let gains: Vec<DMatrix<f64>> = wk
            .iter()
            .map(|wkk| {
                let lt = &po_inv * wkk.eval(&sol);
                DMatrix::from_fn(no, p, |q, r| lt[(q, r)] / s.d[np + q] * w)
            })
            .collect();
        let lyapunov = s.unscale_lyapunov(&big_p.eval(&sol));
        let certified_decay = decay_with(&model.conditions(&gains), &lyapunov);
        if certified_decay < decay * (1.0 - 1e-6) {
            return Err(numerical(format!(
                "the returned gains' P certifies only decay {certified_decay:.6} rad/s"
            )));
        }
        Ok(Some(CoupledObserverDesign {
            gains,
            lyapunov,
            certified_decay,
            solver_iterations: iterations,
        }))
    }
}

/// The largest decay rate of a coupled loop with the given observer gains that one
/// common (full) Lyapunov matrix proves at every parameter vertex and pair.
pub fn certify_coupled(model: &CoupledLoop, l: &[DMatrix<f64>]) -> Result<Certificate, LmiError> {
    model.check_gains(l)?;
    certify(&model.conditions(l))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant `x_p' = -a x_p + eps_1` (a at two parameter vertices) observed through
    /// `eps' = A_o eps` with `A_o = [[0, 1], [0, 0]]` and `C = [1, 0]` (a double
    /// integrator's error), the plant driven by the observer error: a cascade that the
    /// observer gain alone must make fast.
    fn cascade(a: &[f64]) -> CoupledLoop {
        let loops = a
            .iter()
            .map(|&aj| {
                let m =
                    DMatrix::from_row_slice(3, 3, &[-aj, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
                vec![vec![m.clone(), m.clone()], vec![m.clone(), m]]
            })
            .collect();
        CoupledLoop::new(loops, 1, DMatrix::from_row_slice(1, 2, &[1.0, 0.0])).unwrap()
    }

    #[test]
    fn observer_gains_make_the_coupled_loop_decay_at_every_vertex() {
        let model = cascade(&[2.0, 5.0]);
        let d = CoupledObserverProblem {
            model: model.clone(),
            decay: 1.5,
        }
        .solve()
        .unwrap();
        assert!(
            d.certified_decay >= 1.5 * (1.0 - 1e-6),
            "{}",
            d.certified_decay
        );
        // independently: a full P found for these gains, and the eigenvalues
        let cert = certify_coupled(&model, &d.gains).unwrap();
        assert!(cert.decay >= 1.5 * (1.0 - 1e-3), "{cert:?}");
        for c in model.conditions(&d.gains) {
            assert!(crate::check::spectral_abscissa(&c.h) <= -1.5 * (1.0 - 1e-6));
        }
        // the plant's own rate bounds the loop's: 2 at the slow vertex
        match (CoupledObserverProblem { model, decay: 2.5 }).solve() {
            Err(LmiError::Infeasible { achievable, .. }) => {
                let a = achievable.unwrap();
                assert!(
                    a.contains("largest feasible decay rate is about 1.99"),
                    "{a}"
                );
            }
            other => panic!("expected infeasible, got {other:?}"),
        }
    }

    #[test]
    fn loops_and_gains_of_the_wrong_shape_are_refused_naming_them() {
        let m = DMatrix::<f64>::zeros(3, 3);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let e = CoupledLoop::new(vec![vec![vec![m.clone()]]], 2, c.clone()).unwrap_err();
        assert!(e.to_string().contains("expected 4x4"), "{e}");
        let e = CoupledLoop::new(vec![vec![vec![m.clone(), m.clone()]]], 1, c.clone());
        assert!(e.unwrap_err().to_string().contains("premise pairs"));
        let model = cascade(&[1.0]);
        let e = certify_coupled(&model, &[DMatrix::zeros(2, 1)]).unwrap_err();
        assert!(e.to_string().contains("1 observer gains for 2"), "{e}");
        let e = certify_coupled(&model, &[DMatrix::zeros(1, 2), DMatrix::zeros(2, 1)]);
        assert!(e.unwrap_err().to_string().contains("L_0 is 1x2"));
    }
}
