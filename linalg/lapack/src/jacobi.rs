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
//! * Square SVD up to 8 x 8 ([`svd_square`], Clarabel's `?gesdd` calls): the same method
//!   on fixed-size stack arrays, with column norms carried through the rotations within a
//!   sweep, and the sorted result written straight into the caller's outputs.

use crate::{pow2_scale, Real};

/// Largest size handled here; larger matrices use nalgebra.
pub(crate) const MAX_N: usize = 16;

const MAX_SWEEPS: usize = 60;

/// The tangent `t` of the Jacobi rotation for `zeta = cot(2 theta)`: the root of smaller
/// magnitude of `t^2 + 2 zeta t - 1 = 0`, `sign(zeta) / (|zeta| + sqrt(1 + zeta^2))`,
/// and `1` for `zeta = 0`. Beyond `big_zeta = 1 / sqrt(eps)` it is `1 / (2 zeta)`, the
/// same to working precision, where `zeta^2` could overflow (and the rotation stall).
#[inline(always)]
fn jacobi_tangent<T: Real>(zeta: T, big_zeta: T) -> T {
    let one = T::one();
    if zeta == T::zero() {
        one
    } else if zeta.abs() > big_zeta {
        one / ((one + one) * zeta)
    } else {
        zeta.signum() / (zeta.abs() + (one + zeta * zeta).sqrt())
    }
}

/// The one-sided Jacobi rotation of a pair of columns with squared norms `al`, `be` and
/// inner product `ga`: `None` if they are already orthogonal to `tol`
/// (`|ga| <= tol sqrt(al be)`, LAPACK's `?gesvj` criterion), else `(t, c, s)`, the
/// tangent, cosine and sine that make them orthogonal.
#[inline(always)]
fn column_rotation<T: Real>(al: T, be: T, ga: T, tol: T, big_zeta: T) -> Option<(T, T, T)> {
    if ga == T::zero() || ga.abs() <= tol * (al * be).sqrt() {
        return None;
    }
    let zeta = (be - al) / ((T::one() + T::one()) * ga);
    let t = jacobi_tangent(zeta, big_zeta);
    let c = T::one() / (T::one() + t * t).sqrt();
    Some((t, c, c * t))
}

/// `1 / sqrt(eps)`: see [`jacobi_tangent`].
fn big_zeta<T: Real>() -> T {
    T::one() / T::default_epsilon().sqrt()
}

