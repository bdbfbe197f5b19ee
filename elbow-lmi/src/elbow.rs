//! The elbow problem of the paper (section IV), as the controller FMU calls it.
//!
//! Controller model (tracking error `e_bar = (e, e')`, `e = th_d - th`):
//!
//! ```text
//! A_i = [[0, 1], [-(g/l) z^i, 0]],   B = [0, 1/(m l^2)]^T,   z = sin(x)/x in [z_min, z_max]
//! ```
//!
//! Observer model (state `(th, th', tau_h, tau_h', tau_h'')`, `tau_h''' = 0`):
//!
//! ```text
//! A_oi = [[0, 1, 0, 0, 0],
//!         [-(g/l) z^i, 0, 1/(m l^2), 0, 0],
//!         [0, 0, 0, 1, 0], [0, 0, 0, 0, 1], [0, 0, 0, 0, 0]],
//! C = [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0]]        (angle and velocity measured)
//! ```
//!
//! (The paper prints `g/l` in row 2, column 3; the model it derives from has `1/(m l^2)`,
//! which is what is used here; a test shows the printed version does not reach 15.)
//!
//! # Default controller decay rate
//!
//! [`ElbowDesign::default`] asks the controller for a decay rate of 30 rad/s. The
//! paper's own gains F0, F1 certify 31.7 rad/s (our checker; their vertex poles are near
//! -32 and -166 rad/s), so 30 rad/s gives the same guaranteed convergence of the
//! tracking error (time constant 33 ms, thirty times faster than the 1 rad/s reference
//! `1.57 sin(t + 1.5 pi) + 1.5`, hence a tracking lag of a few hundredths of a radian)
//! with gains about three times smaller than the paper's (`F_0 ~ [-128.6, -4.16]`,
//! `F_1 ~ [-121.3, -4.05]`, poles `-30.8 +- 30.8i` and `-30 +- 30.8i`), because the
//! regularised feasibility problem does not push a fast pole out to -166 rad/s as the
//! paper's gains do. (Gains differing by exactly what cancels the premise's effect,
//! `F_1 - F_0 = (g/l)(z_max - z_min) m l^2` on the angle, would make both vertex loops
//! one matrix and need one LMI only, but restrict the regulariser's choice: see
//! [`lmi::pdc`]; the bisections for the largest feasible decay use that.) Asking more
//! grows the gains roughly with the square of the rate and amplifies the measurement
//! noise and the sampling effects; asking much less (say 5 rad/s) lets the model
//! mismatch with arm26 show up as visible tracking error. The observer default is the
//! paper's 15 rad/s.

use nalgebra::{DMatrix, SMatrix};

use lmi::check::{certify, controller_conditions, Condition};
use lmi::controller::{ControllerProblem, Objective};
use lmi::error::LmiError;
use lmi::observer::ObserverProblem;
use lmi::pdc::Pairing;
use lmi::sampled::{max_stable_step, SampledLoop};
use lmi::ts::{Premise, TsModel};

/// Which outputs the elbow observer measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverOutput {
    /// Angle and velocity (the paper).
    AngleAndVelocity,
    /// Angle only (the paper's future work).
    AngleOnly,
}

/// Parameters of the elbow design.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ElbowDesign {
    /// Forearm mass in the controller's model (kg).
    pub m: f64,
    /// Distance of the centre of mass from the elbow (m).
    pub l: f64,
    /// Gravity (m/s^2).
    pub g: f64,
    /// Lower bound of the premise `sin(x)/x`.
    pub z_min: f64,
    /// Upper bound of the premise `sin(x)/x`.
    pub z_max: f64,
    /// Requested controller decay rate (rad/s).
    pub controller_decay: f64,
    /// Requested observer decay rate (rad/s).
    pub observer_decay: f64,
}

impl Default for ElbowDesign {
    /// The paper's patient model and premise bounds, controller decay 30 rad/s (see the
    /// module documentation), observer decay 15 rad/s.
    fn default() -> Self {
        ElbowDesign {
            m: 1.53,
            l: 0.21,
            g: 9.81,
            z_min: -0.217,
            z_max: 1.0,
            controller_decay: 30.0,
            observer_decay: 15.0,
        }
    }
}

