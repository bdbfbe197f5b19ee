//! The level-2 and level-3 BLAS routines that Clarabel's PSD cones call, in safe Rust.
//!
//! This crate stands in for the crates.io `blas` crate (version 0.22, substituted through
//! `[patch.crates-io]` in the workspace root). It exposes exactly the functions
//! Clarabel 0.11 uses, with the same Rust signatures as the real wrappers, but instead of
//! calling an external Fortran symbol (`dgemm_`, ...) each routine is implemented here.
//! Consequences:
//!
//! * `cargo build` needs no system library;
//! * no `#[no_mangle]` symbol is defined, so a `cdylib` that links Clarabel (the FMUs)
//!   still exports only its own symbols.
//!
//! The functions are safe `fn`s; Clarabel calls them inside `unsafe` blocks written for
//! the FFI version, which is allowed.
//!
//! # Conventions (identical to reference BLAS)
//!
//! * Matrices are column-major: element `(i, j)` of a matrix with leading dimension
//!   `lda` is `a[i + j * lda]`, with `lda >= max(1, rows)`.
//! * `trans` is `b'N'` (no transpose) or `b'T'`/`b'C'` (transpose; real data so `C = T`),
//!   upper or lower case.
//! * `uplo` is `b'U'` or `b'L'`: which triangle of a symmetric matrix is read (`symv`) or
//!   written (`syrk`, `syr2k`); the other triangle is never touched.
//! * When `beta == 0` the output is overwritten without being read, so NaN or garbage in
//!   it does not propagate (as in reference BLAS).
//! * Vector increments may be negative: the vector is then traversed from its end.
//!
//! Invalid arguments (a bad flag, a too-small leading dimension or slice) make reference
//! BLAS call `xerbla`, which stops the program; here they panic with a message naming the
//! routine and the argument. Clarabel never passes invalid arguments.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod scalar;

pub use scalar::Scalar;

/// Whether `op(A)` is `A` (false) or `A^T` (true), from a BLAS `trans` flag; panics,
/// naming `routine`, on an invalid one.
fn transposed(routine: &str, flag: u8) -> bool {
    trans_of(flag).unwrap_or_else(|| {
        panic!(
            "{routine}: invalid trans flag {:?}",
            flag.to_ascii_uppercase() as char
        )
    })
}

/// Whether the upper triangle is meant (true) or the lower (false), from a `uplo` flag;
/// panics, naming `routine`, on an invalid one.
fn upper(routine: &str, flag: u8) -> bool {
    uplo_of(flag).unwrap_or_else(|| {
        panic!(
            "{routine}: invalid uplo flag {:?}",
            flag.to_ascii_uppercase() as char
        )
    })
}

/// Check a column-major `rows x cols` operand with leading dimension `ld` fits in `len`.
/// One combined test on the hot path; the message is built in [`matrix_error`].
#[inline(always)]
fn check_matrix(routine: &str, name: &str, rows: i32, cols: i32, ld: i32, len: usize) {
    // len >= (cols - 1) ld + rows, in u64 (products of clamped i32 values cannot wrap)
    let (r, c, l) = (rows.max(0) as u64, cols.max(0) as u64, ld.max(0) as u64);
    let ok = (rows >= 0)
        & (cols >= 0)
        & (ld >= rows.max(1))
        & ((r == 0) | (c == 0) | (len as u64 + l >= c * l + r));
    if !ok {
        matrix_error(routine, name, rows, cols, ld, len);
    }
}

/// The panic of a failed [`check_matrix`], naming the routine and the argument.
#[cold]
#[inline(never)]
fn matrix_error(routine: &str, name: &str, rows: i32, cols: i32, ld: i32, len: usize) -> ! {
    assert!(
        rows >= 0 && cols >= 0,
        "{routine}: negative dimension for {name}"
    );
    assert!(
        ld >= rows.max(1),
        "{routine}: leading dimension of {name} ({ld}) smaller than its rows ({rows})"
    );
    let needed = (cols as usize - 1) * ld as usize + rows as usize;
    panic!("{routine}: {name} has {len} elements, needs {needed}");
}

