//! The synthesis LMIs shared by the controller and (through duality) the observer.
//!
//! For vertices `(A_i, B_i)` and PDC gains `F_k`, the closed loop is
//! `x' = sum_i sum_k w_i w_k (A_i + B_i F_k) x`. With `X = P^-1 > 0`, `M_k = F_k X`,
//!
//! ```text
//! Y_ik = A_i X + B_i M_k + X A_i^T + M_k^T B_i^T + 2 alpha X
//! ```
//!
//! and the conditions are (eq. 6-7 with the decay rate, and Tanaka's relaxation):
//!
//! ```text
//! X > 0,   Y_ii < 0 (every i),   Y_ik + Y_ki <= 0 (every i < k)          [Tanaka]
//! X > 0,   Y_ii < 0 (every i)                                            [Matched]
//! ```
//!
//! `Matched` is the observer's structure (gain `L_i` always acts with vertex `i`). Any
//! solution certifies `V = x^T P x` decreasing at rate `2 alpha`: `||x(t)|| <= c e^{-alpha t}`.
//!
//! When all vertices share one input matrix `B` and differ only in its range,
//! `A_i = A_0 + B K_i` (the paper's elbow controller, `B = [0, 1/(m l^2)]^T`, and its
//! observer through duality, where `sin(th)/th` multiplies the measured angle), the gains
//! are written `F_k = F_0 - K_k` (`M_k = M_0 - K_k X`): every pair then has the same
//! closed loop and only the LMI of pair `(0, 0)` is imposed. That is exact: the full
//! problem is feasible iff this one is (its pair `(0, 0)` is one of the full problem's
//! LMIs). But restricting the gains to that form changes the regulariser's optimum
//! (below): for the paper's observer it puts every pole of both vertices at exactly
//! `-alpha`, a slower and less accurate estimator than the full problem's. So only
//! feasibility probes use it (`Spec::feasibility_only`: the bisections for the largest
//! feasible decay), whose gains are not returned, and never with a gain bound or the
//! minimal-norm objective, which constrain each gain separately.
//!
//! Optional constraints:
//! * disk pole region `|s - c| < r` (Chilali-Gahinet), per vertex pair, relaxed the same
//!   way: `[[-r X, (A_i X + B_i M_k) - c X], [(.)^T, -r X]] < 0`;
//! * gain bound `||F_k|| <= mu` through `[[X, M_k^T], [M_k, mu^2 I]] >= 0` with `X >= I`
//!   (both written in the scaled coordinates of [`crate::scaling`]).
//!
//! Strict inequalities become margins `<= -eps I` in the scaled problem, whose entries
//! are of order one. Without an explicit objective the solution is regularised: the
//! problem minimises `t + 1e-3 trace(X~)/n` with `||vec(M~_k)||_2 <= t` (second-order
//! cones), which bounds the scaled gains (`||F~_k|| <= t` since `X~ >= I`) and keeps the
//! answer away from the numerically useless corners of the feasible set (and the
//! observer free of needlessly fast poles).

use nalgebra::DMatrix;

use crate::error::LmiError;
use crate::linexpr::{Affine, LinMat};
use crate::scaling::Scaling;
use crate::sdp::{Sdp, SdpOutcome, TIGHT_TOLERANCE};

/// Which vertex/gain pairs must satisfy the LMIs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    /// All pairs `(i, k)`, combined by Tanaka's relaxation (PDC controller).
    Tanaka,
    /// Only `(i, i)`: gain `i` always acts with vertex `i` (TS observer).
    Matched,
}

/// A disk pole region `{ s : |s - center| < radius }` of the complex plane.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Disk {
    /// Centre on the real axis (negative for a stable region), rad/s.
    pub center: f64,
    /// Radius, rad/s.
    pub radius: f64,
}

/// The specification handed to [`synthesize`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spec {
    pub decay: f64,
    pub disk: Option<Disk>,
    pub gain_bound: Option<f64>,
    pub min_gain_norm: bool,
    /// How accurately to solve ([`Accuracy`]); [`TIGHT`] is used instead with a gain
    /// bound or the minimal-norm objective, whose proven bound is read from the solution.
    /// Callers try [`ATTEMPTS`] in turn, re-verifying the gains after each solve.
    pub accuracy: Accuracy,
    /// A feasibility probe: only whether the LMIs are feasible matters, not which gains
    /// come back, so the one-LMI reduction of input-matched vertices may be used.
    pub feasibility_only: bool,
}

