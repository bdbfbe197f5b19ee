//! Jacobi methods for the small matrices of Clarabel's PSD cones.
//!
//! Clarabel calls `?syevr` and `?gesdd` on matrices of the cone's size (5 x 5 for the
//! observer LMI) several times per interior-point iteration. For such sizes the cyclic
//! Jacobi eigenvalue method and the one-sided (Hestenes) Jacobi SVD are both faster than
//! a general Householder + QR decomposition (no heap-allocated decomposition objects) and
//! at least as accurate (Jacobi methods are the most accurate known for symmetric
//! eigenvalues and singular values). Larger matrices go to nalgebra.
//!
//! * Eigen: repeat sweeps over all `(p, q)`, `p < q`, applying the rotation
//!   `A <- J^T A J` that zeroes `A[p, q]` (`t = tan(phi)` solves
//!   `t^2 + 2 t theta - 1 = 0`, `theta = (A[q,q] - A[p,p]) / (2 A[p,q])`), accumulating
//!   `V <- V J`, until the off-diagonal mass is below `(eps ||A||_F)^2`.
//! * SVD (`m >= n`): rotate pairs of columns of `U = A` (and `V = I`) until all are
//!   mutually orthogonal (to `sqrt(m) eps` relative, LAPACK's `?gesvj` criterion); then `s_j = ||U[:, j]||`, `U[:, j] /= s_j`. Columns with
//!   `s_j <= max(m, n) eps s_max` count as zero and are completed to an orthonormal set by Gram-Schmidt on unit vectors.

use crate::Real;

/// Largest size handled here; larger matrices use nalgebra.
pub(crate) const MAX_N: usize = 16;

const MAX_SWEEPS: usize = 60;

/// Eigen-decomposition of the symmetric `n x n` column-major `a` (full storage,
/// overwritten). On success returns the eigenvalues (unsorted, `a`'s diagonal) and, if
/// `v` is given, writes the eigenvectors into its columns. `None` if not converged.
pub(crate) fn sym_eigen<T: Real>(n: usize, a: &mut [T], mut v: Option<&mut [T]>) -> Option<()> {
    if let Some(v) = v.as_deref_mut() {
        for j in 0..n {
            for i in 0..n {
                v[i + j * n] = if i == j { T::one() } else { T::zero() };
            }
        }
    }
    let frob2: T = a.iter().fold(T::zero(), |s, &x| s + x * x);
    let eps = T::default_epsilon();
    let tol = eps * eps * frob2;
    for _ in 0..MAX_SWEEPS {
        let mut off = T::zero();
        for q in 1..n {
            for p in 0..q {
                off += a[p + q * n] * a[p + q * n];
            }
        }
        if off <= tol || off == T::zero() {
            return Some(());
        }
        for q in 1..n {
            for p in 0..q {
                let apq = a[p + q * n];
                if apq == T::zero() {
                    continue;
                }
                let two = T::one() + T::one();
                let theta = (a[q + q * n] - a[p + p * n]) / (two * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + T::one()).sqrt());
                let t = if theta == T::zero() { T::one() } else { t };
                let c = T::one() / (t * t + T::one()).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k + p * n], a[k + q * n]);
                    a[k + p * n] = c * akp - s * akq;
                    a[k + q * n] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p + k * n], a[q + k * n]);
                    a[p + k * n] = c * apk - s * aqk;
                    a[q + k * n] = s * apk + c * aqk;
                }
                a[p + q * n] = T::zero();
                a[q + p * n] = T::zero();
                if let Some(v) = v.as_deref_mut() {
                    for k in 0..n {
                        let (vkp, vkq) = (v[k + p * n], v[k + q * n]);
                        v[k + p * n] = c * vkp - s * vkq;
                        v[k + q * n] = s * vkp + c * vkq;
                    }
                }
            }
        }
    }
    None
}