/// Index of element `k` (0-based) of a strided BLAS vector of length `n`.
fn vidx(k: usize, n: usize, inc: i32) -> usize {
    if inc > 0 {
        k * inc as usize
    } else {
        (n - 1 - k) * inc.unsigned_abs() as usize
    }
}

fn check_vector(routine: &str, name: &str, n: usize, inc: i32, len: usize) {
    assert!(inc != 0, "{routine}: increment of {name} is zero");
    if n > 0 {
        let needed = (n - 1) * inc.unsigned_abs() as usize + 1;
        assert!(
            len >= needed,
            "{routine}: {name} has {len} elements, needs {needed}"
        );
    }
}

/// `y <- beta * y` over `n` strided elements, without reading `y` when `beta == 0`.
fn scale_vector<T: Scalar>(n: usize, beta: T, y: &mut [T], incy: i32) {
    for k in 0..n {
        let i = vidx(k, n, incy);
        y[i] = if beta == T::ZERO {
            T::ZERO
        } else {
            beta * y[i]
        };
    }
}

/// A `trans` flag as `Some(transposed)`, or `None` if invalid (the square fast paths
/// then leave the call to the general path, whose [`transposed`] panics). One OR and
/// compares: `flag | 0x20` is the lower case of a letter, and only `'N'`/`'n'`
/// (`'T'`/`'t'`, `'C'`/`'c'`) map to `'n'` (`'t'`, `'c'`).
#[inline(always)]
fn trans_of(flag: u8) -> Option<bool> {
    match flag | 0x20 {
        b'n' => Some(false),
        b't' | b'c' => Some(true),
        _ => None,
    }
}

/// A `uplo` flag as `Some(upper)`, or `None` if invalid (as [`trans_of`]).
#[inline(always)]
fn uplo_of(flag: u8) -> Option<bool> {
    match flag | 0x20 {
        b'u' => Some(true),
        b'l' => Some(false),
        _ => None,
    }
}

/// Whether an `n x n` operand (`1 <= n <= 8`) with leading dimension `ld` fits in `len`:
/// the whole [`check_matrix`] for the square fast paths, which run only when this holds
/// (otherwise the general path checks again and panics with the message).
#[inline(always)]
fn square_fits(n: usize, ld: i32, len: usize) -> bool {
    // in u64: (n - 1) ld <= 7 (2^31 - 1) cannot wrap
    (ld >= n as i32) & ((n as u64 - 1) * ld.max(0) as u64 + n as u64 <= len as u64)
}

/// The leading dimensions as `usize` if the `n x n` operands, each given as
/// `(ld, len)`, fit ([`square_fits`]); `None` sends the call to the general path, which
/// checks again and names what is wrong.
#[inline(always)]
fn square_operands<const K: usize>(n: usize, ops: [(i32, usize); K]) -> Option<[usize; K]> {
    let fit = ops
        .iter()
        .fold(true, |ok, &(ld, len)| ok & square_fits(n, ld, len));
    fit.then(|| ops.map(|(ld, _)| ld as usize))
}

/// Runs `f::<N>` for `n = N` in `1..=8`; `n` must be in that range.
macro_rules! square_dispatch {
    ($f:ident, $T:ty, $n:expr, $args:expr) => {
        match $n {
            1 => $f::<$T, 1>($args),
            2 => $f::<$T, 2>($args),
            3 => $f::<$T, 3>($args),
            4 => $f::<$T, 4>($args),
            5 => $f::<$T, 5>($args),
            6 => $f::<$T, 6>($args),
            7 => $f::<$T, 7>($args),
            _ => $f::<$T, 8>($args),
        }
    };
}

