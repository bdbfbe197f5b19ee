//! Eigenvalues only of a small symmetric matrix: Householder reduction to tridiagonal
//! form, then implicit QL iterations with Wilkinson shifts on the tridiagonal matrix.
//!
//! This is the path of `?syevr` with `jobz = 'N'`, which is how Clarabel calls it (step
//! lengths and margins of its PSD cones need the smallest eigenvalue, several times per
//! interior-point iteration). It costs about `4/3 n^3` flops for the reduction and
//! `O(n^2)` for the iterations, where cyclic Jacobi needs several sweeps of `O(n^3)` each;
//! both are backward stable (eigenvalues exact for a matrix within `O(eps ||A||)`), which
//! is also LAPACK's guarantee for `?syevr`.
//!
//! * Scaling: the matrix is multiplied by a power of two that brings its largest entry
//!   into `[1/2, 2]` (sums of squares then neither overflow nor underflow entirely; the
//!   scaling rounds nothing) and the eigenvalues are divided by it at the end.
//! * Reduction: for `k = 0 .. n-3`, the reflector `H = I - 2 v v^T` that maps column `k`
//!   below the diagonal onto `-sign(x_0) ||x|| e_1` is applied from both sides to the
//!   trailing block as a rank-2 update `A <- A - 2 (v w^T + w v^T)`, `w = p - (v^T p) v`,
//!   `p = A v`. The diagonal is `d`, the sub-diagonal `e`.
//! * QL: for each leading index `l`, while the sub-diagonal `e[l]` is not negligible
//!   (`|e[m]| <= eps (|d[m]| + |d[m+1]|)` splits the matrix), one implicit QL step with the
//!   Wilkinson shift from the leading 2 x 2 block is chased from the bottom of the
//!   unreduced block `l..=m` up to `l` by plane rotations.

use crate::Real;

/// Largest size handled here (stack storage); larger matrices use nalgebra.
pub(crate) const MAX_N: usize = 16;

const MAX_QL_STEPS_PER_VALUE: usize = 60;

/// `|a| * sign(b)`.
fn with_sign<T: Real>(a: T, b: T) -> T {
    if b >= T::zero() {
        a.abs()
    } else {
        -a.abs()
    }
}

/// `sqrt(a^2 + b^2)` without overflow or underflow.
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

/// The eigenvalues (unsorted) of the symmetric `n x n` column-major matrix `a` (full
/// storage, `n <= MAX_N`; overwritten), written to `w[..n]`. `None` if the QL iteration
/// did not converge.
pub(crate) fn sym_eigenvalues<T: Real>(n: usize, a: &mut [T], w: &mut [T]) -> Option<()> {
    assert!(n <= MAX_N && a.len() >= n * n && w.len() >= n);
    let two = T::one() + T::one();
    let d = &mut w[..n];
    // scale by a power of two to max |a_ij| in [1/2, 2], so that sums of squares can
    // neither overflow nor lose everything to underflow; the eigenvalues scale back
    // linearly
    let amax = a[..n * n]
        .iter()
        .fold(T::zero(), |m, &x| if x.abs() > m { x.abs() } else { m });
    if amax == T::zero() {
        d.fill(T::zero());
        return Some(());
    }
    if !amax.is_finite() {
        return None;
    }
    // a power of two, so that the scaling itself rounds nothing
    let (big, small): (T, T) = (
        nalgebra::convert(2f64.powi(32)),
        nalgebra::convert(2f64.powi(-32)),
    );
    let mut scale = T::one();
    while amax * scale >= big {
        scale *= small;
    }
    while amax * scale < small {
        scale *= big;
    }
    while amax * scale > two {
        scale /= two;
    }
    while amax * scale < T::one() / two {
        scale *= two;
    }
    for x in &mut a[..n * n] {
        *x *= scale;
    }
    let mut e = [T::zero(); MAX_N];
    // Householder reduction; `v` and `p` live in the rows k+1..n
    let mut v = [T::zero(); MAX_N];
    let mut p = [T::zero(); MAX_N];
    for k in 0..n.saturating_sub(2) {
        let col = &a[k * n..(k + 1) * n];
        let norm = col[k + 1..]
            .iter()
            .fold(T::zero(), |s, &x| s + x * x)
            .sqrt();
        if norm == T::zero() {
            e[k] = T::zero();
            continue;
        }
        let alpha = -with_sign(norm, col[k + 1]);
        // v = x - alpha e_1, normalised
        v[k + 1..n].copy_from_slice(&col[k + 1..n]);
        v[k + 1] -= alpha;
        let vnorm = v[k + 1..n].iter().fold(T::zero(), |s, &x| s + x * x).sqrt();
        e[k] = alpha;
        if vnorm == T::zero() {
            continue;
        }
        for x in &mut v[k + 1..n] {
            *x /= vnorm;
        }
        // p = A22 v, K = v^T p, w = p - K v (stored in p)
        for i in k + 1..n {
            let mut s = T::zero();
            for j in k + 1..n {
                s += a[i + j * n] * v[j];
            }
            p[i] = s;
        }
        let kk = (k + 1..n).fold(T::zero(), |s, i| s + v[i] * p[i]);
        for i in k + 1..n {
            p[i] -= kk * v[i];
        }
        for j in k + 1..n {
            for i in k + 1..n {
                a[i + j * n] -= two * (v[i] * p[j] + p[i] * v[j]);
            }
        }
    }
    for (i, di) in d.iter_mut().enumerate() {
        *di = a[i + i * n];
    }
    if n >= 2 {
        e[n - 2] = a[(n - 1) + (n - 2) * n];
    }
    // implicit QL; e[i] couples d[i] and d[i + 1], e[n - 1] = 0
    let eps = T::default_epsilon();
    for l in 0..n {
        let mut steps = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= eps * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            steps += 1;
            if steps > MAX_QL_STEPS_PER_VALUE {
                return None;
            }
            // Wilkinson shift from the leading 2 x 2 block of l..=m
            let mut g = (d[l + 1] - d[l]) / (two * e[l]);
            let mut r = hypot(g, T::one());
            g = d[m] - d[l] + e[l] / (g + with_sign(r, g));
            let (mut s, mut c, mut shift) = (T::one(), T::one(), T::zero());
            let mut deflated = false;
            for i in (l..m).rev() {
                let f = s * e[i];
                let b = c * e[i];
                r = hypot(f, g);
                e[i + 1] = r;
                if r == T::zero() {
                    // underflow: the block splits at i + 1
                    d[i + 1] -= shift;
                    e[m] = T::zero();
                    deflated = true;
                    break;
                }
                s = f / r;
                c = g / r;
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
            e[m] = T::zero();
        }
    }
    for x in d.iter_mut() {
        *x /= scale;
    }
    Some(())
}