/// How one solve of a synthesis goes: Clarabel's stopping tolerances and a margin on
/// the requested decay rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Accuracy {
    /// Clarabel's `tol_feas`: the primal and dual residuals at which it may stop.
    pub feasibility: f64,
    /// Clarabel's `tol_gap_abs` and `tol_gap_rel`: how near the regulariser's optimum.
    pub gap: f64,
    /// The LMIs are posed for the decay rate `decay (1 + decay_margin)`, so that a solve
    /// stopped early still certifies `decay` when its gains are re-verified.
    pub decay_margin: f64,
}

/// The accurate solve: every tolerance at [`TIGHT_TOLERANCE`], no decay margin. Its
/// verdict on feasibility is final.
pub(crate) const TIGHT: Accuracy = Accuracy {
    feasibility: TIGHT_TOLERANCE,
    gap: TIGHT_TOLERANCE,
    decay_margin: 0.0,
};

/// The fast solve, tried first.
///
/// * Residuals to `1e-5`: the LMIs' residuals stay ten times below their margin [`EPS`].
/// * The regulariser to `3e-4` of its optimum. It only picks one point of the feasible
///   set, and its optimum is flat: the gains already depended on Clarabel's path at
///   `1e-5` (posting the controller's 2x2 LMIs as second-order cones moved its `F_k` by
///   2e-4 relative: `lmi design elbow-lmi/examples/elbow.toml` before and after commit
///   77ea7a1), and stopping at `3e-4` moves `F_k` by 4e-4 and `L_i` by about 1 %
///   (Frobenius; the same command before and after commit 15290ec).
/// * The decay rate asked with a relative margin of `3e-4`: an iterate stopped that
///   early misses the requested rate by about 1e-4 relative (the elbow observer certified
///   14.9991 of 15), which the margin covers (it certifies 15.0036).
///
/// On the elbow problem this saves one iteration of each design (controller 7 -> 6,
/// observer 12 -> 11); a loose solve also skips iterative refinement (see
/// [`crate::sdp::Sdp::solve_with`]). If it is infeasible (the margin may be what makes
/// it so) or its gains fail the verification, the [`TIGHT`] solve decides.
pub(crate) const FAST: Accuracy = Accuracy {
    feasibility: 1e-5,
    gap: 3e-4,
    decay_margin: 3e-4,
};

/// The solves a synthesis tries in turn: a fast one, then, if it fails numerically, is
/// infeasible with its margin, or its gains do not pass the re-verification, a tight
/// one.
pub(crate) const ATTEMPTS: [Accuracy; 2] = [FAST, TIGHT];

/// Runs `attempt` (solve and re-verify, `Err(None)`: infeasible) at each of `attempts`
/// in turn while it fails numerically or in verification (`Err(Some(_))`); the last
/// result is returned.
pub(crate) fn first_settled<T>(
    attempts: &[Accuracy],
    mut attempt: impl FnMut(Accuracy) -> Result<T, Option<LmiError>>,
) -> Result<T, Option<LmiError>> {
    let mut last = Err(Some(LmiError::InvalidInput(
        "no accuracy to solve to".into(),
    )));
    for &accuracy in attempts {
        last = attempt(accuracy);
        if !matches!(last, Err(Some(_))) {
            break;
        }
    }
    last
}

