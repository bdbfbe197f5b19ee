//! `?syevr`: eigenvalues and optionally eigenvectors of a real symmetric matrix.
//!
//! The symmetric matrix is assembled from the `uplo` triangle of `A`. Eigenvalues alone
//! (`jobz = 'N'`, Clarabel's only use) come from Householder tridiagonalization and
//! implicit QL up to 16 x 16 ([`crate::tridiagonal`], no allocation). With eigenvectors
//! it is decomposed by cyclic Jacobi rotations up to 16 x 16 ([`crate::jacobi`]), or with
//! `nalgebra::SymmetricEigen` (Householder tridiagonalization and implicit QR) beyond,
//! `A = Z diag(w) Z^T` with orthonormal `Z`. Eigenvalues are returned in ascending order,
//! eigenvector `k` in column `k` of `Z`, as LAPACK does. `range` selects all eigenvalues
//! (`'A'`), those in the half-open interval `(vl, vu]` (`'V'`), or those with ascending
//! 1-based indices `il..=iu` (`'I'`); `m` returns how many were selected. `abstol` is
//! accepted and ignored (the QR iteration converges to machine precision). `isuppz`
//! reports every eigenvector as supported on all rows (`1..=n`); `A` is not modified.
//! `info = 1` if the input is not finite or the iteration did not converge.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::{fits, jacobi, parse_uplo, tridiagonal, Real};

