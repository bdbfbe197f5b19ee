//! Certificates: given gains, prove the closed-loop conditions, or say which one fails.
//!
//! A *condition* is a matrix `H` that must satisfy, for one common `P = P^T > 0`,
//!
//! ```text
//! H^T P + P H + 2 alpha P <= 0
//! ```
//!
//! For a PDC controller the conditions are `H_ii = A_i + B_i F_i` and, by Tanaka's
//! relaxation, `H_ik = (A_i + B_i F_k + A_k + B_k F_i) / 2` for `i < k`; for a TS observer
//! they are `H_i = A_i - L_i C`. If all hold, `V = x^T P x` satisfies `V' <= -2 alpha V`
//! along every blend of the vertex dynamics, so `alpha` is a certified decay rate.
//!
//! * [`decay_with`]: the largest `alpha` a *given* `P` certifies: with `P = L L^T`,
//!   `alpha(P) = min_H lambda_min(L^-1 (-(H^T P + P H)) L^-T) / 2` (a generalized
//!   eigenvalue, computed in balanced coordinates). This is how every synthesized gain is
//!   re-verified, independently of the solver's own claims.
//! * [`certify`]: the largest `alpha` for which *some* common `P` exists (bisection on
//!   an LMI feasibility problem; the set of feasible `alpha` is an interval), with the
//!   necessary bound `alpha <= min_H -max Re eig(H)` and a message naming the failing
//!   condition otherwise.

use nalgebra::DMatrix;

use crate::error::LmiError;
use crate::linexpr::LinMat;
use crate::pdc::{pairs, Pairing};
use crate::scaling::Scaling;
use crate::sdp::{Sdp, SdpOutcome};

/// One Lyapunov condition `H^T P + P H + 2 alpha P <= 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Which vertex pair it comes from, e.g. `"A_0 + B_0 F_1 (Tanaka pair 0,1)"`.
    pub label: String,
    /// The matrix `H`.
    pub h: DMatrix<f64>,
}

/// The conditions of a PDC controller (`pairing = Tanaka`) or of a TS observer written
/// as `A_i + B_i F_i` (`Matched`; pass `B = -C`-style data through [`observer_conditions`]).
pub fn controller_conditions(
    a: &[DMatrix<f64>],
    b: &[DMatrix<f64>],
    gains: &[DMatrix<f64>],
    pairing: Pairing,
) -> Vec<Condition> {
    pairs(a.len(), pairing)
        .into_iter()
        .map(|(i, k)| {
            if i == k {
                Condition {
                    label: format!("A_{i} + B_{i} F_{i}"),
                    h: &a[i] + &b[i] * &gains[i],
                }
            } else {
                Condition {
                    label: format!("(A_{i} + B_{i} F_{k} + A_{k} + B_{k} F_{i})/2"),
                    h: (&a[i] + &b[i] * &gains[k] + &a[k] + &b[k] * &gains[i]) * 0.5,
                }
            }
        })
        .collect()
}

/// The conditions `A_i - L_i C` of a TS observer.
pub fn observer_conditions(
    a: &[DMatrix<f64>],
    c: &DMatrix<f64>,
    gains: &[DMatrix<f64>],
) -> Vec<Condition> {
    a.iter()
        .zip(gains)
        .enumerate()
        .map(|(i, (ai, li))| Condition {
            label: format!("A_{i} - L_{i} C"),
            h: ai - li * c,
        })
        .collect()
}

