//! Each routine against nalgebra or against the defining identity, including LAPACK's
//! info codes and workspace queries.

use super::*;
use nalgebra::DMatrix;

fn rand_mat(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    DMatrix::from_fn(rows, cols, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    })
}

fn spd(n: usize, seed: u64) -> DMatrix<f64> {
    let r = rand_mat(n, n, seed);
    &r * r.transpose() + DMatrix::identity(n, n) * 0.5
}

#[test]
fn potrf_lower_and_upper_reproduce_the_matrix_and_keep_the_other_triangle() {
    let n = 5;
    let a = spd(n, 1);
    for uplo in [b'L', b'U'] {
        let lda = n + 1;
        let mut s = vec![7.0; lda * n];
        for j in 0..n {
            for i in 0..n {
                let inside = if uplo == b'L' { i >= j } else { i <= j };
                if inside {
                    s[i + j * lda] = a[(i, j)];
                }
            }
        }
        let mut info = -99;
        dpotrf(uplo, n as i32, &mut s, lda as i32, &mut info);
        assert_eq!(info, 0);
        let f = DMatrix::from_fn(n, n, |i, j| {
            let inside = if uplo == b'L' { i >= j } else { i <= j };
            if inside {
                s[i + j * lda]
            } else {
                0.0
            }
        });
        let rebuilt = if uplo == b'L' {
            &f * f.transpose()
        } else {
            f.transpose() * &f
        };
        assert!((rebuilt - &a).abs().max() < 1e-12);
        // the other triangle and the padding row still hold the fill value
        for j in 0..n {
            for i in 0..lda {
                let inside = i < n && if uplo == b'L' { i >= j } else { i <= j };
                if !inside {
                    assert_eq!(s[i + j * lda], 7.0);
                }
            }
        }
        // potrs solves A x = b
        let b = rand_mat(n, 2, 2);
        let mut x = b.as_slice().to_vec();
        dpotrs(
            uplo, n as i32, 2, &s, lda as i32, &mut x, n as i32, &mut info,
        );
        assert_eq!(info, 0);
        let x = DMatrix::from_column_slice(n, 2, &x);
        assert!((&a * x - b).abs().max() < 1e-10);
    }
}

#[test]
fn potrf_reports_the_first_non_positive_minor() {
    // leading 2x2 minor is PD, the 3x3 is not
    let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.0, 2.0, 5.0, 3.0, 0.0, 3.0, 1.0]);
    let mut s = a.as_slice().to_vec();
    let mut info = 0;
    dpotrf(b'L', 3, &mut s, 3, &mut info);
    assert_eq!(info, 3);
    dpotrf(b'X', 3, &mut s, 3, &mut info);
    assert_eq!(info, -1);
    dpotrf(b'L', 3, &mut s, 2, &mut info);
    assert_eq!(info, -4);
}

#[test]
fn gesv_matches_nalgebra_lu_and_reports_singularity() {
    let n = 6;
    let a = rand_mat(n, n, 3);
    let b = rand_mat(n, 3, 4);
    let mut s = a.as_slice().to_vec();
    let mut x = b.as_slice().to_vec();
    let mut ipiv = vec![0; n];
    let mut info = -1;
    dgesv(
        n as i32, 3, &mut s, n as i32, &mut ipiv, &mut x, n as i32, &mut info,
    );
    assert_eq!(info, 0);
    let expect = a.clone().lu().solve(&b).unwrap();
    assert!((DMatrix::from_column_slice(n, 3, &x) - expect).abs().max() < 1e-10);
    assert!(ipiv.iter().all(|&p| p >= 1 && p <= n as i32));

    let sing = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    let mut s = sing.as_slice().to_vec();
    let mut x = vec![1.0, 1.0];
    dgesv(2, 1, &mut s, 2, &mut ipiv, &mut x, 2, &mut info);
    assert_eq!(info, 2);
}

