//! The Thelen 2003 muscle as OpenSim 4.6's `Thelen2003Muscle` implements it, with
//! its `MuscleFirstOrderActivationDynamicModel` and `MuscleFixedWidthPennationModel`.
//!
//! States: activation a and fibre length l_M. With l_MT the musculotendon length:
//!
//! * Activation: a' = (u - a~) / tau, tau = tau_a (0.5 + 1.5 a~) if u > a~ else
//!   tau_d / (0.5 + 1.5 a~), with a~ = clamp(a, a_min, 1).
//! * Pennation (fixed width): h = l_o sin(phi_o), sin(phi) = h / l_M (phi capped at
//!   `maximum_pennation_angle`), l_M >= l_min = h / sin(phi_max).
//! * Tendon length l_T = l_MT - l_M cos(phi), strain e = l_T / l_s - 1.
//! * Tendon force-strain (Thelen, with OpenSim's exact toe constants):
//!   e_toe = 99 e0 e^3 / (166 e^3 - 67), k_lin = 0.67 / (e0 - e_toe), k_toe = 3, F_toe = 0.33;
//!   f_T = F_toe / (e^k_toe - 1) (exp(k_toe e / e_toe) - 1) for 0 < e <= e_toe,
//!   k_lin (e - e_toe) + F_toe beyond, 0 when slack.
//! * Active force-length: f_L = exp(-(l~ - 1)^2 / gamma), l~ = l_M / l_o.
//! * Passive force-length: f_PE = (exp(k_PE (l~ - 1) / e0_M) - 1) / (exp(k_PE) - 1), l~ > 1.
//! * Force-velocity: equilibrium f_T = (a f_L f_V + f_PE) cos(phi) gives
//!   a f_L f_V = f_T / cos(phi) - f_PE, and Thelen's eqs. 6-7 (with OpenSim's linear
//!   extrapolation beyond `fv_linear_extrap_threshold` of the eccentric asymptote and
//!   below zero force) give the normalized fibre velocity, so
//!   l_M' = v_max l_o v~(a~, f_L, a f_L f_V).
//! * Tendon force F_T = F_iso f_T, moment about the elbow r F_T.

use crate::error::Error;
use crate::osim::ThelenParams;

/// Precomputed Thelen 2003 muscle.
#[derive(Debug, Clone)]
pub struct Thelen {
    /// Name.
    pub name: String,
    /// Parameters from the file.
    pub p: ThelenParams,
    height: f64,
    max_sin_penn: f64,
    /// Minimum fibre length l_min (m).
    pub min_fiber_length: f64,
    min_fiber_length_at: f64,
    e_toe: f64,
    k_lin: f64,
    /// F_toe / (exp(k_toe) - 1).
    toe_scale: f64,
    /// exp(k_PE) - 1.
    pe_den: f64,
}

const K_TOE: f64 = 3.0;
const F_TOE: f64 = 0.33;
/// SimTK::SignificantReal = eps^(7/8).
const SIGNIFICANT_REAL: f64 = 2.0097183471152322e-14;

/// Instantaneous muscle quantities at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MuscleRates {
    /// a' (1/s).
    pub activation_rate: f64,
    /// l_M' (m/s).
    pub fiber_velocity: f64,
    /// F_T (N).
    pub tendon_force: f64,
}

/// Partial derivatives of [`MuscleRates`] with respect to the activation a, the fibre
/// length l_M and the musculotendon length l_MT (the excitation held). The tendon force
/// does not depend on a (Thelen's fibre and tendon are in series, the force is the
/// tendon's). One-sided at the kinks (activation clamp, minimum fibre length, pennation
/// cap, toe and linear tendon regions, force-velocity extrapolation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MusclePartials {
    /// d a' / d a (1/s).
    pub activation_rate_a: f64,
    /// d l_M' / d a (m/s).
    pub fiber_velocity_a: f64,
    /// d l_M' / d l_M (1/s).
    pub fiber_velocity_l: f64,
    /// d l_M' / d l_MT (1/s).
    pub fiber_velocity_lmt: f64,
    /// d F_T / d l_M (N/m).
    pub tendon_force_l: f64,
    /// d F_T / d l_MT (N/m).
    pub tendon_force_lmt: f64,
}

