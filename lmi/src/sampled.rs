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

use nalgebra::DMatrix;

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
    /// One-step map `Phi_ij(h)` for controller vertex `i` and observer vertex `j`.
    pub fn step_map(&self, i: usize, j: usize, h: f64) -> DMatrix<f64> {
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
        let e = (big * h).exp();
        let top = e.rows(0, nz);
        top.columns(0, nz) + top.columns(nz, nz)
    }

    /// `max_ij rho(Phi_ij(h))`.
    pub fn spectral_radius(&self, h: f64) -> f64 {
        let mut rho: f64 = 0.0;
        for i in 0..self.a.len() {
            for j in 0..self.ao.len() {
                let m = self.step_map(i, j, h);
                let r = m
                    .complex_eigenvalues()
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max);
                rho = rho.max(r);
            }
        }
        rho
    }
}

/// Largest `h` in `[h_min, h_max]` such that every smaller step on the geometric scan is
/// stable (`rho < 1`), refined by bisection to 1e-3 relative. Returns `None` if `h_min`
/// is already unstable, `Some(h_max)` if nothing up to `h_max` is unstable.
pub fn max_stable_step(lp: &SampledLoop, h_min: f64, h_max: f64) -> Option<f64> {
    if lp.spectral_radius(h_min) >= 1.0 {
        return None;
    }
    let mut lo = h_min;
    let mut hi = None;
    let mut h = h_min;
    while h < h_max {
        let next = (h * 1.5).min(h_max);
        if lp.spectral_radius(next) >= 1.0 {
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
        if lp.spectral_radius(mid) < 1.0 {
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
