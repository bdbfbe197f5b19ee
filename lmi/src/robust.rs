//! Robust PDC design: parametric uncertainty as a polytope, H-infinity attenuation
//! (bounded real lemma) and an input bound on an ellipsoid of initial errors, with
//! their certificates for given gains.
//!
//! # Uncertainty polytope
//!
//! The plant's parameters are known only within ranges. When the model is affine in
//! parameters `theta` that lie in a box, every admissible model is a convex blend of the
//! models at the box's corners (the *parameter vertices* `j`), and these corners enter
//! the LMIs beside the premise vertices (Tanaka and Wang, *Fuzzy Control Systems Design
//! and Analysis*, 2001, ch. 2 and 3, robust stabilisation). The gains can be scheduled
//! only on what is measured, the premises, not on the unknown parameters:
//!
//! ```text
//! x' = sum_j mu_j sum_i sum_k w_i w_k (A_i^j + B_i^j F_k) x + B_w^j w,   z = C_z x
//! ```
//!
//! With `X = P^-1`, `M_k = F_k X`, `Y_ik^j = He(A_i^j X + B_i^j M_k) + 2 alpha X`, the
//! conditions are Tanaka's relaxed ones at every parameter vertex with one common `X`:
//!
//! ```text
//! Y_ii^j < 0,   Y_ik^j + Y_ki^j <= 0  (i < k),   every j                          (R)
//! ```
//!
//! They are affine in `(A^j, B^j)`, so they hold for every blend `mu`, also for
//! parameters that vary in time within the box. For the elbow (`elbow_lmi::robust`) the
//! parameters are `g/l` and `1/(m l^2)` (gravity torque over inertia, inverse inertia):
//! the box of these two over `m in [m_min, m_max]`, `l in [l_min, l_max]` contains every
//! `(m, l)` of the ranges (a conservative cover: the true set is curved).
//!
//! # H-infinity attenuation (bounded real lemma)
//!
//! The disturbance `w` (for the elbow the torque-estimation error `tau_h - tau_h^` and
//! the torque of the model mismatch, both entering like the robot's torque,
//! `B_w^j = B^j`) and the performance output `z = C_z x` (the angle error). The LMI
//!
//! ```text
//! [[He(A_i^j X + B_i^j M_k), B_w^j, X C_z^T],
//!  [B_w^j^T,                 -g I,  0      ],
//!  [C_z X,                   0,     -g I   ]]  =: Psi_ik^j < 0,   Psi_ik^j + Psi_ki^j <= 0
//! ```
//!
//! at every parameter vertex (the same relaxation) proves `||z||_2 < g ||w||_2` from
//! zero initial error for every blend (congruence with `diag(P, I, I)` gives the bounded
//! real lemma in its `P` form; Schur on the last block and `P' = g P` its textbook form).
//! `g` is bounded (given) or minimised. Minimising needs a bound on the gains (an input
//! bound): with a matched disturbance, as the elbow's, high gain makes `g` as small as
//! wished and the infimum 0 is not attained.
//!
//! # Input bound on an ellipsoid of initial errors
//!
//! Tanaka and Wang's input-constraint LMIs (ch. 3): for the region
//! `E = { x : x^T X^-1 x <= 1 }`, invariant since `V = x^T P x` decreases,
//!
//! ```text
//! [[1, x_0^T], [x_0, X]] >= 0                 x_0 in E        (every corner of the box)
//! [[X, M_k^T], [M_k, u_max^2 I]] >= 0          |F_k x| <= u_max on E
//! ```
//!
//! so `|u(t)| <= sum_k w_k |F_k x(t)| <= u_max` for every `t` from every initial error in
//! the box `|x_0,i| <= h_i` (the user's half-widths). The region is stated as `P` and a
//! level: `E_rho = { x : x^T P x <= rho }`, the largest level on which the bound holds,
//! and the factor `s` by which the box can be scaled and stay inside (`s >= 1` when the
//! design met the request). For the elbow, `u` is the PDC part of the law,
//! `tau_robot = m l^2 th_d'' + m g l sin(th_d) - tau_h^ - u`: a bound `tau_max` on
//! `tau_robot` leaves `u_max = tau_max - max |feedforward - tau_h^|` to the feedback.
//!
//! # Certificates
//!
//! Every design is re-verified from `P = X^-1` by closed forms ([`decay_with`],
//! [`gamma_with`], [`region_with`]) that do not trust the solver. For gains brought by
//! the user, [`certify_robust`] searches a Lyapunov matrix for each property separately
//! (largest decay, smallest `g`, largest region) and re-verifies each with the same
//! closed forms.

use nalgebra::{DMatrix, DVector};

use crate::check::{certify, controller_conditions, decay_with, Certificate, Condition};
use crate::error::{check_finite, LmiError};
use crate::linexpr::{Affine, LinMat};
use crate::pdc::{add_gain_regulariser, pairs, Pairing};
use crate::scaling::Scaling;
use crate::sdp::{Sdp, SdpOutcome};
use crate::ts::TsModel;

/// Margin of the strict inequalities in the scaled problems (entries of order one).
const EPS: f64 = 1e-4;