/// Largest real part of the eigenvalues of `h`.
pub fn spectral_abscissa(h: &DMatrix<f64>) -> f64 {
    h.complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn balance_conditions(conds: &[Condition]) -> Scaling {
    let hs: Vec<DMatrix<f64>> = conds.iter().map(|c| c.h.clone()).collect();
    Scaling::balance(&hs, &[], 0.0)
}

/// The largest decay rate that the given `P` certifies for all conditions (negative if
/// `P` does not even prove stability; `-inf` if `P` is not positive definite).
///
/// The result never exceeds the necessary bound `min_H -max Re eig(H)`: with badly
/// scaled data (e.g. premise bounds of `1e7`) rounding can make the Lyapunov test claim
/// more than any `P` can prove, and such a claim must not pass as a certificate.
pub fn decay_with(conds: &[Condition], p: &DMatrix<f64>) -> f64 {
    let upper = conds
        .iter()
        .map(|c| -spectral_abscissa(&c.h))
        .fold(f64::INFINITY, f64::min);
    decay_with_lyapunov(conds, p).min(upper)
}

fn decay_with_lyapunov(conds: &[Condition], p: &DMatrix<f64>) -> f64 {
    let s = balance_conditions(conds);
    let pt = DMatrix::from_fn(p.nrows(), p.ncols(), |i, j| p[(i, j)] / (s.d[i] * s.d[j]));
    let pt = (&pt + pt.transpose()) * 0.5;
    let Some(chol) = pt.clone().cholesky() else {
        return f64::NEG_INFINITY;
    };
    let l = chol.l();
    let Some(linv) = l.clone().try_inverse() else {
        return f64::NEG_INFINITY;
    };
    conds
        .iter()
        .map(|c| {
            let ht = s.state_matrix(&c.h);
            let q = -(ht.transpose() * &pt + &pt * &ht);
            let g = &linv * q * linv.transpose();
            let g = (&g + g.transpose()) * 0.5;
            g.symmetric_eigenvalues().min() / 2.0 * s.omega
        })
        .fold(f64::INFINITY, f64::min)
}

/// Is there a common `P` for decay `alpha`? Returns it (physical coordinates).
pub fn common_lyapunov(conds: &[Condition], alpha: f64) -> Option<DMatrix<f64>> {
    let s = balance_conditions(conds);
    common_lyapunov_scaled(conds, alpha, &s)
}

fn common_lyapunov_scaled(conds: &[Condition], alpha: f64, s: &Scaling) -> Option<DMatrix<f64>> {
    let n = conds.first()?.h.nrows();
    let eye = LinMat::constant(&DMatrix::identity(n, n));
    let mut sdp = Sdp::new();
    let p = sdp.sym(n);
    sdp.cost_trace(&p);
    sdp.psd(p.add_scaled(&eye, -1.0));
    let at = alpha / s.omega;
    for c in conds {
        let ht = s.state_matrix(&c.h);
        // -(H~^T P~ + P~ H~ + 2 alpha~ P~) - eps I >= 0
        let y = p.postmul(&ht).he().add_scaled(&p, 2.0 * at);
        sdp.psd(y.scale(-1.0).add_scaled(&eye, -1e-7));
    }
    match sdp.solve() {
        SdpOutcome::Solved { x, .. } => {
            let pt = p.eval(&x);
            Some(DMatrix::from_fn(n, n, |i, j| pt[(i, j)] * s.d[i] * s.d[j]))
        }
        _ => None,
    }
}

/// A proof that the conditions hold with a common Lyapunov matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    /// Largest certified decay rate `alpha` (rad/s), within the bisection tolerance.
    pub decay: f64,
    /// The common Lyapunov matrix `P` that certifies it (physical coordinates).
    pub lyapunov: DMatrix<f64>,
    /// Necessary bound: `min_H -max Re eig(H)`; no `P` can certify more.
    pub decay_upper_bound: f64,
    /// Per condition: label, spectral abscissa of `H`, decay certified by `P` alone.
    pub per_condition: Vec<(String, f64, f64)>,
}

/// Find the largest decay rate with a common Lyapunov matrix (relative tolerance
/// `1e-3`). Fails with a message naming the failing condition when even `alpha = 0`
/// (plain stability) cannot be certified.
pub fn certify(conds: &[Condition]) -> Result<Certificate, LmiError> {
    if conds.is_empty() {
        return Err(LmiError::InvalidInput("no conditions to certify".into()));
    }
    for c in conds {
        crate::error::check_finite(&c.label, &c.h)?;
    }
    let mut upper = f64::INFINITY;
    let mut worst = 0;
    for (k, c) in conds.iter().enumerate() {
        let a = -spectral_abscissa(&c.h);
        if a < upper {
            upper = a;
            worst = k;
        }
    }
    if upper <= 0.0 {
        return Err(LmiError::Infeasible {
            asked: "a common Lyapunov matrix (stability)".into(),
            achievable: Some(format!(
                "{} is not Hurwitz (eigenvalue with real part {:.6e})",
                conds[worst].label, -upper
            )),
        });
    }
    let s = balance_conditions(conds);
    let Some(mut best) = common_lyapunov_scaled(conds, 0.0, &s) else {
        return Err(LmiError::Infeasible {
            asked: "a common Lyapunov matrix (stability)".into(),
            achievable: Some(format!(
                "every condition is Hurwitz (slowest: {}, decay {:.6}), but no common P \
                 exists for all of them together",
                conds[worst].label, upper
            )),
        });
    };
    let mut lo = decay_with(conds, &best).max(0.0);
    let mut hi = upper;
    while hi - lo > 1e-3 * hi {
        let mid = 0.5 * (lo + hi);
        match common_lyapunov_scaled(conds, mid, &s) {
            Some(p) => {
                lo = decay_with(conds, &p).max(mid);
                best = p;
            }
            None => hi = mid,
        }
    }
    let decay = decay_with(conds, &best);
    let per_condition = conds
        .iter()
        .map(|c| {
            let one = [c.clone()];
            (
                c.label.clone(),
                spectral_abscissa(&c.h),
                decay_with(&one, &best),
            )
        })
        .collect();
    Ok(Certificate {
        decay,
        lyapunov: best,
        decay_upper_bound: upper,
        per_condition,
    })
}
