//! Seeded draws for a sweep: a counter-based generator, the named distributions by
//! their quantile functions, and Latin hypercube strata.
//!
//! Every draw is a pure function of (seed, axis, case index): a case's values do not
//! depend on how many threads run the sweep, on which shard it is, or on what was run
//! before it, which is what makes sharded, resumed and parallel sweeps give one table.
//!
//! The generator is SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom
//! number generators", OOPSLA 2014), used as a hash of the counter. Every
//! distribution is sampled by inversion, x = F⁻¹(u), so a Latin hypercube (one u per
//! stratum of [0, 1), McKay, Beckman, Conover, Technometrics 21, 1979) samples any of
//! them the same way.

/// SplitMix64's output function of the state `x` (one step of the generator).
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A 64-bit hash of (seed, a, b): chained SplitMix64 steps.
pub fn hash3(seed: u64, a: u64, b: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(seed) ^ a) ^ b)
}

/// A uniform number in the open interval (0, 1) from 53 bits of `bits` (the midpoint
/// of one of 2⁵³ equal cells, so never 0 or 1 and every quantile is finite).
pub fn open_unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A random permutation of 0..n (Fisher-Yates) from the stream of `state`.
pub fn permutation(n: usize, mut state: u64) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        state = splitmix64(state);
        // Multiply-shift to 0..=i; the bias is below (i+1)/2⁶⁴, far under what a
        // sweep of any size could see.
        let j = ((u128::from(state) * (i as u128 + 1)) >> 64) as usize;
        p.swap(i, j);
    }
    p
}

/// A named distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on [low, high].
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
    },
    /// The normal (mean, sd) restricted to [low, high].
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Its standard deviation (> 0).
        sd: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// exp(N(mu, sigma)): mu and sigma are those of the logarithm (the median is e^mu).
    LogNormal {
        /// Mean of ln x.
        mu: f64,
        /// Standard deviation of ln x (> 0).
        sigma: f64,
    },
}

impl Distribution {
    /// The quantile x = F⁻¹(u) for u in (0, 1).
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Self::Uniform { low, high } => low + u * (high - low),
            Self::Normal { mean, sd } => mean + sd * normal_quantile(u),
            Self::LogNormal { mu, sigma } => (mu + sigma * normal_quantile(u)).exp(),
            Self::TruncatedNormal {
                mean,
                sd,
                low,
                high,
            } => {
                let (a, b) = ((low - mean) / sd, (high - mean) / sd);
                // In the upper tail, work in the mirrored lower tail, where Φ keeps
                // its relative precision.
                let z = if a > 0.0 {
                    -truncated_standard(-b, -a, 1.0 - u)
                } else {
                    truncated_standard(a, b, u)
                };
                (mean + sd * z).clamp(low, high)
            }
        }
    }
}

fn truncated_standard(a: f64, b: f64, u: f64) -> f64 {
    let (pa, pb) = (normal_cdf(a), normal_cdf(b));
    normal_quantile(pa + u * (pb - pa))
}

/// erfc(x) for x >= 0: 1 − the Maclaurin series of erf below 2, the continued
/// fraction erfc(x) = e^(−x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + ...)))) above
/// (Abramowitz and Stegun 7.1.5 and 7.1.14), both to about 1e-15.
fn erfc_nonnegative(x: f64) -> f64 {
    const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;
    if x < 2.0 {
        // erf x = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1))
        let (mut term, mut sum) = (x, x);
        let x2 = x * x;
        for n in 1..60 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        1.0 - 2.0 * FRAC_1_SQRT_PI * sum
    } else {
        // Evaluated from the tail up; 80 levels converge to double precision at x = 2.
        let mut f = x;
        for n in (1..=80).rev() {
            f = x + (n as f64 / 2.0) / f;
        }
        (-x * x).exp() * FRAC_1_SQRT_PI / f
    }
}

/// Φ(x), the standard normal distribution function.
pub fn normal_cdf(x: f64) -> f64 {
    let t = x / std::f64::consts::SQRT_2;
    if t <= 0.0 {
        0.5 * erfc_nonnegative(-t)
    } else {
        1.0 - 0.5 * erfc_nonnegative(t)
    }
}

/// Φ⁻¹(p) for p in (0, 1): the rational start of Abramowitz and Stegun 26.2.23
/// (error below 4.5e-4), then Newton steps on Φ(x) = p to double precision.
pub fn normal_quantile(p: f64) -> f64 {
    if p > 0.5 {
        return -normal_quantile(1.0 - p);
    }
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let t = (-2.0 * p.ln()).sqrt();
    let mut x = -(t
        - (2.515_517 + 0.802_853 * t + 0.010_328 * t * t)
            / (1.0 + 1.432_788 * t + 0.189_269 * t * t + 0.001_308 * t * t * t));
    for _ in 0..6 {
        let density = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let step = (normal_cdf(x) - p) / density;
        x -= step;
        if step.abs() <= 1e-15 * x.abs().max(1.0) {
            break;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_cdf_and_quantile_match_tabulated_values() {
        // Φ(1.96) and Φ⁻¹(0.975), Φ(-3), to the digits of standard tables.
        assert!((normal_cdf(1.96) - 0.975_002_104_851_780).abs() < 1e-14);
        assert!((normal_cdf(-3.0) - 0.001_349_898_031_630_095).abs() < 1e-16);
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!(normal_quantile(0.5).abs() < 1e-15);
        for &p in &[1e-12, 1e-6, 0.01, 0.3, 0.77, 0.999] {
            let x = normal_quantile(p);
            assert!(((normal_cdf(x) - p) / p).abs() < 1e-10, "p {p}: x {x}");
        }
    }

    #[test]
    fn truncated_draws_stay_inside_and_lognormal_median_is_e_to_mu() {
        let d = Distribution::TruncatedNormal {
            mean: 1.0,
            sd: 0.5,
            low: 2.0,
            high: 2.5,
        };
        for k in 0..1000 {
            let x = d.quantile(open_unit(hash3(1, 2, k)));
            assert!((2.0..=2.5).contains(&x), "{x}");
        }
        let ln = Distribution::LogNormal {
            mu: 0.3,
            sigma: 0.2,
        };
        assert!((ln.quantile(0.5) - 0.3f64.exp()).abs() < 1e-15);
    }

    #[test]
    fn a_permutation_holds_each_index_once() {
        let mut p = permutation(100, 7);
        assert_ne!(p, (0..100).collect::<Vec<_>>());
        p.sort();
        assert_eq!(p, (0..100).collect::<Vec<_>>());
    }
}