/// General matrix product: `C <- alpha * op(A) * op(B) + beta * C`, `C` being `m x n`
/// and the inner dimension `k`.
///
/// Square products up to 8 x 8 with valid arguments (Clarabel's, 5 x 5 in all four
/// forms) go to [`gemm_square`] after the few checks they need. Otherwise, column by
/// column of `C`: first `C[:, j] *= beta`, then with `A` as stored the columns of `A` are
/// accumulated into it (`C[:, j] += A[:, l] * alpha op(B)[l, j]`), with `A^T` each entry
/// is a dot product of two stored columns, so every inner loop runs over contiguous
/// memory.
#[allow(clippy::too_many_arguments)]
fn gemm<T: Scalar>(
    transa: u8,
    transb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    b: &[T],
    ldb: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    if m == n && n == k && (1..=8).contains(&n) && alpha != T::ZERO {
        let nu = n as usize;
        let ops = [(lda, a.len()), (ldb, b.len()), (ldc, c.len())];
        if let (Some(ta), Some(tb), Some([lda, ldb, ldc])) =
            (trans_of(transa), trans_of(transb), square_operands(nu, ops))
        {
            let args = (ta, tb, alpha, a, lda, b, ldb, beta, &mut *c, ldc);
            square_dispatch!(gemm_square, T, nu, args);
            return;
        }
    }
    let ta = transposed("gemm", transa);
    let tb = transposed("gemm", transb);
    let (ar, ac) = if ta { (k, m) } else { (m, k) };
    let (br, bc) = if tb { (n, k) } else { (k, n) };
    check_matrix("gemm", "A", ar, ac, lda, a.len());
    check_matrix("gemm", "B", br, bc, ldb, b.len());
    check_matrix("gemm", "C", m, n, ldc, c.len());
    let (m, n, k) = (m as usize, n as usize, k as usize);
    let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
    if m == 0 {
        return;
    }
    let opb = |l: usize, j: usize| if tb { b[j + l * ldb] } else { b[l + j * ldb] };
    for j in 0..n {
        let cj = &mut c[j * ldc..j * ldc + m];
        if beta == T::ZERO {
            cj.fill(T::ZERO);
        } else if beta != T::ONE {
            for x in cj.iter_mut() {
                *x = beta * *x;
            }
        }
        if alpha == T::ZERO {
            continue;
        }
        if ta {
            for (i, cij) in cj.iter_mut().enumerate() {
                let ai = &a[i * lda..i * lda + k];
                let mut acc = T::ZERO;
                if tb {
                    for (l, &x) in ai.iter().enumerate() {
                        acc += x * b[j + l * ldb];
                    }
                } else {
                    for (&x, &y) in ai.iter().zip(&b[j * ldb..j * ldb + k]) {
                        acc += x * y;
                    }
                }
                *cij += alpha * acc;
            }
        } else {
            for l in 0..k {
                let blj = alpha * opb(l, j);
                for (cij, &x) in cj.iter_mut().zip(&a[l * lda..l * lda + m]) {
                    *cij += x * blj;
                }
            }
        }
    }
}

/// Arguments of the square fast paths: `(ta, tb, alpha, a, lda, b, ldb, beta, c, ldc)`
/// for [`gemm_square`]; for [`syrk_square`] and [`syr2k_square`] the two flags are
/// `(upper, trans)` (and `syrk_square` ignores `b`). The operands are known to fit.
type SquareArgs<'a, T> = (
    bool,
    bool,
    T,
    &'a [T],
    usize,
    &'a [T],
    usize,
    T,
    &'a mut [T],
    usize,
);

/// `gemm` for `m = n = k = N` (the cones' products: Clarabel multiplies `n x n` matrices
/// for an `n x n` PSD cone), `alpha != 0`. The product is formed by columns
/// ([`square_product`]) with `X = op(A)` read by columns and `op(B)` by entries, then
/// written once. `B` is used in place whether transposed or not; so is `A` when not
/// transposed, and `A^T` is first copied to columns. Each of the four forms is its own
/// straight-line code. Inlined into `gemm`, where the arguments are still in registers
/// (measured: 20 instructions per call fewer than a call).
#[inline(always)]
fn gemm_square<T: Scalar, const N: usize>(args: SquareArgs<'_, T>) {
    let (ta, tb, alpha, a, lda, b, ldb, beta, c, ldc) = args;
    let acol = columns::<T, N>(a, lda);
    let bcol = columns::<T, N>(b, ldb);
    match (ta, tb) {
        (false, false) => {
            let p = square_product(&acol, |l, j| bcol[j][l]);
            write_scaled::<T, N>(Part::All, alpha, |i, j| p[j][i], beta, c, ldc);
        }
        (false, true) => {
            let p = square_product(&acol, |l, j| bcol[l][j]);
            write_scaled::<T, N>(Part::All, alpha, |i, j| p[j][i], beta, c, ldc);
        }
        (true, false) => {
            let p = square_product(&transpose(&acol).each_ref(), |l, j| bcol[j][l]);
            write_scaled::<T, N>(Part::All, alpha, |i, j| p[j][i], beta, c, ldc);
        }
        (true, true) => {
            let p = square_product(&transpose(&acol).each_ref(), |l, j| bcol[l][j]);
            write_scaled::<T, N>(Part::All, alpha, |i, j| p[j][i], beta, c, ldc);
        }
    }
}

