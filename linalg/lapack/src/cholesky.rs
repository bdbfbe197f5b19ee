//! `?potrf` (Cholesky factorization) and `?potrs` (solve with the factor).
//!
//! For a symmetric positive definite `A`, `potrf` with `uplo = 'L'` computes the lower
//! triangular `L` with `A = L L^T`, reading and overwriting only the lower triangle; with
//! `uplo = 'U'` it computes `U` with `A = U^T U` in the upper triangle. The algorithm is
//! the column-oriented (left-looking) Cholesky:
//!
//! ```text
//! L[j,j] = sqrt(A[j,j] - sum_{k<j} L[j,k]^2)
//! L[i,j] = (A[i,j] - sum_{k<j} L[i,k] L[j,k]) / L[j,j]      for i > j
//! ```
//!
//! If the pivot under the square root is not positive (or not finite) the leading minor
//! of order `j + 1` is not positive definite: `info = j + 1` and the factorization stops,
//! exactly as LAPACK reports it (which is why this is a loop of our own rather than
//! `nalgebra::Cholesky`, which does not say where it failed).

use crate::{fits, parse_uplo, Real};

/// Index of `L[i, j]` (i >= j) in the stored triangle: lower as is, upper as `U[j, i]`.
fn at(upper: bool, i: usize, j: usize, lda: usize) -> usize {
    if upper {
        j + i * lda
    } else {
        i + j * lda
    }
}

fn potrf<T: Real>(uplo: u8, n: i32, a: &mut [T], lda: i32, info: &mut i32) {
    let Some(up) = parse_uplo(uplo) else {
        *info = -1;
        return;
    };
    if n < 0 {
        *info = -2;
        return;
    }
    if lda < n.max(1) || !fits(n as usize, n as usize, lda as usize, a.len()) {
        *info = -4;
        return;
    }
    *info = 0;
    let (n, lda) = (n as usize, lda as usize);
    for j in 0..n {
        let mut d = a[at(up, j, j, lda)];
        for k in 0..j {
            let l = a[at(up, j, k, lda)];
            d -= l * l;
        }
        if !d.is_finite() || d <= T::zero() {
            a[at(up, j, j, lda)] = d;
            *info = j as i32 + 1;
            return;
        }
        let d = d.sqrt();
        a[at(up, j, j, lda)] = d;
        for i in j + 1..n {
            let mut s = a[at(up, i, j, lda)];
            for k in 0..j {
                s -= a[at(up, i, k, lda)] * a[at(up, j, k, lda)];
            }
            a[at(up, i, j, lda)] = s / d;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn potrs<T: Real>(
    uplo: u8,
    n: i32,
    nrhs: i32,
    a: &[T],
    lda: i32,
    b: &mut [T],
    ldb: i32,
    info: &mut i32,
) {
    let Some(up) = parse_uplo(uplo) else {
        *info = -1;
        return;
    };
    if n < 0 {
        *info = -2;
        return;
    }
    if nrhs < 0 {
        *info = -3;
        return;
    }
    if lda < n.max(1) || !fits(n as usize, n as usize, lda as usize, a.len()) {
        *info = -5;
        return;
    }
    if ldb < n.max(1) || !fits(n as usize, nrhs as usize, ldb as usize, b.len()) {
        *info = -7;
        return;
    }
    *info = 0;
    let (n, nrhs, lda, ldb) = (n as usize, nrhs as usize, lda as usize, ldb as usize);
    for c in 0..nrhs {
        let col = &mut b[c * ldb..c * ldb + n];
        // forward: L y = b
        for i in 0..n {
            let mut s = col[i];
            for k in 0..i {
                s -= a[at(up, i, k, lda)] * col[k];
            }
            col[i] = s / a[at(up, i, i, lda)];
        }
        // backward: L^T x = y
        for i in (0..n).rev() {
            let mut s = col[i];
            for k in i + 1..n {
                s -= a[at(up, k, i, lda)] * col[k];
            }
            col[i] = s / a[at(up, i, i, lda)];
        }
    }
}

macro_rules! cholesky_routines {
    ($T:ty, $potrf:ident, $potrs:ident) => {
        /// Cholesky factorization of a symmetric positive definite matrix (LAPACK
        /// `?potrf`): `info = k > 0` if the leading minor of order `k` is not positive
        /// definite.
        pub fn $potrf(uplo: u8, n: i32, a: &mut [$T], lda: i32, info: &mut i32) {
            potrf(uplo, n, a, lda, info)
        }

        /// Solve `A X = B` with the Cholesky factor computed by `?potrf` (LAPACK
        /// `?potrs`); `B` (`n x nrhs`) is overwritten by `X`.
        #[allow(clippy::too_many_arguments)]
        pub fn $potrs(
            uplo: u8,
            n: i32,
            nrhs: i32,
            a: &[$T],
            lda: i32,
            b: &mut [$T],
            ldb: i32,
            info: &mut i32,
        ) {
            potrs(uplo, n, nrhs, a, lda, b, ldb, info)
        }
    };
}

cholesky_routines!(f64, dpotrf, dpotrs);
cholesky_routines!(f32, spotrf, spotrs);