/// Call `dsyevr` the way Clarabel does: a workspace query, a resize, the real call.
fn syevr_like_clarabel(a: &DMatrix<f64>, jobz: u8) -> (Vec<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let mut s = a.as_slice().to_vec();
    // poison the strictly lower triangle: uplo = 'U' must not read it
    for j in 0..n {
        for i in j + 1..n {
            s[i + j * n] = f64::NAN;
        }
    }
    let (mut w, mut z, mut isuppz) = (vec![0.0; n], vec![0.0; n * n], vec![0; 2 * n]);
    let (mut work, mut iwork) = (vec![1.0], vec![1]);
    let (mut lwork, mut liwork, mut m, mut info) = (-1, -1, 0, 0);
    for pass in 0..2 {
        dsyevr(
            jobz,
            b'A',
            b'U',
            n as i32,
            &mut s,
            n as i32,
            0.0,
            0.0,
            0,
            0,
            -1.0,
            &mut m,
            &mut w,
            &mut z,
            n as i32,
            &mut isuppz,
            &mut work,
            lwork,
            &mut iwork,
            liwork,
            &mut info,
        );
        assert_eq!(info, 0);
        if pass == 0 {
            lwork = work[0] as i32;
            liwork = iwork[0];
            assert_eq!(lwork, 26 * n as i32);
            assert_eq!(liwork, 10 * n as i32);
            work.resize(lwork as usize, 0.0);
            iwork.resize(liwork as usize, 0);
        }
    }
    assert_eq!(m, n as i32);
    (w, DMatrix::from_column_slice(n, n, &z))
}

#[test]
fn syevr_eigenpairs_ascending_and_orthonormal() {
    let n = 6;
    let r = rand_mat(n, n, 5);
    let a = &r + r.transpose();
    let (w, z) = syevr_like_clarabel(&a, b'V');
    assert!(w.windows(2).all(|p| p[0] <= p[1]));
    let rebuilt =
        &z * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(w.clone())) * z.transpose();
    assert!((rebuilt - &a).abs().max() < 1e-12);
    assert!(
        (z.transpose() * &z - DMatrix::<f64>::identity(n, n))
            .abs()
            .max()
            < 1e-12
    );
    // values only: same eigenvalues
    let (w2, _) = syevr_like_clarabel(&a, b'N');
    for (x, y) in w.iter().zip(&w2) {
        assert!((x - y).abs() < 1e-12);
    }
    // Clarabel's own 4x4 test matrix: eigenvalues -1, -1, 8, 9
    let c = DMatrix::from_row_slice(
        4,
        4,
        &[
            3., 2., 4., 0., 2., 0., 2., 0., 4., 2., 3., 0., 0., 0., 0., 9.,
        ],
    );
    let (w, _) = syevr_like_clarabel(&c, b'V');
    for (x, y) in w.iter().zip([-1.0, -1.0, 8.0, 9.0]) {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn syevr_index_and_value_ranges() {
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, -1.0, 2.0, 5.0]));
    let mut s = a.as_slice().to_vec();
    let (info, m, w) = syevr_values(&mut s, 4, 4, b'L', (b'I', 0.0, 0.0, 2, 3));
    assert_eq!((info, m), (0, 2));
    assert_eq!(&w[..2], &[2.0, 3.0]);
    let (info, m, w) = syevr_values(&mut s, 4, 4, b'L', (b'V', 2.0, 5.0, 0, 0));
    assert_eq!((info, m), (0, 2));
    assert_eq!(&w[..2], &[3.0, 5.0]);
}