/// `X Y` for `N x N` operands, from the columns of `X` and the entries `y(l, j)` of
/// `Y`, by columns (`p[j][i]` is entry `(i, j)`; see [`product_column`]).
#[inline(always)]
fn square_product<T: Scalar, const N: usize>(
    xcol: &[&[T; N]; N],
    y: impl Fn(usize, usize) -> T,
) -> [[T; N]; N] {
    let mut p = [[T::ZERO; N]; N];
    for (j, pj) in p.iter_mut().enumerate() {
        *pj = product_column(xcol, |l| y(l, j));
    }
    p
}

/// Column `j` of `X Y` for `N x N` operands, from the columns of `X` and the entries
/// `y(l) = Y[l, j]`: `sum_l X[:, l] y(l)`, `N` scaled column additions over arrays of
/// known size, summed over `l` in order (as a dot product over `l` would). The sum starts
/// from the first product rather than from zero (which would only turn an all `-0` sum
/// into `+0`).
#[inline(always)]
fn product_column<T: Scalar, const N: usize>(
    xcol: &[&[T; N]; N],
    y: impl Fn(usize) -> T,
) -> [T; N] {
    let y0 = y(0);
    let mut s = *xcol[0];
    for x in s.iter_mut() {
        *x = *x * y0;
    }
    for (l, col) in xcol.iter().enumerate().skip(1) {
        let yl = y(l);
        for i in 0..N {
            s[i] += col[i] * yl;
        }
    }
    s
}

/// The transpose of the `N x N` matrix with columns `x`, by columns.
#[inline(always)]
fn transpose<T: Scalar, const N: usize>(x: &[&[T; N]; N]) -> [[T; N]; N] {
    let mut t = [[T::ZERO; N]; N];
    for (l, tl) in t.iter_mut().enumerate() {
        for (i, til) in tl.iter_mut().enumerate() {
            *til = x[i][l];
        }
    }
    t
}

/// The entries of `C` a square fast path writes.
#[derive(Clone, Copy)]
enum Part {
    All,
    Upper,
    Lower,
}

impl Part {
    /// The triangle `uplo` selects.
    fn triangle(up: bool) -> Self {
        if up {
            Part::Upper
        } else {
            Part::Lower
        }
    }
}

/// Writes `part` of `C <- alpha P + beta C` from `q(i, j)` (`P[i, j]`), without reading
/// `C` when `beta == 0`. `C` is `N x N` with leading dimension `ldc` and known to fit.
#[inline(always)]
fn write_scaled<T: Scalar, const N: usize>(
    part: Part,
    alpha: T,
    q: impl Fn(usize, usize) -> T,
    beta: T,
    c: &mut [T],
    ldc: usize,
) {
    for j in 0..N {
        let cj: &mut [T; N] = (&mut c[j * ldc..j * ldc + N])
            .try_into()
            .expect("a slice of length N");
        let (lo, hi) = match part {
            Part::All => (0, N),
            Part::Upper => (0, j + 1),
            Part::Lower => (j, N),
        };
        // `beta` tested outside the loop, which then has constant bounds for `All`
        if beta == T::ZERO {
            for (i, cij) in cj[lo..hi].iter_mut().enumerate() {
                *cij = alpha * q(lo + i, j);
            }
        } else {
            for (i, cij) in cj[lo..hi].iter_mut().enumerate() {
                *cij = alpha * q(lo + i, j) + beta * *cij;
            }
        }
    }
}

/// `syrk` for `n = k = N`, `alpha != 0`: `op(A) op(A)^T` by [`square_product`] (the
/// same products summed in the same order as the general loop), then its triangle.
fn syrk_square<T: Scalar, const N: usize>(args: SquareArgs<'_, T>) {
    let (up, t, alpha, a, lda, _, _, beta, c, ldc) = args;
    let acol = columns::<T, N>(a, lda);
    let p = if t {
        // A^T A
        square_product(&transpose(&acol).each_ref(), |l, j| acol[j][l])
    } else {
        // A A^T
        square_product(&acol, |l, j| acol[l][j])
    };
    write_scaled::<T, N>(Part::triangle(up), alpha, |i, j| p[j][i], beta, c, ldc);
}

