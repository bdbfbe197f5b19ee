//! Diagonal scaling of state, input and time, so that the LMIs Clarabel sees have
//! entries of order one.
//!
//! The observer of the paper has gains up to `2e5`: written in the physical units, its
//! LMI mixes entries of `1`, `1/(m l^2) ~ 15` and a Lyapunov matrix whose entries span
//! many decades, and an interior-point solver then stops on numerical grounds although
//! the problem is comfortably feasible. A change of coordinates fixes that without
//! changing the problem:
//!
//! ```text
//! x~ = D x,   u~ = G u,   t~ = omega t      (D, G positive diagonal)
//! A~ = D A D^-1 / omega,  B~ = D B G^-1 / omega,  alpha~ = alpha / omega
//! X~ = D X D,   M~ = G M D,   F = G^-1 F~ D
//! ```
//!
//! `A X + B M + (.)^T + 2 alpha X < 0` holds iff `A~ X~ + B~ M~ + (.)^T + 2 alpha~ X~ < 0`
//! (congruence with `D` and division by `omega > 0`), so feasibility and gains are
//! unchanged. The scales are chosen by *geometric balancing*: with `d = log D`,
//! `g = log G`, `l = log omega`, least squares on every non-zero entry
//!
//! ```text
//! log|A_ij| + d_i - d_j - l = 0,    log|B_ij| + d_i - g_j - l = 0,    log alpha - l = 0
//! ```
//!
//! (magnitudes are the largest over the vertices), plus a small ridge on `d`, `g` that
//! fixes the common offset. For a chain of integrators this makes every link exactly 1.

use nalgebra::{DMatrix, DVector};

/// A diagonal change of coordinates (state `D`, input `G`, time `omega`).
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// State scale `D` (diagonal entries).
    pub d: DVector<f64>,
    /// Input scale `G` (diagonal entries).
    pub g: DVector<f64>,
    /// Time scale `omega`.
    pub omega: f64,
}

impl Scaling {
    /// The identity scaling for `n` states and `m` inputs.
    pub fn identity(n: usize, m: usize) -> Self {
        Scaling {
            d: DVector::from_element(n, 1.0),
            g: DVector::from_element(m, 1.0),
            omega: 1.0,
        }
    }

    /// Balance the vertex matrices `a` (n x n) and `b` (n x m, may be empty) for a decay
    /// rate `alpha` (ignored when not positive).
    pub fn balance(a: &[DMatrix<f64>], b: &[DMatrix<f64>], alpha: f64) -> Self {
        let n = a[0].nrows();
        let m = b.first().map_or(0, |bi| bi.ncols());
        let nu = n + m + 1; // unknowns: d (n), g (m), l
        let mag = |mats: &[DMatrix<f64>], i: usize, j: usize| {
            mats.iter().map(|x| x[(i, j)].abs()).fold(0.0, f64::max)
        };
        let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let v = mag(a, i, j);
                if v > 0.0 {
                    let mut r = vec![(n + m, -1.0)];
                    if i != j {
                        r.push((i, 1.0));
                        r.push((j, -1.0));
                    }
                    rows.push((r, -v.ln()));
                }
            }
            for j in 0..m {
                let v = mag(b, i, j);
                if v > 0.0 {
                    rows.push((vec![(i, 1.0), (n + j, -1.0), (n + m, -1.0)], -v.ln()));
                }
            }
        }
        if alpha > 0.0 {
            rows.push((vec![(n + m, -1.0)], -alpha.ln()));
        }
        if rows.is_empty() {
            return Scaling::identity(n, m);
        }
        // normal equations (J^T J + ridge) y = J^T r
        let mut jtj = DMatrix::<f64>::zeros(nu, nu);
        let mut jtr = DVector::<f64>::zeros(nu);
        for (r, rhs) in &rows {
            for &(p, vp) in r {
                jtr[p] += vp * rhs;
                for &(q, vq) in r {
                    jtj[(p, q)] += vp * vq;
                }
            }
        }
        for k in 0..n + m {
            jtj[(k, k)] += 1e-6;
        }
        jtj[(n + m, n + m)] += 1e-9;
        let Some(y) = jtj.cholesky().map(|c| c.solve(&jtr)) else {
            return Scaling::identity(n, m);
        };
        // keep the scales within a sane range
        let e = |v: f64| v.clamp(-30.0, 30.0).exp();
        Scaling {
            d: DVector::from_fn(n, |i, _| e(y[i])),
            g: DVector::from_fn(m, |j, _| e(y[n + j])),
            omega: e(y[n + m]),
        }
    }

    /// `D A D^-1 / omega`.
    pub fn state_matrix(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
            a[(i, j)] * self.d[i] / self.d[j] / self.omega
        })
    }

    /// `D B G^-1 / omega`.
    pub fn input_matrix(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(b.nrows(), b.ncols(), |i, j| {
            b[(i, j)] * self.d[i] / self.g[j] / self.omega
        })
    }

    /// Gain back in physical coordinates: `F = G^-1 F~ D`.
    pub fn unscale_gain(&self, f: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(f.nrows(), f.ncols(), |i, j| {
            f[(i, j)] * self.d[j] / self.g[i]
        })
    }

    /// `X = D^-1 X~ D^-1`.
    pub fn unscale_gram(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| {
            x[(i, j)] / (self.d[i] * self.d[j])
        })
    }

    /// A Lyapunov matrix back in physical coordinates, symmetrised: `P = D P~ D`
    /// (`V = x~^T P~ x~` with `x~ = D x`).
    pub fn unscale_lyapunov(&self, pt: &DMatrix<f64>) -> DMatrix<f64> {
        let p = DMatrix::from_fn(pt.nrows(), pt.ncols(), |i, j| {
            pt[(i, j)] * self.d[i] * self.d[j]
        });
        (&p + p.transpose()) * 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_chain_is_balanced_to_unit_links() {
        // x1' = x2, x2' = 15 x3, x3' = x4, x4' = x5, u enters x2 with gain 15
        let mut a = DMatrix::zeros(5, 5);
        a[(0, 1)] = 1.0;
        a[(1, 2)] = 15.0;
        a[(2, 3)] = 1.0;
        a[(3, 4)] = 1.0;
        let mut b = DMatrix::zeros(5, 1);
        b[(1, 0)] = 15.0;
        let s = Scaling::balance(&[a.clone()], &[b.clone()], 20.0);
        assert!((s.omega - 20.0).abs() < 1e-3 * 20.0);
        let at = s.state_matrix(&a);
        for (i, j) in [(0, 1), (1, 2), (2, 3), (3, 4)] {
            assert!((at[(i, j)] - 1.0).abs() < 1e-3, "{at}");
        }
        // gain round trip
        let f = DMatrix::from_row_slice(1, 5, &[1.0, 2.0, 3.0, 4.0, 5.0]);
        let ft = DMatrix::from_fn(1, 5, |i, j| f[(i, j)] * s.g[i] / s.d[j]);
        assert!((s.unscale_gain(&ft) - f).abs().max() < 1e-12);
    }
}
