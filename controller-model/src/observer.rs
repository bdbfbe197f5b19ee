//! The Takagi-Sugeno human-torque observer of section IV (eq. 17-18), and its exact
//! discretisation over one communication step.
//!
//! State `x = (th, th', tau_h, tau_h', tau_h'')`, measured output `y = (th, th')`,
//! input `tau_r`. Vertex models (`z_i` = `z_min`, `z_max`):
//!
//! ```text
//!         [ 0            1  0        0  0 ]        [ 0        ]
//!         [ -(g/l) z_i   0  1/(m l^2) 0 0 ]        [ 1/(m l^2) ]
//! A_i =   [ 0            0  0        1  0 ]    B = [ 0        ]    C = [I_2 0]
//!         [ 0            0  0        0  1 ]        [ 0        ]
//!         [ 0            0  0        0  0 ]        [ 0        ]
//! ```
//!
//! The paper prints `g/l` in place of `1/(m l^2)` in the second row; that is a typo (the
//! model it is derived from has `1/(m l^2)`, and the published `L_i` meet the decay rate
//! 15 only with it: see the tests). The observer is
//! `x_hat' = sum_i w_i(z) (A_i x_hat + B tau_r + L_i (y - C x_hat))`, `z = sin(th)/th`
//! with the *measured* angle.
//!
//! # Integration over a communication step
//!
//! The observer's poles reach about -140 rad/s, so explicit Euler is unstable at a 10 ms
//! step. Instead, over one step `[t, t + h]` the premise `z(th(t))`, the measurement
//! `y(t)` and the robot torque `tau_r(t)` are held (zero-order hold: the master only
//! gives the controller its inputs at communication points). The observer is then linear
//! time-invariant over the step, `x' = M x + v` with `M = A_w - L_w C`,
//! `v = B tau_r + L_w y`, `A_w = sum w_i A_i`, `L_w = sum w_i L_i`, and it is integrated
//! *exactly*:
//!
//! ```text
//! exp( h [[M, v], [0, 0]] ) = [[Phi, Gamma], [0, 1]],    x(t + h) = Phi x(t) + Gamma
//! ```
//!
//! with the 6x6 matrix exponential of [`crate::expm`] (scaling and squaring with Pade
//! approximants, Higham 2005), on fixed-size matrices: no allocation. Its gains make
//! `M` badly scaled (entries up to `1e5`, poles near `-100`), so the exponential is taken
//! of `D^-1 M D` with a diagonal `D` of powers of two found once from both vertices
//! (exact in floating point), which lets it use a low-degree approximant.
//!
//! # The step's matrices, interpolated in the premise
//!
//! The exponential costs about 5k instructions per step and depends on the step only
//! through `h` and the premise: with `s = w_1 - w_0` in `[-1, 1]`,
//! `h M = h (M_0 + M_1) / 2 + s h (M_1 - M_0) / 2`, and the step is
//! `x(t + h) = Phi(s) x(t) + Psi(s) h v` with `Phi = exp(h M)`,
//! `Psi = int_0^1 exp(tau h M) d tau`, both entire functions of `s`. So by default
//! ([`StepMethod::Interpolated`]) the observer tabulates, once per step length `h`,
//! the Chebyshev interpolant of degree `n` of `[Phi | Psi]` (balanced coordinates) in
//! `s` from exact exponentials at the `n + 1` Chebyshev points (which include both
//! vertices), and each step evaluates it by Clenshaw's recurrence, applied to
//! `(x, h v)`: about a fifth of the cost. The degree is the least that makes the
//! interpolation error bound of Trefethen (Approximation Theory and Approximation
//! Practice, 2013, Theorem 8.2) at most [`INTERPOLATION_TOLERANCE`] (four units in the
//! last place): for `s` in the Bernstein ellipse `E_rho`,
//! `|s| <= (rho + 1/rho) / 2 = a_rho` and
//! `||[Phi | Psi]||_1 <= exp(||h M_c||_1 + a_rho ||h M_d||_1) = K_rho`
//! (`M_c`, `M_d` the balanced mean and half difference), so
//! `||[Phi~ | Psi~] - [Phi | Psi]||_1 <= 4 K_rho rho^-n / (rho - 1)`, minimised over
//! `rho`. The balanced state after a step therefore differs from the exact step's by at
//! most that bound times `||x_b||_1 + ||h v_b||_1`, plus rounding (tested). With the
//! paper's gains the degree is 8 at 1 ms and 14 at 10 ms, and [`MAX_DEGREE`] covers
//! steps up to about 20 ms; beyond, or with [`StepMethod::Exact`], each step takes the
//! exponential. The table is a function of `h` and the observer's
//! matrices only, so a copied or restored observer steps exactly like the original.
//!
//! A master that computes the step as `t_{k+1} - t_k` (the orchestrator does, as
//! FMI 2.0 allows) hands over lengths that differ from step to step in their last bits
//! (a few ulps of `t`: 2e-12 relative at 1 ms and t = 10 s). Rebuilding the table for
//! each would cost more than the exponentials it saves, so the table is built for `h`
//! rounded to 30 significant bits, `hk` ([`step_key`], within 2^-31 of `h`), and the
//! step of `h` is taken as a first-order step of `h - hk` along the flow followed by the
//! tabulated step of `hk`, exact to `(h - hk)^2 |M|^2 / 2` (below 2^-60 relative at
//! 1 ms). The rounding depends on `h` alone, so the result does not depend on which
//! step lengths came before.
//!
//! Stability for any step: the observer LMI (19) asks for one Lyapunov matrix `P` for
//! both vertices, so every blend `M` is then Hurwitz with the designed decay rate and
//! `Phi = exp(M h)` contracts (in the `P` norm) for every `h > 0`; explicit Euler, by
//! contrast, leaves the unit circle at 10 ms (tested). What the hold costs is accuracy:
//! the measurement is up to one step old, and the estimate error grows like `h^2`
//! (about 0.3 % relative RMS error of `tau_h` at 1 ms in the tests, 35 % at 10 ms).