/// `syr2k` for `n = k = N`, `alpha != 0`: `P = op(A) op(B)^T` by [`square_product`],
/// then the triangle of `P + P^T`.
fn syr2k_square<T: Scalar, const N: usize>(args: SquareArgs<'_, T>) {
    let (up, t, alpha, a, lda, b, ldb, beta, c, ldc) = args;
    let (acol, bcol) = (columns::<T, N>(a, lda), columns::<T, N>(b, ldb));
    let p = if t {
        // A^T B
        square_product(&transpose(&acol).each_ref(), |l, j| bcol[j][l])
    } else {
        // A B^T
        square_product(&acol, |l, j| bcol[l][j])
    };
    let part = Part::triangle(up);
    write_scaled::<T, N>(part, alpha, |i, j| p[j][i] + p[i][j], beta, c, ldc);
}

/// The columns of the `N x N` matrix `x` (leading dimension `ld`, known to fit), in
/// place. Contiguous columns (`ld == N`, Clarabel's case) cost one length check in all.
#[inline(always)]
fn columns<T: Scalar, const N: usize>(x: &[T], ld: usize) -> [&[T; N]; N] {
    // (no `core::array::from_fn` in these kernels: its closure is not always inlined)
    let cols = |x, ld| {
        let mut out = [column(x, ld, 0); N];
        for (j, o) in out.iter_mut().enumerate().skip(1) {
            *o = column(x, ld, j);
        }
        out
    };
    if ld == N {
        cols(&x[..N * N], N)
    } else {
        cols(x, ld)
    }
}

/// Column `j` of `x` (leading dimension `ld`) as an array reference.
#[inline(always)]
fn column<T: Scalar, const N: usize>(x: &[T], ld: usize, j: usize) -> &[T; N] {
    x[j * ld..j * ld + N]
        .try_into()
        .expect("a slice of length N")
}

/// General matrix-vector product: `y <- alpha * op(A) * x + beta * y`, `A` being `m x n`.
#[allow(clippy::too_many_arguments)]
fn gemv<T: Scalar>(
    trans: u8,
    m: i32,
    n: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    x: &[T],
    incx: i32,
    beta: T,
    y: &mut [T],
    incy: i32,
) {
    let t = transposed("gemv", trans);
    check_matrix("gemv", "A", m, n, lda, a.len());
    let (m, n, lda) = (m as usize, n as usize, lda as usize);
    let (lx, ly) = if t { (m, n) } else { (n, m) };
    check_vector("gemv", "x", lx, incx, x.len());
    check_vector("gemv", "y", ly, incy, y.len());
    scale_vector(ly, beta, y, incy);
    if alpha == T::ZERO {
        return;
    }
    if t {
        for j in 0..n {
            let mut acc = T::ZERO;
            for i in 0..m {
                acc += a[i + j * lda] * x[vidx(i, m, incx)];
            }
            y[vidx(j, n, incy)] += alpha * acc;
        }
    } else {
        for j in 0..n {
            let xj = alpha * x[vidx(j, n, incx)];
            for i in 0..m {
                y[vidx(i, m, incy)] += a[i + j * lda] * xj;
            }
        }
    }
}

/// Element `(i, j)` of a symmetric matrix of which only the `upper` (or lower) triangle
/// is stored.
fn sym_at<T: Scalar>(a: &[T], lda: usize, upper: bool, i: usize, j: usize) -> T {
    let (r, c) = if (i <= j) == upper { (i, j) } else { (j, i) };
    a[r + c * lda]
}

