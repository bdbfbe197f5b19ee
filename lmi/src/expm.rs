//! The exponential of a small fixed-size matrix: the controller's observer step and
//! the one-step maps of [`crate::sampled`].
//!
//! Scaling and squaring with diagonal Padé approximants of degree 3, 5, 7, 9 or 13,
//! chosen from the 1-norm (Higham, "The scaling and squaring method for the matrix
//! exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3):
//! the degree is the lowest whose bound `theta_m` covers `||A||_1`, which keeps the
//! backward error below the unit roundoff; above `theta_13` the matrix is halved `s`
//! times and the result squared back.
//!
//! The 1-norm overestimates what the approximant needs when the matrix is badly
//! scaled, and the observer's is: its gains reach `1e5` while its poles stay near
//! `-100` rad/s. So [`Balance`] first applies a diagonal similarity `D^-1 A D`
//! (`exp(D^-1 A D) = D^-1 exp(A) D`) with powers of two, which are exact in floating
//! point, found once for a family of matrices. For the observer at 1 ms that brings
//! `||A||_1` from about 100 (Padé 13 and five squarings) to about 0.2 (Padé 5, no
//! squaring): 4.9k instructions instead of the 8k of nalgebra's general `exp`, which
//! estimates norms of matrix powers to decide the same thing for any matrix.

use nalgebra::{Const, DimMin, SMatrix};

/// `theta_m` of Higham 2005 (Table 2.3) for the degrees `m` = 3, 5, 7, 9 tried in turn.
const THETA: [f64; 4] = [
    1.495_585_217_958_292e-2,
    2.539_398_330_063_23e-1,
    9.504_178_996_162_932e-1,
    2.097_847_961_257_068e0,
];
/// `theta_13`: above it the matrix is scaled by `2^-s`.
const THETA_13: f64 = 5.371_920_351_148_152;

/// Coefficients `b_0 ..= b_m` of the degree-`m` Padé approximant of `exp`.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const B9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// The 1-norm (largest column sum of absolute values), which picks the degree.
pub fn norm1<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Most squarings [`expm`] does: it refuses a matrix whose 1-norm exceeds
/// `2^MAX_SQUARINGS theta_13` (about 1e20) instead of squaring without end; the
/// exponential of such a matrix is not representable anyway unless it is nilpotent-like,
/// and the controller's observer never comes near (about 2e3 at the FMU's largest step).
pub const MAX_SQUARINGS: i32 = 64;

/// Why [`expm`] gave no result.
#[derive(Clone, Debug, PartialEq)]
pub enum ExpmError {
    /// An entry is NaN or infinite.
    NotFinite,
    /// The 1-norm is beyond what [`MAX_SQUARINGS`] squarings cover.
    NormTooLarge(f64),
    /// The Padé denominator is singular (excluded by the bounds `theta_m` for finite input).
    Singular,
    /// The result overflowed.
    Overflow,
}

impl std::fmt::Display for ExpmError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExpmError::NotFinite => f.write_str("matrix exponential of a non-finite matrix"),
            ExpmError::NormTooLarge(n) => write!(
                f,
                "matrix exponential refused: 1-norm {n:e} exceeds {:e} (2^{MAX_SQUARINGS} \
                 theta_13)",
                THETA_13 * 2f64.powi(MAX_SQUARINGS)
            ),
            ExpmError::Singular => f.write_str("matrix exponential: singular Padé denominator"),
            ExpmError::Overflow => f.write_str("matrix exponential overflowed"),
        }
    }
}

