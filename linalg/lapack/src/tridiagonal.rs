//! Eigenvalues only of a small symmetric matrix: Householder reduction to tridiagonal
//! form, then implicit QL iterations with Wilkinson shifts on the tridiagonal matrix.
//!
//! This is the path of `?syevr` with `jobz = 'N'`, which is how Clarabel calls it (step
//! lengths and margins of its PSD cones need the smallest eigenvalue, several times per
//! interior-point iteration). It costs about `4/3 n^3` flops for the reduction and
//! `O(n^2)` for the iterations, where cyclic Jacobi needs several sweeps of `O(n^3)` each;
//! both are backward stable (eigenvalues exact for a matrix within `O(eps ||A||)`), which
//! is also LAPACK's guarantee for `?syevr`. The matrix is copied once from the caller's
//! triangle into a fixed-size array (the code is instantiated for every `n <= 16`, so the
//! loops have constant bounds), and nothing is allocated.
//!
//! * Scaling: the matrix is multiplied by a power of two that brings its largest entry
//!   into `[1/2, 2]` (sums of squares then neither overflow nor underflow entirely; the
//!   scaling rounds nothing) and the eigenvalues are divided by it at the end.
//! * Reduction: for `k = 0 .. n-3`, the reflector `H = I - tau v v^T`, `v = x - alpha e_1`,
//!   `tau = 2 / ||v||^2 = 1 / (||x|| (||x|| + |x_0|))`, that maps column `k` below the
//!   diagonal onto `alpha e_1`, `alpha = -sign(x_0) ||x||`, is applied from both sides to
//!   the trailing block as a rank-2 update `A <- A - (v w^T + w v^T)`,
//!   `w = p - (tau/2) (v^T p) v`, `p = tau A v` (LAPACK's `?sytd2`). A column whose sum of
//!   squares is below `safe_min / eps` (norm about `1e-146` for `f64`, against
//!   `||A|| >= 1/2` after the scaling) is taken as already reduced: its entries below the
//!   sub-diagonal are dropped, a backward error far below `eps ||A||`, and `tau` cannot
//!   overflow. The diagonal is `d`, the sub-diagonal `e`.
//! * QL: for each leading index `l`, while the sub-diagonal `e[l]` is not negligible
//!   (`|e[m]| <= eps (|d[m]| + |d[m+1]|)` splits the matrix), one implicit QL step with the
//!   Wilkinson shift from the leading 2 x 2 block is chased from the bottom of the
//!   unreduced block `l..=m` up to `l` by plane rotations. After the scaling no quantity
//!   of the iteration can overflow, so the rotation lengths are plain `sqrt(f^2 + g^2)`,
//!   with an overflow/underflow-safe `hypot` only when the sum of squares is below
//!   `safe_min / eps` (where it would lose accuracy to underflow).

use crate::{pow2_scale, Real};

/// Largest size handled here (stack storage); larger matrices use nalgebra.
pub(crate) const MAX_N: usize = 16;

const MAX_QL_STEPS_PER_VALUE: usize = 60;

/// `|a| * sign(b)`.
#[inline(always)]
fn with_sign<T: Real>(a: T, b: T) -> T {
    if b >= T::zero() {
        a.abs()
    } else {
        -a.abs()
    }
}

/// `sqrt(a^2 + b^2)` without overflow or underflow.
#[cold]
#[inline(never)]
fn hypot<T: Real>(a: T, b: T) -> T {
    let (a, b) = (a.abs(), b.abs());
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    if big == T::zero() {
        T::zero()
    } else {
        let r = small / big;
        big * (T::one() + r * r).sqrt()
    }
}

/// The eigenvalues (unsorted) of the symmetric `n x n` (`n <= MAX_N`) column-major
/// matrix of which the `upper` (or lower) triangle is stored in `a` with leading
/// dimension `lda` (not modified), written to `w[..n]`. `None` if an entry is not
/// finite or the QL iteration did not converge.
pub(crate) fn sym_eigenvalues<T: Real>(
    n: usize,
    a: &[T],
    lda: usize,
    upper: bool,
    w: &mut [T],
) -> Option<()> {
    let w = &mut w[..n];
    match n {
        0 => Some(()),
        1 => fixed::<T, 1>(a, lda, upper, w),
        2 => fixed::<T, 2>(a, lda, upper, w),
        3 => fixed::<T, 3>(a, lda, upper, w),
        4 => fixed::<T, 4>(a, lda, upper, w),
        5 => fixed::<T, 5>(a, lda, upper, w),
        6 => fixed::<T, 6>(a, lda, upper, w),
        7 => fixed::<T, 7>(a, lda, upper, w),
        8 => fixed::<T, 8>(a, lda, upper, w),
        9 => fixed::<T, 9>(a, lda, upper, w),
        10 => fixed::<T, 10>(a, lda, upper, w),
        11 => fixed::<T, 11>(a, lda, upper, w),
        12 => fixed::<T, 12>(a, lda, upper, w),
        13 => fixed::<T, 13>(a, lda, upper, w),
        14 => fixed::<T, 14>(a, lda, upper, w),
        15 => fixed::<T, 15>(a, lda, upper, w),
        16 => fixed::<T, 16>(a, lda, upper, w),
        _ => panic!("sym_eigenvalues: n = {n} > {MAX_N}"),
    }
}