/// A TS model with parametric uncertainty: one TS model per parameter vertex (same
/// premises, same dimensions), the disturbance input per parameter vertex and the
/// performance output.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainModel {
    /// The TS model at each corner of the parameter box.
    pub vertices: Vec<TsModel>,
    /// `B_w^j` (`n x q`), one per parameter vertex.
    pub bw: Vec<DMatrix<f64>>,
    /// `C_z` (`r x n`).
    pub cz: DMatrix<f64>,
}

impl UncertainModel {
    /// Checks that the parameter vertices share premises and dimensions.
    pub fn new(
        vertices: Vec<TsModel>,
        bw: Vec<DMatrix<f64>>,
        cz: DMatrix<f64>,
    ) -> Result<Self, LmiError> {
        let Some(first) = vertices.first() else {
            return Err(LmiError::InvalidInput(
                "an uncertain model needs at least one parameter vertex".into(),
            ));
        };
        let (n, m, nv) = (first.nx(), first.nu(), first.nvertices());
        if bw.len() != vertices.len() {
            return Err(LmiError::InvalidInput(format!(
                "{} parameter vertices but {} disturbance matrices B_w",
                vertices.len(),
                bw.len()
            )));
        }
        let q = bw[0].ncols();
        for (j, (v, b)) in vertices.iter().zip(&bw).enumerate() {
            if v.premises != first.premises || v.nx() != n || v.nu() != m || v.nvertices() != nv {
                return Err(LmiError::InvalidInput(format!(
                    "parameter vertex {j}: premises or dimensions differ from vertex 0"
                )));
            }
            if b.shape() != (n, q) || q == 0 {
                return Err(LmiError::InvalidInput(format!(
                    "B_w of parameter vertex {j} is {:?}, expected ({n}, {q} > 0)",
                    b.shape()
                )));
            }
            check_finite(&format!("B_w of parameter vertex {j}"), b)?;
        }
        if cz.ncols() != n || cz.nrows() == 0 {
            return Err(LmiError::InvalidInput(format!(
                "C_z is {:?}, expected (outputs, {n})",
                cz.shape()
            )));
        }
        check_finite("C_z", &cz)?;
        Ok(UncertainModel { vertices, bw, cz })
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.vertices[0].nx()
    }

    /// Number of premise vertices (= number of gains).
    pub fn npremise_vertices(&self) -> usize {
        self.vertices[0].nvertices()
    }

    /// The closed-loop conditions of gains `F_k` at every parameter vertex and Tanaka
    /// pair, each with the index of its parameter vertex.
    pub fn conditions(&self, gains: &[DMatrix<f64>]) -> Vec<(usize, Condition)> {
        self.vertices
            .iter()
            .enumerate()
            .flat_map(|(j, v)| {
                controller_conditions(&v.a, &v.b, gains, Pairing::Tanaka)
                    .into_iter()
                    .map(move |mut c| {
                        c.label = format!("parameter vertex {j}: {}", c.label);
                        (j, c)
                    })
            })
            .collect()
    }

    /// Checks that there is one `m x n` finite gain per premise vertex.
    pub fn check_gains(&self, gains: &[DMatrix<f64>]) -> Result<(), LmiError> {
        let (n, m) = (self.nx(), self.vertices[0].nu());
        if gains.len() != self.npremise_vertices() {
            return Err(LmiError::InvalidInput(format!(
                "{} premise vertices need as many gains, got {}",
                self.npremise_vertices(),
                gains.len()
            )));
        }
        for (k, f) in gains.iter().enumerate() {
            if f.shape() != (m, n) {
                return Err(LmiError::InvalidInput(format!(
                    "F_{k} is {:?}, expected ({m}, {n})",
                    f.shape()
                )));
            }
            check_finite(&format!("F_{k}"), f)?;
        }
        Ok(())
    }
}

/// What to ask of the L2 gain from `w` to `z`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Attenuation {
    /// The smallest certified gain (needs an input bound, see the module documentation).
    Minimise,
    /// A certified gain below this bound.
    Bound(f64),
}

/// `|u| <= u_max` on a region containing the box of initial errors `|x_0,i| <= h_i`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InputBound {
    /// Bound on the feedback input (single-input systems).
    pub u_max: f64,
    /// Half-widths `h_i > 0` of the box of initial errors (one per state).
    pub initial_errors: Vec<f64>,
}

/// A certified region: the ellipsoid `x^T P x <= level` on which `|u| <= u_max`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Region {
    /// The input bound.
    pub u_max: f64,
    /// The Lyapunov matrix `P` of the ellipsoid (row-major rows).
    pub lyapunov: Vec<Vec<f64>>,
    /// The largest level `rho` of `{ x^T P x <= rho }` on which every `|F_k x| <= u_max`.
    pub level: f64,
    /// The box's half-widths it was measured with.
    pub initial_errors: Vec<f64>,
    /// The largest factor `s` with the box `|x_i| <= s h_i` inside the ellipsoid.
    pub box_scale: f64,
}

/// A robust controller synthesis problem.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustControllerProblem {
    /// The model at every parameter vertex.
    pub model: UncertainModel,
    /// Requested decay rate `alpha >= 0` (rad/s) at every vertex.
    pub decay: f64,
    /// Optional H-infinity attenuation.
    pub attenuation: Option<Attenuation>,
    /// Optional input bound.
    pub input_bound: Option<InputBound>,
}