/// The largest decay rate in `[lo, hi]` that `feasible` accepts, `lo` being accepted
/// (bisection to 1e-3 relative).
pub(crate) fn largest_feasible(mut lo: f64, mut hi: f64, feasible: impl Fn(f64) -> bool) -> f64 {
    while hi - lo > 1e-3 * hi.max(1e-3) {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Solution in physical coordinates.
#[derive(Debug, Clone)]
pub(crate) struct CoreSolution {
    /// `F_k`, `m x n`.
    pub gains: Vec<DMatrix<f64>>,
    /// `X` (so `P = X^-1` for the controller), physical coordinates.
    pub x: DMatrix<f64>,
    /// Upper bound on every `||F_k||` proven by the LMIs, when requested.
    pub gain_norm_bound: Option<f64>,
    /// Clarabel's interior-point iterations.
    pub iterations: u32,
}

/// Why [`synthesize`] gave no solution.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CoreFailure {
    Infeasible,
    Failed(String),
}

/// Margin for strict inequalities in the scaled problem.
const EPS: f64 = 1e-4;

/// The gain regulariser of the syntheses: minimise `t + 1e-3 trace(X~)/n` with
/// `||vec(M~_k)||_2 <= t` for every `M~_k` (`m x n`), second-order cones (see
/// [`synthesize`] for why the weight on `t` dominates).
pub(crate) fn add_gain_regulariser(sdp: &mut Sdp, x: &LinMat, mk: &[LinMat], n: usize, m: usize) {
    let t = sdp.vars(1);
    sdp.cost(t, 1.0);
    sdp.cost_trace(&x.scale(1e-3 / n as f64));
    for mkk in mk {
        let mut cone = vec![Affine::new(0.0, &[(t, 1.0)])];
        for c in 0..n {
            for r in 0..m {
                cone.push(mkk.at(r, c));
            }
        }
        sdp.soc(cone);
    }
}

/// The vertex-pair index list for a pairing.
pub(crate) fn pairs(nv: usize, pairing: Pairing) -> Vec<(usize, usize)> {
    let mut p = Vec::new();
    for i in 0..nv {
        p.push((i, i));
        if pairing == Pairing::Tanaka {
            for k in i + 1..nv {
                p.push((i, k));
            }
        }
    }
    p
}

/// `K_i` with `A_i = A_0 + B K_i` for every vertex, if all vertices share one input
/// matrix `B` (of full column rank) and differ only in its range; `None` otherwise.
///
/// Then the gains `F_k = F_0 - K_k` make every closed-loop pair the same matrix,
/// `A_i + B F_k (+ A_k + B F_i) = (2) (A_0 + B F_0)`, so the LMIs of all pairs, matched
/// or Tanaka, and of the disk region, coincide with the one of pair `(0, 0)`. Solving
/// that one LMI is exact, not conservative: any solution of the full problem satisfies
/// it, and any solution of it gives gains satisfying the full problem. This is the
/// paper's observer: the premise `sin(th)/th` enters `A_o` only through the measured
/// angle's column, so `L_i C` can cancel the difference between the vertices.
fn input_matched_offsets(a: &[DMatrix<f64>], b: &[DMatrix<f64>]) -> Option<Vec<DMatrix<f64>>> {
    let b0 = &b[0];
    let scale = b0.norm().max(f64::MIN_POSITIVE);
    if b.iter().any(|bi| (bi - b0).norm() > 1e-12 * scale) {
        return None;
    }
    let gram = (b0.transpose() * b0).cholesky()?;
    a.iter()
        .map(|ai| {
            let d = ai - &a[0];
            let k = gram.solve(&(b0.transpose() * &d));
            let residual = (&d - b0 * &k).norm();
            (residual <= 1e-12 * d.norm()).then_some(k)
        })
        .collect()
}

/// Solves the PDC LMIs of `spec` for the vertices `(a_i, b_i)` (scaled, solved, and the
/// gains unscaled; not yet re-verified: the callers do that).
pub(crate) fn synthesize(
    a: &[DMatrix<f64>],
    b: &[DMatrix<f64>],
    pairing: Pairing,
    spec: &Spec,
) -> Result<CoreSolution, CoreFailure> {
    let nv = a.len();
    let n = a[0].nrows();
    let m = b[0].ncols();
    let scaling = Scaling::balance(a, b, spec.decay);
    let w = scaling.omega;
    let at: Vec<_> = a.iter().map(|x| scaling.state_matrix(x)).collect();
    let bt: Vec<_> = b.iter().map(|x| scaling.input_matrix(x)).collect();
    let bounded = spec.gain_bound.is_some() || spec.min_gain_norm;
    let accuracy = if bounded { TIGHT } else { spec.accuracy };
    let alpha = spec.decay * (1.0 + accuracy.decay_margin) / w;
    let eye = |k: usize| LinMat::constant(&DMatrix::identity(k, k));

    // Vertices that differ only in the range of a common input matrix need one LMI, not
    // one per pair (see `input_matched_offsets`); gain bounds are per gain, so then every
    // gain keeps its own variable and every pair its LMI.
    let offsets = if bounded || !spec.feasibility_only {
        None
    } else {
        input_matched_offsets(&at, &bt)
    };

    let mut sdp = Sdp::new();
    let x = sdp.sym(n);
    let mk: Vec<LinMat> = match &offsets {
        // M_k = M_0 - K_k X, i.e. F_k = F_0 - K_k
        Some(k) => {
            let m0 = sdp.full(m, n);
            k.iter()
                .map(|kk| m0.add_scaled(&x.premul(kk), -1.0))
                .collect()
        }
        None => (0..nv).map(|_| sdp.full(m, n)).collect(),
    };
    let ax_bm = |i: usize, k: usize| x.premul(&at[i]).add(&mk[k].premul(&bt[i]));
    let dmax = scaling.d.max();

    // normalisation: X~ >= I, or (for gain bounds) X >= I / dmax^2 in physical units
    if bounded {
        let dhat = DMatrix::from_diagonal(&scaling.d.map(|d| (d / dmax).powi(2)));
        sdp.psd(x.add_scaled(&LinMat::constant(&dhat), -1.0));
    } else {
        sdp.psd(x.add_scaled(&eye(n), -1.0));
    }

    let lmi_pairs = if offsets.is_some() {
        vec![(0, 0)]
    } else {
        pairs(nv, pairing)
    };
    for &(i, k) in &lmi_pairs {
        // -(Y_ik [+ Y_ki]) - eps I >= 0
        let mut y = ax_bm(i, k).he().add_scaled(&x, 2.0 * alpha);
        if i != k {
            y = y.add(&ax_bm(k, i).he().add_scaled(&x, 2.0 * alpha));
        }
        sdp.psd(y.scale(-1.0).add_scaled(&eye(n), -EPS));
        if let Some(disk) = spec.disk {
            let (c, r) = (disk.center / w, disk.radius / w);
            let mut off = ax_bm(i, k).add_scaled(&x, -c);
            let mut diag = x.scale(r);
            if i != k {
                off = off.add(&ax_bm(k, i).add_scaled(&x, -c));
                diag = diag.scale(2.0);
            }
            let blk = LinMat::block2(&diag, &off, &off.t(), &diag);
            sdp.psd(blk.add_scaled(&eye(2 * n), -EPS));
        }
    }

    let mut s_var = None;
    if bounded {
        // [[X~, M~^T], [M~, s G^2]] >= 0  =>  ||F_k||^2 <= s dmax^2
        let g2 = DMatrix::from_diagonal(&scaling.g.map(|g| g * g));
        let s_block = match spec.gain_bound {
            Some(mu) if !spec.min_gain_norm => LinMat::constant(&(g2 * (mu * mu / (dmax * dmax)))),
            _ => {
                let s = sdp.vars(1);
                sdp.cost(s, 1.0);
                s_var = Some(s);
                LinMat::diag_var(g2.diagonal().as_slice(), s)
            }
        };
        for mkk in &mk {
            sdp.psd(LinMat::block2(&x, &mkk.t(), mkk, &s_block));
        }
        if let (Some(mu), Some(s)) = (spec.gain_bound, s_var) {
            // min-norm objective with a bound as well: s <= mu^2 / dmax^2
            let cap = DMatrix::from_element(1, 1, mu * mu / (dmax * dmax));
            sdp.psd(LinMat::constant(&cap).add_scaled(&LinMat::scalar_identity(1, s, 1.0), -1.0));
        }
    } else {
        // regulariser: min t + 1e-3 trace(X~)/n with ||vec(M~_k)||_2 <= t (second-order
        // cones: much cheaper than PSD blocks). With X~ >= I this bounds the scaled gains,
        // ||F~_k|| <= ||M~_k|| ||X~^-1|| <= t. The weight on t must dominate: with equal
        // weights the optimum trades a small X~ for a large M~ and the observer got a
        // pole at -3700 rad/s (PSD blocks [[X~, M~^T], [M~, t I]] avoid it too, at five
        // times the cost).
        add_gain_regulariser(&mut sdp, &x, &mk, n, m);
    }

    let (sol, iterations) = match sdp.solve_with(accuracy.feasibility, accuracy.gap) {
        SdpOutcome::Solved {
            x: v, iterations, ..
        } => (v, iterations),
        SdpOutcome::Infeasible if accuracy.decay_margin > 0.0 => {
            return Err(CoreFailure::Failed(format!(
                "infeasible with the fast solve's decay margin (decay {})",
                spec.decay * (1.0 + accuracy.decay_margin)
            )))
        }
        SdpOutcome::Infeasible => return Err(CoreFailure::Infeasible),
        SdpOutcome::Failed(s) => return Err(CoreFailure::Failed(s)),
    };
    let xt = x.eval(&sol);
    let Some(xinv) = xt.clone().try_inverse() else {
        return Err(CoreFailure::Failed("singular X".into()));
    };
    let gains = mk
        .iter()
        .map(|mkk| scaling.unscale_gain(&(mkk.eval(&sol) * &xinv)))
        .collect();
    let gain_norm_bound = if bounded {
        Some(match s_var {
            Some(s) => (sol[s].max(0.0)).sqrt() * dmax,
            None => spec.gain_bound.unwrap_or(f64::INFINITY),
        })
    } else {
        None
    };
    Ok(CoreSolution {
        gains,
        x: scaling.unscale_gram(&xt),
        gain_norm_bound,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(decay: f64) -> Spec {
        Spec {
            decay,
            disk: None,
            gain_bound: None,
            min_gain_norm: false,
            accuracy: TIGHT,
            feasibility_only: false,
        }
    }

    /// `x1' = -2 x1` is not reachable from the input, so no gains give a decay above 2;
    /// the vertices differ in the input's row only (`A_1 = A_0 + B [3, 0.5]`).
    fn stabilisable_pair() -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        let a0 = DMatrix::from_row_slice(2, 2, &[-2.0, 0.0, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let a1 = &a0 + &b * DMatrix::from_row_slice(1, 2, &[3.0, 0.5]);
        (vec![a0, a1], vec![b.clone(), b])
    }

    #[test]
    fn a_request_only_the_fast_margin_makes_infeasible_is_settled_by_the_tight_solve() {
        // the largest decay is 2: at 1.9997 the fast solve's margin asks 2.0003
        let (a, b) = stabilisable_pair();
        let solve = |decay: f64| {
            first_settled(&ATTEMPTS, |accuracy| {
                let s = Spec {
                    accuracy,
                    ..spec(decay)
                };
                match synthesize(&a, &b, Pairing::Tanaka, &s) {
                    Ok(sol) => Ok((accuracy, sol)),
                    Err(CoreFailure::Infeasible) => Err(None),
                    Err(CoreFailure::Failed(d)) => Err(Some(LmiError::InvalidInput(d))),
                }
            })
        };
        let fast_alone = synthesize(
            &a,
            &b,
            Pairing::Tanaka,
            &Spec {
                accuracy: FAST,
                ..spec(1.9997)
            },
        );
        match fast_alone {
            Err(CoreFailure::Failed(d)) => assert!(d.contains("decay margin"), "{d}"),
            other => panic!("expected the margin to make it infeasible: {other:?}"),
        }
        let (accuracy, _) = solve(1.9997).expect("feasible without the margin");
        assert_eq!(accuracy, TIGHT);
        // beyond 2 the tight solve's infeasibility is the answer
        assert!(matches!(solve(2.01), Err(None)));
    }

    #[test]
    fn offsets_are_found_only_in_the_range_of_a_common_input() {
        let (a, b) = stabilisable_pair();
        let k = input_matched_offsets(&a, &b).expect("input-matched vertices");
        assert!((&k[1] - DMatrix::from_row_slice(1, 2, &[3.0, 0.5])).norm() < 1e-12);
        assert!(k[0].norm() == 0.0);
        // a difference outside the range of B (row 0) is not input-matched
        let mut a2 = a.clone();
        a2[1][(0, 1)] = 0.1;
        assert!(input_matched_offsets(&a2, &b).is_none());
        // nor are vertices with different input matrices
        let mut b2 = b.clone();
        b2[1][(1, 0)] = 2.0;
        assert!(input_matched_offsets(&a, &b2).is_none());
    }

    #[test]
    fn one_lmi_is_feasible_exactly_when_all_pairs_are() {
        // the reduction is exact: reduced and full problems agree on both sides of the
        // largest achievable decay (2), for both pairings, and the reduced gains make
        // every vertex closed loop the same matrix
        let (a, b) = stabilisable_pair();
        for pairing in [Pairing::Tanaka, Pairing::Matched] {
            for (decay, feasible) in [(1.8, true), (2.2, false)] {
                for reduce in [true, false] {
                    let probe = Spec {
                        feasibility_only: reduce,
                        ..spec(decay)
                    };
                    let r = synthesize(&a, &b, pairing, &probe);
                    assert!(
                        if feasible {
                            r.is_ok()
                        } else {
                            matches!(r, Err(CoreFailure::Infeasible))
                        },
                        "{pairing:?} decay {decay} reduce {reduce}: {r:?}"
                    );
                    if let (Ok(sol), true) = (&r, reduce) {
                        let h0 = &a[0] + &b[0] * &sol.gains[0];
                        let h1 = &a[1] + &b[1] * &sol.gains[1];
                        assert!((&h0 - &h1).norm() < 1e-9 * h0.norm(), "{h0} vs {h1}");
                    }
                }
            }
        }
    }
}