fn svd_like_clarabel(
    a: &DMatrix<f64>,
    divide_and_conquer: bool,
) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (m, n) = a.shape();
    let k = m.min(n);
    let mut s_a = a.as_slice().to_vec();
    let (mut s, mut u, mut vt) = (vec![0.0; k], vec![0.0; m * k], vec![0.0; k * n]);
    let mut work = vec![1.0];
    let mut iwork = vec![0; 8 * k];
    let (mut lwork, mut info) = (-1, 0);
    for pass in 0..2 {
        if divide_and_conquer {
            dgesdd(
                b'S', m as i32, n as i32, &mut s_a, m as i32, &mut s, &mut u, m as i32, &mut vt,
                k as i32, &mut work, lwork, &mut iwork, &mut info,
            );
        } else {
            dgesvd(
                b'S', b'S', m as i32, n as i32, &mut s_a, m as i32, &mut s, &mut u, m as i32,
                &mut vt, k as i32, &mut work, lwork, &mut info,
            );
        }
        assert_eq!(info, 0);
        if pass == 0 {
            lwork = work[0] as i32;
            assert!(lwork >= 1);
            work.resize(lwork as usize, 0.0);
        }
    }
    (
        s,
        DMatrix::from_column_slice(m, k, &u),
        DMatrix::from_column_slice(k, n, &vt),
    )
}

