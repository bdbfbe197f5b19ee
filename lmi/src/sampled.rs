//! Sampled-data check: the designs are continuous-time, the co-simulation holds inputs
//! over a communication step `h`.
//!
//! Model of one step, at a frozen vertex (`i` for the controller's premise, `j` for the
//! observer's), with the reference frozen (`th_d = 0`, so the measured output is
//! `y = -S e_bar`, `S` selecting the measured components of the tracking error) and the
//! human torque chain at rest:
//!
//! ```text
//! e_bar' = A_i e_bar + B_i (F_i e_bar(t_k) + e_tau(t_k))        control and estimate held
//! e_o'   = (A_oj - L_j C) e_o + L_j (y(t) - y(t_k))             observer fed the held y
//!        = (A_oj - L_j C) e_o - L_j S (e_bar(t) - e_bar(t_k))
//! ```
//!
//! (`e_tau = tau_h - tau_h^` is component `tau_index` of `e_o`; the observer itself is
//! integrated exactly inside the step, the plant input `tau_r` is the same held value in
//! plant and observer and cancels.) Stacking `z = (e_bar, e_o)` and the held copy
//! `z_k`, the step map is
//!
//! ```text
//! z_{k+1} = [I 0] expm([[A_z, B_z], [0, 0]] h) [I; I] z_k  =: Phi_ij(h) z_k
//! ```
//!
//! The loop is stable at that vertex pair iff the spectral radius `rho(Phi_ij(h)) < 1`.
//! [`max_stable_step`] reports the largest `h` below which every vertex pair is Schur
//! stable (a necessary condition for the blended system; it is what "certified step"
//! means in this crate, and it is what the controller FMU compares its step with).

use crate::expm::{balancing_scales, expm};
use nalgebra::{Const, DMatrix, DimMin, SMatrix};

/// The closed loop of one sampled-data analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    /// Controller vertices `A_i` (`n x n`).
    pub a: Vec<DMatrix<f64>>,
    /// Controller vertices `B_i` (`n x 1`).
    pub b: Vec<DMatrix<f64>>,
    /// PDC gains `F_i` (`1 x n`).
    pub f: Vec<DMatrix<f64>>,
    /// Observer vertices `A_oj` (`no x no`).
    pub ao: Vec<DMatrix<f64>>,
    /// Observer output matrix `C` (`p x no`).
    pub c: DMatrix<f64>,
    /// Observer gains `L_j` (`no x p`).
    pub l: Vec<DMatrix<f64>>,
    /// Which tracking-error components are measured (`S`, `p x n`).
    pub s: DMatrix<f64>,
    /// Index of `tau_h` in the observer state.
    pub tau_index: usize,
    /// With an observer that measures the angle only, the law feeds back the observer's
    /// velocity instead of a measured one: `(component of e_bar, index in e_o)` of that
    /// velocity. The control is then `F_i (e_bar + E e_o)(t_k)`, `E` putting `e_o[k]` in
    /// that component (`e_bar = th_d - th`, `e_o = x - x_hat`, so the law's velocity
    /// error `th_d' - th_hat'` is `e_bar[c] + e_o[k]`). `None`: the velocity is measured.
    pub estimated_velocity: Option<(usize, usize)>,
}

impl SampledLoop {
    /// The generator `[[A_z, B_z], [0, 0]]` of vertex pair `(i, j)` (`2 nz x 2 nz`),
    /// whose exponential over `h` holds `Phi_ij(h)` in its top rows.
    fn generator(&self, i: usize, j: usize) -> DMatrix<f64> {
        let n = self.a[i].nrows();
        let no = self.ao[j].nrows();
        let nz = n + no;
        let mut big = DMatrix::<f64>::zeros(2 * nz, 2 * nz);
        let ls = &self.l[j] * &self.s;
        let aol = &self.ao[j] - &self.l[j] * &self.c;
        // A_z
        big.view_mut((0, 0), (n, n)).copy_from(&self.a[i]);
        big.view_mut((n, 0), (no, n)).copy_from(&(-&ls));
        big.view_mut((n, n), (no, no)).copy_from(&aol);
        // B_z (coupling to the held copy)
        big.view_mut((0, nz), (n, n))
            .copy_from(&(&self.b[i] * &self.f[i]));
        for r in 0..n {
            big[(r, nz + n + self.tau_index)] = self.b[i][(r, 0)];
            if let Some((c, k)) = self.estimated_velocity {
                big[(r, nz + n + k)] += self.b[i][(r, 0)] * self.f[i][(0, c)];
            }
        }
        big.view_mut((n, nz), (no, n)).copy_from(&ls);
        big
    }