#[allow(clippy::too_many_arguments)]
fn syevr<T: Real>(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: &mut [T],
    lda: i32,
    vl: T,
    vu: T,
    il: i32,
    iu: i32,
    _abstol: T,
    m: &mut i32,
    w: &mut [T],
    z: &mut [T],
    ldz: i32,
    isuppz: &mut [i32],
    work: &mut [T],
    lwork: i32,
    iwork: &mut [i32],
    liwork: i32,
    info: &mut i32,
) {
    let vectors = match jobz.to_ascii_uppercase() {
        b'N' => false,
        b'V' => true,
        _ => {
            *info = -1;
            return;
        }
    };
    let range = range.to_ascii_uppercase();
    if !matches!(range, b'A' | b'V' | b'I') {
        *info = -2;
        return;
    }
    let Some(up) = parse_uplo(uplo) else {
        *info = -3;
        return;
    };
    if n < 0 {
        *info = -4;
        return;
    }
    let nu = n as usize;
    if lda < n.max(1) || !fits(nu, nu, lda as usize, a.len()) {
        *info = -6;
        return;
    }
    if range == b'V' && nu > 0 && vl >= vu {
        *info = -8;
        return;
    }
    if range == b'I' && (il < 1.min(n) || il > n.max(1)) {
        *info = -9;
        return;
    }
    if range == b'I' && (iu < il.min(n) || iu > n) {
        *info = -10;
        return;
    }
    if ldz < 1 || (vectors && (ldz < n || !fits(nu, nu, ldz as usize, z.len()))) {
        *info = -15;
        return;
    }
    let (min_work, min_iwork) = (26 * nu.max(1), 10 * nu.max(1));
    if lwork == -1 || liwork == -1 {
        if let Some(w0) = work.first_mut() {
            *w0 = T::workspace_size(min_work);
        }
        if let Some(i0) = iwork.first_mut() {
            *i0 = min_iwork as i32;
        }
        *info = 0;
        return;
    }
    if w.len() < nu {
        *info = -13;
        return;
    }
    *info = 0;
    *m = 0;
    if nu == 0 {
        return;
    }
    let lda = lda as usize;
    if !vectors && nu <= tridiagonal::MAX_N {
        // values only (Clarabel's case): tridiagonal QL on the stack, no allocation
        let mut values = [T::zero(); tridiagonal::MAX_N];
        if tridiagonal::sym_eigenvalues(nu, a, lda, up, &mut values).is_some() {
            let values = &mut values[..nu];
            values.sort_unstable_by(|p, q| p.partial_cmp(q).unwrap_or(core::cmp::Ordering::Equal));
            let (first, last) = match range {
                b'A' => (0, nu),
                b'V' => (
                    values.iter().take_while(|&&x| x <= vl).count(),
                    values.iter().take_while(|&&x| x <= vu).count(),
                ),
                _ => ((il - 1) as usize, iu as usize),
            };
            for (out, k) in (first..last).enumerate() {
                w[out] = values[k];
                if isuppz.len() >= 2 * (out + 1) {
                    isuppz[2 * out] = 1;
                    isuppz[2 * out + 1] = n;
                }
            }
            *m = (last - first) as i32;
            return;
        }
        // not finite or not converged (never seen): the general path below decides
    }
    let sym = |k: usize| {
        let (i, j) = (k % nu, k / nu);
        let (r, c) = if (i <= j) == up { (i, j) } else { (j, i) };
        a[r + c * lda]
    };
    let full: Vec<T> = (0..nu * nu).map(sym).collect();
    if full.iter().any(|x| !x.is_finite()) {
        *info = 1;
        return;
    }
    // eigenvalues and (column-major, n x n) eigenvectors
    // Jacobi for small sizes; nalgebra beyond, or if Jacobi did not converge
    let jac = (nu <= jacobi::MAX_N)
        .then(|| {
            let mut work = full.clone();
            let mut v = vec![T::zero(); if vectors { nu * nu } else { 0 }];
            let vref = if vectors {
                Some(v.as_mut_slice())
            } else {
                None
            };
            jacobi::sym_eigen(nu, &mut work, vref)?;
            Some(((0..nu).map(|i| work[i + i * nu]).collect::<Vec<T>>(), v))
        })
        .flatten();
    let (values, vecs): (Vec<T>, Vec<T>) = match jac {
        Some(r) => r,
        None => {
            let sym = DMatrix::from_column_slice(nu, nu, &full);
            let Some(eig) = SymmetricEigen::try_new(sym, T::default_epsilon(), 1000 * nu) else {
                *info = 1;
                return;
            };
            (
                eig.eigenvalues.iter().copied().collect(),
                eig.eigenvectors.as_slice().to_vec(),
            )
        }
    };
    let mut order: Vec<usize> = (0..nu).collect();
    order.sort_by(|&p, &q| {
        values[p]
            .partial_cmp(&values[q])
            .unwrap_or(core::cmp::Ordering::Equal)
    });
    let selected: Vec<usize> = match range {
        b'A' => order,
        b'V' => order
            .into_iter()
            .filter(|&k| values[k] > vl && values[k] <= vu)
            .collect(),
        _ => order[(il - 1) as usize..iu as usize].to_vec(),
    };
    let ldz = ldz as usize;
    for (out, &k) in selected.iter().enumerate() {
        w[out] = values[k];
        if vectors {
            for i in 0..nu {
                z[i + out * ldz] = vecs[i + k * nu];
            }
        }
        if isuppz.len() >= 2 * (out + 1) {
            isuppz[2 * out] = 1;
            isuppz[2 * out + 1] = n;
        }
    }
    *m = selected.len() as i32;
}

macro_rules! eigen_routine {
    ($T:ty, $syevr:ident) => {
        /// Eigenvalues (ascending) and optionally eigenvectors of a symmetric matrix
        /// (LAPACK `?syevr`); see the module documentation for the supported options.
        #[allow(clippy::too_many_arguments)]
        pub fn $syevr(
            jobz: u8,
            range: u8,
            uplo: u8,
            n: i32,
            a: &mut [$T],
            lda: i32,
            vl: $T,
            vu: $T,
            il: i32,
            iu: i32,
            abstol: $T,
            m: &mut i32,
            w: &mut [$T],
            z: &mut [$T],
            ldz: i32,
            isuppz: &mut [i32],
            work: &mut [$T],
            lwork: i32,
            iwork: &mut [i32],
            liwork: i32,
            info: &mut i32,
        ) {
            syevr(
                jobz, range, uplo, n, a, lda, vl, vu, il, iu, abstol, m, w, z, ldz, isuppz, work,
                lwork, iwork, liwork, info,
            )
        }
    };
}

eigen_routine!(f64, dsyevr);
eigen_routine!(f32, ssyevr);