use crate::expm::{expm, norm1, Balance, ExpmError};
use crate::gains::Gains;
use crate::nominal::NominalModel;
use crate::premise::{Memberships, PremiseBounds};
use nalgebra::{SMatrix, SVector};
use std::f64::consts::PI;

/// A 6x6 matrix: the observer's five states and the constant of its held input.
type Matrix6 = SMatrix<f64, 6, 6>;

/// 5x5 matrix of the observer.
pub type Matrix5 = SMatrix<f64, 5, 5>;
/// Observer state `(th, th', tau_h, tau_h', tau_h'')`.
pub type State = SVector<f64, 5>;

/// Highest degree of the premise interpolant (see the module documentation).
pub const MAX_DEGREE: usize = 24;
/// Bound on the interpolant's error, `||[Phi~ | Psi~] - [Phi | Psi]||_1` in balanced
/// coordinates: four units in the last place (2^-50), the rounding level of the exact
/// exponential itself.
pub const INTERPOLATION_TOLERANCE: f64 = 8.881_784_197_001_252e-16;

/// How [`TsObserver::step`] takes the step's matrices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StepMethod {
    /// The Chebyshev interpolant in the premise, tabulated once per step length, where
    /// its error bound meets [`INTERPOLATION_TOLERANCE`] with at most [`MAX_DEGREE`];
    /// the exponential otherwise. The default: as accurate as the exponential (its
    /// bound is at the exponential's rounding level) for a fifth of the cost.
    #[default]
    Interpolated,
    /// The 6x6 exponential at every step.
    Exact,
}

/// `[Phi | Psi]` in balanced coordinates, a 5x10 matrix applied to `(x_b, h v_b)`.
type StepMatrix = SMatrix<f64, 5, 10>;

/// The Chebyshev coefficients of `[Phi | Psi](s)` for one step length.
#[derive(Clone)]
struct StepTable {
    h: f64,
    /// Degree, or `None` when no degree up to [`MAX_DEGREE`] meets the tolerance at
    /// this `h` (the exponential is then taken at every step).
    degree: Option<usize>,
    /// Its error bound (infinite when `degree` is `None`).
    bound: f64,
    coef: [StepMatrix; MAX_DEGREE + 1],
}

/// A cache of [`StepTable`]: a function of the step length and the observer's
/// matrices only, so two observers that differ only in it step identically. It is
/// therefore left out of comparisons and debug output. Held inline (about 10 kB), so
/// that no step allocates, not even the one that builds it.
#[derive(Clone, Default)]
struct TableCache(Option<StepTable>);

impl PartialEq for TableCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for TableCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(t) => write!(f, "TableCache(h = {}, degree {:?})", t.h, t.degree),
            None => f.write_str("TableCache(empty)"),
        }
    }
}

