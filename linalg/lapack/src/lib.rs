//! The LAPACK routines that Clarabel's PSD cones call, in safe Rust.
//!
//! This crate stands in for the crates.io `lapack` crate (version 0.19, substituted
//! through `[patch.crates-io]` in the workspace root). It exposes exactly the functions
//! Clarabel 0.11 uses, with the same Rust signatures as the real wrappers, implemented
//! here instead of calling external Fortran symbols, so nothing native is linked and no
//! symbol leaks out of a `cdylib`.
//!
//! | routine | what it computes | how |
//! | --- | --- | --- |
//! | [`dpotrf`] | Cholesky factor `A = L L^T` or `U^T U` | column Cholesky (own loop: LAPACK's `info` says which minor fails) |
//! | [`dpotrs`] | solve `A X = B` from that factor | two triangular solves |
//! | [`dgesv`] | LU with partial pivoting and solve | own loop (LAPACK's `ipiv` and factor layout) |
//! | [`dsyevr`] | all (or selected) eigenvalues, ascending, and eigenvectors of a symmetric matrix | values only: Householder tridiagonalization and implicit QL up to 16 x 16; with vectors: cyclic Jacobi up to 16 x 16; `nalgebra::SymmetricEigen` beyond |
//! | [`dgesdd`], [`dgesvd`] | singular value decomposition, values descending | one-sided Jacobi up to 16 columns, `nalgebra::SVD` beyond |
//!
//! `s`-prefixed `f32` versions exist for each (Clarabel's trait bounds require them).
//!
//! # Conventions kept from LAPACK
//!
//! * Column-major storage with leading dimensions; flags are ASCII bytes (`b'U'`, ...).
//! * `info = 0` on success, `info = -i` when argument `i` is invalid (LAPACK's `xerbla`
//!   numbering), `info > 0` for a numerical failure as documented per routine.
//! * Workspace queries: with `lwork = -1` (or `liwork = -1`) the routine only writes the
//!   LAPACK minimal workspace size into `work[0]` (and `iwork[0]`) and returns. The Rust
//!   implementations do not need the caller's workspace; they accept it (any size) for
//!   compatibility. They allocate small temporaries of their own.
//! * Output triangles and matrices are written where LAPACK writes them; the "other"
//!   triangle of a Cholesky factor is left untouched.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod cholesky;
mod eigen;
mod jacobi;
mod lu;
mod svd;
mod tridiagonal;

pub use cholesky::{dpotrf, dpotrs, spotrf, spotrs};
pub use eigen::{dsyevr, ssyevr};
pub use lu::{dgesv, sgesv};
pub use svd::{dgesdd, dgesvd, sgesdd, sgesvd};

/// Scalar types the routines are generic over: `f32` and `f64`.
pub trait Real: nalgebra::RealField + Copy {
    /// Conversion of a workspace size to the scalar stored in `work[0]`.
    fn workspace_size(n: usize) -> Self;
    /// The smallest positive normal number (LAPACK's `safe minimum`).
    fn safe_min() -> Self;
}

impl Real for f64 {
    fn workspace_size(n: usize) -> Self {
        n as f64
    }
    fn safe_min() -> Self {
        f64::MIN_POSITIVE
    }
}

impl Real for f32 {
    fn workspace_size(n: usize) -> Self {
        n as f32
    }
    fn safe_min() -> Self {
        f32::MIN_POSITIVE
    }
}

/// The power of two that brings `amax` (finite, `> 0`) into `[1/2, 2]`. Scaling a matrix
/// whose largest entry is `amax` by it rounds nothing, and sums of squares of the scaled
/// entries neither overflow nor lose everything to underflow.
pub(crate) fn pow2_scale<T: Real>(amax: T) -> T {
    let two = T::one() + T::one();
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
    scale
}

/// Parse a `uplo` flag: `Some(true)` upper, `Some(false)` lower, `None` invalid.
pub(crate) fn parse_uplo(flag: u8) -> Option<bool> {
    match flag.to_ascii_uppercase() {
        b'U' => Some(true),
        b'L' => Some(false),
        _ => None,
    }
}

/// Whether a column-major `rows x cols` matrix with leading dimension `ld` fits in `len`.
pub(crate) fn fits(rows: usize, cols: usize, ld: usize, len: usize) -> bool {
    ld >= rows.max(1) && (rows == 0 || cols == 0 || len >= (cols - 1) * ld + rows)
}

#[cfg(test)]
mod tests;
