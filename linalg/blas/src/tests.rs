//! Each routine against the same product computed with nalgebra, on non-square shapes,
//! padded leading dimensions, both flags and strided vectors.

use super::*;
use nalgebra::DMatrix;

/// Deterministic pseudo-random matrix (a small LCG: no dependency, reproducible).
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

/// Column-major storage with leading dimension `ld >= rows`, padding filled with NaN so
/// that any read outside the matrix shows up in the result.
fn store(m: &DMatrix<f64>, ld: usize) -> Vec<f64> {
    let mut v = vec![f64::NAN; ld * m.ncols().max(1)];
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v[i + j * ld] = m[(i, j)];
        }
    }
    v
}

fn load(v: &[f64], rows: usize, cols: usize, ld: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |i, j| v[i + j * ld])
}

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>) {
    assert_eq!(a.shape(), b.shape());
    let err = (a - b).abs().max();
    assert!(err < 1e-12, "max error {err}\n{a}\n{b}");
}

#[test]
fn gemm_all_transposes_match_nalgebra() {
    let (m, n, k) = (4, 3, 5);
    for (ta, tb) in [(b'N', b'N'), (b'T', b'N'), (b'N', b'T'), (b't', b'c')] {
        let a = if ta == b'N' {
            rand_mat(m, k, 1)
        } else {
            rand_mat(k, m, 1)
        };
        let b = if tb == b'N' {
            rand_mat(k, n, 2)
        } else {
            rand_mat(n, k, 2)
        };
        let c0 = rand_mat(m, n, 3);
        let opa = if ta == b'N' { a.clone() } else { a.transpose() };
        let opb = if tb == b'N' { b.clone() } else { b.transpose() };
        let expect = &opa * &opb * 0.7 + &c0 * -1.3;
        let (lda, ldb, ldc) = (a.nrows() + 2, b.nrows() + 1, m + 3);
        let mut c = store(&c0, ldc);
        dgemm(
            ta,
            tb,
            m as i32,
            n as i32,
            k as i32,
            0.7,
            &store(&a, lda),
            lda as i32,
            &store(&b, ldb),
            ldb as i32,
            -1.3,
            &mut c,
            ldc as i32,
        );
        close(&load(&c, m, n, ldc), &expect);
        // padding untouched
        assert!(c[m + 1].is_nan());
    }
}

#[test]
fn square_gemm_fast_path_matches_nalgebra_for_every_size_and_transpose() {
    // sizes 1..=8 take the fixed-size path, 9 the general loops
    for n in 1..=9 {
        for (ta, tb) in [(b'N', b'N'), (b'T', b'N'), (b'N', b'T'), (b'T', b'T')] {
            for (alpha, beta) in [(0.7, -1.3), (1.0, 0.0), (-2.0, 1.0)] {
                let (a, b, c0) = (
                    rand_mat(n, n, 11 + n as u64),
                    rand_mat(n, n, 12),
                    rand_mat(n, n, 13),
                );
                let opa = if ta == b'N' { a.clone() } else { a.transpose() };
                let opb = if tb == b'N' { b.clone() } else { b.transpose() };
                let expect = &opa * &opb * alpha + &c0 * beta;
                let (lda, ldb, ldc) = (n + 1, n + 2, n + 3);
                let mut c = store(&c0, ldc);
                if beta == 0.0 {
                    for j in 0..n {
                        c[j * ldc..j * ldc + n].fill(f64::NAN);
                    }
                }
                let ni = n as i32;
                dgemm(
                    ta,
                    tb,
                    ni,
                    ni,
                    ni,
                    alpha,
                    &store(&a, lda),
                    lda as i32,
                    &store(&b, ldb),
                    ldb as i32,
                    beta,
                    &mut c,
                    ldc as i32,
                );
                close(&load(&c, n, n, ldc), &expect);
                assert!(c[n].is_nan(), "padding written");
            }
        }
    }
}

#[test]
fn gemm_beta_zero_ignores_garbage_in_c() {
    let a = rand_mat(2, 2, 4);
    let b = rand_mat(2, 2, 5);
    let mut c = vec![f64::NAN; 4];
    dgemm(
        b'N',
        b'N',
        2,
        2,
        2,
        1.0,
        &store(&a, 2),
        2,
        &store(&b, 2),
        2,
        0.0,
        &mut c,
        2,
    );
    close(&load(&c, 2, 2, 2), &(&a * &b));
}