/// Robust gains with their certificates (all re-verified from `P`).
#[derive(Debug, Clone, PartialEq)]
pub struct RobustDesign {
    /// `F_k`, one per premise vertex.
    pub gains: Vec<DMatrix<f64>>,
    /// `P = X^-1`.
    pub lyapunov: DMatrix<f64>,
    /// Decay rate `P` certifies at every parameter vertex and Tanaka pair.
    pub certified_decay: f64,
    /// L2 gain from `w` to `z` certified by the bounded real lemma's `P` (when an
    /// attenuation was asked; [`certify_gamma`] finds one for any gains).
    pub gamma: Option<f64>,
    /// The region of the input bound, if one was asked.
    pub region: Option<Region>,
    /// Clarabel's interior-point iterations.
    pub solver_iterations: u32,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Relative enlargement of the box of initial errors in the design's LMIs: the region
/// the design returns then contains the box itself (`box_scale >= 1`, verified) despite
/// the interior-point solver's tolerance, at a cost of 1e-5 in the box.
const BOX_MARGIN: f64 = 1e-5;

/// The corners of the box `|x_i| <= h_i` up to sign (`x` and `-x` give one constraint).
fn box_corners(h: &[f64]) -> Vec<DVector<f64>> {
    let n = h.len();
    (0..1usize << (n - 1))
        .map(|mask| {
            DVector::from_fn(n, |i, _| {
                if i > 0 && mask >> (i - 1) & 1 == 1 {
                    -h[i]
                } else {
                    h[i]
                }
            })
        })
        .collect()
}

fn validate_bound(b: &InputBound, n: usize, m: usize) -> Result<(), LmiError> {
    if m != 1 {
        return Err(LmiError::InvalidInput(format!(
            "an input bound is for single-input systems, this one has {m} inputs"
        )));
    }
    if !(b.u_max.is_finite() && b.u_max > 0.0) {
        return Err(LmiError::InvalidInput(format!(
            "input bound u_max must be finite and > 0, got {}",
            b.u_max
        )));
    }
    if b.initial_errors.len() != n
        || b.initial_errors
            .iter()
            .any(|h| !(h.is_finite() && *h > 0.0))
    {
        return Err(LmiError::InvalidInput(format!(
            "initial_errors: need {n} finite half-widths > 0, got {:?}",
            b.initial_errors
        )));
    }
    if n > 16 {
        return Err(LmiError::InvalidInput(format!(
            "a box of initial errors in {n} dimensions has too many corners"
        )));
    }
    Ok(())
}

/// The L2 gain from `w` to `z` that `P` certifies for the gains, by the bounded real
/// lemma in its textbook form `H^T P + P H + C_z^T C_z + P B_w B_w^T P / g^2 <= 0` for
/// every condition `H` (parameter vertex `j`): with `N = -(H^T P + P H + C_z^T C_z) > 0`
/// the smallest `g` is `sqrt(lambda_max(B_w^T P N^-1 P B_w))` (Schur complement); the
/// maximum over the conditions. `inf` if some `N` is not positive definite. (`P` here
/// carries its scale: the 3-block LMIs of the module documentation give it as `g P`.)
pub fn gamma_with(model: &UncertainModel, gains: &[DMatrix<f64>], p: &DMatrix<f64>) -> f64 {
    let mut g2: f64 = 0.0;
    let ctc = model.cz.transpose() * &model.cz;
    for (j, c) in model.conditions(gains) {
        let pn = -(c.h.transpose() * p + p * &c.h + &ctc);
        let pn = (&pn + pn.transpose()) * 0.5;
        let Some(chol) = pn.cholesky() else {
            return f64::INFINITY;
        };
        let pb = p * &model.bw[j];
        let s = pb.transpose() * chol.solve(&pb);
        let s = (&s + s.transpose()) * 0.5;
        g2 = g2.max(s.symmetric_eigenvalues().max());
    }
    g2.sqrt()
}

/// The input-bound region that `P` certifies for the gains: `None` if `P` does not
/// prove `V = x^T P x` non-increasing at every parameter vertex (then no sublevel set is
/// known invariant), else the level `rho = u_max^2 / max_k F_k P^-1 F_k^T` and the box
/// scale `s = sqrt(rho / max_corners c^T P c)`.
pub fn region_with(
    model: &UncertainModel,
    gains: &[DMatrix<f64>],
    p: &DMatrix<f64>,
    bound: &InputBound,
) -> Option<Region> {
    let conds: Vec<Condition> = model.conditions(gains).into_iter().map(|x| x.1).collect();
    if decay_with(&conds, p) < 0.0 {
        return None;
    }
    let pinv = p.clone().cholesky()?.inverse();
    let reach = gains
        .iter()
        .map(|f| (f * &pinv * f.transpose())[(0, 0)])
        .fold(0.0, f64::max);
    let level = if reach > 0.0 {
        bound.u_max * bound.u_max / reach
    } else {
        f64::INFINITY
    };
    let widest = box_corners(&bound.initial_errors)
        .iter()
        .map(|c| (c.transpose() * p * c)[(0, 0)])
        .fold(0.0, f64::max);
    Some(Region {
        u_max: bound.u_max,
        lyapunov: rows(p),
        level,
        initial_errors: bound.initial_errors.clone(),
        box_scale: (level / widest).sqrt(),
    })
}

/// Scales of a disturbance input and a performance output in balanced coordinates:
/// `w~ = gw w`, `z~ = gz z`, so that `B_w~ = D B_w / (omega gw)` and `C_z~ = gz C_z D^-1`
/// have largest entries 1, and `g = g~ gw / gz`.
struct IoScaling {
    bw: Vec<DMatrix<f64>>,
    cz: DMatrix<f64>,
    gw: f64,
    gz: f64,
}

fn io_scaling(model: &UncertainModel, s: &Scaling) -> IoScaling {
    let bw: Vec<DMatrix<f64>> = model
        .bw
        .iter()
        .map(|b| DMatrix::from_fn(b.nrows(), b.ncols(), |i, k| b[(i, k)] * s.d[i] / s.omega))
        .collect();
    let cz = DMatrix::from_fn(model.cz.nrows(), model.cz.ncols(), |i, k| {
        model.cz[(i, k)] / s.d[k]
    });
    let amax = |m: &DMatrix<f64>| m.amax();
    let gw = bw.iter().map(amax).fold(0.0, f64::max);
    let gw = if gw > 0.0 { gw } else { 1.0 };
    let gz = cz.amax();
    let gz = if gz > 0.0 { 1.0 / gz } else { 1.0 };
    IoScaling {
        bw: bw.iter().map(|b| b / gw).collect(),
        cz: cz * gz,
        gw,
        gz,
    }
}

/// The physical Lyapunov matrix of the textbook bounded real lemma ([`gamma_with`])
/// from the `P~` of the scaled 3-block LMI with `g~` in both blocks: the scaled system's
/// textbook matrix is `g~ P~`; back in physical units (state `D`, time `omega`, `w~ =
/// gw w`, `z~ = gz z`) it is `g~ D P~ D / (omega gz^2)`.
fn textbook_p(pt: &DMatrix<f64>, gamma_t: f64, s: &Scaling, io: &IoScaling) -> DMatrix<f64> {
    s.unscale_lyapunov(pt) * (gamma_t / (s.omega * io.gz * io.gz))
}

/// Multiply the state and input scales by `kappa` so that the box of initial errors,
/// in scaled coordinates, has largest half-width 1 (feasibility and gains unchanged:
/// `A~` and `B~` do not change).
fn rescale_for_box(s: &Scaling, h: &[f64]) -> Scaling {
    let widest = h
        .iter()
        .zip(s.d.iter())
        .map(|(h, d)| h * d)
        .fold(0.0, f64::max);
    let kappa = 1.0 / widest;
    Scaling {
        d: &s.d * kappa,
        g: &s.g * kappa,
        omega: s.omega,
    }
}

/// `[[a, b], [b^T, d]]` for constant or variable blocks.
fn sym2(a: &LinMat, b: &LinMat, d: &LinMat) -> LinMat {
    LinMat::block2(a, b, &b.t(), d)
}

/// The bounded real lemma's block for `Y = He(A X + B M)`:
/// * `g` minimised (a variable): `[[Y, Bw, X Cz^T], [Bw^T, -g I, 0], [Cz X, 0, -g I]]`;
/// * `g` given: `[[Y + (beta / g^2) Bw Bw^T, X Cz^T], [Cz X, -beta I]]` with a variable
///   `beta > 0` (Schur on the first form's `w` block after the congruence that trades
///   the scale of `X` for the split of `g^2` between the blocks: unlike the first form
///   it is homogeneous in `(X, M, beta)`, so `X~ >= I` normalises it as it does the decay
///   LMIs, and the regulariser keeps the gains moderate).
fn brl_block(y: &LinMat, bw: &DMatrix<f64>, xcz: &LinMat, gamma: &Gamma) -> LinMat {
    let (n, q, r) = (y.nrows(), bw.ncols(), xcz.ncols());
    match gamma {
        Gamma::Var(v) => {
            let minus_g = |k: usize| LinMat::scalar_identity(k, *v, -1.0);
            let top = sym2(y, &LinMat::constant(bw), &minus_g(q));
            // [X Cz^T; 0]: (n + q) x r
            let mut sel = DMatrix::zeros(n + q, n);
            sel.view_mut((0, 0), (n, n)).fill_with_identity();
            sym2(&top, &xcz.premul(&sel), &minus_g(r))
        }
        Gamma::Fixed { gamma, beta } => {
            let bbt = bw * bw.transpose() / (gamma * gamma);
            let yb = y.add(&beta_times(&bbt, *beta));
            sym2(&yb, xcz, &LinMat::scalar_identity(r, *beta, -1.0))
        }
    }
}

/// `beta C` for a constant matrix `C` and a scalar variable `beta`: the sum over the
/// columns `j` of `c_j beta e_j^T`.
fn beta_times(c: &DMatrix<f64>, beta: usize) -> LinMat {
    let n = c.nrows();
    let b1 = LinMat::scalar_identity(1, beta, 1.0);
    let mut acc = LinMat::zeros(n, c.ncols());
    for j in 0..c.ncols() {
        let ej = DMatrix::from_fn(1, c.ncols(), |_, k| if k == j { 1.0 } else { 0.0 });
        let col = DMatrix::from_fn(n, 1, |i, _| c[(i, j)]);
        acc = acc.add(&b1.premul(&col).postmul(&ej));
    }
    acc
}

/// How the L2 gain enters the LMIs (see [`brl_block`]); `gamma` in scaled units.
enum Gamma {
    Var(usize),
    Fixed { gamma: f64, beta: usize },
}

impl RobustControllerProblem {
    fn what(&self) -> String {
        let mut s = format!(
            "robust PDC controller over {} parameter vertices with decay rate {} rad/s",
            self.model.vertices.len(),
            self.decay
        );
        match self.attenuation {
            Some(Attenuation::Minimise) => s += ", smallest L2 gain",
            Some(Attenuation::Bound(g)) => s += &format!(", L2 gain < {g}"),
            None => {}
        }
        if let Some(b) = &self.input_bound {
            s += &format!(
                ", |u| <= {} from every initial error in the box {:?}",
                b.u_max, b.initial_errors
            );
        }
        s
    }

