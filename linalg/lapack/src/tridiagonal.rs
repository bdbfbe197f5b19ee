//! Eigenvalues only of a small symmetric matrix: Householder reduction to tridiagonal
//! form, then implicit QL iterations with Wilkinson shifts on the tridiagonal matrix.
//!
//! This is the path of `?syevr` with `jobz = 'N'`, which is how Clarabel calls it (step
//! lengths and margins of its PSD cones need the smallest eigenvalue, several times per
//! interior-point iteration). It costs about `4/3 n^3` flops for the reduction and
//! `O(n^2)` for the iterations, where cyclic Jacobi needs several sweeps of `O(n^3)` each;
//! both are backward stable (eigenvalues exact for a matrix within `O(eps ||A||)`), which
//! is also LAPACK's guarantee for `?syevr`. The lower triangle is copied once from the
//! caller's triangle into a fixed-size array (the code is instantiated for every
//! `n <= 16`, and each reduction step for its column index, so the loops have constant
//! bounds), and nothing is allocated.
//!
//! * Scaling: the matrix is multiplied by a power of two that brings its largest entry
//!   into `[1/2, 2]` (sums of squares then neither overflow nor underflow entirely; the
//!   scaling rounds nothing) and the eigenvalues are divided by it at the end.
//! * Reduction: for `k = 0 .. n-3`, the reflector `H = I - tau v v^T`, `v = x - alpha e_1`,
//!   `tau = 2 / ||v||^2 = 1 / (||x|| (||x|| + |x_0|))`, that maps column `k` below the
//!   diagonal onto `alpha e_1`, `alpha = -sign(x_0) ||x||`, is applied from both sides to
//!   the trailing block as a rank-2 update `A <- A - (v w^T + w v^T)`,
//!   `w = p - (tau/2) (v^T p) v`, `p = tau A v` (LAPACK's `?sytd2`), on the lower triangle
//!   of the trailing block only. A column whose sum of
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
//!   `safe_min / eps` (where it would lose accuracy to underflow). An unreduced 2 x 2
//!   block is not iterated: its eigenvalues are taken in closed form (as LAPACK's
//!   `?lae2`), within a few ulps of the larger.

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

/// `sqrt(a^2 + b^2)` without overflow or underflow, inlined.
#[inline(always)]
fn hypot_inline<T: Real>(a: T, b: T) -> T {
    let (a, b) = (a.abs(), b.abs());
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    if big == T::zero() {
        T::zero()
    } else {
        let r = small / big;
        big * (T::one() + r * r).sqrt()
    }
}

/// [`hypot_inline`] out of line, for the rare branches where inlining it would only
/// cost the hot path registers.
#[cold]
#[inline(never)]
fn hypot<T: Real>(a: T, b: T) -> T {
    hypot_inline(a, b)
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
    // the lower triangle only, m[j][i] = A[i, j] for i >= j (the matrix stays symmetric
    // through the reduction, so the upper half would repeat it), read by columns from
    // the stored triangle. On the way the largest magnitude, and `zero` = the sum of
    // the entries times 0, which is NaN exactly if an entry is not finite (cheaper than
    // a finiteness test per entry)
    let mut m = [[T::zero(); N]; N];
    let (mut amax, mut zero) = (T::zero(), T::zero());
    let mut take = |x: T| {
        zero += x * T::zero();
        let ax = x.abs();
        amax = if ax > amax { ax } else { amax };
        x
    };
    // one loop per triangle, so that both have constant bounds
    if upper {
        for j in 0..N {
            let col = &a[j * lda..j * lda + N];
            for i in 0..=j {
                m[i][j] = take(col[i]);
            }
        }
    } else {
        for j in 0..N {
            let col = &a[j * lda..j * lda + N];
            for i in j..N {
                m[j][i] = take(col[i]);
            }
        }
    }
    if zero != T::zero() {
        return None;
    }
    if amax == T::zero() {
        w.fill(T::zero());
        return Some(());
    }
    let scale = pow2_scale(amax);
    if scale != T::one() {
        for (j, col) in m.iter_mut().enumerate() {
            for x in col[j..].iter_mut() {
                *x *= scale;
            }
        }
    }
    let eps = T::default_epsilon();
    // sums of squares at least this large lost nothing to underflow
    let safe: T = T::safe_min() / eps;
    let mut e = [T::zero(); N];
    // Householder reduction, one call per column with the column a constant, so that
    // every loop has constant bounds (unrolled) and runs over the trailing block only
    macro_rules! steps {
        ($($k:literal)*) => {
            $(
                if $k + 2 < N {
                    reduce_column::<T, N, $k>(&mut m, &mut e, safe);
                }
            )*
        };
    }
    steps!(0 1 2 3 4 5 6 7 8 9 10 11 12 13);
    let d: &mut [T; N] = w.try_into().expect("w.len() == N");
    for (i, di) in d.iter_mut().enumerate() {
        *di = m[i][i];
    }
    if N >= 2 {
        e[N - 2] = m[N - 2][N - 1];
    }
    ql(d, &mut e, eps, safe)?;
    if scale != T::one() {
        let inv = T::one() / scale;
        for x in d.iter_mut() {
            *x *= inv;
        }
    }
    Some(())
}