/// The TS observer: its vertex matrices (precomputed) and its current estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct TsObserver {
    bounds: PremiseBounds,
    /// `A_i - L_i C`, per vertex.
    closed: [Matrix5; 2],
    /// `L_i`, per vertex.
    l: [SMatrix<f64, 5, 2>; 2],
    /// `B`: only its second entry, `1/(m l^2)`, is non-zero.
    b: State,
    /// Balances every blend of `closed` for [`expm`].
    balance: Balance<5>,
    x: State,
    method: StepMethod,
    table: TableCache,
}

/// Vertex model `A_i` for premise value `z_i`.
pub fn vertex_matrix(model: &NominalModel, z_i: f64) -> Matrix5 {
    let mut a = Matrix5::zeros();
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -model.gravity_over_length() * z_i;
    a[(1, 2)] = 1.0 / model.inertia();
    a[(2, 3)] = 1.0;
    a[(3, 4)] = 1.0;
    a
}

/// Output matrix `C = [I_2 0]`.
pub fn output_matrix() -> SMatrix<f64, 2, 5> {
    let mut c = SMatrix::<f64, 2, 5>::zeros();
    c[(0, 0)] = 1.0;
    c[(1, 1)] = 1.0;
    c
}

impl TsObserver {
    /// Observer for `model` with premise `bounds` and the `L_i` of `gains`, starting
    /// from estimate `x0`.
    pub fn new(model: &NominalModel, bounds: PremiseBounds, gains: &Gains, x0: State) -> Self {
        let c = output_matrix();
        let vertices = bounds.vertices();
        let closed = [0, 1].map(|i| vertex_matrix(model, vertices[i]) - gains.l[i] * c);
        let mut b = State::zeros();
        b[1] = 1.0 / model.inertia();
        // |sum w_i M_i| <= max_i |M_i| entrywise, so one scaling serves every blend.
        let envelope = closed[0].abs().sup(&closed[1].abs());
        TsObserver {
            bounds,
            closed,
            l: gains.l,
            b,
            balance: Balance::of(&envelope),
            x: x0,
            method: StepMethod::default(),
            table: TableCache::default(),
        }
    }

    /// How steps are taken (default [`StepMethod::Interpolated`]).
    pub fn method(&self) -> StepMethod {
        self.method
    }

    /// Chooses how steps are taken.
    pub fn set_method(&mut self, method: StepMethod) {
        self.method = method;
    }

    /// The degree of the premise interpolant used at step length `h` and its error
    /// bound (see the module documentation), or `None` when steps of this length take
    /// the exponential. Builds the table for `h` if needed.
    pub fn interpolant(&mut self, h: f64) -> Result<Option<(usize, f64)>, ExpmError> {
        let t = self.table_for(h)?;
        Ok(t.degree.map(|n| (n, t.bound)))
    }

    /// Current estimate.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Replaces the estimate (initialisation, FMU state restore).
    pub fn set_state(&mut self, x: State) {
        self.x = x;
    }

    /// Blended `(M, L_w)` for memberships `w`.
    fn blend(&self, w: &Memberships) -> (Matrix5, SMatrix<f64, 5, 2>) {
        (
            self.closed[0] * w.w[0] + self.closed[1] * w.w[1],
            self.l[0] * w.w[0] + self.l[1] * w.w[1],
        )
    }

    /// Continuous-time right-hand side `x_hat'` at estimate `x` for measurement
    /// `y = (th, th')` and robot torque `tau_r` (used by tests and by masters that want
    /// the derivative).
    pub fn derivative(&self, x: &State, y: [f64; 2], tau_r: f64) -> State {
        let w = self.bounds.memberships_of_angle(y[0]);
        let (m, l) = self.blend(&w);
        m * x + self.b * tau_r + l * SVector::<f64, 2>::from(y)
    }