    fn validate(&self) -> Result<(), LmiError> {
        if !(self.decay.is_finite() && self.decay >= 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "controller decay rate must be finite and >= 0, got {}",
                self.decay
            )));
        }
        match self.attenuation {
            Some(Attenuation::Bound(g)) if !(g.is_finite() && g > 0.0) => {
                return Err(LmiError::InvalidInput(format!(
                    "the L2 gain bound must be finite and > 0, got {g}"
                )))
            }
            Some(Attenuation::Minimise) if self.input_bound.is_none() => {
                return Err(LmiError::InvalidInput(
                    "minimising the L2 gain needs an input bound: without one, high gain \
                     makes it as small as wished (the infimum is not attained)"
                        .into(),
                ))
            }
            _ => {}
        }
        if let Some(b) = &self.input_bound {
            validate_bound(b, self.model.nx(), self.model.vertices[0].nu())?;
        }
        Ok(())
    }

    /// Solve, re-verify every certificate from `P`, or explain. The smallest L2 gain is
    /// found in two stages: the 3-block form with `g` a variable (its `X` is also the
    /// input bound's ellipsoid, which couples the two and makes it conservative), then a
    /// bisection (to 1e-3 relative) on the bound `g` of the `beta` form below it.
    pub fn solve(&self) -> Result<RobustDesign, LmiError> {
        self.validate()?;
        let first = self.solve_once()?;
        if self.attenuation != Some(Attenuation::Minimise) {
            return Ok(first);
        }
        let (mut lo, mut hi) = (0.0, first.gamma.unwrap_or(f64::INFINITY));
        let mut best = first;
        let bounded = |g: f64| RobustControllerProblem {
            attenuation: Some(Attenuation::Bound(g)),
            ..self.clone()
        };
        while hi - lo > 1e-3 * hi {
            let mid = 0.5 * (lo + hi);
            match bounded(mid).solve_once() {
                Ok(d) => {
                    hi = d.gamma.unwrap_or(mid).min(mid);
                    best = d;
                }
                Err(_) => lo = mid,
            }
        }
        Ok(best)
    }

    fn solve_once(&self) -> Result<RobustDesign, LmiError> {
        let model = &self.model;
        let (n, m, nk) = (
            model.nx(),
            model.vertices[0].nu(),
            model.npremise_vertices(),
        );
        let all_a: Vec<DMatrix<f64>> = model.vertices.iter().flat_map(|v| v.a.clone()).collect();
        let all_b: Vec<DMatrix<f64>> = model.vertices.iter().flat_map(|v| v.b.clone()).collect();
        let mut s = Scaling::balance(&all_a, &all_b, self.decay);
        if let Some(b) = &self.input_bound {
            s = rescale_for_box(&s, &b.initial_errors);
        }
        let io = io_scaling(model, &s);
        let w = s.omega;
        // a relative margin on the rate, as the fast solves of `crate::pdc` have: the
        // verification from P must meet the request itself
        let alpha = self.decay * (1.0 + 1e-4) / w;
        let eye = |k: usize| LinMat::constant(&DMatrix::identity(k, k));

        let mut sdp = Sdp::new();
        let x = sdp.sym(n);
        let mk: Vec<LinMat> = (0..nk).map(|_| sdp.full(m, n)).collect();
        let gamma = match self.attenuation {
            // the 3-block form fixes the scale of X: only with an input bound, whose box
            // fixes it too (see `brl_block`)
            Some(Attenuation::Minimise) => {
                let v = sdp.vars(1);
                sdp.cost(v, 1.0);
                Some(Gamma::Var(v))
            }
            Some(Attenuation::Bound(g)) => Some(Gamma::Fixed {
                gamma: g * io.gz / io.gw,
                beta: sdp.vars(1),
            }),
            None => None,
        };
        // normalisation: X~ >= I for the decay LMIs alone (homogeneous in X, M);
        // with one the box fixes the scale (X~ >= diag((D h)^2) follows) and X~ > 0 only
        // needs a margin far below that
        let floor = match &self.input_bound {
            None => 1.0,
            Some(b) => {
                let hs = b.initial_errors.iter().zip(s.d.iter()).map(|(h, d)| h * d);
                1e-3 * hs.fold(f64::INFINITY, f64::min).powi(2)
            }
        };
        sdp.psd(x.add_scaled(&eye(n), -floor));
        let margin = EPS * floor.min(1.0);
        let xczt = x.postmul(&io.cz.transpose());
        for (j, v) in model.vertices.iter().enumerate() {
            let at: Vec<_> = v.a.iter().map(|a| s.state_matrix(a)).collect();
            let bt: Vec<_> = v.b.iter().map(|b| s.input_matrix(b)).collect();
            let ax_bm = |i: usize, k: usize| x.premul(&at[i]).add(&mk[k].premul(&bt[i]));
            for (i, k) in pairs(nk, Pairing::Tanaka) {
                // He(A_i X + B_i M_k) (+ the same for (k, i)), halved for i < k
                let he = if i == k {
                    ax_bm(i, i).he()
                } else {
                    ax_bm(i, k).he().add(&ax_bm(k, i).he()).scale(0.5)
                };
                let y = he.add_scaled(&x, 2.0 * alpha);
                sdp.psd(y.scale(-1.0).add_scaled(&eye(n), -margin));
                if let Some(g) = &gamma {
                    let blk = brl_block(&he, &io.bw[j], &xczt, g);
                    let k = blk.nrows();
                    sdp.psd(blk.scale(-1.0).add_scaled(&eye(k), -margin));
                }
            }
        }
        if let Some(b) = &self.input_bound {
            let ut = b.u_max * s.g[0];
            let u2 = LinMat::constant(&DMatrix::from_element(1, 1, ut * ut));
            for mkk in &mk {
                sdp.psd(sym2(&x, &mkk.t(), &u2));
            }
            let one = LinMat::constant(&DMatrix::from_element(1, 1, 1.0));
            // The corners enlarged by BOX_MARGIN, so that the solver's tolerance (about
            // 1e-6 relative) cannot leave the box itself outside the returned region.
            for c in box_corners(&b.initial_errors) {
                let ct = DMatrix::from_fn(n, 1, |i, _| c[i] * s.d[i] * (1.0 + BOX_MARGIN));
                sdp.psd(sym2(&one, &LinMat::constant(&ct.transpose()), &x));
            }
        }
        if !matches!(gamma, Some(Gamma::Var(_))) {
            add_gain_regulariser(&mut sdp, &x, &mk, n, m);
        }
        let (sol, iterations) = match sdp.solve() {
            SdpOutcome::Solved { x, iterations, .. } => (x, iterations),
            SdpOutcome::Infeasible => {
                return Err(LmiError::Infeasible {
                    asked: self.what(),
                    achievable: None,
                })
            }
            SdpOutcome::Failed(d) => {
                return Err(LmiError::Numerical {
                    asked: self.what(),
                    detail: d,
                })
            }
        };
        let xt = x.eval(&sol);
        let numerical = |detail: String| LmiError::Numerical {
            asked: self.what(),
            detail,
        };
        let Some(xinv) = xt.clone().try_inverse() else {
            return Err(numerical(
                "the Lyapunov matrix X returned is singular".into(),
            ));
        };
        let gains: Vec<DMatrix<f64>> = mk
            .iter()
            .map(|mkk| s.unscale_gain(&(mkk.eval(&sol) * &xinv)))
            .collect();
        let Some(p) = s.unscale_gram(&xt).try_inverse() else {
            return Err(numerical(
                "the Lyapunov matrix X returned is singular".into(),
            ));
        };
        let p = (&p + p.transpose()) * 0.5;
        // the textbook bounded-real-lemma matrix, from the scaled X~^-1 and g~
        let p_brl = gamma.as_ref().map(|g| {
            let gt = match g {
                Gamma::Var(v) => sol[*v],
                Gamma::Fixed { beta, .. } => sol[*beta],
            };
            textbook_p(&xinv, gt, &s, &io)
        });
        self.verify(gains, p, p_brl, iterations)
    }

    /// The closed-form certificates of `P`, checked against the request.
    fn verify(
        &self,
        gains: Vec<DMatrix<f64>>,
        p: DMatrix<f64>,
        p_brl: Option<DMatrix<f64>>,
        iterations: u32,
    ) -> Result<RobustDesign, LmiError> {
        let numerical = |detail: String| LmiError::Numerical {
            asked: self.what(),
            detail,
        };
        let conds: Vec<Condition> = self
            .model
            .conditions(&gains)
            .into_iter()
            .map(|x| x.1)
            .collect();
        let certified_decay = decay_with(&conds, &p);
        if certified_decay.is_nan() || certified_decay < self.decay * (1.0 - 1e-6) - 1e-9 {
            return Err(numerical(format!(
                "verification of the returned gains certifies only decay {certified_decay:.6}"
            )));
        }
        let gamma = p_brl.map(|pb| gamma_with(&self.model, &gains, &pb));
        if let Some(g) = gamma {
            let bound = match self.attenuation {
                Some(Attenuation::Bound(b)) => b * (1.0 + 1e-6),
                _ => f64::INFINITY,
            };
            if g.is_nan() || g > bound {
                return Err(numerical(format!(
                    "verification of the returned gains certifies only the L2 gain {g:.6e}"
                )));
            }
        }
        let region = match &self.input_bound {
            None => None,
            Some(b) => {
                let r = region_with(&self.model, &gains, &p, b);
                match r {
                    Some(r) if r.box_scale >= 1.0 => Some(r),
                    other => {
                        return Err(numerical(format!(
                            "verification of the returned gains: the box of initial errors \
                             is not inside the certified region ({other:?})"
                        )))
                    }
                }
            }
        };
        Ok(RobustDesign {
            gains,
            lyapunov: p,
            certified_decay,
            gamma,
            region,
            solver_iterations: iterations,
        })
    }
}