/// `(x, y) <- (c x - s y, s x + c y)`, elementwise.
#[inline(always)]
fn rotate<T: Real>(x: &mut [T], y: &mut [T], c: T, s: T) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (p, q) = (*a, *b);
        *a = c * p - s * q;
        *b = s * p + c * q;
    }
}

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
    let big = big_zeta::<T>();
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
                let t = jacobi_tangent(theta, big);
                let c = T::one() / (t * t + T::one()).sqrt();
                let s = t * c;
                {
                    // columns p < q as two disjoint slices
                    let (left, right) = a.split_at_mut(q * n);
                    rotate(&mut left[p * n..p * n + n], &mut right[..n], c, s);
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p + k * n], a[q + k * n]);
                    a[p + k * n] = c * apk - s * aqk;
                    a[q + k * n] = s * apk + c * aqk;
                }
                a[p + q * n] = T::zero();
                a[q + p * n] = T::zero();
                if let Some(v) = v.as_deref_mut() {
                    let (left, right) = v.split_at_mut(q * n);
                    rotate(&mut left[p * n..p * n + n], &mut right[..n], c, s);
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
    let big = big_zeta::<T>();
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
                let Some((_, c, sn)) = column_rotation(al, be, ga, tol, big) else {
                    continue;
                };
                rotated = true;
                rotate(up, uq, c, sn);
                let (left, right) = v.split_at_mut(q * n);
                rotate(&mut left[p * n..p * n + n], &mut right[..n], c, sn);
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

/// Largest square size of [`svd_square`] (fixed-size arrays, loops of constant length).
pub(crate) const SQUARE_MAX_N: usize = 8;

/// Where [`svd_square`] writes: `s` (descending), and optionally `U` and `V^T` as
/// `(slice, leading dimension)`, LAPACK layout.
pub(crate) struct SvdOut<'a, T> {
    /// Singular values, descending.
    pub s: &'a mut [T],
    /// Left singular vectors by columns.
    pub u: Option<(&'a mut [T], usize)>,
    /// Right singular vectors by rows.
    pub vt: Option<(&'a mut [T], usize)>,
}

/// One-sided Jacobi SVD of the square `n x n` (`n <= SQUARE_MAX_N`) column-major `a`
/// (leading dimension `lda`, not modified), sorted and written to `out`. The same
/// rotations, convergence test and rank threshold as [`svd_tall`], on stack arrays, with
/// two savings: the matrix is first scaled by a power of two bringing its largest entry
/// into `[1/2, 2]` (so squared column norms neither overflow nor, for columns that
/// matter, underflow; undone exactly at the end), and within a sweep the squared column
/// norms are updated through each rotation (`|u_p|^2 - t g`, `|u_q|^2 + t g`, Rutishauser)
/// instead of recomputed. They are recomputed at the start of every sweep, so the final
/// sweep, which rotates nothing and ends the iteration, tests orthogonality with exact
/// norms. `None` if an entry is not finite or the iteration did not converge; `out` is then
/// untouched.
pub(crate) fn svd_square<T: Real>(n: usize, a: &[T], lda: usize, out: SvdOut<'_, T>) -> Option<()> {
    match n {
        0 => Some(()),
        1 => square::<T, 1>(a, lda, out),
        2 => square::<T, 2>(a, lda, out),
        3 => square::<T, 3>(a, lda, out),
        4 => square::<T, 4>(a, lda, out),
        5 => square::<T, 5>(a, lda, out),
        6 => square::<T, 6>(a, lda, out),
        7 => square::<T, 7>(a, lda, out),
        8 => square::<T, 8>(a, lda, out),
        _ => panic!("svd_square: n = {n} > {SQUARE_MAX_N}"),
    }
}

/// `x . y`.
#[inline(always)]
fn dot<T: Real, const N: usize>(x: &[T; N], y: &[T; N]) -> T {
    let mut s = T::zero();
    for k in 0..N {
        s += x[k] * y[k];
    }
    s
}

/// [`svd_square`] for `n = N`.
fn square<T: Real, const N: usize>(a: &[T], lda: usize, out: SvdOut<'_, T>) -> Option<()> {
    // u[j] = column j of A; largest entry and finiteness on the way
    let mut u = [[T::zero(); N]; N];
    let (mut amax, mut finite) = (T::zero(), true);
    for (j, col) in u.iter_mut().enumerate() {
        col.copy_from_slice(&a[j * lda..j * lda + N]);
        for &x in col.iter() {
            finite &= x.is_finite();
            if x.abs() > amax {
                amax = x.abs();
            }
        }
    }
    if !finite {
        return None;
    }
    let scale = if amax > T::zero() {
        pow2_scale(amax)
    } else {
        T::one()
    };
    if scale != T::one() {
        for x in u.iter_mut().flatten() {
            *x *= scale;
        }
    }
    let mut v = [[T::zero(); N]; N];
    for (j, col) in v.iter_mut().enumerate() {
        col[j] = T::one();
    }
    let eps = T::default_epsilon();
    // as svd_tall: |u_p . u_q| <= sqrt(n) eps ||u_p|| ||u_q||
    let tol = T::workspace_size(N).sqrt() * eps;
    let big = big_zeta::<T>();
    let mut nrm2 = [T::zero(); N];
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        for (x, col) in nrm2.iter_mut().zip(&u) {
            *x = dot(col, col);
        }
        let mut rotated = false;
        for q in 1..N {
            for p in 0..q {
                let ga = dot(&u[p], &u[q]);
                let (al, be) = (nrm2[p], nrm2[q]);
                let Some((t, c, sn)) = column_rotation(al, be, ga, tol, big) else {
                    continue;
                };
                rotated = true;
                let (left, right) = u.split_at_mut(q);
                rotate(&mut left[p], &mut right[0], c, sn);
                let (left, right) = v.split_at_mut(q);
                rotate(&mut left[p], &mut right[0], c, sn);
                nrm2[p] = al - t * ga;
                nrm2[q] = be + t * ga;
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
    // the last sweep rotated nothing: nrm2 holds the exact squared norms
    let mut s = [T::zero(); N];
    for (x, &y) in s.iter_mut().zip(&nrm2) {
        *x = y.sqrt();
    }
    let smax = s.iter().fold(T::zero(), |a, &b| if b > a { b } else { a });
    let threshold = T::workspace_size(N) * eps * smax;
    let mut zero = [false; N];
    for ((sj, uj), zj) in s.iter_mut().zip(u.iter_mut()).zip(zero.iter_mut()) {
        // numerical rank threshold, as LAPACK: max(m, n) eps s_max
        if *sj > threshold && *sj > T::zero() {
            for x in uj.iter_mut() {
                *x /= *sj;
            }
        } else {
            *sj = T::zero();
            *uj = [T::zero(); N];
            *zj = true;
        }
    }
    // normalise first, then complete: the completion must see the final columns
    for (j, &zj) in zero.iter().enumerate() {
        if zj {
            complete_fixed(j, &mut u);
        }
    }
    // descending order (stable, so ties keep the column order)
    let mut order = [0usize; N];
    for (k, o) in order.iter_mut().enumerate() {
        *o = k;
    }
    for i in 1..N {
        let mut k = i;
        while k > 0 && s[order[k - 1]] < s[order[k]] {
            order.swap(k - 1, k);
            k -= 1;
        }
    }
    let inv = T::one() / scale;
    for (o, &p) in order.iter().enumerate() {
        out.s[o] = s[p] * inv;
    }
    if let Some((uo, ldu)) = out.u {
        for (o, &p) in order.iter().enumerate() {
            uo[o * ldu..o * ldu + N].copy_from_slice(&u[p]);
        }
    }
    if let Some((vto, ldvt)) = out.vt {
        for (o, &p) in order.iter().enumerate() {
            for (j, &x) in v[p].iter().enumerate() {
                vto[o + j * ldvt] = x;
            }
        }
    }
    Some(())
}

/// [`complete_column`] on the fixed-size columns of [`square`].
fn complete_fixed<T: Real, const N: usize>(j: usize, u: &mut [[T; N]; N]) {
    let half = T::one() / (T::one() + T::one());
    for e in 0..N {
        let mut w = [T::zero(); N];
        w[e] = T::one();
        for _ in 0..2 {
            for (c, col) in u.iter().enumerate() {
                if c != j {
                    let d = dot(&w, col);
                    for (x, &y) in w.iter_mut().zip(col) {
                        *x -= d * y;
                    }
                }
            }
        }
        let nrm = dot(&w, &w).sqrt();
        if nrm > half {
            for x in w.iter_mut() {
                *x /= nrm;
            }
            u[j] = w;
            return;
        }
    }
}