    /// Advances the estimate by `h` seconds (`h > 0`), holding `y = (th, th')` and
    /// `tau_r` over the step, by the exact zero-order-hold discretisation described in
    /// the module documentation. Returns the memberships used, or why the exponential
    /// could not be taken (non-finite input, a step far too long): the estimate is then
    /// left as it was.
    pub fn step(&mut self, y: [f64; 2], tau_r: f64, h: f64) -> Result<Memberships, ExpmError> {
        let w = self.bounds.memberships_of_angle(y[0]);
        let (m, l) = self.blend(&w);
        let v = self.b * tau_r + l * SVector::<f64, 2>::from(y);
        let vb = self.balance.to_balanced(&(v * h));
        let xb = self.balance.to_balanced(&self.x);
        let next = match self.method {
            StepMethod::Interpolated if h.is_finite() && vb.iter().all(|x| x.is_finite()) => {
                // The step of h as one of h - hk along the flow (first order: off by
                // (h - hk)^2 |M (M x + v)| / 2, below 2^-60 of the state), then the
                // tabulated one of hk.
                let hk = step_key(h);
                let (xb1, vk) = if h != hk {
                    let x1 = self.x + (m * self.x + v) * (h - hk);
                    (
                        self.balance.to_balanced(&x1),
                        self.balance.to_balanced(&(v * hk)),
                    )
                } else {
                    (xb, vb)
                };
                let t = self.table_for(h)?;
                match t.degree {
                    Some(n) => clenshaw(&t.coef[..=n], w.w[1] - w.w[0], &xb1, &vk),
                    None => exact_step(&self.balance.apply(&(m * h)), &xb, &vb)?,
                }
            }
            _ => exact_step(&self.balance.apply(&(m * h)), &xb, &vb)?,
        };
        self.x = self.balance.from_balanced(&next);
        Ok(w)
    }

    /// The table for step length [`step_key`]`(h)`, built if the cached one is for
    /// another.
    fn table_for(&mut self, h: f64) -> Result<&StepTable, ExpmError> {
        let h = step_key(h);
        if self.table.0.as_ref().is_none_or(|t| t.h != h) {
            self.table.0 = Some(self.build_table(h)?);
        }
        Ok(self.table.0.as_ref().expect("just built"))
    }

    /// The Chebyshev interpolant of `[Phi | Psi](s)` at step `h` (module documentation).
    fn build_table(&self, h: f64) -> Result<StepTable, ExpmError> {
        let half = |a: Matrix5, b: Matrix5| self.balance.apply(&((a * h) * 0.5 + (b * h) * 0.5));
        let mc = half(self.closed[0], self.closed[1]);
        let md = half(-self.closed[0], self.closed[1]);
        let mut table = StepTable {
            h,
            degree: None,
            bound: f64::INFINITY,
            coef: [StepMatrix::zeros(); MAX_DEGREE + 1],
        };
        let (nc, nd) = (norm1(&mc), norm1(&md));
        if !(nc.is_finite() && nd.is_finite()) {
            return Err(ExpmError::NotFinite);
        }
        let Some((n, bound)) = degree_for(nc, nd) else {
            return Ok(table);
        };
        // Values at the Chebyshev points s_j = cos(pi j / n) (j = 0: s = 1, vertex 1;
        // j = n: s = -1, vertex 0), then the coefficients by the discrete cosine sum
        // (first and last terms halved, and so are c_0 and c_n).
        let mut values = [StepMatrix::zeros(); MAX_DEGREE + 1];
        for (j, value) in values.iter_mut().enumerate().take(n + 1) {
            let s = if 2 * j == n {
                0.0
            } else {
                (PI * j as f64 / n as f64).cos()
            };
            let mb = mc + md * s;
            for k in 0..5 {
                let mut e = State::zeros();
                e[k] = 1.0;
                // [Phi | Phi e_k + Psi e_k] from one exponential; Phi from the last.
                let (phi, gamma) = exact_matrices(&mb, &e)?;
                value.fixed_view_mut::<5, 1>(0, 5 + k).copy_from(&gamma);
                if k == 4 {
                    value.fixed_view_mut::<5, 5>(0, 0).copy_from(&phi);
                }
            }
        }
        for k in 0..=n {
            let mut c = StepMatrix::zeros();
            for (j, value) in values.iter().enumerate().take(n + 1) {
                let f = if j == 0 || j == n { 0.5 } else { 1.0 };
                c += value * (f * (PI * (j * k) as f64 / n as f64).cos());
            }
            let f = if k == 0 || k == n { 1.0 } else { 2.0 };
            table.coef[k] = c * (f / n as f64);
        }
        table.degree = Some(n);
        table.bound = bound;
        Ok(table)
    }
}