/// Certificates of given gains over every parameter vertex: the largest decay rate
/// (common Lyapunov matrix, [`crate::check::certify`]), the smallest L2 gain with a
/// common `P` (re-verified by [`gamma_with`]) and, if `bound` is given, the largest box
/// of initial errors (scaled `bound.initial_errors`) on whose ellipsoid `|u| <= u_max`
/// (re-verified by [`region_with`]).
pub fn certify_robust(
    model: &UncertainModel,
    gains: &[DMatrix<f64>],
    bound: Option<&InputBound>,
) -> RobustCertificates {
    let conds: Vec<Condition> = match model.check_gains(gains) {
        Ok(()) => model.conditions(gains).into_iter().map(|x| x.1).collect(),
        Err(e) => {
            return RobustCertificates {
                decay: Err(e.clone()),
                gamma: Err(e.clone()),
                region: bound.map(|_| Err(e)),
            }
        }
    };
    RobustCertificates {
        decay: certify(&conds),
        gamma: certify_gamma(model, gains),
        region: bound.map(|b| certify_region(model, gains, b)),
    }
}

/// What [`certify_robust`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustCertificates {
    /// The decay-rate certificate over every parameter vertex.
    pub decay: Result<Certificate, LmiError>,
    /// The smallest certified L2 gain and its `P`.
    pub gamma: Result<(f64, DMatrix<f64>), LmiError>,
    /// The largest certified region, if a bound was given.
    pub region: Option<Result<Region, LmiError>>,
}