/// Symmetric matrix-vector product `y <- alpha * A * x + beta * y`, reading only the
/// `uplo` triangle of the `n x n` matrix `A`.
#[allow(clippy::too_many_arguments)]
fn symv<T: Scalar>(
    uplo: u8,
    n: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    x: &[T],
    incx: i32,
    beta: T,
    y: &mut [T],
    incy: i32,
) {
    let up = upper("symv", uplo);
    check_matrix("symv", "A", n, n, lda, a.len());
    let (n, lda) = (n as usize, lda as usize);
    check_vector("symv", "x", n, incx, x.len());
    check_vector("symv", "y", n, incy, y.len());
    scale_vector(n, beta, y, incy);
    if alpha == T::ZERO {
        return;
    }
    for i in 0..n {
        let mut acc = T::ZERO;
        for j in 0..n {
            acc += sym_at(a, lda, up, i, j) * x[vidx(j, n, incx)];
        }
        y[vidx(i, n, incy)] += alpha * acc;
    }
}

/// Whether `(i, j)` lies in the stored triangle.
fn in_triangle(upper: bool, i: usize, j: usize) -> bool {
    if upper {
        i <= j
    } else {
        i >= j
    }
}

/// Symmetric rank-k update: `C <- alpha * A * A^T + beta * C` (`trans = N`, `A` is
/// `n x k`) or `C <- alpha * A^T * A + beta * C` (`trans = T`, `A` is `k x n`); only the
/// `uplo` triangle of `C` is written.
#[allow(clippy::too_many_arguments)]
fn syrk<T: Scalar>(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    if n == k && (1..=8).contains(&n) && alpha != T::ZERO {
        // the square fast path after the checks it needs (see `gemm`)
        let nu = n as usize;
        let ops = [(lda, a.len()), (ldc, c.len())];
        if let (Some(up), Some(t), Some([lda, ldc])) =
            (uplo_of(uplo), trans_of(trans), square_operands(nu, ops))
        {
            let args = (up, t, alpha, a, lda, a, lda, beta, &mut *c, ldc);
            square_dispatch!(syrk_square, T, nu, args);
            return;
        }
    }
    let up = upper("syrk", uplo);
    let t = transposed("syrk", trans);
    let (ar, ac) = if t { (k, n) } else { (n, k) };
    check_matrix("syrk", "A", ar, ac, lda, a.len());
    check_matrix("syrk", "C", n, n, ldc, c.len());
    let (n, k, lda, ldc) = (n as usize, k as usize, lda as usize, ldc as usize);
    // op(A)(i, l): row i of the n x k factor
    let f = |i: usize, l: usize| if t { a[l + i * lda] } else { a[i + l * lda] };
    for j in 0..n {
        for i in 0..n {
            if !in_triangle(up, i, j) {
                continue;
            }
            let mut acc = T::ZERO;
            if alpha != T::ZERO {
                for l in 0..k {
                    acc += f(i, l) * f(j, l);
                }
            }
            let cij = &mut c[i + j * ldc];
            *cij = if beta == T::ZERO {
                alpha * acc
            } else {
                alpha * acc + beta * *cij
            };
        }
    }
}

/// Symmetric rank-2k update: `C <- alpha * (A * B^T + B * A^T) + beta * C` (`trans = N`,
/// `A`, `B` are `n x k`) or `C <- alpha * (A^T * B + B^T * A) + beta * C` (`trans = T`,
/// `A`, `B` are `k x n`); only the `uplo` triangle of `C` is written.
#[allow(clippy::too_many_arguments)]
fn syr2k<T: Scalar>(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: T,
    a: &[T],
    lda: i32,
    b: &[T],
    ldb: i32,
    beta: T,
    c: &mut [T],
    ldc: i32,
) {
    if n == k && (1..=8).contains(&n) && alpha != T::ZERO {
        // the square fast path after the checks it needs (see `gemm`)
        let nu = n as usize;
        let ops = [(lda, a.len()), (ldb, b.len()), (ldc, c.len())];
        if let (Some(up), Some(t), Some([lda, ldb, ldc])) =
            (uplo_of(uplo), trans_of(trans), square_operands(nu, ops))
        {
            let args = (up, t, alpha, a, lda, b, ldb, beta, &mut *c, ldc);
            square_dispatch!(syr2k_square, T, nu, args);
            return;
        }
    }
    let up = upper("syr2k", uplo);
    let t = transposed("syr2k", trans);
    let (r, cl) = if t { (k, n) } else { (n, k) };
    check_matrix("syr2k", "A", r, cl, lda, a.len());
    check_matrix("syr2k", "B", r, cl, ldb, b.len());
    check_matrix("syr2k", "C", n, n, ldc, c.len());
    let (n, k) = (n as usize, k as usize);
    let (lda, ldb, ldc) = (lda as usize, ldb as usize, ldc as usize);
    let fa = |i: usize, l: usize| if t { a[l + i * lda] } else { a[i + l * lda] };
    let fb = |i: usize, l: usize| if t { b[l + i * ldb] } else { b[i + l * ldb] };
    for j in 0..n {
        for i in 0..n {
            if !in_triangle(up, i, j) {
                continue;
            }
            let mut acc = T::ZERO;
            if alpha != T::ZERO {
                for l in 0..k {
                    acc += fa(i, l) * fb(j, l) + fb(i, l) * fa(j, l);
                }
            }
            let cij = &mut c[i + j * ldc];
            *cij = if beta == T::ZERO {
                alpha * acc
            } else {
                alpha * acc + beta * *cij
            };
        }
    }
}