#[test]
fn svd_drivers_reconstruct_with_descending_values() {
    for (m, n) in [(5, 5), (6, 4), (3, 5)] {
        let a = rand_mat(m, n, 6 + m as u64);
        for dc in [true, false] {
            let (s, u, vt) = svd_like_clarabel(&a, dc);
            assert!(s.windows(2).all(|p| p[0] >= p[1]));
            let rebuilt =
                &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &vt;
            assert!((rebuilt - &a).abs().max() < 1e-12, "{m}x{n}");
            let expect = a.clone().singular_values();
            let mut expect: Vec<f64> = expect.iter().copied().collect();
            expect.sort_by(|x, y| y.partial_cmp(x).unwrap());
            for (x, y) in s.iter().zip(&expect) {
                assert!((x - y).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn unsupported_svd_jobs_are_argument_errors() {
    let mut a = vec![1.0; 6];
    let (mut s, mut u, mut vt, mut work, mut iwork) = (
        vec![0.0; 2],
        vec![0.0; 9],
        vec![0.0; 4],
        vec![0.0; 100],
        vec![0; 16],
    );
    let mut info = 0;
    dgesdd(
        b'A', 3, 2, &mut a, 3, &mut s, &mut u, 3, &mut vt, 2, &mut work, 100, &mut iwork, &mut info,
    );
    assert_eq!(info, -1);
    dgesvd(
        b'S', b'O', 3, 2, &mut a, 3, &mut s, &mut u, 3, &mut vt, 2, &mut work, 100, &mut info,
    );
    assert_eq!(info, -2);
}

#[test]
fn single_precision_routines() {
    let mut a = vec![4.0f32, 2.0, 2.0, 3.0];
    let mut info = 0;
    spotrf(b'L', 2, &mut a, 2, &mut info);
    assert_eq!(info, 0);
    assert!((a[0] - 2.0).abs() < 1e-6 && (a[1] - 1.0).abs() < 1e-6);
    let mut b = vec![6.0f32, 5.0];
    spotrs(b'L', 2, 1, &a, 2, &mut b, 2, &mut info);
    // [4 2; 2 3] x = [6; 5] -> x = [1, 1]
    assert!((b[0] - 1.0).abs() < 1e-5 && (b[1] - 1.0).abs() < 1e-5);
}

#[test]
fn large_matrices_take_the_nalgebra_path_and_agree() {
    let n = 20;
    let r = rand_mat(n, n, 21);
    let a = &r + r.transpose();
    let (w, z) = syevr_like_clarabel(&a, b'V');
    let rebuilt =
        &z * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(w.clone())) * z.transpose();
    assert!((rebuilt - &a).abs().max() < 1e-11);
    assert!(w.windows(2).all(|p| p[0] <= p[1]));
    let b = rand_mat(18, 17, 22);
    let (s, u, vt) = svd_like_clarabel(&b, true);
    let rebuilt = &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &vt;
    assert!((rebuilt - &b).abs().max() < 1e-11);
}

#[test]
fn rank_deficient_svd_keeps_orthonormal_factors() {
    // rank 2 matrix, 4 x 4
    let x = rand_mat(4, 2, 23);
    let y = rand_mat(2, 4, 24);
    let a = &x * &y;
    let (s, u, vt) = svd_like_clarabel(&a, true);
    assert!(s[2].abs() < 1e-12 && s[3].abs() < 1e-12);
    assert!(
        (u.transpose() * &u - DMatrix::<f64>::identity(4, 4))
            .abs()
            .max()
            < 1e-12
    );
    assert!(
        (&vt * vt.transpose() - DMatrix::<f64>::identity(4, 4))
            .abs()
            .max()
            < 1e-12
    );
    let rebuilt = &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &vt;
    assert!((rebuilt - &a).abs().max() < 1e-12);
}

/// Eigenvalues only (the tridiagonal QL path) against nalgebra's symmetric eigensolver,
/// to `1e-13 ||A||`, on random, graded, clustered, diagonal, rank-one and extreme-scale
/// matrices of every size the path takes.
#[test]
fn syevr_values_only_match_nalgebra_on_hard_cases() {
    let check = |a: &DMatrix<f64>, what: &str| {
        let (w, _) = syevr_like_clarabel(a, b'N');
        let mut want: Vec<f64> = a
            .clone()
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        want.sort_by(|p, q| p.partial_cmp(q).unwrap());
        let scale = a.abs().max().max(f64::MIN_POSITIVE);
        for (x, y) in w.iter().zip(&want) {
            assert!(
                (x - y).abs() <= 1e-13 * scale * a.nrows() as f64,
                "{what} (n = {}): {w:?} vs {want:?}",
                a.nrows()
            );
        }
    };
    for n in 1..=16 {
        for seed in 0..20 {
            let r = rand_mat(n, n, 100 * n as u64 + seed);
            let sym = &r + r.transpose();
            check(&sym, "random");
            // graded entries, 10^-(i + j): up to 30 decades at n = 16
            let g = DMatrix::from_fn(n, n, |i, j| sym[(i, j)] * 10f64.powi(-((i + j) as i32)));
            check(&g, "graded");
            // extreme scales (the path rescales by the largest entry)
            check(&(&sym * 1e150), "huge");
            check(&(&sym * 1e-150), "tiny");
        }
        // repeated eigenvalues: identity, a two-value diagonal, rank one, zero
        check(&DMatrix::identity(n, n), "identity");
        check(
            &DMatrix::from_fn(n, n, |i, j| if i == j { (i % 2) as f64 } else { 0.0 }),
            "two-valued diagonal",
        );
        let u = rand_mat(n, 1, 7);
        check(&(&u * u.transpose()), "rank one");
        check(&DMatrix::zeros(n, n), "zero");
        // a nearly singular PSD matrix like Clarabel's near the optimum
        let q = rand_mat(n, n, 9).qr().q();
        let d = nalgebra::DVector::from_fn(n, |i, _| 10f64.powi(-(i as i32) * 2));
        check(
            &(&q * DMatrix::from_diagonal(&d) * q.transpose()),
            "ill-conditioned",
        );
    }
}

/// `dsyevr` with `jobz = 'N'` on the `n x n` matrix in `s` (leading dimension `lda`),
/// `range = (range, vl, vu, il, iu)`: `(info, m, w)`.
fn syevr_values(
    s: &mut [f64],
    n: usize,
    lda: usize,
    uplo: u8,
    (range, vl, vu, il, iu): (u8, f64, f64, i32, i32),
) -> (i32, i32, Vec<f64>) {
    let (mut w, mut z, mut isuppz) = (vec![0.0; n], vec![0.0; 1], vec![0; 2 * n]);
    let (mut work, mut iwork) = (vec![0.0; 26 * n], vec![0; 10 * n]);
    let (mut m, mut info) = (0, 0);
    dsyevr(
        b'N',
        range,
        uplo,
        n as i32,
        s,
        lda as i32,
        vl,
        vu,
        il,
        iu,
        -1.0,
        &mut m,
        &mut w,
        &mut z,
        1,
        &mut isuppz,
        &mut work,
        26 * n as i32,
        &mut iwork,
        10 * n as i32,
        &mut info,
    );
    (info, m, w)
}

#[test]
fn syevr_values_only_ranges_select_like_lapack() {
    // eigenvalues 1..=6
    let n = 6;
    let q = rand_mat(n, n, 3).qr().q();
    let d = nalgebra::DVector::from_fn(n, |i, _| (i + 1) as f64);
    let a = &q * DMatrix::from_diagonal(&d) * q.transpose();
    let run = |range: u8, vl: f64, vu: f64, il: i32, iu: i32| {
        let mut s = a.as_slice().to_vec();
        let (info, m, w) = syevr_values(&mut s, n, n, b'L', (range, vl, vu, il, iu));
        assert_eq!(info, 0);
        w[..m as usize].to_vec()
    };
    let close = |got: Vec<f64>, want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (x, y) in got.iter().zip(want) {
            assert!((x - y).abs() < 1e-12, "{got:?} vs {want:?}");
        }
    };
    close(run(b'A', 0.0, 0.0, 0, 0), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    // half-open (vl, vu]
    close(run(b'V', 2.5, 5.0 + 1e-9, 0, 0), &[3.0, 4.0, 5.0]);
    close(run(b'V', 6.5, 7.0, 0, 0), &[]);
    close(run(b'I', 0.0, 0.0, 2, 4), &[2.0, 3.0, 4.0]);
}

/// Clarabel's SVD input near the optimum: `L2^T L1` with singular values over up to ten
/// decades (n = 8). Orthonormal factors, reconstruction and the values to `1e-14 ||A||`.
#[test]
fn svd_of_a_graded_product_keeps_orthonormal_factors_and_small_values() {
    for n in [2, 3, 5, 8] {
        let q1 = rand_mat(n, n, 21).qr().q();
        let q2 = rand_mat(n, n, 22).qr().q();
        let want: Vec<f64> = (0..n).map(|i| 10f64.powi(-3 * i as i32 / 2)).collect();
        let a = &q1
            * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(want.clone()))
            * q2.transpose();
        let (s, u, vt) = svd_like_clarabel(&a, true);
        let eye = DMatrix::<f64>::identity(n, n);
        assert!(
            (u.transpose() * &u - &eye).abs().max() < 1e-13,
            "U, n = {n}"
        );
        assert!(
            (&vt * vt.transpose() - &eye).abs().max() < 1e-13,
            "V, n = {n}"
        );
        let rebuilt = &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &vt;
        assert!((rebuilt - &a).abs().max() < 1e-14, "n = {n}");
        for (x, y) in s.iter().zip(&want) {
            assert!((x - y).abs() < 1e-14, "n = {n}: {s:?} vs {want:?}");
        }
    }
}

/// The values-only path reads exactly the `uplo` triangle through a padded leading
/// dimension (the rest is NaN) for every size it takes, and reports a non-finite entry of
/// that triangle as `info = 1`.
#[test]
fn syevr_values_only_reads_its_triangle_through_lda_and_rejects_non_finite() {
    let run = |s: &mut [f64], n: usize, lda: usize, uplo: u8| {
        syevr_values(s, n, lda, uplo, (b'A', 0.0, 0.0, 0, 0))
    };
    for n in 1..=16 {
        let r = rand_mat(n, n, 40 + n as u64);
        let a = &r + r.transpose();
        let mut want: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
        want.sort_by(|p, q| p.partial_cmp(q).unwrap());
        let lda = n + 2;
        for uplo in [b'U', b'L'] {
            let mut s = vec![f64::NAN; lda * n];
            for j in 0..n {
                for i in 0..n {
                    if (uplo == b'U' && i <= j) || (uplo == b'L' && i >= j) {
                        s[i + j * lda] = a[(i, j)];
                    }
                }
            }
            let (info, m, w) = run(&mut s, n, lda, uplo);
            assert_eq!((info, m), (0, n as i32));
            for (x, y) in w.iter().zip(&want) {
                assert!((x - y).abs() < 1e-13 * n as f64 * a.abs().max());
            }
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut t = s.clone();
                t[(n - 1) / 2 + (n - 1) * lda * usize::from(uplo == b'U')] = bad;
                assert_eq!(run(&mut t, n, lda, uplo).0, 1, "n = {n}, {bad}");
            }
        }
    }
}

/// The fixed-size square SVD path (every n it takes, padded leading dimensions) against
/// nalgebra's singular values and the defining identities, on random, rank-deficient,
/// graded, repeated-value, zero and extreme-scale matrices; a non-finite entry is
/// `info = 1`.
#[test]
fn square_svd_fast_path_matches_nalgebra_on_hard_cases() {
    let run = |a: &DMatrix<f64>, jobz: u8| {
        let n = a.nrows();
        let ld = n + 3;
        let mut s_a = vec![f64::NAN; ld * n];
        for j in 0..n {
            for i in 0..n {
                s_a[i + j * ld] = a[(i, j)];
            }
        }
        let (mut s, mut u, mut vt) = (vec![0.0; n], vec![7.0; ld * n], vec![7.0; ld * n]);
        let (mut work, mut iwork, mut info) = (vec![0.0; 1000], vec![0; 8 * n], 0);
        dgesdd(
            jobz, n as i32, n as i32, &mut s_a, ld as i32, &mut s, &mut u, ld as i32, &mut vt,
            ld as i32, &mut work, 1000, &mut iwork, &mut info,
        );
        let u = DMatrix::from_fn(n, n, |i, j| u[i + j * ld]);
        let vt = DMatrix::from_fn(n, n, |i, j| vt[i + j * ld]);
        (info, s, u, vt)
    };
    let check = |a: &DMatrix<f64>, what: &str| {
        let n = a.nrows();
        let (info, s, u, vt) = run(a, b'A');
        assert_eq!(info, 0, "{what}");
        let scale = a.abs().max().max(f64::MIN_POSITIVE);
        let want = a.clone().singular_values();
        for (x, y) in s.iter().zip(want.iter()) {
            assert!(
                (x - y).abs() <= 1e-14 * n as f64 * scale,
                "{what} (n = {n}): {s:?}"
            );
        }
        assert!(s.windows(2).all(|p| p[0] >= p[1]), "{what}: {s:?}");
        let eye = DMatrix::<f64>::identity(n, n);
        assert!((u.transpose() * &u - &eye).abs().max() < 1e-13, "{what}: U");
        assert!(
            (&vt * vt.transpose() - &eye).abs().max() < 1e-13,
            "{what}: V"
        );
        let rebuilt = &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s.clone())) * &vt;
        assert!(
            (rebuilt - a).abs().max() <= 1e-14 * n as f64 * scale,
            "{what} (n = {n}): reconstruction"
        );
        // values only agree with the full job
        let (info, s_only, _, _) = run(a, b'N');
        assert_eq!((info, &s_only), (0, &s), "{what}: values only");
    };
    for n in 1..=8 {
        for seed in 0..10 {
            let r = rand_mat(n, n, 300 + 10 * n as u64 + seed);
            check(&r, "random");
            check(&(&r * 1e200), "huge");
            check(&(&r * 1e-200), "tiny");
            let g = DMatrix::from_fn(n, n, |i, j| r[(i, j)] * 10f64.powi(-2 * j as i32));
            check(&g, "graded columns");
            let g = DMatrix::from_fn(n, n, |i, j| r[(i, j)] * 10f64.powi(-((i + j) as i32)));
            check(&g, "graded");
            if n > 1 {
                let low = rand_mat(n, n / 2, seed) * rand_mat(n / 2, n, seed + 1);
                check(&low, "rank deficient");
            }
        }
        check(&DMatrix::zeros(n, n), "zero");
        check(&DMatrix::identity(n, n), "identity");
        let q = rand_mat(n, n, 5).qr().q();
        check(&(&q * 3.0), "repeated values");
        let mut bad = rand_mat(n, n, 6);
        bad[(n / 2, n - 1)] = f64::NAN;
        assert_eq!(run(&bad, b'A').0, 1);
        bad[(n / 2, n - 1)] = f64::INFINITY;
        assert_eq!(run(&bad, b'A').0, 1);
    }
}