/// Gains of the assist-as-needed controller, scheduled on the premise and on the
/// assistance level.
#[derive(Debug, Clone, PartialEq)]
pub struct AssistedGains {
    /// `f[j][i]`: premise vertex `i` (`z_min`, `z_max`) at level `j` (`lambda_min`, 1).
    pub f: [[[f64; 2]; 2]; 2],
    /// Decay rate certified over the whole range (common Lyapunov matrix, all pairs).
    pub controller_decay: f64,
}

/// An assistance level must be in `(0, 1]`: at 0 the robot gives no torque and the
/// unstable vertex (`z_min < 0`, the inverted pendulum) cannot be stabilised.
fn check_assistance_level(lambda_min: f64) -> Result<(), LmiError> {
    if lambda_min.is_finite() && lambda_min > 0.0 && lambda_min <= 1.0 {
        Ok(())
    } else {
        Err(LmiError::InvalidInput(format!(
            "the smallest assistance level must be in (0, 1], got {lambda_min}"
        )))
    }
}

/// Bisection for the smallest level in `[below, 1]` that `ok` accepts, assuming that a
/// larger level (a smaller range `[level, 1]`) is accepted whenever a smaller one is.
fn smallest_level(below: f64, ok: impl Fn(f64) -> bool) -> Option<f64> {
    let below = below.clamp(1e-6, 1.0);
    if ok(below) {
        return Some(below);
    }
    if !ok(1.0) {
        return None;
    }
    let (mut lo, mut hi) = (below, 1.0);
    while hi - lo > 1e-3 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Gains for the controller FMU, with their certificates.
#[derive(Debug, Clone, PartialEq)]
pub struct ElbowGains {
    /// PDC gains `F_0`, `F_1` (rows `[f_e, f_e']`), `u = sum_i w_i F_i e_bar`.
    pub f: [[f64; 2]; 2],
    /// Observer gains `L_0`, `L_1` (5 x 2; for an angle-only design column 2 is zero).
    pub l: [SMatrix<f64, 5, 2>; 2],
    /// Decay rate certified for the controller (common Lyapunov matrix, all pairs).
    pub controller_decay: f64,
    /// Decay rate certified for the observer error.
    pub observer_decay: f64,
    /// Largest communication step (s) for which every frozen vertex pair of the
    /// sampled-data loop is stable; `None` if even 10 us is not.
    pub max_certified_step: Option<f64>,
}

impl ElbowDesign {
    fn validate(&self) -> Result<(), LmiError> {
        for (name, v) in [("m", self.m), ("l", self.l), ("g", self.g)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LmiError::InvalidInput(format!(
                    "{name} must be finite and > 0, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// `1 / (m l^2)`.
    pub fn inv_inertia(&self) -> f64 {
        1.0 / (self.m * self.l * self.l)
    }

    fn premise(&self) -> Premise {
        Premise::new("sin(x)/x", self.z_min, self.z_max)
    }

    /// The controller's TS model (two vertices).
    pub fn controller_model(&self) -> Result<TsModel, LmiError> {
        self.validate()?;
        let (gl, b) = (self.g / self.l, self.inv_inertia());
        TsModel::from_fn(vec![self.premise()], |z| {
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -gl * z[0], 0.0]),
                DMatrix::from_row_slice(2, 1, &[0.0, b]),
            )
        })
    }

    /// The observer's vertex matrices `A_o0`, `A_o1`, with `coupling` in row 2,
    /// column 3 (`1/(m l^2)` for the model; the paper prints `g/l`).
    pub fn observer_vertices_with(&self, coupling: f64) -> Vec<DMatrix<f64>> {
        let gl = self.g / self.l;
        [self.z_min, self.z_max]
            .iter()
            .map(|&z| {
                let mut a = DMatrix::zeros(5, 5);
                a[(0, 1)] = 1.0;
                a[(1, 0)] = -gl * z;
                a[(1, 2)] = coupling;
                a[(2, 3)] = 1.0;
                a[(3, 4)] = 1.0;
                a
            })
            .collect()
    }

    /// Output matrix for the chosen measurement.
    pub fn output_matrix(output: ObserverOutput) -> DMatrix<f64> {
        match output {
            ObserverOutput::AngleAndVelocity => {
                DMatrix::from_row_slice(2, 5, &[1., 0., 0., 0., 0., 0., 1., 0., 0., 0.])
            }
            ObserverOutput::AngleOnly => DMatrix::from_row_slice(1, 5, &[1., 0., 0., 0., 0.]),
        }
    }

    /// The controller synthesis problem (feasibility at `controller_decay`).
    pub fn controller_problem(&self) -> Result<ControllerProblem, LmiError> {
        Ok(ControllerProblem {
            model: self.controller_model()?,
            decay: self.controller_decay,
            gain_bound: None,
            disk: None,
            objective: Objective::Feasibility,
        })
    }

    /// The controller problem of the assist-as-needed law, whose robot torque is scaled
    /// by the assistance level `lambda in [lambda_min, 1]`: the model's two premise
    /// vertices times `{lambda_min, 1}` ([`ControllerProblem::with_input_scaling`]),
    /// four PDC gains (vertex `i + 2 j`: premise vertex `i`, `j = 0` at `lambda_min`,
    /// `j = 1` at 1). `lambda_min = 1` is the plain problem (no range).
    pub fn assisted_controller_problem(
        &self,
        lambda_min: f64,
    ) -> Result<ControllerProblem, LmiError> {
        check_assistance_level(lambda_min)?;
        let p = self.controller_problem()?;
        if lambda_min == 1.0 {
            Ok(p)
        } else {
            p.with_input_scaling("assistance level", lambda_min, 1.0)
        }
    }

    /// The PDC conditions of premise-vertex gains `f` (not scheduled on the assistance
    /// level) at every vertex of premise x `{lambda_min, 1}`: what must hold for the
    /// same gains to serve every level the adaptation can reach.
    pub fn assisted_conditions(
        &self,
        f: &[[f64; 2]; 2],
        lambda_min: f64,
    ) -> Result<Vec<Condition>, LmiError> {
        let p = self.assisted_controller_problem(lambda_min)?;
        let gains: Vec<DMatrix<f64>> = (0..p.model.nvertices())
            .map(|v| DMatrix::from_row_slice(1, 2, &f[v % 2]))
            .collect();
        Ok(controller_conditions(
            &p.model.a,
            &p.model.b,
            &gains,
            Pairing::Tanaka,
        ))
    }

    /// Synthesizes the assist-as-needed controller's gains over `[lambda_min, 1]` at
    /// `controller_decay`: `f[j][i]` for premise vertex `i` at level `j` (0:
    /// `lambda_min`, 1: full assistance), re-verified like every design, with the decay
    /// rate certified over the whole range. An infeasible `lambda_min` is refused with
    /// the smallest level that can be certified at this decay rate.
    pub fn synthesize_assisted(&self, lambda_min: f64) -> Result<AssistedGains, LmiError> {
        let p = self.assisted_controller_problem(lambda_min)?;
        match p.solve() {
            Ok(d) => {
                let row = |v: usize| [d.gains[v][(0, 0)], d.gains[v][(0, 1)]];
                let f = if lambda_min == 1.0 {
                    [[row(0), row(1)], [row(0), row(1)]]
                } else {
                    [[row(0), row(1)], [row(2), row(3)]]
                };
                Ok(AssistedGains {
                    f,
                    controller_decay: d.certified_decay,
                })
            }
            Err(LmiError::Infeasible { asked, .. }) => Err(LmiError::Infeasible {
                asked: format!("{asked}, assistance level in [{lambda_min}, 1]"),
                achievable: Some(match self.smallest_feasible_assistance(lambda_min) {
                    Some(l) => format!(
                        "the smallest assistance level certifiable at decay rate {} rad/s                          is about {l:.4}",
                        self.controller_decay
                    ),
                    None => format!(
                        "not even full assistance is feasible at decay rate {} rad/s",
                        self.controller_decay
                    ),
                }),
            }),
            Err(e) => Err(e),
        }
    }

    /// The smallest `lambda_min` in `[below, 1]` (to 1e-3 relative) for which the
    /// assisted synthesis is feasible at `controller_decay`; `None` if even `1` is not.
    pub fn smallest_feasible_assistance(&self, below: f64) -> Option<f64> {
        smallest_level(below, |l| {
            self.assisted_controller_problem(l)
                .is_ok_and(|p| p.feasible(self.controller_decay))
        })
    }

    /// The smallest `lambda_min` in `[below, 1]` (to 1e-3 relative) for which the
    /// conditions of [`Self::assisted_conditions`] certify `decay` (within the 1e-3
    /// relative tolerance of [`certify`]'s bisection); `None` if even full assistance
    /// does not.
    pub fn smallest_certifiable_assistance(
        &self,
        f: &[[f64; 2]; 2],
        below: f64,
        decay: f64,
    ) -> Option<f64> {
        smallest_level(below, |l| {
            self.assisted_conditions(f, l)
                .and_then(|c| certify(&c))
                .is_ok_and(|c| c.decay >= decay * (1.0 - 1e-3))
        })
    }

    /// The observer synthesis problem at `observer_decay`.
    pub fn observer_problem(&self, output: ObserverOutput) -> Result<ObserverProblem, LmiError> {
        self.validate()?;
        Ok(ObserverProblem {
            a: self.observer_vertices_with(self.inv_inertia()),
            c: Self::output_matrix(output),
            decay: self.observer_decay,
        })
    }

    /// Sampled-data loop of these gains (for [`lmi::sampled`]).
    pub fn sampled_loop(
        &self,
        f: &[[f64; 2]; 2],
        l: &[SMatrix<f64, 5, 2>; 2],
        output: ObserverOutput,
    ) -> Result<SampledLoop, LmiError> {
        let model = self.controller_model()?;
        let p = if output == ObserverOutput::AngleOnly {
            1
        } else {
            2
        };
        Ok(SampledLoop {
            a: model.a,
            b: model.b,
            f: f.iter().map(|r| DMatrix::from_row_slice(1, 2, r)).collect(),
            ao: self.observer_vertices_with(self.inv_inertia()),
            c: Self::output_matrix(output),
            l: l.iter()
                .map(|li| DMatrix::from_fn(5, p, |i, j| li[(i, j)]))
                .collect(),
            s: DMatrix::from_fn(p, 2, |i, j| if i == j { -1.0 } else { 0.0 }),
            tau_index: 2,
            // Angle only: the law's velocity error is the observer's (state 1).
            estimated_velocity: (output == ObserverOutput::AngleOnly).then_some((1, 1)),
        })
    }

    /// Synthesize both designs (angle-and-velocity observer) without the sampled-data
    /// analysis; every gain is re-verified before it is returned.
    pub fn synthesize(&self) -> Result<ElbowGains, LmiError> {
        self.synthesize_with(ObserverOutput::AngleAndVelocity)
    }

    /// As [`Self::synthesize`] for a chosen observer output.
    pub fn synthesize_with(&self, output: ObserverOutput) -> Result<ElbowGains, LmiError> {
        let ctrl = self.controller_problem()?.solve()?;
        let obs = self.observer_problem(output)?.solve()?;
        let f = [
            [ctrl.gains[0][(0, 0)], ctrl.gains[0][(0, 1)]],
            [ctrl.gains[1][(0, 0)], ctrl.gains[1][(0, 1)]],
        ];
        let mut l = [SMatrix::<f64, 5, 2>::zeros(); 2];
        for (li, g) in l.iter_mut().zip(&obs.gains) {
            for i in 0..5 {
                for j in 0..g.ncols() {
                    li[(i, j)] = g[(i, j)];
                }
            }
        }
        Ok(ElbowGains {
            f,
            l,
            controller_decay: ctrl.certified_decay,
            observer_decay: obs.certified_decay,
            max_certified_step: None,
        })
    }

    /// Synthesize both designs and the largest stable communication step (searched in
    /// `[10 us, 1 s]`).
    pub fn design(&self) -> Result<ElbowGains, LmiError> {
        let mut g = self.synthesize()?;
        let lp = self.sampled_loop(&g.f, &g.l, ObserverOutput::AngleAndVelocity)?;
        g.max_certified_step = max_stable_step(&lp, 1e-5, 1.0);
        Ok(g)
    }
}