    /// One-step map `Phi_ij(h)` for controller vertex `i` and observer vertex `j`
    /// (every entry NaN if it cannot be computed: a non-finite generator or step, an
    /// exponential whose norm is out of range or that overflows).
    pub fn step_map(&self, i: usize, j: usize, h: f64) -> DMatrix<f64> {
        PairMap::new(&self.generator(i, j)).at(h)
    }

    /// `max_ij rho(Phi_ij(h))` (infinite if a map or its eigenvalues are not finite).
    pub fn spectral_radius(&self, h: f64) -> f64 {
        self.pair_maps()
            .iter()
            .map(|p| p.radius(h))
            .fold(0.0, f64::max)
    }

    /// Every vertex pair's generator, balanced once for any number of steps `h`.
    fn pair_maps(&self) -> Vec<PairMap> {
        (0..self.a.len())
            .flat_map(|i| (0..self.ao.len()).map(move |j| (i, j)))
            .map(|(i, j)| PairMap::new(&self.generator(i, j)))
            .collect()
    }
}

/// The one-step maps `Phi(h) = [I 0] exp(G h) [I; I]` of one vertex pair, for many `h`.
///
/// `G` is balanced once, `G_b = D^-1 G D` with `D` of powers of two
/// ([`balancing_scales`]): the held copy's coupling (observer gains against unit blocks)
/// scales it badly, which would cost squarings. Then `exp(G h) = D exp(G_b h) D^-1`
/// exactly, as `(G_b h)_ij` is `(G h)_ij d_j / d_i` to the bit. For `nz <= 8` the
/// exponential is [`crate::expm`]'s on stack matrices, beyond that nalgebra's general
/// `exp`; both agree to rounding (tested). For the paper's loop (`nz = 7`) a map costs
/// 60k instructions against 134k with nalgebra's `exp` of the unbalanced generator,
/// which estimates norms of matrix powers to choose its degree and squarings.
struct PairMap {
    /// `G_b`, `2 nz x 2 nz`.
    balanced: DMatrix<f64>,
    /// `d_j / d_i`, so that `exp(G h)_ij = exp(G_b h)_ij / ratio_ij`.
    ratio: DMatrix<f64>,
}

impl PairMap {
    fn new(g: &DMatrix<f64>) -> Self {
        let n = g.nrows();
        let mut d = vec![1.0; n];
        balancing_scales(|i, j| g[(i, j)].abs(), &mut d);
        let ratio = DMatrix::from_fn(n, n, |i, j| d[j] / d[i]);
        PairMap {
            balanced: g.component_mul(&ratio),
            ratio,
        }
    }

    /// `Phi(h)`, every entry NaN if it cannot be computed or is not finite.
    fn at(&self, h: f64) -> DMatrix<f64> {
        let m = &self.balanced * h;
        let nz = m.nrows() / 2;
        let e = match nz {
            2 => fixed_exp::<4>(&m),
            3 => fixed_exp::<6>(&m),
            4 => fixed_exp::<8>(&m),
            5 => fixed_exp::<10>(&m),
            6 => fixed_exp::<12>(&m),
            7 => fixed_exp::<14>(&m),
            8 => fixed_exp::<16>(&m),
            _ => m.iter().all(|x| x.is_finite()).then(|| m.exp()),
        };
        let phi = e.map(|e| {
            let e = e.component_div(&self.ratio);
            let top = e.rows(0, nz);
            top.columns(0, nz) + top.columns(nz, nz)
        });
        match phi {
            Some(phi) if phi.iter().all(|x| x.is_finite()) => phi,
            _ => DMatrix::from_element(nz, nz, f64::NAN),
        }
    }

    /// `rho(Phi(h))`, infinite when the map or its eigenvalues are not finite.
    fn radius(&self, h: f64) -> f64 {
        let phi = self.at(h);
        // Checked first: nalgebra's Schur iteration has no bound and never deflates a
        // NaN, so the eigenvalues of a non-finite map would not return.
        if !phi.iter().all(|x| x.is_finite()) {
            return f64::INFINITY;
        }
        let eig = phi.complex_eigenvalues();
        if eig.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return f64::INFINITY;
        }
        eig.iter().map(|z| z.norm()).fold(0.0, f64::max)
    }
}