/// Balanced coordinates for the closed-loop conditions (as [`crate::check`] uses).
fn balance_conditions(conds: &[(usize, Condition)]) -> Scaling {
    let hs: Vec<DMatrix<f64>> = conds.iter().map(|c| c.1.h.clone()).collect();
    Scaling::balance(&hs, &[], 0.0)
}

/// `P` in physical coordinates from `P~` (`x^T P x = x~^T P~ x~`, `x~ = D x`).
fn solve_for_p(sdp: &Sdp, p: &LinMat, what: &str) -> Result<(Vec<f64>, DMatrix<f64>), LmiError> {
    match sdp.solve() {
        SdpOutcome::Solved { x, .. } => {
            let pt = p.eval(&x);
            Ok((x, pt))
        }
        SdpOutcome::Infeasible => Err(LmiError::Infeasible {
            asked: what.into(),
            achievable: Some("no common Lyapunov matrix exists for it".into()),
        }),
        SdpOutcome::Failed(d) => Err(LmiError::Numerical {
            asked: what.into(),
            detail: d,
        }),
    }
}

/// The smallest L2 gain from `w` to `z` with a common `P` for every condition (the
/// bounded real lemma in its `P` form, balanced coordinates), re-verified by
/// [`gamma_with`] (the value returned is the verified one).
pub fn certify_gamma(
    model: &UncertainModel,
    gains: &[DMatrix<f64>],
) -> Result<(f64, DMatrix<f64>), LmiError> {
    model.check_gains(gains)?;
    let what = "an L2 gain bound (bounded real lemma) for these gains";
    let conds = model.conditions(gains);
    let s = balance_conditions(&conds);
    let io = io_scaling(model, &s);
    let n = model.nx();
    let eye = |k: usize| LinMat::constant(&DMatrix::identity(k, k));
    let mut sdp = Sdp::new();
    let p = sdp.sym(n);
    let g = sdp.vars(1);
    sdp.cost(g, 1.0);
    sdp.psd(p.add_scaled(&eye(n), -1e-6));
    let czt = LinMat::constant(&io.cz.transpose());
    for (j, c) in &conds {
        // [[He(P~ H~), P~ Bw~, Cz~^T], [., -g I, 0], [., 0, -g I]] <= -eps I
        let ht = s.state_matrix(&c.h);
        let he = p.postmul(&ht).he();
        let (q, r) = (io.bw[*j].ncols(), io.cz.nrows());
        let minus_g = |k: usize| LinMat::scalar_identity(k, g, -1.0);
        let top = sym2(&he, &p.postmul(&io.bw[*j]), &minus_g(q));
        let mut sel = DMatrix::zeros(n + q, n);
        sel.view_mut((0, 0), (n, n)).fill_with_identity();
        let blk = sym2(&top, &czt.premul(&sel), &minus_g(r));
        let k = blk.nrows();
        sdp.psd(blk.scale(-1.0).add_scaled(&eye(k), -1e-7));
    }
    let (x, pt) = solve_for_p(&sdp, &p, what)?;
    let p_phys = textbook_p(&pt, x[g], &s, &io);
    let gamma = gamma_with(model, gains, &p_phys);
    if !gamma.is_finite() {
        return Err(LmiError::Numerical {
            asked: what.into(),
            detail: "the P found does not pass the closed-form verification".into(),
        });
    }
    Ok((gamma, p_phys))
}