/// `h` rounded to the nearest float with 30 significant bits (the low 22 of the 52
/// mantissa bits cleared, rounding half up): the step length the interpolated step
/// takes, so that lengths differing only in their last bits share one table (module
/// documentation). For finite positive `h`; the carry of the rounding moves into the
/// exponent as it should.
pub fn step_key(h: f64) -> f64 {
    const LOW: u32 = 22;
    let bits = h.to_bits();
    f64::from_bits((bits + (1 << (LOW - 1))) & !((1u64 << LOW) - 1))
}

/// The least degree `n` (at least 2, at most [`MAX_DEGREE`]) whose interpolation error
/// bound `4 exp(nc + a_rho nd) rho^-n / (rho - 1)`, minimised over `rho` on a grid,
/// is at most [`INTERPOLATION_TOLERANCE`], with that bound; `nc`, `nd` are the
/// balanced 1-norms of `h M_c` and `h M_d`.
fn degree_for(nc: f64, nd: f64) -> Option<(usize, f64)> {
    (2..=MAX_DEGREE).find_map(|n| {
        let bound = (1..=400)
            .map(|i| {
                let rho = 1.0 + i as f64 * 0.05 * (1.0 + i as f64 * 0.05);
                let a = 0.5 * (rho + 1.0 / rho);
                4.0 * (nc + a * nd - n as f64 * rho.ln()).exp() / (rho - 1.0)
            })
            .fold(f64::INFINITY, f64::min);
        (bound <= INTERPOLATION_TOLERANCE).then_some((n, bound))
    })
}

/// `sum_k c_k T_k(s)` applied to `(xb, vb)` by Clenshaw's recurrence on the 5-vectors
/// `c_k (xb, vb)`.
fn clenshaw(coef: &[StepMatrix], s: f64, xb: &State, vb: &State) -> State {
    let mut z = SVector::<f64, 10>::zeros();
    z.fixed_rows_mut::<5>(0).copy_from(xb);
    z.fixed_rows_mut::<5>(5).copy_from(vb);
    let (mut b1, mut b2) = (State::zeros(), State::zeros());
    for c in coef[1..].iter().rev() {
        let b0 = c * z + b1 * (2.0 * s) - b2;
        b2 = b1;
        b1 = b0;
    }
    coef[0] * z + b1 * s - b2
}

/// `(Phi_b, Phi_b x_b ... )`: the exact step's `Phi_b` and `Gamma_b = Psi_b vb` for the
/// balanced `mb = D^-1 h M D` and `vb = D^-1 h v`.
///
/// xi = (x, 1): xi' = [[M, v], [0, 0]] xi, so xi(h) = exp(h [[M, v], [0, 0]]) xi(0).
/// In balanced coordinates x = D xb, and the constant 1 scaled by a power of two `c`
/// that keeps the last column from dominating the norm (its row is zero, so any `c` is
/// a similarity): exp(h [[Mb, vb / c], [0, 0]]) = [[Phi_b, Gamma_b / c], [0, 1]].
fn exact_matrices(mb: &Matrix5, vb: &State) -> Result<(Matrix5, State), ExpmError> {
    let (col, norm) = (vb.abs().sum(), norm1(mb));
    let c = if col > norm && norm > 0.0 {
        2f64.powi((col / norm).log2().ceil() as i32)
    } else {
        1.0
    };
    let mut aug = Matrix6::zeros();
    aug.fixed_view_mut::<5, 5>(0, 0).copy_from(mb);
    aug.fixed_view_mut::<5, 1>(0, 5).copy_from(&(vb / c));
    let e = expm(&aug)?;
    Ok((
        e.fixed_view::<5, 5>(0, 0).into_owned(),
        e.fixed_view::<5, 1>(0, 5) * c,
    ))
}