#[test]
fn gemm_alpha_zero_scales_and_beta_one_accumulates() {
    let (a, b, c0) = (rand_mat(3, 4, 8), rand_mat(4, 2, 9), rand_mat(3, 2, 10));
    let run = |alpha: f64, beta: f64| {
        let mut c = store(&c0, 3);
        dgemm(
            b'N',
            b'N',
            3,
            2,
            4,
            alpha,
            &store(&a, 3),
            3,
            &store(&b, 4),
            4,
            beta,
            &mut c,
            3,
        );
        load(&c, 3, 2, 3)
    };
    close(&run(0.0, 2.5), &(&c0 * 2.5));
    close(&run(0.0, 0.0), &DMatrix::zeros(3, 2));
    close(&run(-0.5, 1.0), &(&c0 + &a * &b * -0.5));
}

#[test]
fn gemv_with_negative_and_positive_strides() {
    let (m, n) = (5, 3);
    let a = rand_mat(m, n, 6);
    let x = rand_mat(n, 1, 7);
    let y0 = rand_mat(m, 1, 8);
    // incx = -2: x stored reversed with a gap
    let mut xs = vec![f64::NAN; 2 * (n - 1) + 1];
    for k in 0..n {
        xs[(n - 1 - k) * 2] = x[k];
    }
    let mut ys = vec![f64::NAN; 3 * (m - 1) + 1];
    for k in 0..m {
        ys[k * 3] = y0[k];
    }
    dgemv(
        b'N',
        m as i32,
        n as i32,
        2.0,
        &store(&a, m + 1),
        (m + 1) as i32,
        &xs,
        -2,
        0.5,
        &mut ys,
        3,
    );
    let expect = &a * &x * 2.0 + &y0 * 0.5;
    for k in 0..m {
        assert!((ys[k * 3] - expect[k]).abs() < 1e-12);
    }
    // transposed
    let xt = rand_mat(m, 1, 9);
    let mut yt = vec![0.25; n];
    dgemv(
        b'T',
        m as i32,
        n as i32,
        -1.0,
        &store(&a, m),
        m as i32,
        xt.as_slice(),
        1,
        1.0,
        &mut yt,
        1,
    );
    let expect = a.transpose() * &xt * -1.0 + DMatrix::from_element(n, 1, 0.25);
    close(&DMatrix::from_column_slice(n, 1, &yt), &expect);
}

#[test]
fn symv_reads_only_its_triangle() {
    let n = 4;
    let s = rand_mat(n, n, 10);
    let s = &s + s.transpose();
    let x = rand_mat(n, 1, 11);
    for uplo in [b'U', b'L'] {
        let mut a = store(&s, n);
        // poison the other triangle
        for j in 0..n {
            for i in 0..n {
                if (uplo == b'U' && i > j) || (uplo == b'L' && i < j) {
                    a[i + j * n] = f64::NAN;
                }
            }
        }
        let mut y = vec![1.0; n];
        dsymv(
            uplo,
            n as i32,
            1.5,
            &a,
            n as i32,
            x.as_slice(),
            1,
            -2.0,
            &mut y,
            1,
        );
        let expect = &s * &x * 1.5 - DMatrix::from_element(n, 1, 2.0);
        close(&DMatrix::from_column_slice(n, 1, &y), &expect);
    }
}