impl Thelen {
    /// Checks the parameters as OpenSim does and precomputes constants.
    pub fn new(name: &str, p: &ThelenParams) -> Result<Self, Error> {
        let bad = |what: &str| Err(Error::Model(format!("muscle `{name}`: {what}")));
        // `holds(x > 0.0)` is false for NaN too, so non-numbers are rejected.
        let holds = |c: bool| c;
        if !holds(p.max_isometric_force > 0.0) {
            return bad("max_isometric_force must be > 0");
        }
        if !holds(p.optimal_fiber_length > 0.0) {
            return bad("optimal_fiber_length must be > 0");
        }
        if !holds(p.tendon_slack_length > 0.0) {
            return bad("tendon_slack_length must be > 0");
        }
        if !holds(p.fmax_tendon_strain > 0.0 && p.fmax_muscle_strain > 0.0) {
            return bad("FmaxTendonStrain and FmaxMuscleStrain must be > 0");
        }
        if !holds(p.kshape_active > 0.0 && p.kshape_passive > 0.0 && p.af > 0.0) {
            return bad("KshapeActive, KshapePassive and Af must be > 0");
        }
        if !holds(p.flen > 1.0) {
            return bad("Flen must be > 1");
        }
        if !holds(p.fv_linear_extrap_threshold > 1.0 / p.flen) {
            return bad("fv_linear_extrap_threshold must be > 1/Flen");
        }
        if !holds(p.minimum_activation >= 0.01 && p.minimum_activation < 1.0) {
            return bad("minimum_activation must be in [0.01, 1)");
        }
        if !holds(p.activation_time_constant > 0.0 && p.deactivation_time_constant > 0.0) {
            return bad("time constants must be > 0");
        }
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&p.pennation_angle_at_optimal) {
            return bad("pennation_angle_at_optimal must be in [0, pi/2)");
        }
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&p.maximum_pennation_angle) {
            return bad("maximum_pennation_angle must be in [0, pi/2]");
        }
        let height = p.optimal_fiber_length * p.pennation_angle_at_optimal.sin();
        let max_sin_penn = p.maximum_pennation_angle.sin();
        let min_fiber_length = if p.maximum_pennation_angle > 1e-14 {
            height / max_sin_penn
        } else {
            p.optimal_fiber_length * 0.01
        };
        let e0 = p.fmax_tendon_strain;
        let t1 = 3.0f64.exp();
        let e_toe = (99.0 * e0 * t1) / (166.0 * t1 - 67.0);
        let k_lin = 0.67 / (e0 - e_toe);
        Ok(Thelen {
            name: name.to_string(),
            p: p.clone(),
            height,
            max_sin_penn,
            min_fiber_length,
            min_fiber_length_at: min_fiber_length * p.maximum_pennation_angle.cos(),
            e_toe,
            k_lin,
            toe_scale: F_TOE / (K_TOE.exp() - 1.0),
            pe_den: p.kshape_passive.exp() - 1.0,
        })
    }

    /// Normalized tendon force f_T(l_T / l_s).
    pub fn fse(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        if x > self.e_toe {
            self.k_lin * (x - self.e_toe) + F_TOE
        } else if x > 0.0 {
            self.toe_scale * ((K_TOE * x / self.e_toe).exp() - 1.0)
        } else {
            0.0
        }
    }

    /// d f_T / d(l_T / l_s).
    pub fn dfse(&self, tl_n: f64) -> f64 {
        let x = tl_n - 1.0;
        if x > self.e_toe {
            self.k_lin
        } else if x > 0.0 {
            self.toe_scale * (K_TOE / self.e_toe) * (K_TOE * x / self.e_toe).exp()
        } else {
            0.0
        }
    }

    /// Active force-length multiplier f_L(l~).
    pub fn fal(&self, lce_n: f64) -> f64 {
        (-(lce_n - 1.0) * (lce_n - 1.0) / self.p.kshape_active).exp()
    }

    /// d f_L / d l~.
    pub fn dfal(&self, lce_n: f64) -> f64 {
        let t1 = lce_n - 1.0;
        -2.0 * t1 / self.p.kshape_active * (-t1 * t1 / self.p.kshape_active).exp()
    }

    /// Passive force-length multiplier f_PE(l~).
    pub fn fpe(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let kpe = self.p.kshape_passive;
            ((kpe * (lce_n - 1.0) / self.p.fmax_muscle_strain).exp() - 1.0) / self.pe_den
        } else {
            0.0
        }
    }

    /// d f_PE / d l~.
    pub fn dfpe(&self, lce_n: f64) -> f64 {
        if lce_n > 1.0 {
            let kpe = self.p.kshape_passive;
            let t1 = 1.0 / self.p.fmax_muscle_strain;
            kpe * t1 * (kpe * (lce_n - 1.0) * t1).exp() / self.pe_den
        } else {
            0.0
        }
    }

    /// Thelen's b and db/dFm of eq. 7 at active force `fm` (concentric or eccentric).
    fn b_db(&self, afl: f64, fm: f64) -> (f64, f64) {
        let af = self.p.af;
        let flen = self.p.flen;
        if fm <= afl {
            (afl + fm / af, 1.0 / af)
        } else {
            (
                ((2.0 + 2.0 / af) * (afl * flen - fm)) / (flen - 1.0),
                -(2.0 + 2.0 / af) / (flen - 1.0),
            )
        }
    }

    /// Normalized fibre velocity (in l_o v_max units) from activation `a`, f_L and the
    /// active force a f_L f_V (`calcdlceN`), and its derivative with respect to that force
    /// (`calcDdlceDaFalFv`).
    pub fn dlce_n(&self, a: f64, fal: f64, fm: f64) -> (f64, f64) {
        let afl = a * fal;
        let asy_e = afl * self.p.flen;
        let thr = self.p.fv_linear_extrap_threshold;
        let k = 0.25 + 0.75 * a;
        if fm > 0.0 && fm < asy_e * thr {
            let (b, db) = self.b_db(afl, fm);
            (k * (fm - afl) / b, k / b - (k * (fm - afl) / (b * b)) * db)
        } else {
            let fm0 = if fm <= 0.0 { 0.0 } else { thr * asy_e };
            let (b, db) = self.b_db(afl, fm0);
            let v0 = k * (fm0 - afl) / b;
            let slope = k / b - (k * (fm0 - afl) / (b * b)) * db;
            (v0 + slope * (fm - fm0), slope)
        }
    }

    /// Inverse force-velocity (`calcfvInv`): f_V such that the fibre velocity is
    /// `dlce_n`, by Newton's method on the active force (tolerance `tol`).
    pub fn fv_inv(
        &self,
        a: f64,
        fal: f64,
        dlce_n: f64,
        tol: f64,
        max_iter: usize,
    ) -> Result<f64, Error> {
        let mut ferr: f64 = 1.0;
        let mut fm = a * fal;
        let mut iter = 0;
        while ferr.abs() >= tol && iter < max_iter {
            let (v, dv) = self.dlce_n(a, fal, fm);
            ferr = v - dlce_n;
            if dv.abs() > SIGNIFICANT_REAL {
                fm -= ferr / dv;
            }
            iter += 1;
        }
        if ferr.abs() < tol {
            Ok((fm / (a * fal)).max(0.0))
        } else {
            Err(Error::Equilibrium(format!(
                "muscle `{}`: force-velocity inverse did not converge",
                self.name
            )))
        }
    }

    /// Pennation angle phi(l_M).
    pub fn pennation(&self, lce: f64) -> f64 {
        if self.p.pennation_angle_at_optimal > f64::EPSILON {
            if lce > self.min_fiber_length {
                let s = self.height / lce;
                if s < self.max_sin_penn {
                    s.asin()
                } else {
                    self.p.maximum_pennation_angle
                }
            } else {
                self.p.maximum_pennation_angle
            }
        } else {
            0.0
        }
    }

    /// Fibre length for musculotendon length `lmt` and tendon length `tl`.
    pub fn fiber_length_from(&self, lmt: f64, tl: f64) -> f64 {
        let at = lmt - tl;
        if at >= self.min_fiber_length_at {
            (self.height * self.height + at * at).sqrt()
        } else {
            self.min_fiber_length
        }
    }

    /// Activation derivative a'(a, u).
    pub fn activation_rate(&self, a: f64, u: f64) -> f64 {
        let a = a.clamp(self.p.minimum_activation, 1.0);
        let tau = if u > a {
            self.p.activation_time_constant * (0.5 + 1.5 * a)
        } else {
            self.p.deactivation_time_constant / (0.5 + 1.5 * a)
        };
        (u - a) / tau
    }

    /// State derivatives and tendon force at activation `a`, fibre length `lce`,
    /// excitation `u` and musculotendon length `lmt` (OpenSim's
    /// `calcFiberVelocityInfo`, including the clamp of a fibre at its minimum length).
    pub fn rates(&self, a: f64, lce: f64, u: f64, lmt: f64) -> MuscleRates {
        self.rates_impl::<false>(a, lce, u, lmt).0
    }

    /// [`Thelen::rates`] and their partial derivatives with respect to a, l_M and l_MT
    /// (see [`MusclePartials`]), from the same intermediate values: the curves'
    /// derivatives reuse their exponentials, so the partials cost a few multiplications.
    pub fn rates_partials(
        &self,
        a: f64,
        lce: f64,
        u: f64,
        lmt: f64,
    ) -> (MuscleRates, MusclePartials) {
        self.rates_impl::<true>(a, lce, u, lmt)
    }

    /// The one implementation of the rates; with `P` the partials too (without, they are
    /// left at zero and the compiler drops their arithmetic).
    #[inline(always)]
    fn rates_impl<const P: bool>(
        &self,
        a: f64,
        lce: f64,
        u: f64,
        lmt: f64,
    ) -> (MuscleRates, MusclePartials) {
        let p = &self.p;
        let ac = a.clamp(p.minimum_activation, 1.0);
        let l = lce.max(self.min_fiber_length);
        let ln = l / p.optimal_fiber_length;
        let phi = self.pennation(l);
        let cphi = phi.cos();
        let tl = lmt - l * cphi;
        let tl_n = tl / p.tendon_slack_length;
        let (fse, dfse) = self.fse_dfse::<P>(tl_n);
        let t1 = ln - 1.0;
        let fal = (-t1 * t1 / p.kshape_active).exp();
        let (fpe, dfpe) = self.fpe_dfpe::<P>(ln);
        let afalfv = fse / cphi - fpe;
        let (mut dlce_n, mut dv_dfm) = self.dlce_n(ac, fal, afalfv);
        let clamped = lce <= self.min_fiber_length && dlce_n <= 0.0;
        if clamped {
            dlce_n = 0.0;
            dv_dfm = 0.0;
        }
        let vscale = p.max_contraction_velocity * p.optimal_fiber_length;
        let (activation_rate, da_da) = if P {
            self.activation_rate_partial(a, u)
        } else {
            (self.activation_rate_d::<false>(ac, u).0, 0.0)
        };
        let rates = MuscleRates {
            activation_rate,
            fiber_velocity: dlce_n * vscale,
            tendon_force: fse * p.max_isometric_force,
        };
        let mut d = MusclePartials::default();
        if P {
            let dac_da = self.dclamp(a);
            d.activation_rate_a = da_da;
            // l_M = max(lce, l_min): flat below l_min.
            let dl_dlce = if lce > self.min_fiber_length {
                1.0
            } else {
                0.0
            };
            // Fixed width: l_M cos(phi) = sqrt(l_M^2 - h^2) while phi is below its cap,
            // so d cos(phi) / d l_M = sin(phi)^2 / (l_M cos(phi)); constant once capped.
            let s = self.height / l;
            let smooth = p.pennation_angle_at_optimal > f64::EPSILON
                && l > self.min_fiber_length
                && s < self.max_sin_penn;
            let dcphi = if smooth { s * s / (l * cphi) } else { 0.0 };
            let dtl_dl = -(cphi + l * dcphi);
            let ls = p.tendon_slack_length;
            let dfm_dl = dfse * dtl_dl / ls / cphi
                - fse * dcphi / (cphi * cphi)
                - dfpe / p.optimal_fiber_length;
            let dfm_dlmt = dfse / ls / cphi;
            let dfal_dl = -2.0 * t1 / p.kshape_active * fal / p.optimal_fiber_length;
            // v~ = k(a~) g(a~ f_L, F) with k = 0.25 + 0.75 a~ and g homogeneous of degree
            // 0 in (a~ f_L, F) on every branch of Thelen's curve (extrapolations
            // included), so by Euler's theorem dg/d(a~ f_L) = -(F / (a~ f_L)) dg/dF.
            let afl = ac * fal;
            let dv_dafl = if afl > 0.0 {
                -(afalfv / afl) * dv_dfm
            } else {
                0.0
            };
            let k = 0.25 + 0.75 * ac;
            let dv_dac = if clamped {
                0.0
            } else {
                0.75 * dlce_n / k + fal * dv_dafl
            };
            let dv_dfal = if clamped { 0.0 } else { ac * dv_dafl };
            d.fiber_velocity_a = vscale * dac_da * dv_dac;
            d.fiber_velocity_l = vscale * dl_dlce * (dv_dfm * dfm_dl + dv_dfal * dfal_dl);
            d.fiber_velocity_lmt = vscale * dv_dfm * dfm_dlmt;
            d.tendon_force_l = p.max_isometric_force * dl_dlce * dfse * dtl_dl / ls;
            d.tendon_force_lmt = p.max_isometric_force * dfse / ls;
        }
        (rates, d)
    }

    /// f_T and (with `P`) its derivative, sharing the exponential.
    #[inline(always)]
    fn fse_dfse<const P: bool>(&self, tl_n: f64) -> (f64, f64) {
        let x = tl_n - 1.0;
        if x > self.e_toe {
            (self.k_lin * (x - self.e_toe) + F_TOE, self.k_lin)
        } else if x > 0.0 {
            let e = (K_TOE * x / self.e_toe).exp();
            let d = if P {
                self.toe_scale * (K_TOE / self.e_toe) * e
            } else {
                0.0
            };
            (self.toe_scale * (e - 1.0), d)
        } else {
            (0.0, 0.0)
        }
    }

    /// f_PE and (with `P`) its derivative d f_PE / d l~, sharing the exponential.
    #[inline(always)]
    fn fpe_dfpe<const P: bool>(&self, lce_n: f64) -> (f64, f64) {
        if lce_n > 1.0 {
            let kpe = self.p.kshape_passive;
            let e = (kpe * (lce_n - 1.0) / self.p.fmax_muscle_strain).exp();
            let d = if P {
                kpe / self.p.fmax_muscle_strain * e / self.pe_den
            } else {
                0.0
            };
            ((e - 1.0) / self.pe_den, d)
        } else {
            (0.0, 0.0)
        }
    }

    /// d a~ / d a for a~ = clamp(a, a_min, 1): flat outside [a_min, 1) (one-sided at
    /// a_min).
    fn dclamp(&self, a: f64) -> f64 {
        if a >= self.p.minimum_activation && a < 1.0 {
            1.0
        } else {
            0.0
        }
    }

    /// a'(a, u) and d a' / d a, the same numbers as [`Thelen::rates_partials`] gives
    /// (the only part of the rates that depends on the excitation).
    pub fn activation_rate_partial(&self, a: f64, u: f64) -> (f64, f64) {
        let ac = a.clamp(self.p.minimum_activation, 1.0);
        let (r, d) = self.activation_rate_d::<true>(ac, u);
        (r, self.dclamp(a) * d)
    }

    /// a'(a~, u) for a clamped activation a~, and (with `P`) d a' / d a~.
    #[inline(always)]
    fn activation_rate_d<const P: bool>(&self, ac: f64, u: f64) -> (f64, f64) {
        let p = &self.p;
        if u > ac {
            let tau = p.activation_time_constant * (0.5 + 1.5 * ac);
            let r = (u - ac) / tau;
            (
                r,
                if P {
                    -(1.0 + r * 1.5 * p.activation_time_constant) / tau
                } else {
                    0.0
                },
            )
        } else {
            let tau = p.deactivation_time_constant / (0.5 + 1.5 * ac);
            let r = (u - ac) / tau;
            (
                r,
                if P {
                    -1.0 / tau + (u - ac) * 1.5 / p.deactivation_time_constant
                } else {
                    0.0
                },
            )
        }
    }

    /// Fibre length in equilibrium with the tendon (`Thelen2003Muscle::initMuscleState`,
    /// as `Model::equilibrateMuscles` runs it): Newton iterations on
    /// F_iso (a f_L f_V + f_PE) cos(phi) - F_iso f_T = 0 with halving line search, the
    /// fibre velocity split between tendon and fibre by their stiffnesses.
    /// Returns (fibre length, tendon force).
    #[allow(unused_assignments)] // the macros mirror OpenSim's lambdas, which set all values
    pub fn equilibrium(&self, a: f64, lmt: f64, dlmt: f64) -> Result<(f64, f64), Error> {
        let p = &self.p;
        let fiso = p.max_isometric_force;
        let tol = (1e-8 * fiso).max(SIGNIFICANT_REAL * 10.0);
        let max_iter = 20;
        let (tsl, ofl, vmax) = (
            p.tendon_slack_length,
            p.optimal_fiber_length,
            p.max_contraction_velocity,
        );
        let vol = ofl * p.pennation_angle_at_optimal.sin();
        let ma = a;
        let mut lce = self.fiber_length_from(lmt, tsl * 1.01);
        let (mut phi, mut cphi, mut tl, mut lce_n, mut tl_n);
        let (mut fse, mut fal, mut fpe, mut fv) = (0.0, 0.0, 0.0, 1.0);
        let (mut fm, mut ferr);
        let (mut dfm_at_dlce, mut dft_dlce, mut dfm_at_dlce_at, mut dft_dtl);

        macro_rules! position {
            () => {
                phi = self.pennation(lce);
                cphi = phi.cos();
                tl = lmt - lce * cphi;
                lce_n = lce / ofl;
                tl_n = tl / tsl;
            };
        }
        macro_rules! multipliers {
            () => {
                fse = self.fse(tl_n);
                fal = self.fal(lce_n);
                fpe = self.fpe(lce_n);
            };
        }
        macro_rules! ferr_f {
            () => {
                fm = (ma * fal * fv + fpe) * fiso;
                ferr = fm * cphi - fse * fiso;
            };
        }
        macro_rules! partials {
            () => {
                let dfm_dlce = ((ma * fv) * self.dfal(lce_n) + self.dfpe(lce_n)) * fiso / ofl;
                let h2 = vol * vol;
                let l2 = lce * lce;
                let dcos = h2 / (l2 * lce * (1.0 - h2 / l2).sqrt());
                dfm_at_dlce = dfm_dlce * cphi + fm * dcos;
                dfm_at_dlce_at = dfm_at_dlce * cphi;
                dft_dtl = self.dfse(tl / tsl) * fiso / tsl;
                let t = vol / lce;
                let dphi = -vol / (lce * lce * (1.0 - t * t).sqrt());
                let dtl_dlce = -phi.cos() + lce * phi.sin() * dphi;
                dft_dlce = self.dfse(tl / tsl) * dtl_dlce * fiso / tsl;
            };
        }
        macro_rules! velocity {
            () => {
                let dtl = if (dfm_at_dlce_at + dft_dtl).abs() > SIGNIFICANT_REAL && tl > tsl {
                    (dfm_at_dlce_at / (dfm_at_dlce_at + dft_dtl)) * dlmt
                } else {
                    dlmt
                };
                let dlce = (dlmt - dtl) * cphi;
                let dlce_nv = dlce / (vmax * ofl);
                fv = self.fv_inv(ma, fal, dlce_nv, tol, 100)?;
            };
        }
        fm = 0.0;
        position!();
        multipliers!();
        fv = 1.0;
        partials!();
        velocity!();
        ferr_f!();
        partials!();
        let mut ferr_prev = ferr;
        let mut lce_prev = lce;
        let mut iter = 0;
        while ferr.abs() > tol && iter < max_iter {
            let dferr = dfm_at_dlce - dft_dlce;
            let mut h = 1.0;
            while ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / dferr;
                if delta.abs() > SIGNIFICANT_REAL {
                    lce = lce_prev + delta;
                } else {
                    lce = lce_prev - delta.signum() * f64::EPSILON.sqrt();
                    h = 0.0;
                }
                if lce < self.min_fiber_length {
                    lce = self.min_fiber_length;
                }
                position!();
                multipliers!();
                ferr_f!();
                if h <= f64::EPSILON.sqrt() {
                    break;
                }
                h *= 0.5;
            }
            ferr_prev = ferr;
            lce_prev = lce;
            partials!();
            velocity!();
            iter += 1;
        }
        let _ = (phi, fse);
        if ferr.abs() < tol {
            return Ok((lce, self.fse(tl_n) * fiso));
        }
        if lce <= self.min_fiber_length {
            let l = self.min_fiber_length;
            let c = self.pennation(l).cos();
            let t = lmt - l * c;
            return Ok((l, self.fse(t / tsl) * fiso));
        }
        Err(Error::Equilibrium(format!(
            "muscle `{}`: no fibre equilibrium after {max_iter} iterations (error {:.3e} N, a = {a}, l_MT = {lmt})",
            self.name,
            ferr.abs()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::osim::{OsimModel, ARM26_OSIM};

    fn bic() -> Thelen {
        let m = OsimModel::parse(ARM26_OSIM).unwrap();
        let d = &m.muscles[3];
        Thelen::new(&d.name, &d.params).unwrap()
    }

    #[test]
    fn curves_at_known_points() {
        let m = bic();
        let e0 = m.p.fmax_tendon_strain;
        // f_T(1 + e0) = 1 by construction of Thelen's curve; continuous at the toe.
        assert!((m.fse(1.0 + e0) - 1.0).abs() < 1e-12);
        let et = m.e_toe;
        assert!((m.fse(1.0 + et - 1e-12) - m.fse(1.0 + et + 1e-12)).abs() < 1e-9);
        assert!((m.fse(1.0 + et) - F_TOE).abs() < 1e-12);
        assert_eq!(m.fse(0.99), 0.0);
        // e_toe = 0.609 e0 as in the paper (OpenSim's exact value differs in the 4th digit).
        assert!((et / e0 - 0.609).abs() < 1e-3);
        // f_L(1) = 1, f_L(1 +- sqrt(gamma)) = e^-1; f_PE(1 + e0_M) = 1.
        assert_eq!(m.fal(1.0), 1.0);
        let g = m.p.kshape_active.sqrt();
        assert!((m.fal(1.0 + g) - (-1.0f64).exp()).abs() < 1e-15);
        assert!((m.fpe(1.0 + m.p.fmax_muscle_strain) - 1.0).abs() < 1e-12);
        // Derivatives against central differences.
        for x in [0.7, 1.0, 1.2, 1.5] {
            let h = 1e-6;
            assert!((m.dfal(x) - (m.fal(x + h) - m.fal(x - h)) / (2.0 * h)).abs() < 1e-6);
            assert!(
                (m.dfpe(x + 0.01) - (m.fpe(x + 0.01 + h) - m.fpe(x + 0.01 - h)) / (2.0 * h)).abs()
                    < 1e-5
            );
        }
        for x in [1.005, 1.02, 1.03, 1.05] {
            let h = 1e-7;
            assert!((m.dfse(x) - (m.fse(x + h) - m.fse(x - h)) / (2.0 * h)).abs() < 1e-4);
        }
    }

    #[test]
    fn force_velocity_is_monotonic_and_isometric_at_zero() {
        let m = bic();
        let (a, fal) = (0.5, 0.9);
        // Isometric: active force a f_L gives zero velocity.
        assert!(m.dlce_n(a, fal, a * fal).0.abs() < 1e-15);
        let mut prev = f64::NEG_INFINITY;
        for i in -10..=20 {
            let fm = a * fal * (i as f64) / 10.0;
            let (v, dv) = m.dlce_n(a, fal, fm);
            assert!(v > prev && dv > 0.0);
            prev = v;
            let fv = m.fv_inv(a, fal, v, 1e-10, 100).unwrap();
            assert!((fv - (fm / (a * fal)).max(0.0)).abs() < 1e-6, "{fv} {fm}");
        }
    }

    #[test]
    fn equilibrium_balances_fibre_and_tendon() {
        let m = bic();
        for (a, lmt) in [(0.01, 0.40), (0.3, 0.38), (1.0, 0.42)] {
            let (lce, ft) = m.equilibrium(a, lmt, 0.0).unwrap();
            let r = m.rates(a, lce, a, lmt);
            // In equilibrium the fibre does not move, and the tendon force matches.
            assert!(r.fiber_velocity.abs() < 1e-6, "{}", r.fiber_velocity);
            assert!((r.tendon_force - ft).abs() < 1e-6 * m.p.max_isometric_force);
        }
    }

    /// The analytic partials agree with central differences of the rates, on every
    /// muscle, both activation branches, slack-to-stretched tendons and both sides of
    /// isometric (away from the kinks, where they are one-sided).
    #[test]
    fn partials_match_central_differences() {
        let model = OsimModel::parse(ARM26_OSIM).unwrap();
        let mut checked = 0;
        for d in &model.muscles {
            let m = Thelen::new(&d.name, &d.params).unwrap();
            let lo = m.p.optimal_fiber_length;
            let ls = m.p.tendon_slack_length;
            for (a, u) in [(0.05, 0.3), (0.4, 0.1), (0.8, 0.9)] {
                for ln in [0.7, 0.95, 1.1, 1.3] {
                    for strain in [0.005, 0.02, 0.045] {
                        let l = ln * lo;
                        let lmt = l * m.pennation(l).cos() + ls * (1.0 + strain);
                        let (r, p) = m.rates_partials(a, l, u, lmt);
                        assert_eq!(r, m.rates(a, l, u, lmt));
                        let fd = |f: &dyn Fn(f64) -> MuscleRates, x: f64, h: f64| {
                            let (p, q) = (f(x + h), f(x - h));
                            (
                                (p.activation_rate - q.activation_rate) / (2.0 * h),
                                (p.fiber_velocity - q.fiber_velocity) / (2.0 * h),
                                (p.tendon_force - q.tendon_force) / (2.0 * h),
                            )
                        };
                        let close = |x: f64, y: f64, what: &str| {
                            assert!(
                                (x - y).abs() <= 1e-5 * y.abs().max(1e-3),
                                "{} {what} at a {a} ln {ln} strain {strain}: {x} vs {y}",
                                m.name
                            );
                        };
                        let (aa, la, fa) = fd(&|x| m.rates(x, l, u, lmt), a, 1e-6);
                        close(p.activation_rate_a, aa, "da'/da");
                        close(p.fiber_velocity_a, la, "dl'/da");
                        assert_eq!(fa, 0.0);
                        let h = 1e-8 * lo;
                        let (_, ll, fl) = fd(&|x| m.rates(a, x, u, lmt), l, h);
                        close(p.fiber_velocity_l, ll, "dl'/dl");
                        close(p.tendon_force_l, fl, "dF/dl");
                        let (_, lt, ft) = fd(&|x| m.rates(a, l, u, x), lmt, h);
                        close(p.fiber_velocity_lmt, lt, "dl'/dlmt");
                        close(p.tendon_force_lmt, ft, "dF/dlmt");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 6 * 3 * 4 * 3);
    }

    #[test]
    fn activation_dynamics() {
        let m = bic();
        // Rising: tau = tau_a (0.5 + 1.5 a); falling: tau_d / (0.5 + 1.5 a).
        let a = 0.2;
        let up = m.activation_rate(a, 1.0);
        assert!((up - 0.8 / (m.p.activation_time_constant * 0.8)).abs() < 1e-12);
        let down = m.activation_rate(a, 0.01);
        assert!((down - (0.01 - 0.2) / (m.p.deactivation_time_constant / 0.8)).abs() < 1e-12);
        // Activation below the minimum is treated as the minimum.
        assert_eq!(m.activation_rate(0.0, 0.01), 0.0);
    }
}