/// `exp(a)` (see the module documentation). Refuses a non-finite `a`, a 1-norm that
/// would need more than [`MAX_SQUARINGS`] squarings, a singular Padé denominator (which
/// the bounds `theta_m` exclude for finite input) and an overflowing result: it always
/// returns after a bounded amount of work.
pub fn expm<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<SMatrix<f64, N, N>, ExpmError>
where
    // nalgebra's LU of a fixed size (every size used here has it).
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let norm = norm1(a);
    if !norm.is_finite() {
        return Err(ExpmError::NotFinite);
    }
    if norm > THETA_13 * 2f64.powi(MAX_SQUARINGS) {
        return Err(ExpmError::NormTooLarge(norm));
    }
    let eye = SMatrix::<f64, N, N>::identity();
    let a2 = a * a;
    // U (odd part) and V (even part) of the approximant r = (V - U)^-1 (V + U).
    let (u, v, s) = if norm <= THETA[0] {
        let b = &B3;
        (a * (a2 * b[3] + eye * b[1]), a2 * b[2] + eye * b[0], 0)
    } else if norm <= THETA[1] {
        let b = &B5;
        let a4 = a2 * a2;
        (
            a * (a4 * b[5] + a2 * b[3] + eye * b[1]),
            a4 * b[4] + a2 * b[2] + eye * b[0],
            0,
        )
    } else if norm <= THETA[2] {
        let b = &B7;
        let a4 = a2 * a2;
        let a6 = a4 * a2;
        (
            a * (a6 * b[7] + a4 * b[5] + a2 * b[3] + eye * b[1]),
            a6 * b[6] + a4 * b[4] + a2 * b[2] + eye * b[0],
            0,
        )
    } else if norm <= THETA[3] {
        let b = &B9;
        let a4 = a2 * a2;
        let a6 = a4 * a2;
        let a8 = a6 * a2;
        (
            a * (a8 * b[9] + a6 * b[7] + a4 * b[5] + a2 * b[3] + eye * b[1]),
            a8 * b[8] + a6 * b[6] + a4 * b[4] + a2 * b[2] + eye * b[0],
            0,
        )
    } else {
        // a / 2^s with ||a / 2^s||_1 <= theta_13 (the scaling is exact).
        let s = (norm / THETA_13).log2().ceil().max(0.0) as i32;
        let k = 2f64.powi(-s);
        let (a1, a2) = (a * k, a2 * (k * k));
        let a4 = a2 * a2;
        let a6 = a4 * a2;
        let b = &B13;
        let u = a1
            * (a6 * (a6 * b[13] + a4 * b[11] + a2 * b[9])
                + a6 * b[7]
                + a4 * b[5]
                + a2 * b[3]
                + eye * b[1]);
        let v = a6 * (a6 * b[12] + a4 * b[10] + a2 * b[8])
            + a6 * b[6]
            + a4 * b[4]
            + a2 * b[2]
            + eye * b[0];
        (u, v, s)
    };
    let mut r = (v - u).lu().solve(&(v + u)).ok_or(ExpmError::Singular)?;
    for _ in 0..s {
        r = r * r;
    }
    if r.iter().all(|x| x.is_finite()) {
        Ok(r)
    } else {
        Err(ExpmError::Overflow)
    }
}

/// A diagonal similarity by powers of two that balances a family of matrices:
/// `A -> D^-1 A D`, so `(D^-1 A D)_ij = A_ij d_j / d_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance<const N: usize> {
    d: [f64; N],
    /// `d_j / d_i` (exact: powers of two), so that [`Balance::apply`], which runs at
    /// every observer step, multiplies only.
    ratio: SMatrix<f64, N, N>,
}

impl<const N: usize> Balance<N> {
    /// The scaling that balances `|a|`, the entrywise largest magnitudes of the family
    /// (Osborne's iteration as in LAPACK's `dgebal`, on powers of two: row and column
    /// `i` of `D^-1 |a| D` are brought to within a factor of two of each other).
    pub fn of(a: &SMatrix<f64, N, N>) -> Self {
        let a = a.abs();
        let mut d = [1.0; N];
        balancing_scales(|i, j| a[(i, j)], &mut d);
        Balance {
            d,
            ratio: SMatrix::from_fn(|i, j| d[j] / d[i]),
        }
    }

    /// `D^-1 a D`.
    pub fn apply(&self, a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        a.component_mul(&self.ratio)
    }

    /// `D e D^-1`: back from the balanced coordinates (`exp(A)` from the exponential
    /// of [`Balance::apply`]'s matrix). Exact, as `d` holds powers of two.
    pub fn restore(&self, e: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        e.component_div(&self.ratio)
    }

    /// `D^-1 b` (a column in the balanced coordinates).
    pub fn to_balanced(&self, b: &SMatrix<f64, N, 1>) -> SMatrix<f64, N, 1> {
        SMatrix::from_fn(|i, _| b[i] / self.d[i])
    }

    /// `D b` (back from the balanced coordinates).
    pub fn from_balanced(&self, b: &SMatrix<f64, N, 1>) -> SMatrix<f64, N, 1> {
        SMatrix::from_fn(|i, _| b[i] * self.d[i])
    }
}