/// `exp(m)` for an `N x N` `m` through [`expm`] on stack matrices; `None` if it fails.
fn fixed_exp<const N: usize>(m: &DMatrix<f64>) -> Option<DMatrix<f64>>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let e = expm(&SMatrix::<f64, N, N>::from_column_slice(m.as_slice())).ok()?;
    Some(DMatrix::from_column_slice(N, N, e.as_slice()))
}

/// Largest `h` in `[h_min, h_max]` such that every smaller step on the geometric scan is
/// stable (`rho < 1`), refined by bisection to 1e-3 relative. Returns `None` if `h_min`
/// is already unstable, `Some(h_max)` if nothing up to `h_max` is unstable.
pub fn max_stable_step(lp: &SampledLoop, h_min: f64, h_max: f64) -> Option<f64> {
    let maps = lp.pair_maps();
    // Stable at h: every pair's rho < 1 (stops at the first pair that is not).
    let is_stable = |h: f64| maps.iter().all(|p| p.radius(h) < 1.0);
    if !is_stable(h_min) {
        return None;
    }
    let mut lo = h_min;
    let mut hi = None;
    let mut h = h_min;
    while h < h_max {
        let next = (h * 1.5).min(h_max);
        if !is_stable(next) {
            hi = Some(next);
            break;
        }
        lo = next;
        h = next;
    }
    let Some(mut hi) = hi else {
        return Some(h_max);
    };
    while hi - lo > 1e-3 * lo {
        let mid = 0.5 * (lo + hi);
        if is_stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// Largest step for which one forward-Euler step `I + h H` of every matrix `H` is Schur
/// stable: `h < min_lambda -2 Re(lambda) / |lambda|^2` over the eigenvalues of every `H`
/// (`0` if some `H` is not Hurwitz). This is the limit for a controller that advances its
/// observer `x^' = (A_i - L_i C) x^ + ...` by one explicit Euler step per communication
/// step, which is far stricter than the exact-integration limit of [`max_stable_step`]
/// when the observer gains are large.
pub fn forward_euler_max_step(hs: &[DMatrix<f64>]) -> f64 {
    hs.iter()
        .flat_map(|h| h.complex_eigenvalues().iter().copied().collect::<Vec<_>>())
        .map(|z| {
            if z.re >= 0.0 {
                0.0
            } else {
                -2.0 * z.re / z.norm_sqr()
            }
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random `r x c` matrix with entries in `[-scale, scale]`.
    fn sample(seed: &mut u64, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
        })
    }

    /// A loop shaped like the elbow's (`n` tracking errors, `no` observer states, two
    /// vertices each) with observer gains of `gain`, which scales the generator badly.
    fn a_loop(seed: u64, n: usize, no: usize, gain: f64) -> SampledLoop {
        let mut s = seed;
        let two = |s: &mut u64, r, c, k| vec![sample(s, r, c, k), sample(s, r, c, k)];
        SampledLoop {
            a: two(&mut s, n, n, 3.0),
            b: two(&mut s, n, 1, 20.0),
            f: two(&mut s, 1, n, 50.0),
            ao: two(&mut s, no, no, 30.0),
            c: DMatrix::from_fn(1, no, |_, j| if j == 0 { 1.0 } else { 0.0 }),
            l: two(&mut s, no, 1, gain),
            s: DMatrix::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 }),
            tau_index: no - 1,
            estimated_velocity: None,
        }
    }

    /// A loop that is stable for small steps and not for large ones: a double
    /// integrator with damping under PD feedback of bandwidth `k` (held over the step,
    /// which destabilises it near `h ~ 1/k`) and an observer with gain `gain`.
    fn a_stable_loop(seed: u64, k: f64, gain: f64) -> SampledLoop {
        let mut lp = a_loop(seed, 2, 5, 1.0);
        let mut s = seed;
        for i in 0..2 {
            lp.a[i] =
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -1.0]) + sample(&mut s, 2, 2, 0.1);
            lp.b[i] = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
            lp.f[i] = DMatrix::from_row_slice(1, 2, &[-k * k, -2.0 * k]) * (1.0 + 0.1 * i as f64);
            lp.ao[i] = DMatrix::from_fn(
                5,
                5,
                |r, c| if r == c { -5.0 * (r + 1) as f64 } else { 0.0 },
            ) + sample(&mut s, 5, 5, 0.5);
            lp.l[i] = DMatrix::from_fn(5, 1, |r, _| if r == 0 { gain } else { 0.0 })
                + sample(&mut s, 5, 1, 0.1 * gain);
        }
        lp
    }

    /// `Phi(h)` the direct way: nalgebra's general `exp` of the unbalanced generator.
    fn reference(lp: &SampledLoop, i: usize, j: usize, h: f64) -> DMatrix<f64> {
        let g = lp.generator(i, j);
        let nz = g.nrows() / 2;
        let e = (g * h).exp();
        let top = e.rows(0, nz);
        top.columns(0, nz) + top.columns(nz, nz)
    }

    #[test]
    fn the_balanced_stack_exponential_gives_the_step_map_of_the_general_one() {
        // nz = 2 to 8 (stack matrices) and 9 (nalgebra's exp), gains up to 1e5 (the
        // observer's), steps from 10 us to 1 s.
        let sizes = [
            (1, 1),
            (1, 2),
            (2, 2),
            (2, 3),
            (3, 3),
            (2, 5),
            (4, 4),
            (4, 5),
        ];
        for (seed, (n, no)) in sizes.into_iter().enumerate() {
            let mut compared = 0;
            for gain in [1.0, 1e3, 1e5] {
                let lp = a_loop(seed as u64 + 1, n, no, gain);
                for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    for h in [1e-5, 1e-4, 1e-3, 4e-3, 1e-2, 0.1, 1.0] {
                        let want = reference(&lp, i, j, h);
                        if !want.iter().all(|x| x.is_finite()) || want.amax() > 1e100 {
                            continue;
                        }
                        let got = lp.step_map(i, j, h);
                        let e = (&got - &want).amax() / want.amax();
                        compared += 1;
                        assert!(
                            e < 1e-11,
                            "n {n}, no {no}, gain {gain:e}, pair {i},{j}, h {h}: \
                             relative difference {e:e}"
                        );
                    }
                }
            }
            assert!(
                compared >= 40,
                "n {n}, no {no}: only {compared} maps compared"
            );
        }
    }

    #[test]
    fn a_map_that_cannot_be_computed_is_unstable_not_a_hang() {
        // A NaN gain, a NaN step and a step whose generator norm is beyond what the
        // exponential squares: every entry NaN, an infinite radius, no certified step.
        let mut lp = a_stable_loop(3, 20.0, 1e3);
        assert!(lp.spectral_radius(1e-3) < 1.0);
        for h in [f64::NAN, 1e30] {
            assert!(lp.step_map(0, 0, h).iter().all(|x| x.is_nan()), "h {h}");
            assert_eq!(lp.spectral_radius(h), f64::INFINITY, "h {h}");
        }
        lp.l[1][(2, 0)] = f64::NAN;
        assert_eq!(lp.spectral_radius(1e-3), f64::INFINITY);
        assert_eq!(max_stable_step(&lp, 1e-5, 1.0), None);
    }

    #[test]
    fn the_largest_stable_step_is_the_one_of_the_general_exponential() {
        // The same scan and bisection with the reference map: the same step to the bit
        // (the search compares radii with 1, far from the rounding of either map).
        let rho = |lp: &SampledLoop, h: f64| {
            let mut r: f64 = 0.0;
            for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let m = reference(lp, i, j, h);
                r = r.max(
                    m.complex_eigenvalues()
                        .iter()
                        .map(|z| z.norm())
                        .fold(0.0, f64::max),
                );
            }
            r
        };
        let mut found = 0;
        for seed in 0..12 {
            let lp = a_stable_loop(
                100 + seed,
                20.0 * (1 + seed) as f64,
                1e3 * (1 + seed % 3) as f64,
            );
            let got = max_stable_step(&lp, 1e-5, 1.0);
            // the reference search (the algorithm of max_stable_step, spelled out)
            let want = (|| {
                if rho(&lp, 1e-5) >= 1.0 {
                    return None;
                }
                let (mut lo, mut h) = (1e-5, 1e-5);
                let mut hi = None;
                while h < 1.0 {
                    let next = (h * 1.5f64).min(1.0);
                    if rho(&lp, next) >= 1.0 {
                        hi = Some(next);
                        break;
                    }
                    lo = next;
                    h = next;
                }
                let Some(mut hi) = hi else {
                    return Some(1.0);
                };
                while hi - lo > 1e-3 * lo {
                    let mid = 0.5 * (lo + hi);
                    if rho(&lp, mid) < 1.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                Some(lo)
            })();
            assert_eq!(got, want, "seed {seed}");
            found += usize::from(matches!(got, Some(h) if h < 1.0));
        }
        assert_eq!(
            found, 12,
            "loops without a finite bound: not a test of the search"
        );
    }
}