/// Step `K` of the Householder reduction of the lower triangle `m` (`m[j][i]`, `i >= j`):
/// the reflector `H = I - tau v v^T` that maps column `K` below the diagonal onto
/// `alpha e_1` is applied from both sides to the trailing block `K+1..N` as
/// `A22 <- A22 - (v w^T + w v^T)`; `e[K] = alpha`. Each sum runs over the same terms in
/// the same order as a full-length sum with zeros in the rows `0..=K` would (those add
/// exact zeros), and only the lower triangle is updated.
#[inline(always)]
fn reduce_column<T: Real, const N: usize, const K: usize>(
    m: &mut [[T; N]; N],
    e: &mut [T; N],
    safe: T,
) {
    let two = T::one() + T::one();
    let mut v = [T::zero(); N];
    let mut norm2 = T::zero();
    for i in K + 1..N {
        v[i] = m[K][i];
        norm2 += v[i] * v[i];
    }
    let x0 = v[K + 1];
    if norm2 < safe {
        // negligible (and its squares lose accuracy to underflow): already reduced
        e[K] = x0;
        return;
    }
    let norm = norm2.sqrt();
    let alpha = -with_sign(norm, x0);
    let tau = T::one() / (norm * (norm + x0.abs()));
    e[K] = alpha;
    v[K + 1] -= alpha;
    let mut tv = [T::zero(); N];
    for j in K + 1..N {
        tv[j] = tau * v[j];
    }
    // p = tau A22 v: p_i = sum_j A[i, j] (tau v_j), j ascending; A[i, j] is m[j][i] for
    // j < i and m[i][j] for j >= i
    let mut p = [T::zero(); N];
    for i in K + 1..N {
        let mut s = m[K + 1][i] * tv[K + 1];
        if i == K + 1 {
            for j in i + 1..N {
                s += m[i][j] * tv[j];
            }
        } else {
            for j in K + 2..i {
                s += m[j][i] * tv[j];
            }
            for j in i..N {
                s += m[i][j] * tv[j];
            }
        }
        p[i] = s;
    }
    // w = p - (tau/2) (v^T p) v, stored in p
    let mut vp = T::zero();
    for i in K + 1..N {
        vp += v[i] * p[i];
    }
    let kk = tau * vp / two;
    for i in K + 1..N {
        p[i] -= kk * v[i];
    }
    // A22 -= v w^T + w v^T, lower triangle
    for j in K + 1..N {
        let (vj, pj) = (v[j], p[j]);
        for i in j..N {
            m[j][i] -= v[i] * pj + p[i] * vj;
        }
    }
}

/// Whether `e[i]` is negligible against `d[i]` and `d[i + 1]` (the matrix splits there).
#[inline(always)]
fn negligible<T: Real>(e: T, d0: T, d1: T, eps: T) -> bool {
    e.abs() <= eps * (d0.abs() + d1.abs())
}

/// Eigenvalues of the symmetric tridiagonal matrix with diagonal `d` and sub-diagonal
/// `e` (`e[i]` couples `d[i]` and `d[i + 1]`; `e[N - 1]` is ignored), overwriting `d`;
/// `None` if the iteration did not converge. The entries are at most a small multiple of
/// 1 (the caller scaled them). An unreduced 2 x 2 block is closed by its eigenvalues in
/// closed form: one QL step and a scan cost more, and round no better.
fn ql<T: Real, const N: usize>(d: &mut [T; N], e: &mut [T; N], eps: T, safe: T) -> Option<()> {
    let two = T::one() + T::one();
    let mut l = 0;
    let mut steps = 0;
    while l < N {
        let mut mm = l;
        while mm + 1 < N {
            if negligible(e[mm], d[mm], d[mm + 1], eps) {
                break;
            }
            mm += 1;
        }
        if mm == l {
            l += 1;
            steps = 0;
            continue;
        }
        if mm == l + 1 {
            (d[l], d[l + 1]) = eigenvalues_2x2(d[l], e[l], d[l + 1], safe);
            e[l] = T::zero();
            l += 2;
            steps = 0;
            continue;
        }
        steps += 1;
        if steps > MAX_QL_STEPS_PER_VALUE {
            return None;
        }
        // Wilkinson shift from the leading 2 x 2 block of l..=mm; e[l] is not
        // negligible, so |g| < 1 / (2 eps) and g^2 + 1 cannot overflow. (r >= 1 takes
        // the sign of g by copysign, a -0 included: either sign is right for g = 0)
        let mut g = (d[l + 1] - d[l]) / (two * e[l]);
        let mut r = (g * g + T::one()).sqrt();
        g = d[mm] - d[l] + e[l] / (g + r.copysign(g));
        let (mut s, mut c, mut shift) = (T::one(), T::one(), T::zero());
        let mut deflated = false;
        for i in (l..mm).rev() {
            let f = s * e[i];
            let b = c * e[i];
            let r2 = f * f + g * g;
            r = if r2 >= safe {
                r2.sqrt()
            } else {
                hypot_inline(f, g)
            };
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
    Some(())
}

/// The eigenvalues of `[[a, b], [b, c]]` (`b` not negligible, entries at most a small
/// multiple of 1): the one of larger magnitude, `((a + c) +- sqrt((a - c)^2 + 4 b^2)) / 2`
/// with the sign of `a + c` (no cancellation), then the other as `(a c - b^2)` over it,
/// written as `(acmx / rt1) acmn - (b / rt1) b` so that each product is at most about 1;
/// both within a few ulps of the larger.
#[inline(always)]
fn eigenvalues_2x2<T: Real>(a: T, b: T, c: T, safe: T) -> (T, T) {
    let half = T::one() / (T::one() + T::one());
    let sm = a + c;
    let df = a - c;
    let tb = b + b;
    let q = df * df + tb * tb;
    let rt = if q >= safe { q.sqrt() } else { hypot(df, tb) };
    let (acmx, acmn) = if a.abs() > c.abs() { (a, c) } else { (c, a) };
    // rt >= |2 b| > 0, so rt1 != 0
    let rt1 = if sm < T::zero() {
        half * (sm - rt)
    } else {
        half * (sm + rt)
    };
    let rt2 = (acmx / rt1) * acmn - (b / rt1) * b;
    (rt1, rt2)
}