/// The closed-form 2 x 2 eigenvalues of the values-only path (`n = 2`, and the last
/// unreduced 2 x 2 block of any larger matrix) against the exact ones, to a few ulps of
/// the larger: sums of either sign and zero, equal diagonals, a dominant off-diagonal,
/// nearly repeated values, a singular block.
#[test]
fn syevr_values_only_closes_2x2_blocks_exactly_enough() {
    let exact = |a: f64, b: f64, c: f64| {
        // in extended form: mean +- sqrt(((a - c) / 2)^2 + b^2), both roots
        let (m, h) = ((a + c) / 2.0, ((a - c) / 2.0).hypot(b));
        [m - h, m + h]
    };
    let cases = [
        (1.0, 0.5, 2.0),
        (-1.0, 0.5, -2.0),
        (1.0, 0.75, -1.0),
        (0.3, 1.0, 0.3),
        (1.0, 1e-7, 1.0 + 1e-9),
        (1.0, 1e-3, -1e-12),
        (4.0, 2.0, 1.0),
        (1e-3, 1.0, 1e3),
        (-7.5, 3.25, 7.5),
    ];
    for &(a, b, c) in &cases {
        for scale in [1.0, 3.0e200, 5.0e-200] {
            let (a, b, c) = (a * scale, b * scale, c * scale);
            let want = exact(a, b, c);
            let top = want[0].abs().max(want[1].abs());
            for uplo in [b'U', b'L'] {
                let mut s = [a, b, b, c];
                let (info, m, w) = syevr_values(&mut s, 2, 2, uplo, (b'A', 0.0, 0.0, 0, 0));
                assert_eq!((info, m), (0, 2));
                for (x, y) in w.iter().zip(&want) {
                    assert!(
                        (x - y).abs() <= 4.0 * f64::EPSILON * top,
                        "{a} {b} {c}: {w:?} vs {want:?}"
                    );
                }
            }
        }
    }
}