/// The largest box `|x_i| <= s h_i` inside an ellipsoid `x^T P x <= 1` that is invariant
/// (`V` non-increasing at every vertex) and on which every `|F_k x| <= u_max`:
/// minimise `q = 1/s^2` subject to `c^T P c <= q` at every corner `c` of the box,
/// `[[P, F_k^T], [F_k, u_max^2]] >= 0`, `H^T P + P H <= 0`; re-verified by
/// [`region_with`] (the region returned is the verified one).
pub fn certify_region(
    model: &UncertainModel,
    gains: &[DMatrix<f64>],
    bound: &InputBound,
) -> Result<Region, LmiError> {
    model.check_gains(gains)?;
    validate_bound(bound, model.nx(), gains[0].nrows())?;
    let what = format!(
        "an invariant ellipsoid with |u| <= {} for these gains",
        bound.u_max
    );
    let conds = model.conditions(gains);
    let s = rescale_for_box(&balance_conditions(&conds), &bound.initial_errors);
    let n = model.nx();
    let eye = |k: usize| LinMat::constant(&DMatrix::identity(k, k));
    let mut sdp = Sdp::new();
    let p = sdp.sym(n);
    let q = sdp.vars(1);
    sdp.cost(q, 1.0);
    sdp.psd(p.add_scaled(&eye(n), -1e-6));
    for (_, c) in &conds {
        let ht = s.state_matrix(&c.h);
        sdp.psd(p.postmul(&ht).he().scale(-1.0).add_scaled(&eye(n), -1e-7));
    }
    let one = LinMat::constant(&DMatrix::from_element(1, 1, 1.0));
    for f in gains {
        // u = F x = (F D^-1 / u_max) x~ u_max
        let ft = DMatrix::from_fn(1, n, |_, k| f[(0, k)] / s.d[k] / bound.u_max);
        sdp.psd(sym2(&p, &LinMat::constant(&ft.transpose()), &one));
    }
    for c in box_corners(&bound.initial_errors) {
        let ct = DMatrix::from_fn(n, 1, |i, _| c[i] * s.d[i]);
        // q - c~^T P~ c~ >= 0
        let cpc = p.premul(&ct.transpose()).postmul(&ct);
        let mut e = cpc.at(0, 0);
        e.constant = -e.constant;
        for t in &mut e.terms {
            t.1 = -t.1;
        }
        sdp.nonneg(Affine::new(
            e.constant,
            &[e.terms.as_slice(), &[(q, 1.0)]].concat(),
        ));
    }
    let (_, pt) = solve_for_p(&sdp, &p, &what)?;
    let p_phys = s.unscale_lyapunov(&pt);
    region_with(model, gains, &p_phys, bound).ok_or_else(|| LmiError::Numerical {
        asked: what,
        detail: "the P found does not pass the closed-form verification".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::pendulum_controller;

    /// The pendulum with its input gain `b` known within `[b/2, 2b]`: two parameter
    /// vertices, the disturbance entering like the input, the angle as performance.
    fn uncertain_input_gain() -> UncertainModel {
        let nominal = pendulum_controller(30.0).model;
        let vertices: Vec<TsModel> = [0.5, 2.0]
            .iter()
            .map(|&s| {
                let mut v = nominal.clone();
                v.b.iter_mut().for_each(|b| *b *= s);
                v
            })
            .collect();
        let bw = vertices.iter().map(|v| v.b[0].clone()).collect();
        UncertainModel::new(vertices, bw, DMatrix::from_row_slice(1, 2, &[1.0, 0.0])).unwrap()
    }

    #[test]
    fn robust_gains_certify_their_decay_and_gamma_at_every_parameter_vertex() {
        let model = uncertain_input_gain();
        let design = RobustControllerProblem {
            model: model.clone(),
            decay: 10.0,
            attenuation: Some(Attenuation::Bound(0.05)),
            input_bound: None,
        }
        .solve()
        .unwrap();
        assert!(design.certified_decay >= 10.0 * (1.0 - 1e-6), "{design:?}");
        assert!(design.gamma.is_some_and(|g| g <= 0.05), "{design:?}");
        // independently of the solver: the checker's search over 2 vertices x 3 pairs
        let cert = certify_robust(&model, &design.gains, None);
        let d = cert.decay.unwrap();
        assert_eq!(d.per_condition.len(), 6);
        assert!(d.decay >= 10.0 * 0.999, "{d:?}");
        // and the smallest L2 gain a bounded-real-lemma P proves for these gains alone,
        // searched without the design's P
        let (g, _) = certify_gamma(&model, &design.gains).unwrap();
        assert!(g <= 0.05 * (1.0 + 1e-6), "{g}");
    }

    #[test]
    fn parameter_vertices_must_share_premises_and_dimensions() {
        let good = uncertain_input_gain();
        let mut bw = good.bw.clone();
        bw.pop();
        let e = UncertainModel::new(good.vertices.clone(), bw, good.cz.clone()).unwrap_err();
        assert!(e.to_string().contains("2 parameter vertices but 1"), "{e}");
        let e = UncertainModel::new(vec![], vec![], good.cz.clone()).unwrap_err();
        assert!(
            e.to_string().contains("at least one parameter vertex"),
            "{e}"
        );
    }
}