#[test]
fn syrk_and_syr2k_write_only_their_triangle() {
    let (n, k) = (4, 3);
    for trans in [b'N', b'T'] {
        let (r, c) = if trans == b'N' { (n, k) } else { (k, n) };
        let a = rand_mat(r, c, 12);
        let b = rand_mat(r, c, 13);
        let opa = if trans == b'N' {
            a.clone()
        } else {
            a.transpose()
        };
        let opb = if trans == b'N' {
            b.clone()
        } else {
            b.transpose()
        };
        let c0 = rand_mat(n, n, 14);
        let c0 = &c0 + c0.transpose();
        for uplo in [b'U', b'L'] {
            let mut cs = store(&c0, n);
            dsyrk(
                uplo,
                trans,
                n as i32,
                k as i32,
                0.3,
                &store(&a, r),
                r as i32,
                2.0,
                &mut cs,
                n as i32,
            );
            let expect = &opa * opa.transpose() * 0.3 + &c0 * 2.0;
            let mut cs2 = store(&c0, n);
            dsyr2k(
                uplo,
                trans,
                n as i32,
                k as i32,
                -0.4,
                &store(&a, r),
                r as i32,
                &store(&b, r),
                r as i32,
                1.0,
                &mut cs2,
                n as i32,
            );
            let expect2 = (&opa * opb.transpose() + &opb * opa.transpose()) * -0.4 + &c0;
            for j in 0..n {
                for i in 0..n {
                    let inside = if uplo == b'U' { i <= j } else { i >= j };
                    let (want, want2) = if inside {
                        (expect[(i, j)], expect2[(i, j)])
                    } else {
                        (c0[(i, j)], c0[(i, j)])
                    };
                    assert!((cs[i + j * n] - want).abs() < 1e-12);
                    assert!((cs2[i + j * n] - want2).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn single_precision_matches_double() {
    let a: Vec<f32> = vec![1.0, 2.0, 3.0, 4.0];
    let b: Vec<f32> = vec![0.5, -1.0, 2.0, 0.25];
    let mut c = vec![0.0f32; 4];
    sgemm(b'N', b'N', 2, 2, 2, 1.0, &a, 2, &b, 2, 0.0, &mut c, 2);
    // [1 3; 2 4] * [0.5 2; -1 0.25] = [-2.5 2.75; -3 5]
    assert_eq!(c, vec![-2.5, -3.0, 2.75, 5.0]);
}

#[test]
#[should_panic(expected = "leading dimension")]
fn too_small_leading_dimension_is_rejected() {
    let a = [0.0; 4];
    let mut y = [0.0; 2];
    dgemv(b'N', 2, 2, 1.0, &a, 1, &[1.0, 1.0], 1, 0.0, &mut y, 1);
}

#[test]
#[should_panic(expected = "gemm: B has 24 elements, needs 25")]
fn too_short_operand_is_rejected_on_the_square_path() {
    let a = [0.0; 25];
    let mut c = [0.0; 25];
    dgemm(b'N', b'T', 5, 5, 5, 1.0, &a, 5, &a[..24], 5, 0.0, &mut c, 5);
}

#[test]
#[should_panic(expected = "gemm: negative dimension for A")]
fn negative_dimension_is_rejected() {
    let a = [0.0; 4];
    let mut c = [0.0; 4];
    dgemm(b'N', b'N', -1, 2, 2, 1.0, &a, 2, &a, 2, 0.0, &mut c, 2);
}

/// The square (`n = k <= 8`) rank-k and rank-2k fast paths, and the general loop at
/// `n = k = 9`, against nalgebra: both `trans`, both triangles, padded leading
/// dimensions, `beta = 0` with NaN in `C` (not read) and `beta != 0`; the other triangle
/// and the padding stay untouched.
#[test]
fn square_syrk_and_syr2k_match_nalgebra_for_every_size() {
    for n in 1..=9 {
        for trans in [b'N', b'T'] {
            let a = rand_mat(n, n, 40 + n as u64);
            let b = rand_mat(n, n, 60 + n as u64);
            let (opa, opb) = if trans == b'N' {
                (a.clone(), b.clone())
            } else {
                (a.transpose(), b.transpose())
            };
            let c0 = rand_mat(n, n, 80 + n as u64);
            let (lda, ldc) = (n + 1, n + 2);
            for uplo in [b'U', b'L'] {
                for beta in [0.0, 1.5] {
                    let fill = |m: &DMatrix<f64>| {
                        let mut v = store(m, ldc);
                        if beta == 0.0 {
                            v.iter_mut().for_each(|x| *x = f64::NAN);
                        }
                        v
                    };
                    let mut cs = fill(&c0);
                    dsyrk(
                        uplo,
                        trans,
                        n as i32,
                        n as i32,
                        0.7,
                        &store(&a, lda),
                        lda as i32,
                        beta,
                        &mut cs,
                        ldc as i32,
                    );
                    let mut cs2 = fill(&c0);
                    dsyr2k(
                        uplo,
                        trans,
                        n as i32,
                        n as i32,
                        -0.4,
                        &store(&a, lda),
                        lda as i32,
                        &store(&b, lda),
                        lda as i32,
                        beta,
                        &mut cs2,
                        ldc as i32,
                    );
                    let base = &c0 * beta;
                    let want = &opa * opa.transpose() * 0.7 + &base;
                    let want2 = (&opa * opb.transpose() + &opb * opa.transpose()) * -0.4 + &base;
                    for j in 0..n {
                        for i in 0..ldc {
                            let inside = i < n && if uplo == b'U' { i <= j } else { i >= j };
                            let (got, got2) = (cs[i + j * ldc], cs2[i + j * ldc]);
                            if inside {
                                assert!((got - want[(i, j)]).abs() < 1e-12, "syrk n = {n}");
                                assert!((got2 - want2[(i, j)]).abs() < 1e-12, "syr2k n = {n}");
                            } else if beta == 0.0 || i >= n {
                                // NaN fill or NaN padding of `store`
                                assert!(got.is_nan() && got2.is_nan(), "n = {n}: wrote outside");
                            } else {
                                let keep = c0[(i, j)];
                                assert!(got == keep && got2 == keep, "n = {n}: wrote outside");
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The square fast paths with contiguous operands (`ld = n`, Clarabel's layout, which
/// takes the one-length-check column split), mixed with a padded one, against nalgebra:
/// `gemm` in all four forms and `syrk`/`syr2k` in both, for every fast-path size.
#[test]
fn square_fast_paths_with_contiguous_operands_match_nalgebra() {
    for n in 1..=8 {
        let (a, b, c0) = (
            rand_mat(n, n, 100 + n as u64),
            rand_mat(n, n, 200 + n as u64),
            rand_mat(n, n, 300 + n as u64),
        );
        let ni = n as i32;
        for (ta, tb) in [(b'N', b'N'), (b'T', b'N'), (b'n', b't'), (b'C', b'T')] {
            let opa = if ta | 0x20 == b'n' {
                a.clone()
            } else {
                a.transpose()
            };
            let opb = if tb | 0x20 == b'n' {
                b.clone()
            } else {
                b.transpose()
            };
            for (alpha, beta, ldb) in [(1.0, 0.0, n), (-0.6, 0.9, n), (2.0, 0.0, n + 1)] {
                let expect = &opa * &opb * alpha + &c0 * beta;
                let mut c = store(&c0, n);
                dgemm(
                    ta,
                    tb,
                    ni,
                    ni,
                    ni,
                    alpha,
                    &store(&a, n),
                    ni,
                    &store(&b, ldb),
                    ldb as i32,
                    beta,
                    &mut c,
                    ni,
                );
                close(&load(&c, n, n, n), &expect);
            }
        }
        for trans in [b'N', b'T'] {
            let (opa, opb) = if trans == b'N' {
                (a.clone(), b.clone())
            } else {
                (a.transpose(), b.transpose())
            };
            for uplo in [b'U', b'l'] {
                let mut cs = store(&c0, n);
                dsyrk(
                    uplo,
                    trans,
                    ni,
                    ni,
                    0.7,
                    &store(&a, n),
                    ni,
                    0.5,
                    &mut cs,
                    ni,
                );
                let mut cs2 = store(&c0, n);
                let (sa, sb) = (store(&a, n), store(&b, n));
                dsyr2k(
                    uplo, trans, ni, ni, 1.0, &sa, ni, &sb, ni, 0.0, &mut cs2, ni,
                );
                let want = &opa * opa.transpose() * 0.7 + &c0 * 0.5;
                let want2 = &opa * opb.transpose() + &opb * opa.transpose();
                for j in 0..n {
                    for i in 0..n {
                        let (got, got2) = (cs[i + j * n], cs2[i + j * n]);
                        if (i <= j) == (uplo == b'U') || i == j {
                            assert!((got - want[(i, j)]).abs() < 1e-12, "syrk n = {n}");
                            assert!((got2 - want2[(i, j)]).abs() < 1e-12, "syr2k n = {n}");
                        } else {
                            assert_eq!(got, c0[(i, j)], "syrk n = {n}: wrote outside");
                            assert_eq!(got2, c0[(i, j)], "syr2k n = {n}: wrote outside");
                        }
                    }
                }
            }
        }
    }
}

/// A bad flag on an otherwise valid square call still panics as reference BLAS's
/// `xerbla` would (the fast path declines it and the general checks report it).
#[test]
#[should_panic(expected = "gemm: invalid trans flag 'X'")]
fn invalid_flag_is_rejected_on_the_square_path() {
    let a = [0.0; 25];
    let mut c = [0.0; 25];
    dgemm(b'N', b'X', 5, 5, 5, 1.0, &a, 5, &a, 5, 0.0, &mut c, 5);
}

/// The same for `uplo` of the square `syrk`.
#[test]
#[should_panic(expected = "syrk: invalid uplo flag 'M'")]
fn invalid_uplo_is_rejected_on_the_square_path() {
    let a = [0.0; 25];
    let mut c = [0.0; 25];
    dsyrk(b'M', b'N', 5, 5, 1.0, &a, 5, 0.0, &mut c, 5);
}