/// A decoupled 2 x 2 block of entries near `1e-150` next to a value of order 1: the block
/// stays unreduced (its coupling is not negligible against its own diagonal), and its
/// squares underflow the plain formula, so the closed form takes its underflow-safe
/// branch; the tiny eigenvalues still come out to working precision relative to
/// themselves. Entries near the overflow threshold are finite and must not be mistaken
/// for non-finite ones.
#[test]
fn syevr_values_only_tiny_blocks_and_near_overflow_entries() {
    let t = 1e-150;
    // eigenvalues t (3 -+ sqrt 5) / 2 and 1
    #[rustfmt::skip]
    let a = [
        t, t, 0.0,
        t, 2.0 * t, 0.0,
        0.0, 0.0, 1.0,
    ];
    let want = [
        t * (3.0 - 5f64.sqrt()) / 2.0,
        t * (3.0 + 5f64.sqrt()) / 2.0,
        1.0,
    ];
    let (info, m, w) = syevr_values(&mut a.clone(), 3, 3, b'U', (b'A', 0.0, 0.0, 0, 0));
    assert_eq!((info, m), (0, 3));
    for (x, y) in w.iter().zip(&want) {
        assert!((x - y).abs() <= 8.0 * f64::EPSILON * y.abs(), "{w:?}");
    }
    for n in [2, 5, 9] {
        let r = rand_mat(n, n, 77 + n as u64);
        let big = (&r + r.transpose()) * 1e306;
        let mut s = big.as_slice().to_vec();
        let (info, m, w) = syevr_values(&mut s, n, n, b'L', (b'A', 0.0, 0.0, 0, 0));
        assert_eq!((info, m), (0, n as i32), "n = {n}");
        let mut want: Vec<f64> = (&big / 1e306)
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        want.sort_by(|p, q| p.partial_cmp(q).unwrap());
        let top = (&big / 1e306).abs().max();
        for (x, y) in w.iter().zip(&want) {
            assert!(
                (x / 1e306 - y).abs() <= 1e-13 * n as f64 * top,
                "n = {n}: {w:?}"
            );
        }
    }
}
