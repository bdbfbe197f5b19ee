//! `?gesv`: solve `A X = B` by LU factorization with partial (row) pivoting.
//!
//! On exit `A` holds `L` (unit lower triangular, below the diagonal) and `U` (on and
//! above it) of `P A = L U`, `ipiv[i]` (1-based, LAPACK convention) is the row that row
//! `i` was interchanged with, and `B` holds `X`. If `U[i,i]` is exactly zero the matrix is
//! singular: `info = i + 1` and `B` is left unsolved, as in LAPACK. The loop is our own so
//! that the factor layout and `ipiv` are LAPACK's.

use crate::{fits, Real};

#[allow(clippy::too_many_arguments)]
fn gesv<T: Real>(
    n: i32,
    nrhs: i32,
    a: &mut [T],
    lda: i32,
    ipiv: &mut [i32],
    b: &mut [T],
    ldb: i32,
    info: &mut i32,
) {
    if n < 0 {
        *info = -1;
        return;
    }
    if nrhs < 0 {
        *info = -2;
        return;
    }
    if lda < n.max(1) || !fits(n as usize, n as usize, lda as usize, a.len()) {
        *info = -4;
        return;
    }
    if ipiv.len() < n as usize {
        *info = -5;
        return;
    }
    if ldb < n.max(1) || !fits(n as usize, nrhs as usize, ldb as usize, b.len()) {
        *info = -7;
        return;
    }
    *info = 0;
    let (n, nrhs, lda, ldb) = (n as usize, nrhs as usize, lda as usize, ldb as usize);
    for j in 0..n {
        // pivot: largest magnitude in column j at or below the diagonal
        let mut p = j;
        for i in j + 1..n {
            if a[i + j * lda].abs() > a[p + j * lda].abs() {
                p = i;
            }
        }
        ipiv[j] = p as i32 + 1;
        if p != j {
            for c in 0..n {
                a.swap(j + c * lda, p + c * lda);
            }
        }
        let d = a[j + j * lda];
        if d == T::zero() {
            if *info == 0 {
                *info = j as i32 + 1;
            }
            continue;
        }
        for i in j + 1..n {
            a[i + j * lda] /= d;
        }
        for c in j + 1..n {
            let ajc = a[j + c * lda];
            if ajc != T::zero() {
                for i in j + 1..n {
                    let l = a[i + j * lda];
                    a[i + c * lda] -= l * ajc;
                }
            }
        }
    }
    if *info != 0 {
        return;
    }
    for c in 0..nrhs {
        let col = &mut b[c * ldb..c * ldb + n];
        for (j, &pj) in ipiv.iter().enumerate().take(n) {
            col.swap(j, pj as usize - 1);
        }
        for i in 0..n {
            let mut s = col[i];
            for k in 0..i {
                s -= a[i + k * lda] * col[k];
            }
            col[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = col[i];
            for k in i + 1..n {
                s -= a[i + k * lda] * col[k];
            }
            col[i] = s / a[i + i * lda];
        }
    }
}

macro_rules! lu_routine {
    ($T:ty, $gesv:ident) => {
        /// Solve `A X = B` by LU with partial pivoting (LAPACK `?gesv`); `info = k > 0`
        /// if `U[k-1, k-1]` is exactly zero.
        #[allow(clippy::too_many_arguments)]
        pub fn $gesv(
            n: i32,
            nrhs: i32,
            a: &mut [$T],
            lda: i32,
            ipiv: &mut [i32],
            b: &mut [$T],
            ldb: i32,
            info: &mut i32,
        ) {
            gesv(n, nrhs, a, lda, ipiv, b, ldb, info)
        }
    };
}

lu_routine!(f64, dgesv);
lu_routine!(f32, sgesv);