/// One-sided Jacobi SVD of the `m x n` (`m >= n`) column-major `u` (overwritten by the
/// left singular vectors), with `v` (`n x n`) receiving the right singular vectors and
/// `s` the singular values, all unsorted. `None` if not converged.
pub(crate) fn svd_tall<T: Real>(
    m: usize,
    n: usize,
    u: &mut [T],
    v: &mut [T],
    s: &mut [T],
) -> Option<()> {
    for j in 0..n {
        for i in 0..n {
            v[i + j * n] = if i == j { T::one() } else { T::zero() };
        }
    }
    let eps = T::default_epsilon();
    // LAPACK's ?gesvj criterion: columns p, q count as orthogonal once
    // |u_p . u_q| <= sqrt(m) eps ||u_p|| ||u_q||
    let tol = T::workspace_size(m).sqrt() * eps;
    let two = T::one() + T::one();
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for q in 1..n {
            for p in 0..q {
                // columns p < q of U (and V) as two disjoint slices
                let (left, right) = u.split_at_mut(q * m);
                let (up, uq) = (&mut left[p * m..p * m + m], &mut right[..m]);
                let (mut al, mut be, mut ga) = (T::zero(), T::zero(), T::zero());
                for (&x, &y) in up.iter().zip(uq.iter()) {
                    al += x * x;
                    be += y * y;
                    ga += x * y;
                }
                if ga == T::zero() || ga.abs() <= tol * (al * be).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (be - al) / (two * ga);
                let t = zeta.signum() / (zeta.abs() + (T::one() + zeta * zeta).sqrt());
                let t = if zeta == T::zero() { T::one() } else { t };
                let c = T::one() / (T::one() + t * t).sqrt();
                let sn = c * t;
                for (x, y) in up.iter_mut().zip(uq.iter_mut()) {
                    let (a, b) = (*x, *y);
                    *x = c * a - sn * b;
                    *y = sn * a + c * b;
                }
                let (left, right) = v.split_at_mut(q * n);
                let (vp, vq) = (&mut left[p * n..p * n + n], &mut right[..n]);
                for (x, y) in vp.iter_mut().zip(vq.iter_mut()) {
                    let (a, b) = (*x, *y);
                    *x = c * a - sn * b;
                    *y = sn * a + c * b;
                }
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let smax = (0..n)
        .map(|j| {
            (0..m)
                .fold(T::zero(), |acc, k| acc + u[k + j * m] * u[k + j * m])
                .sqrt()
        })
        .fold(T::zero(), |a, b| if b > a { b } else { a });
    // normalise the non-zero columns first, zero the others, then complete those: the
    // completion must see the final (unit or zero) columns
    let mut zero_cols = Vec::new();
    for j in 0..n {
        let nrm = (0..m)
            .fold(T::zero(), |acc, k| acc + u[k + j * m] * u[k + j * m])
            .sqrt();
        s[j] = nrm;
        // numerical rank threshold, as LAPACK: max(m, n) eps s_max
        if nrm > T::workspace_size(m.max(n)) * eps * smax && nrm > T::zero() {
            for k in 0..m {
                u[k + j * m] /= nrm;
            }
        } else {
            s[j] = T::zero();
            for k in 0..m {
                u[k + j * m] = T::zero();
            }
            zero_cols.push(j);
        }
    }
    for j in zero_cols {
        complete_column(m, j, u, n);
    }
    Some(())
}

/// Replace column `j` of `u` by a unit vector orthogonal to the other normalised columns
/// (those with index `< ncols`, except `j`), by Gram-Schmidt on unit vectors `e_k`.
fn complete_column<T: Real>(m: usize, j: usize, u: &mut [T], ncols: usize) {
    for e in 0..m {
        let mut w: Vec<T> = (0..m)
            .map(|k| if k == e { T::one() } else { T::zero() })
            .collect();
        for _ in 0..2 {
            for c in (0..ncols).filter(|&c| c != j) {
                let d = (0..m).fold(T::zero(), |acc, k| acc + w[k] * u[k + c * m]);
                for k in 0..m {
                    w[k] -= d * u[k + c * m];
                }
            }
        }
        let nrm = w.iter().fold(T::zero(), |acc, &x| acc + x * x).sqrt();
        let half = T::one() / (T::one() + T::one());
        if nrm > half {
            for k in 0..m {
                u[k + j * m] = w[k] / nrm;
            }
            return;
        }
    }
}