/// The exact step in balanced coordinates: `Phi_b xb + Gamma_b`.
fn exact_step(mb: &Matrix5, xb: &State, vb: &State) -> Result<State, ExpmError> {
    let (phi, gamma) = exact_matrices(mb, vb)?;
    Ok(phi * xb + gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_model() -> NominalModel {
        NominalModel {
            mass: 1.53,
            length: 0.21,
            gravity: 9.81,
        }
    }

    const BOUNDS: PremiseBounds = PremiseBounds {
        z_min: -0.217,
        z_max: 1.0,
    };

    fn spectral_abscissa(a: &Matrix5) -> f64 {
        a.complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn published_gains_meet_decay_rate_15_with_one_over_m_l2() {
        let obs = TsObserver::new(&paper_model(), BOUNDS, &Gains::published(), State::zeros());
        for m in &obs.closed {
            let a = spectral_abscissa(m);
            assert!(a < -15.0, "spectral abscissa {a}");
        }
    }

    #[test]
    fn printed_g_over_l_entry_misses_the_decay_rate() {
        // The fixture behind the typo: with g/l in row 2, column 3 a vertex has a pole
        // to the right of -15.
        let model = paper_model();
        let gains = Gains::published();
        let worst = [0, 1]
            .map(|i| {
                let mut a = vertex_matrix(&model, BOUNDS.vertices()[i]);
                a[(1, 2)] = model.gravity_over_length();
                spectral_abscissa(&(a - gains.l[i] * output_matrix()))
            })
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst > -15.0, "worst abscissa {worst}");
    }

    #[test]
    fn zoh_step_is_exact_for_held_inputs() {
        // With y and tau_r held, one exact step must equal a fine RK4 integration of the
        // same LTI system.
        let obs0 = TsObserver::new(
            &paper_model(),
            BOUNDS,
            &Gains::published(),
            State::from_column_slice(&[0.1, -0.2, 0.5, 0.0, 1.0]),
        );
        let (y, tau_r) = ([0.8, 0.3], 1.7);
        for h in [1e-3, 1e-2, 0.05] {
            let mut obs = obs0.clone();
            obs.step(y, tau_r, h).unwrap();
            let n = 20_000;
            let dt = h / n as f64;
            let mut x = *obs0.state();
            for _ in 0..n {
                let k1 = obs0.derivative(&x, y, tau_r);
                let k2 = obs0.derivative(&(x + k1 * (dt / 2.0)), y, tau_r);
                let k3 = obs0.derivative(&(x + k2 * (dt / 2.0)), y, tau_r);
                let k4 = obs0.derivative(&(x + k3 * dt), y, tau_r);
                x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            }
            let err = (obs.state() - x).abs().max() / x.abs().max();
            assert!(err < 1e-9, "h = {h}: relative error {err}");
        }
    }

    #[test]
    fn explicit_euler_would_diverge_at_10_ms_but_the_exact_step_contracts() {
        let obs = TsObserver::new(&paper_model(), BOUNDS, &Gains::published(), State::zeros());
        let h = 0.01;
        let rho_euler = obs
            .closed
            .iter()
            .map(|m| {
                (Matrix5::identity() + m * h)
                    .complex_eigenvalues()
                    .iter()
                    .map(|l| l.norm())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        // Vertex 1 (z = 1, poles -63 +- 117j) takes explicit Euler outside the unit circle.
        assert!(rho_euler > 1.0, "Euler spectral radius {rho_euler}");
        for m in &obs.closed {
            let exact = (m * h).exp();
            let rho = exact
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max);
            assert!(rho < (-15.0 * h).exp(), "exact spectral radius {rho}");
        }
    }

    /// True nominal plant under a smooth robot torque and the default human torque,
    /// integrated by RK4 at 0.05 ms, observed with communication step `h`; returns
    /// (time, tau_h, tau_h_hat) at communication points.
    fn observe(h: f64, t_end: f64, method: StepMethod) -> Vec<(f64, f64, f64)> {
        let model = paper_model();
        let tau_h = |t: f64| 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
        // A robot torque that holds the arm up and moves it: sampled-and-held, as a
        // controller output would be.
        let tau_r = |t: f64| model.gravity_torque() * 0.8 * (0.5 * t).sin() + 0.3;
        let mut obs = TsObserver::new(&model, BOUNDS, &Gains::published(), State::zeros());
        obs.set_method(method);
        let mut x = [0.0_f64, 0.0];
        let steps = (t_end / h).round() as usize;
        let sub = (h / 5e-5).round() as usize;
        let dt = h / sub as f64;
        let mut out = Vec::with_capacity(steps);
        for k in 0..steps {
            let t = k as f64 * h;
            let u = tau_r(t);
            obs.step(x, u, h).unwrap();
            let f = |s: f64, x: [f64; 2]| {
                [
                    x[1],
                    (u + tau_h(s) - model.gravity_torque() * x[0].sin()) / model.inertia(),
                ]
            };
            for j in 0..sub {
                let s = t + j as f64 * dt;
                let k1 = f(s, x);
                let k2 = f(
                    s + dt / 2.0,
                    [x[0] + dt / 2.0 * k1[0], x[1] + dt / 2.0 * k1[1]],
                );
                let k3 = f(
                    s + dt / 2.0,
                    [x[0] + dt / 2.0 * k2[0], x[1] + dt / 2.0 * k2[1]],
                );
                let k4 = f(s + dt, [x[0] + dt * k3[0], x[1] + dt * k3[1]]);
                for i in 0..2 {
                    x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            out.push((t + h, tau_h(t + h), obs.state()[2]));
        }
        out
    }

    fn relative_rms_after(samples: &[(f64, f64, f64)], t0: f64) -> f64 {
        let late: Vec<_> = samples.iter().filter(|s| s.0 > t0).collect();
        let err = late.iter().map(|s| (s.1 - s.2).powi(2)).sum::<f64>();
        let sig = late.iter().map(|s| s.1.powi(2)).sum::<f64>();
        (err / sig).sqrt()
    }

    /// The degrees the module documentation states, and where the table gives way.
    #[test]
    fn interpolant_degrees() {
        let mut obs = TsObserver::new(&paper_model(), BOUNDS, &Gains::published(), State::zeros());
        let degree = |o: &mut TsObserver, h: f64| o.interpolant(h).unwrap().map(|d| d.0);
        assert_eq!(degree(&mut obs, 1e-3), Some(8));
        assert_eq!(degree(&mut obs, 1e-2), Some(14));
        assert!(degree(&mut obs, 0.02).is_some());
        assert_eq!(degree(&mut obs, 0.05), None);
        for h in [1e-4, 1e-3, 1e-2] {
            let (_, bound) = obs.interpolant(h).unwrap().unwrap();
            assert!(bound <= INTERPOLATION_TOLERANCE, "{h}: {bound}");
        }
    }

    /// One interpolated step against the exact one, for steps up to 20 ms, premises
    /// over the whole sector and beyond (clamped), and states and inputs spanning
    /// several orders of magnitude: the balanced difference stays within the stated
    /// bound times `||x_b||_1 + ||h v_b||_1`, plus the rounding of both evaluations
    /// (taken as 2^-47 of that scale, 64 units in the last place; the largest difference
    /// seen here is 3.7e-15 of it, at 10 ms, with bounds of 9e-18 to 7e-16: rounding).
    #[test]
    fn interpolated_step_is_within_its_bound() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut rand = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst: f64 = 0.0;
        for h in [1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2] {
            let mut fast =
                TsObserver::new(&paper_model(), BOUNDS, &Gains::published(), State::zeros());
            let (_, bound) = fast.interpolant(h).unwrap().expect("tabulated");
            let mut exact = fast.clone();
            exact.set_method(StepMethod::Exact);
            for k in 0..400 {
                let mag = 10f64.powi(k % 5 - 2);
                let x0 = State::from_fn(|_, _| rand() * mag);
                let th = 5.0 * rand();
                let y = [th, 3.0 * rand()];
                let tau_r = 20.0 * rand();
                fast.set_state(x0);
                exact.set_state(x0);
                fast.step(y, tau_r, h).unwrap();
                exact.step(y, tau_r, h).unwrap();
                let bal = &exact.balance;
                let (_, l) = exact.blend(&BOUNDS.memberships_of_angle(th));
                let v = exact.b * tau_r + l * SVector::<f64, 2>::from(y);
                let scale =
                    bal.to_balanced(&x0).abs().sum() + bal.to_balanced(&(v * h)).abs().sum();
                let diff = bal.to_balanced(&(fast.state() - exact.state())).abs().sum();
                let allowed = (bound + 2f64.powi(-47)) * scale;
                assert!(diff <= allowed, "h {h}, case {k}: {diff:e} > {allowed:e}");
                worst = worst.max(diff / scale);
            }
        }
        // And it is not trivially met: the two differ (by rounding) somewhere.
        assert!(worst > 0.0 && worst < 2f64.powi(-47), "{worst:e}");
    }

    /// Steps computed as `t_{k+1} - t_k` (as the orchestrator passes them) vary in their
    /// last bits; they share one table (its key is `h`'s 30-bit rounding) and step as
    /// the exact exponential of each length does.
    #[test]
    fn jittered_step_lengths_share_a_table_and_stay_exact() {
        let h = 1e-3;
        let new = || TsObserver::new(&paper_model(), BOUNDS, &Gains::published(), State::zeros());
        // Interpolated and exact, each with the master's lengths and with h itself.
        let mut obs = [new(), new(), new(), new()];
        obs[2].set_method(StepMethod::Exact);
        obs[3].set_method(StepMethod::Exact);
        let mut worst = [0.0_f64; 3]; // |jittered - exact|, |constant - exact|, |jittered - constant|
        let mut jittered = 0;
        for k in 0..5000u32 {
            let (t0, t1) = (f64::from(k) * h, f64::from(k + 1) * h);
            let hj = t1 - t0;
            jittered += usize::from(hj != h);
            assert_eq!(step_key(hj), step_key(h), "step {k}: {hj:e}");
            let th = 1.57 * (t0 + 4.712).sin() + 1.5;
            let y = [th, 1.57 * (t0 + 4.712).cos()];
            for (o, len) in obs.iter_mut().zip([hj, h, hj, h]) {
                o.step(y, 3.0 * th.sin(), len).unwrap();
            }
            let d = |a: usize, b: usize| (obs[a].state() - obs[b].state()).abs().max();
            for (w, x) in worst.iter_mut().zip([d(0, 2), d(1, 3), d(0, 1)]) {
                *w = w.max(x);
            }
        }
        // The master's lengths do vary (else this shows nothing)...
        assert!(jittered > 1000, "{jittered}");
        // ...the estimate follows the exact one as closely with them as with h itself
        // (the interpolant's own error, 2.8e-11 of a unit state here, as measured)...
        assert!(worst[0] <= 2.0 * worst[1], "{worst:?}");
        // ...and they move it by rounding only (the exact estimate moves by 3e-12).
        assert!(worst[2] < 1e-11, "{worst:?}");
        let t = obs[0].table.0.as_ref().expect("built");
        assert_eq!(t.h, step_key(h));
    }

    /// A whole estimate, interpolated and exact, at 1 and 10 ms: the same to 1e-12 of
    /// the torque's scale.
    #[test]
    fn interpolated_estimate_follows_the_exact_one() {
        for h in [1e-3, 1e-2] {
            let fast = observe(h, 5.0, StepMethod::Interpolated);
            let exact = observe(h, 5.0, StepMethod::Exact);
            let worst = fast
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a.2 - b.2).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-12, "h {h}: {worst:e}");
        }
    }

    #[test]
    fn estimate_converges_at_1_ms() {
        let samples = observe(1e-3, 10.0, StepMethod::Interpolated);
        let r = relative_rms_after(&samples, 2.0);
        assert!(r < 0.01, "relative RMS error {r}");
        // It starts from a zero estimate, so early on it is wrong.
        assert!(relative_rms_after(&samples[..50], 0.0) > 0.2);
    }

    #[test]
    fn estimate_error_shrinks_with_the_step() {
        // The hold of y over a step is the only approximation: its cost falls like h^2.
        let e2 = relative_rms_after(&observe(2e-3, 10.0, StepMethod::Interpolated), 2.0);
        let e5 = relative_rms_after(&observe(5e-3, 10.0, StepMethod::Interpolated), 2.0);
        assert!(e2 < e5 / 4.0, "2 ms: {e2}, 5 ms: {e5}");
    }

    #[test]
    fn estimate_stays_stable_at_10_ms() {
        // 10 ms is past the point where explicit Euler diverges. The estimate must stay
        // bounded and not grow: its error over the last 10 s is no larger than over
        // 2..10 s, and the human torque is still recognisably tracked (the hold of the
        // measurement over 10 ms costs about 35 % relative RMS error here, against 0.3 %
        // at 1 ms; the decay and the h^2 trend are checked above).
        let samples = observe(1e-2, 20.0, StepMethod::Interpolated);
        assert!(samples.iter().all(|s| s.2.is_finite() && s.2.abs() < 5.0));
        let window = |a: f64, b: f64| {
            let w: Vec<_> = samples
                .iter()
                .filter(|s| s.0 > a && s.0 <= b)
                .copied()
                .collect();
            relative_rms_after(&w, a)
        };
        let (early, late) = (window(2.0, 10.0), window(10.0, 20.0));
        assert!(
            late < 1.5 * early && late < 0.5,
            "2-10 s: {early}, 10-20 s: {late}"
        );
    }
}
