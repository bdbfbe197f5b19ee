//! `?gesdd` and `?gesvd`: singular value decomposition `A = U diag(s) V^T`.
//!
//! Both are computed by one-sided Jacobi up to 16 columns ([`crate::jacobi`]; square
//! matrices up to 8 x 8, Clarabel's case, on fixed-size stack arrays without allocation)
//! or with `nalgebra::SVD` (bidiagonalization and implicit QR) beyond; the two
//! LAPACK drivers differ only in their algorithm, not in their result, so they share one
//! implementation. Singular values are returned in descending order with the matching
//! columns of `U` and rows of `V^T`, as LAPACK does.
//!
//! Supported jobs: `'N'` (values only), `'S'` (thin: `U` is `m x min(m,n)`, `V^T` is
//! `min(m,n) x n`), and `'A'` (full) when `m == n` (where thin and full coincide). `'O'`
//! (overwrite `A`) and full factors of a non-square matrix are not implemented and
//! return the argument error LAPACK would give for an unknown job. `info = 1` if the
//! input is not finite or the iteration did not converge. `A` is not modified.

use nalgebra::{DMatrix, SVD};

use crate::{fits, jacobi, Real};

/// Which factors a job flag asks for: `Some(true)` = thin/full factor, `Some(false)` =
/// none, `None` = unsupported for this shape.
fn job_wants(flag: u8, square: bool) -> Option<bool> {
    match flag.to_ascii_uppercase() {
        b'N' => Some(false),
        b'S' => Some(true),
        b'A' if square => Some(true),
        _ => None,
    }
}

/// Shared body. Argument positions for `info` follow `gesvd` when `gesvd` is true.
#[allow(clippy::too_many_arguments)]
fn svd<T: Real>(
    want_u: bool,
    want_vt: bool,
    m: usize,
    n: usize,
    a: &[T],
    lda: usize,
    s: &mut [T],
    u: &mut [T],
    ldu: usize,
    vt: &mut [T],
    ldvt: usize,
    info: &mut i32,
) {
    let k = m.min(n);
    *info = 0;
    if k == 0 {
        return;
    }
    if m == n && n <= jacobi::SQUARE_MAX_N {
        // Clarabel's case: fixed-size Jacobi on the stack, written straight to the outputs
        let out = jacobi::SvdOut {
            s: &mut *s,
            u: want_u.then_some((&mut *u, ldu)),
            vt: want_vt.then_some((&mut *vt, ldvt)),
        };
        if jacobi::svd_square(n, a, lda, out).is_some() {
            return;
        }
        // not finite or not converged: the general path below decides
    }
    if (0..n).any(|j| (0..m).any(|i| !a[i + j * lda].is_finite())) {
        *info = 1;
        return;
    }
    // (values, U m x k, V^T k x n), column-major, unsorted
    // Jacobi for small sizes; nalgebra beyond, or if Jacobi did not converge
    let (sv, uu, vt_full): (Vec<T>, Vec<T>, Vec<T>) = match (k <= jacobi::MAX_N)
        .then(|| jacobi_svd(m, n, a, lda))
        .flatten()
    {
        Some(r) => r,
        None => match nalgebra_svd(m, n, a, lda) {
            Some(r) => r,
            None => {
                *info = 1;
                return;
            }
        },
    };
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&p, &q| {
        sv[q]
            .partial_cmp(&sv[p])
            .unwrap_or(core::cmp::Ordering::Equal)
    });
    for (out, &p) in order.iter().enumerate() {
        s[out] = sv[p];
        if want_u {
            for i in 0..m {
                u[i + out * ldu] = uu[i + p * m];
            }
        }
        if want_vt {
            for j in 0..n {
                vt[out + j * ldvt] = vt_full[p + j * k];
            }
        }
    }
}

/// `(s, U (m x k), V^T (k x n))`, column-major and unsorted, by one-sided Jacobi.
fn jacobi_svd<T: Real>(
    m: usize,
    n: usize,
    a: &[T],
    lda: usize,
) -> Option<(Vec<T>, Vec<T>, Vec<T>)> {
    let k = m.min(n);
    // Jacobi on the tall orientation: A (m >= n) or A^T
    let tall = m >= n;
    let (r, c) = if tall { (m, n) } else { (n, m) };
    let mut w: Vec<T> = (0..r * c)
        .map(|idx| {
            let (i, j) = (idx % r, idx / r);
            if tall {
                a[i + j * lda]
            } else {
                a[j + i * lda]
            }
        })
        .collect();
    let mut v = vec![T::zero(); c * c];
    let mut s = vec![T::zero(); c];
    jacobi::svd_tall(r, c, &mut w, &mut v, &mut s)?;
    // tall: A = W S V^T.  wide: A^T = W S V^T, so A = V S W^T
    let (uu, vv) = if tall { (w, v) } else { (v, w) };
    // vv holds V (n x k, column-major); store V^T (k x n)
    let vt: Vec<T> = (0..k * n)
        .map(|idx| {
            let (i, j) = (idx % k, idx / k);
            vv[j + i * n]
        })
        .collect();
    Some((s, uu, vt))
}

/// The same with `nalgebra::SVD`.
fn nalgebra_svd<T: Real>(
    m: usize,
    n: usize,
    a: &[T],
    lda: usize,
) -> Option<(Vec<T>, Vec<T>, Vec<T>)> {
    let k = m.min(n);
    let mat = DMatrix::from_fn(m, n, |i, j| a[i + j * lda]);
    let dec = SVD::try_new(mat, true, true, T::default_epsilon(), 1000 * k)?;
    let (uu, vt) = (dec.u?, dec.v_t?);
    Some((
        dec.singular_values.iter().copied().collect(),
        uu.as_slice().to_vec(),
        vt.as_slice().to_vec(),
    ))
}