macro_rules! blas_routines {
    ($T:ty, $gemm:ident, $gemv:ident, $symv:ident, $syrk:ident, $syr2k:ident) => {
        /// General matrix product `C <- alpha op(A) op(B) + beta C` (`C` is `m x n`, inner
        /// dimension `k`), reference-BLAS semantics.
        #[allow(clippy::too_many_arguments)]
        pub fn $gemm(
            transa: u8,
            transb: u8,
            m: i32,
            n: i32,
            k: i32,
            alpha: $T,
            a: &[$T],
            lda: i32,
            b: &[$T],
            ldb: i32,
            beta: $T,
            c: &mut [$T],
            ldc: i32,
        ) {
            gemm(transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
        }

        /// Matrix-vector product `y <- alpha op(A) x + beta y` (`A` is `m x n`),
        /// reference-BLAS semantics.
        #[allow(clippy::too_many_arguments)]
        pub fn $gemv(
            trans: u8,
            m: i32,
            n: i32,
            alpha: $T,
            a: &[$T],
            lda: i32,
            x: &[$T],
            incx: i32,
            beta: $T,
            y: &mut [$T],
            incy: i32,
        ) {
            gemv(trans, m, n, alpha, a, lda, x, incx, beta, y, incy)
        }

        /// Symmetric matrix-vector product `y <- alpha A x + beta y`, reading the `uplo`
        /// triangle of `A` only.
        #[allow(clippy::too_many_arguments)]
        pub fn $symv(
            uplo: u8,
            n: i32,
            alpha: $T,
            a: &[$T],
            lda: i32,
            x: &[$T],
            incx: i32,
            beta: $T,
            y: &mut [$T],
            incy: i32,
        ) {
            symv(uplo, n, alpha, a, lda, x, incx, beta, y, incy)
        }

        /// Symmetric rank-k update `C <- alpha A A^T + beta C` (or `A^T A`), writing the
        /// `uplo` triangle of `C` only.
        #[allow(clippy::too_many_arguments)]
        pub fn $syrk(
            uplo: u8,
            trans: u8,
            n: i32,
            k: i32,
            alpha: $T,
            a: &[$T],
            lda: i32,
            beta: $T,
            c: &mut [$T],
            ldc: i32,
        ) {
            syrk(uplo, trans, n, k, alpha, a, lda, beta, c, ldc)
        }

        /// Symmetric rank-2k update `C <- alpha (A B^T + B A^T) + beta C` (or the
        /// transposed form), writing the `uplo` triangle of `C` only.
        #[allow(clippy::too_many_arguments)]
        pub fn $syr2k(
            uplo: u8,
            trans: u8,
            n: i32,
            k: i32,
            alpha: $T,
            a: &[$T],
            lda: i32,
            b: &[$T],
            ldb: i32,
            beta: $T,
            c: &mut [$T],
            ldc: i32,
        ) {
            syr2k(uplo, trans, n, k, alpha, a, lda, b, ldb, beta, c, ldc)
        }
    };
}

blas_routines!(f64, dgemm, dgemv, dsymv, dsyrk, dsyr2k);
blas_routines!(f32, sgemm, sgemv, ssymv, ssyrk, ssyr2k);

#[cfg(test)]
mod tests;