/// The powers of two `d` of a balancing `D^-1 |A| D` (Osborne's iteration as in
/// LAPACK's `dgebal`: row and column `i` of the scaled matrix are brought to within a
/// factor of two of each other); `a(i, j)` is `|A_ij|`, `d` starts at ones and holds
/// one scale per row.
pub fn balancing_scales(a: impl Fn(usize, usize) -> f64, d: &mut [f64]) {
    let n = d.len();
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            // off-diagonal column and row sums of the scaled matrix
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a(j, i) * d[i] / d[j];
                    r += a(i, j) * d[j] / d[i];
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut cf, mut rf) = (c, r);
            while cf < rf / 2.0 {
                cf *= 2.0;
                rf /= 2.0;
                f *= 2.0;
            }
            while cf > rf * 2.0 {
                cf /= 2.0;
                rf *= 2.0;
                f /= 2.0;
            }
            // only when it reduces the combined norm noticeably (dgebal's test)
            if (cf + rf) < 0.95 * (c + r) {
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type M6 = SMatrix<f64, 6, 6>;

    fn rel(a: &M6, b: &M6) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// A deterministic pseudo-random matrix with entries in [-1, 1].
    fn sample(seed: u64) -> M6 {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        M6::from_fn(|_, _| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
    }

    #[test]
    fn every_degree_and_the_scaled_case_agree_with_nalgebra() {
        // norms across all five branches: 3, 5, 7, 9 and 13 with squaring
        for (k, scale) in [1e-3, 0.03, 0.1, 0.3, 0.5, 1.0, 3.0, 10.0, 100.0]
            .into_iter()
            .enumerate()
        {
            for seed in 0..20 {
                let a = sample(seed * 31 + k as u64) * scale;
                let ours = expm(&a).unwrap();
                let reference = a.exp();
                let e = rel(&ours, &reference);
                // the two algorithms round differently; for norms of 100 (seven
                // squarings) exp(A) itself is conditioned like e^{||A||}
                let tol = if scale >= 10.0 { 1e-11 } else { 1e-14 };
                assert!(
                    e < tol,
                    "scale {scale}, seed {seed}: relative difference {e}"
                );
            }
        }
    }

    #[test]
    fn known_exponentials() {
        // a nilpotent block: exp = I + N + N^2/2
        let mut n = M6::zeros();
        n[(0, 1)] = 2.0;
        n[(1, 2)] = 3.0;
        let mut want = M6::identity() + n;
        want[(0, 2)] = 3.0;
        assert!(rel(&expm(&n).unwrap(), &want) < 1e-15);
        // a rotation generator: exp = [[cos, -sin], [sin, cos]] in the first block
        let mut r = M6::zeros();
        r[(0, 1)] = -1.3;
        r[(1, 0)] = 1.3;
        let e = expm(&r).unwrap();
        assert!((e[(0, 0)] - 1.3f64.cos()).abs() < 1e-15);
        assert!((e[(1, 0)] - 1.3f64.sin()).abs() < 1e-15);
        assert!((e[(5, 5)] - 1.0).abs() < 1e-15);
        // a diagonal matrix needing squarings (each squaring doubles the relative error
        // of the approximant: about 2e-14 for exp(-35) after three)
        let d = M6::from_diagonal(&nalgebra::SVector::<f64, 6>::from_fn(|i, _| {
            -(i as f64) * 7.0
        }));
        let e = expm(&d).unwrap();
        for i in 0..6 {
            let want = (-(i as f64) * 7.0).exp();
            let err = (e[(i, i)] - want).abs() / want;
            assert!(
                err < 1e-13,
                "exp({}): relative error {err}",
                -(i as f64) * 7.0
            );
        }
    }

    #[test]
    fn huge_norms_are_refused_not_squared_without_end() {
        // -1e308 in one entry: before, s = 1021 squarings of an overflowing matrix.
        for x in [-1e308, 1e25, f64::MAX] {
            let mut a = M6::identity();
            a[(1, 4)] = x;
            assert!(
                matches!(expm(&a), Err(ExpmError::NormTooLarge(_))),
                "{x}: {:?}",
                expm(&a)
            );
        }
        // Just inside the bound: answered (overflow is an error, not a hang).
        let a = M6::identity() * (THETA_13 * 2f64.powi(MAX_SQUARINGS - 1));
        assert_eq!(expm(&a), Err(ExpmError::Overflow));
    }

    #[test]
    fn non_finite_input_gives_none() {
        let mut a = M6::identity();
        a[(2, 3)] = f64::NAN;
        assert!(expm(&a).is_err());
        a[(2, 3)] = f64::INFINITY;
        assert!(expm(&a).is_err());
    }

    #[test]
    fn balancing_is_an_exact_similarity_that_shrinks_a_badly_scaled_norm() {
        let mut a = sample(7);
        for i in 0..6 {
            for j in 0..6 {
                a[(i, j)] *= 10f64.powi(i as i32 - j as i32);
            }
        }
        let b = Balance::of(&a);
        let ab = b.apply(&a);
        assert!(
            norm1(&ab) < 0.05 * norm1(&a),
            "{} vs {}",
            norm1(&ab),
            norm1(&a)
        );
        for d in b.d {
            assert_eq!(d, 2f64.powi(d.log2().round() as i32), "not a power of two");
        }
        // exp(D^-1 A D) = D^-1 exp(A) D
        let eb = expm(&ab).unwrap();
        let back = b.restore(&eb);
        assert_eq!(back, M6::from_fn(|i, j| eb[(i, j)] * b.d[i] / b.d[j]));
        assert!(rel(&back, &a.exp()) < 1e-12);
        // and a column round trip is exact
        let v = SMatrix::<f64, 6, 1>::from_fn(|i, _| i as f64 + 0.3);
        assert_eq!(b.from_balanced(&b.to_balanced(&v)), v);
    }
}