/// Argument checks common to both drivers; returns `Err(position)` of a bad argument.
#[allow(clippy::too_many_arguments)]
fn check(
    m: i32,
    n: i32,
    a_len: usize,
    lda: i32,
    s_len: usize,
    want_u: bool,
    u_len: usize,
    ldu: i32,
    want_vt: bool,
    vt_len: usize,
    ldvt: i32,
    pos: [i32; 6],
) -> Result<(usize, usize), i32> {
    if m < 0 {
        return Err(pos[0]);
    }
    if n < 0 {
        return Err(pos[1]);
    }
    let (mu, nu) = (m as usize, n as usize);
    let k = mu.min(nu);
    if lda < m.max(1) || !fits(mu, nu, lda as usize, a_len) {
        return Err(pos[2]);
    }
    if s_len < k {
        return Err(pos[3]);
    }
    if ldu < 1 || (want_u && (ldu < m || !fits(mu, k, ldu as usize, u_len))) {
        return Err(pos[4]);
    }
    if ldvt < 1 || (want_vt && (ldvt < k as i32 || !fits(k, nu, ldvt as usize, vt_len))) {
        return Err(pos[5]);
    }
    Ok((mu, nu))
}

#[allow(clippy::too_many_arguments)]
fn gesdd<T: Real>(
    jobz: u8,
    m: i32,
    n: i32,
    a: &mut [T],
    lda: i32,
    s: &mut [T],
    u: &mut [T],
    ldu: i32,
    vt: &mut [T],
    ldvt: i32,
    work: &mut [T],
    lwork: i32,
    _iwork: &mut [i32],
    info: &mut i32,
) {
    let Some(want) = job_wants(jobz, m == n) else {
        *info = -1;
        return;
    };
    let (mu, nu) = match check(
        m,
        n,
        a.len(),
        lda,
        s.len(),
        want,
        u.len(),
        ldu,
        want,
        vt.len(),
        ldvt,
        [-2, -3, -5, -6, -8, -10],
    ) {
        Ok(d) => d,
        Err(p) => {
            *info = p;
            return;
        }
    };
    if lwork == -1 {
        let (k, mx) = (mu.min(nu), mu.max(nu));
        let min_work = if want {
            3 * k * k + mx.max(4 * k * k + 4 * k)
        } else {
            3 * k + mx.max(7 * k)
        };
        if let Some(w0) = work.first_mut() {
            *w0 = T::workspace_size(min_work.max(1));
        }
        *info = 0;
        return;
    }
    svd(
        want,
        want,
        mu,
        nu,
        a,
        lda as usize,
        s,
        u,
        ldu as usize,
        vt,
        ldvt as usize,
        info,
    );
}

#[allow(clippy::too_many_arguments)]
fn gesvd<T: Real>(
    jobu: u8,
    jobvt: u8,
    m: i32,
    n: i32,
    a: &mut [T],
    lda: i32,
    s: &mut [T],
    u: &mut [T],
    ldu: i32,
    vt: &mut [T],
    ldvt: i32,
    work: &mut [T],
    lwork: i32,
    info: &mut i32,
) {
    let Some(want_u) = job_wants(jobu, m == n) else {
        *info = -1;
        return;
    };
    let Some(want_vt) = job_wants(jobvt, m == n) else {
        *info = -2;
        return;
    };
    let (mu, nu) = match check(
        m,
        n,
        a.len(),
        lda,
        s.len(),
        want_u,
        u.len(),
        ldu,
        want_vt,
        vt.len(),
        ldvt,
        [-3, -4, -6, -7, -9, -11],
    ) {
        Ok(d) => d,
        Err(p) => {
            *info = p;
            return;
        }
    };
    if lwork == -1 {
        let (k, mx) = (mu.min(nu), mu.max(nu));
        if let Some(w0) = work.first_mut() {
            *w0 = T::workspace_size((3 * k + mx).max(5 * k).max(1));
        }
        *info = 0;
        return;
    }
    svd(
        want_u,
        want_vt,
        mu,
        nu,
        a,
        lda as usize,
        s,
        u,
        ldu as usize,
        vt,
        ldvt as usize,
        info,
    );
}

macro_rules! svd_routines {
    ($T:ty, $gesdd:ident, $gesvd:ident) => {
        /// Singular value decomposition, divide-and-conquer driver (LAPACK `?gesdd`);
        /// see the module documentation for the supported jobs.
        #[allow(clippy::too_many_arguments)]
        pub fn $gesdd(
            jobz: u8,
            m: i32,
            n: i32,
            a: &mut [$T],
            lda: i32,
            s: &mut [$T],
            u: &mut [$T],
            ldu: i32,
            vt: &mut [$T],
            ldvt: i32,
            work: &mut [$T],
            lwork: i32,
            iwork: &mut [i32],
            info: &mut i32,
        ) {
            gesdd(
                jobz, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, iwork, info,
            )
        }

        /// Singular value decomposition, QR driver (LAPACK `?gesvd`); see the module
        /// documentation for the supported jobs.
        #[allow(clippy::too_many_arguments)]
        pub fn $gesvd(
            jobu: u8,
            jobvt: u8,
            m: i32,
            n: i32,
            a: &mut [$T],
            lda: i32,
            s: &mut [$T],
            u: &mut [$T],
            ldu: i32,
            vt: &mut [$T],
            ldvt: i32,
            work: &mut [$T],
            lwork: i32,
            info: &mut i32,
        ) {
            gesvd(
                jobu, jobvt, m, n, a, lda, s, u, ldu, vt, ldvt, work, lwork, info,
            )
        }
    };
}

svd_routines!(f64, dgesdd, dgesvd);
svd_routines!(f32, sgesdd, sgesvd);