/// [`sym_eigenvalues`] for `n = N`; `w.len() == N`.
fn fixed<T: Real, const N: usize>(a: &[T], lda: usize, upper: bool, w: &mut [T]) -> Option<()> {
    let two = T::one() + T::one();
    // full symmetric copy, m[j][i] = A[i, j], from the stored triangle; largest entry and
    // finiteness on the way
    let mut m = [[T::zero(); N]; N];
    let (mut amax, mut finite) = (T::zero(), true);
    for j in 0..N {
        let col = &a[j * lda..j * lda + N];
        let (lo, hi) = if upper { (0, j + 1) } else { (j, N) };
        for i in lo..hi {
            let x = col[i];
            m[j][i] = x;
            m[i][j] = x;
            finite &= x.is_finite();
            if x.abs() > amax {
                amax = x.abs();
            }
        }
    }
    if !finite {
        return None;
    }
    if amax == T::zero() {
        w.fill(T::zero());
        return Some(());
    }
    let scale = pow2_scale(amax);
    if scale != T::one() {
        for col in m.iter_mut() {
            for x in col.iter_mut() {
                *x *= scale;
            }
        }
    }
    let eps = T::default_epsilon();
    // sums of squares at least this large lost nothing to underflow
    let safe: T = T::safe_min() / eps;
    let mut e = [T::zero(); N];
    // Householder reduction. `v` and `p` are full-length with zeros in the rows 0..=k, so
    // that every loop runs over 0..N (constant bounds, unrolled); the zero rows add exact
    // zeros, and the rank-2 update leaves the rows and columns 0..=k unchanged
    let mut v = [T::zero(); N];
    for k in 0..N.saturating_sub(2) {
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = if i > k { m[k][i] } else { T::zero() };
        }
        let norm2 = v.iter().fold(T::zero(), |s, &y| s + y * y);
        let x0 = v[k + 1];
        if norm2 < safe {
            // negligible (and its squares lose accuracy to underflow): already reduced
            e[k] = x0;
            continue;
        }
        let norm = norm2.sqrt();
        let alpha = -with_sign(norm, x0);
        let tau = T::one() / (norm * (norm + x0.abs()));
        e[k] = alpha;
        v[k + 1] -= alpha;
        // p = tau A v, by columns, restricted to the rows k+1..N
        let mut p = [T::zero(); N];
        for (col, &vj) in m.iter().zip(&v) {
            let vj = tau * vj;
            for (pi, &aij) in p.iter_mut().zip(col) {
                *pi += aij * vj;
            }
        }
        for (i, pi) in p.iter_mut().enumerate() {
            if i <= k {
                *pi = T::zero();
            }
        }
        // w = p - (tau/2) (v^T p) v, stored in p
        let vp = v
            .iter()
            .zip(&p)
            .fold(T::zero(), |s, (&vi, &pi)| s + vi * pi);
        let kk = tau * vp / two;
        for (pi, &vi) in p.iter_mut().zip(&v) {
            *pi -= kk * vi;
        }
        // A22 -= v w^T + w v^T
        for (col, (&vj, &pj)) in m.iter_mut().zip(v.iter().zip(&p)) {
            for ((aij, &vi), &pi) in col.iter_mut().zip(&v).zip(&p) {
                *aij -= vi * pj + pi * vj;
            }
        }
    }
    let d = w;
    for (i, di) in d.iter_mut().enumerate() {
        *di = m[i][i];
    }
    if N >= 2 {
        e[N - 2] = m[N - 2][N - 1];
    }
    // implicit QL; e[i] couples d[i] and d[i + 1], e[N - 1] = 0
    for l in 0..N {
        let mut steps = 0;
        loop {
            let mut mm = l;
            while mm + 1 < N {
                let dd = d[mm].abs() + d[mm + 1].abs();
                if e[mm].abs() <= eps * dd {
                    break;
                }
                mm += 1;
            }
            if mm == l {
                break;
            }
            steps += 1;
            if steps > MAX_QL_STEPS_PER_VALUE {
                return None;
            }
            // Wilkinson shift from the leading 2 x 2 block of l..=mm; e[l] is not
            // negligible, so |g| < 1 / (2 eps) and g^2 + 1 cannot overflow
            let mut g = (d[l + 1] - d[l]) / (two * e[l]);
            let mut r = (g * g + T::one()).sqrt();
            g = d[mm] - d[l] + e[l] / (g + with_sign(r, g));
            let (mut s, mut c, mut shift) = (T::one(), T::one(), T::zero());
            let mut deflated = false;
            for i in (l..mm).rev() {
                let f = s * e[i];
                let b = c * e[i];
                let r2 = f * f + g * g;
                r = if r2 >= safe { r2.sqrt() } else { hypot(f, g) };
                e[i + 1] = r;
                if r == T::zero() {
                    // underflow: the block splits at i + 1
                    d[i + 1] -= shift;
                    e[mm] = T::zero();
                    deflated = true;
                    break;
                }
                let inv = T::one() / r;
                s = f * inv;
                c = g * inv;
                g = d[i + 1] - shift;
                r = (d[i] - g) * s + two * c * b;
                shift = s * r;
                d[i + 1] = g + shift;
                g = c * r - b;
            }
            if deflated {
                continue;
            }
            d[l] -= shift;
            e[l] = g;
            e[mm] = T::zero();
        }
    }
    if scale != T::one() {
        let inv = T::one() / scale;
        for x in d.iter_mut() {
            *x *= inv;
        }
    }
    Some(())
}
