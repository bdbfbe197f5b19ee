//! Problem and gain files of the `lmi` CLI (TOML or JSON, chosen by file extension).
//!
//! Matrices are written row by row (`[[a11, a12], [a21, a22]]`); per-vertex lists are
//! indexed like [`lmi::ts`] vertices (premise 1 is the least significant bit).
//!
//! Design problems (`lmi design FILE`), by `kind`:
//! * `"elbow"`: the paper's problem, fields of [`ElbowDesign`] plus `observer_output`;
//! * `"controller"`: `premises`, `a`, `b` (vertices), `decay`, optional `gain_bound`,
//!   `disk`, `objective` (`"feasibility"`, `"min_gain_norm"`, `{ max_decay = { max_decay = 100 } }`);
//! * `"observer"`: `a` (vertices), `c`, `decay`;
//! * `"robust_elbow"`: [`ElbowDesign`] fields (the controller part), the ranges
//!   `m_min`, `m_max`, `l_min`, `l_max` ([`ParameterRanges`]), optional `hinf_gamma`
//!   (an L2 gain bound, `0` = minimise), optional `u_max` with `initial_errors`
//!   (half-widths of the box of initial errors `[e, e']`): see `lmi::robust` and [`crate::robust`].
//! * `"coupled_observer"`: [`ElbowDesign`] fields, the ranges, `F` (the controller
//!   gains the loop uses), `loop_decay`, optional `observer_output`: observer gains `L`
//!   for which the loop of controller and nominal observer decays at `loop_decay` for
//!   every forearm of the ranges (`lmi::coupled`, [`crate::coupled`]).
//!
//! Check inputs (`lmi check FILE`), by `kind`:
//! * `"controller"`: `a`, `b`, `F` (gains per vertex);
//! * `"observer"`: `a`, `c`, `L`;
//! * `"elbow"`: [`ElbowDesign`] fields, `F`, `L` and optionally `observer_coupling`
//!   (row 2, column 3 of the observer matrix; default `1/(m l^2)`). Here
//!   `controller_decay` and `observer_decay` are *requirements*: a certified rate below
//!   them is reported as a failure. With `assistance_min` the controller is the
//!   assist-as-needed one, certified over the assistance levels `[assistance_min, 1]`
//!   (`F`: two gains used at every level, or four scheduled on it); two gains that fail
//!   are reported with the smallest level they certify (bisection);
//! * `"robust_elbow"`: [`ElbowDesign`] fields, the ranges, `F`, optional `hinf_gamma`
//!   (required bound on the certified L2 gain), optional `u_max` with `initial_errors`
//!   (the box must lie in the certified region): decay rate, L2 gain and region are
//!   certified over every parameter vertex.
//! * `"coupled_elbow"`: [`ElbowDesign`] fields, the ranges, `F`, `L`, optional
//!   `observer_output` and `loop_decay` (a required rate): the decay rate of the loop of
//!   controller and nominal observer over every forearm of the ranges.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::coupled::coupled_loop;
use crate::elbow::{ElbowDesign, ObserverOutput};
use crate::robust::{elbow_model, ParameterRanges};
use lmi::check::{
    certify, controller_conditions, decay_with, observer_conditions, spectral_abscissa,
    Certificate, Condition,
};
use lmi::controller::{ControllerProblem, Objective};
use lmi::coupled::{certify_coupled, CoupledObserverProblem};
use lmi::error::LmiError;
use lmi::observer::ObserverProblem;
use lmi::pdc::{Disk, Pairing};
use lmi::robust::{certify_robust, Attenuation, InputBound, Region, RobustControllerProblem};
use lmi::ts::{Premise, TsModel};

/// A row-major matrix as written in files.
pub type Rows = Vec<Vec<f64>>;

/// A premise as written in files.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PremiseSpec {
    /// Name.
    pub name: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// A design problem file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DesignFile {
    /// The paper's elbow problem.
    Elbow {
        /// Model and decay rates.
        #[serde(flatten)]
        design: ElbowDesign,
        /// Measured outputs of the observer (default angle and velocity).
        #[serde(default = "default_output")]
        observer_output: ObserverOutput,
    },
    /// A generic PDC controller problem.
    Controller {
        /// Premises.
        premises: Vec<PremiseSpec>,
        /// `A_i`.
        a: Vec<Rows>,
        /// `B_i`.
        b: Vec<Rows>,
        /// Decay rate.
        decay: f64,
        /// Optional gain bound.
        #[serde(default)]
        gain_bound: Option<f64>,
        /// Optional disk region.
        #[serde(default)]
        disk: Option<Disk>,
        /// Objective (default feasibility).
        #[serde(default = "default_objective")]
        objective: Objective,
    },
    /// A generic TS observer problem.
    Observer {
        /// `A_oi`.
        a: Vec<Rows>,
        /// `C`.
        c: Rows,
        /// Decay rate.
        decay: f64,
    },
    /// The elbow controller designed for ranges of `m` and `l`.
    RobustElbow {
        /// Model and decay rate (`m`, `l` are not used: the ranges are).
        #[serde(flatten)]
        design: ElbowDesign,
        /// Ranges of `m` and `l`.
        #[serde(flatten)]
        ranges: ParameterRanges,
        /// L2 gain bound from the disturbance torque to the angle error (0 = minimise).
        #[serde(default)]
        hinf_gamma: Option<f64>,
        /// Bound on the PDC feedback torque `|u|` (N m).
        #[serde(default)]
        u_max: Option<f64>,
        /// Half-widths of the box of initial errors `[e, e']` for `u_max`.
        #[serde(default)]
        initial_errors: Option<Vec<f64>>,
    },
    /// Observer gains for the loop of controller and nominal observer over ranges of
    /// `m` and `l`.
    CoupledObserver {
        /// The nominal model (the observer's and the law's).
        #[serde(flatten)]
        design: ElbowDesign,
        /// Ranges of `m` and `l`.
        #[serde(flatten)]
        ranges: ParameterRanges,
        /// `F_0`, `F_1` (key `F`).
        #[serde(rename = "F")]
        f: Vec<Rows>,
        /// Requested decay rate of the whole loop (rad/s).
        loop_decay: f64,
        /// Measured outputs of the observer (default angle and velocity).
        #[serde(default = "default_output")]
        observer_output: ObserverOutput,
    },
}

fn input_bound(
    u_max: Option<f64>,
    initial_errors: &Option<Vec<f64>>,
) -> Result<Option<InputBound>, LmiError> {
    match (u_max, initial_errors) {
        (None, None) => Ok(None),
        (Some(u_max), Some(h)) => Ok(Some(InputBound {
            u_max,
            initial_errors: h.clone(),
        })),
        _ => Err(LmiError::InvalidInput(
            "u_max and initial_errors go together: the input bound holds on a region \
             containing the box of initial errors"
                .into(),
        )),
    }
}

fn default_output() -> ObserverOutput {
    ObserverOutput::AngleAndVelocity
}

fn default_objective() -> Objective {
    Objective::Feasibility
}

/// A gains file to check.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CheckFile {
    /// PDC controller gains.
    Controller {
        /// `A_i`.
        a: Vec<Rows>,
        /// `B_i`.
        b: Vec<Rows>,
        /// `F_i` (key `F`).
        #[serde(rename = "F")]
        f: Vec<Rows>,
    },
    /// TS observer gains.
    Observer {
        /// `A_oi`.
        a: Vec<Rows>,
        /// `C`.
        c: Rows,
        /// `L_i` (key `L`).
        #[serde(rename = "L")]
        l: Vec<Rows>,
    },
    /// Elbow controller and observer gains.
    Elbow {
        /// Model parameters; the decay rates are the rates the gains must certify.
        #[serde(flatten)]
        design: ElbowDesign,
        /// `F_0`, `F_1` (1 x 2 each; key `F`, since `l` is the forearm length).
        #[serde(rename = "F")]
        f: Vec<Rows>,
        /// `L_0`, `L_1` (5 x p each; key `L`).
        #[serde(rename = "L")]
        l: Vec<Rows>,
        /// Row 2, column 3 of the observer matrix (default `1/(m l^2)`).
        #[serde(default)]
        observer_coupling: Option<f64>,
        /// The assist-as-needed controller's smallest assistance level `lambda_min`: the
        /// controller is certified at every vertex of premise x `{lambda_min, 1}`, with
        /// `F` either the two premise-vertex gains used at every level or four gains
        /// scheduled on the level (`F_{i + 2 j}`, `j = 0` at `lambda_min`).
        #[serde(default)]
        assistance_min: Option<f64>,
    },
    /// Elbow controller gains over ranges of `m` and `l`.
    RobustElbow {
        /// Model parameters; `controller_decay` is the rate the gains must certify.
        #[serde(flatten)]
        design: ElbowDesign,
        /// Ranges of `m` and `l`.
        #[serde(flatten)]
        ranges: ParameterRanges,
        /// `F_0`, `F_1` (key `F`).
        #[serde(rename = "F")]
        f: Vec<Rows>,
        /// Required bound on the certified L2 gain.
        #[serde(default)]
        hinf_gamma: Option<f64>,
        /// Bound on the PDC feedback torque `|u|` (N m).
        #[serde(default)]
        u_max: Option<f64>,
        /// Half-widths of the box of initial errors that must lie in the region.
        #[serde(default)]
        initial_errors: Option<Vec<f64>>,
    },
    /// The loop of controller and nominal observer over ranges of `m` and `l`.
    CoupledElbow {
        /// The nominal model (the observer's and the law's).
        #[serde(flatten)]
        design: ElbowDesign,
        /// Ranges of `m` and `l`.
        #[serde(flatten)]
        ranges: ParameterRanges,
        /// `F_0`, `F_1` (key `F`).
        #[serde(rename = "F")]
        f: Vec<Rows>,
        /// `L_0`, `L_1` (key `L`).
        #[serde(rename = "L")]
        l: Vec<Rows>,
        /// Measured outputs of the observer (default angle and velocity).
        #[serde(default = "default_output")]
        observer_output: ObserverOutput,
        /// Required decay rate of the loop (rad/s).
        #[serde(default)]
        loop_decay: Option<f64>,
    },
}

/// Convert file rows to a matrix, checking they are rectangular.
pub fn to_matrix(name: &str, rows: &Rows) -> Result<DMatrix<f64>, LmiError> {
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    if r == 0 || c == 0 || rows.iter().any(|x| x.len() != c) {
        return Err(LmiError::InvalidInput(format!(
            "{name}: not a non-empty rectangular matrix"
        )));
    }
    Ok(DMatrix::from_fn(r, c, |i, j| rows[i][j]))
}

fn to_matrices(name: &str, v: &[Rows]) -> Result<Vec<DMatrix<f64>>, LmiError> {
    v.iter()
        .enumerate()
        .map(|(i, m)| to_matrix(&format!("{name}[{i}]"), m))
        .collect()
}

/// Matrix to file rows.
pub fn to_rows(m: &DMatrix<f64>) -> Rows {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Parse TOML or JSON by extension (`.toml`, `.json`).
pub fn parse<T: serde::de::DeserializeOwned>(path: &str, text: &str) -> Result<T, LmiError> {
    if path.ends_with(".toml") {
        toml::from_str(text).map_err(|e| LmiError::InvalidInput(format!("{path}: {e}")))
    } else if path.ends_with(".json") {
        serde_json::from_str(text).map_err(|e| LmiError::InvalidInput(format!("{path}: {e}")))
    } else {
        Err(LmiError::InvalidInput(format!(
            "{path}: expected a .toml or .json file"
        )))
    }
}

/// Result of `lmi design`: gains and certificates, serialised to JSON.
#[derive(Debug, Clone, Serialize)]
pub struct DesignOutput {
    /// Controller gains `F_i` (if a controller was designed; key `F`).
    #[serde(rename = "F")]
    pub f: Option<Vec<Rows>>,
    /// Observer gains `L_i` (if an observer was designed; key `L`).
    #[serde(rename = "L")]
    pub l: Option<Vec<Rows>>,
    /// Certified controller decay rate.
    pub controller_decay: Option<f64>,
    /// Certified observer decay rate.
    pub observer_decay: Option<f64>,
    /// Certified decay rate of the loop of controller and observer (coupled designs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_decay: Option<f64>,
    /// Largest stable communication step (elbow only).
    pub max_certified_step: Option<f64>,
    /// Proven gain norm bound (gain-bounded controller problems).
    pub gain_norm_bound: Option<f64>,
    /// Certified L2 gain (robust designs with an attenuation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// Certified input-bound region (robust designs with `u_max`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region: Option<Region>,
    /// Eigenvalues per vertex closed loop, `[re, im]`, for the report.
    #[serde(skip)]
    pub eigenvalues: Vec<(String, Vec<[f64; 2]>)>,
}

fn eig_list(label: &str, e: &[Vec<nalgebra::Complex<f64>>]) -> Vec<(String, Vec<[f64; 2]>)> {
    e.iter()
        .enumerate()
        .map(|(i, v)| {
            (
                format!("{label}{i}"),
                v.iter().map(|z| [z.re, z.im]).collect(),
            )
        })
        .collect()
}

/// Run a design file.
pub fn run_design(file: &DesignFile) -> Result<DesignOutput, LmiError> {
    match file {
        DesignFile::CoupledObserver {
            design,
            ranges,
            f,
            loop_decay,
            observer_output,
        } => {
            let problem = CoupledObserverProblem {
                model: coupled_loop(design, ranges, &to_matrices("F", f)?, *observer_output)?,
                decay: *loop_decay,
            };
            let d = problem.solve()?;
            let eigenvalues = problem
                .model
                .conditions(&d.gains)
                .iter()
                .map(|c| {
                    let e = c.h.complex_eigenvalues();
                    (c.label.clone(), e.iter().map(|z| [z.re, z.im]).collect())
                })
                .collect();
            Ok(DesignOutput {
                f: None,
                l: Some(d.gains.iter().map(to_rows).collect()),
                controller_decay: None,
                observer_decay: None,
                loop_decay: Some(d.certified_decay),
                max_certified_step: None,
                gain_norm_bound: None,
                gamma: None,
                region: None,
                eigenvalues,
            })
        }
        DesignFile::Elbow {
            design,
            observer_output,
        } => {
            let ctrl = design.controller_problem()?.solve()?;
            let obs = design.observer_problem(*observer_output)?.solve()?;
            let g = design.synthesize_with(*observer_output)?;
            let lp = design.sampled_loop(&g.f, &g.l, *observer_output)?;
            let mut eigenvalues = eig_list("A_i + B F_i, i = ", &ctrl.vertex_eigenvalues);
            eigenvalues.extend(eig_list("A_oi - L_i C, i = ", &obs.vertex_eigenvalues));
            Ok(DesignOutput {
                f: Some(ctrl.gains.iter().map(to_rows).collect()),
                l: Some(obs.gains.iter().map(to_rows).collect()),
                controller_decay: Some(ctrl.certified_decay),
                observer_decay: Some(obs.certified_decay),
                loop_decay: None,
                max_certified_step: lmi::sampled::max_stable_step(&lp, 1e-5, 1.0),
                gain_norm_bound: None,
                gamma: None,
                region: None,
                eigenvalues,
            })
        }
        DesignFile::Controller {
            premises,
            a,
            b,
            decay,
            gain_bound,
            disk,
            objective,
        } => {
            let model = TsModel::from_vertices(
                premises
                    .iter()
                    .map(|p| Premise::new(p.name.clone(), p.min, p.max))
                    .collect(),
                to_matrices("a", a)?,
                to_matrices("b", b)?,
            )?;
            let d = ControllerProblem {
                model,
                decay: *decay,
                gain_bound: *gain_bound,
                disk: *disk,
                objective: *objective,
            }
            .solve()?;
            Ok(DesignOutput {
                f: Some(d.gains.iter().map(to_rows).collect()),
                l: None,
                controller_decay: Some(d.certified_decay),
                observer_decay: None,
                loop_decay: None,
                max_certified_step: None,
                gain_norm_bound: d.gain_norm_bound,
                gamma: None,
                region: None,
                eigenvalues: eig_list("A_i + B_i F_i, i = ", &d.vertex_eigenvalues),
            })
        }
        DesignFile::Observer { a, c, decay } => {
            let d = ObserverProblem {
                a: to_matrices("a", a)?,
                c: to_matrix("c", c)?,
                decay: *decay,
            }
            .solve()?;
            Ok(DesignOutput {
                f: None,
                l: Some(d.gains.iter().map(to_rows).collect()),
                controller_decay: None,
                observer_decay: Some(d.certified_decay),
                loop_decay: None,
                max_certified_step: None,
                gain_norm_bound: None,
                gamma: None,
                region: None,
                eigenvalues: eig_list("A_oi - L_i C, i = ", &d.vertex_eigenvalues),
            })
        }
        DesignFile::RobustElbow {
            design,
            ranges,
            hinf_gamma,
            u_max,
            initial_errors,
        } => {
            let attenuation = match *hinf_gamma {
                None => None,
                Some(0.0) => Some(Attenuation::Minimise),
                Some(g) => Some(Attenuation::Bound(g)),
            };
            let d = RobustControllerProblem {
                model: elbow_model(design, ranges)?,
                decay: design.controller_decay,
                attenuation,
                input_bound: input_bound(*u_max, initial_errors)?,
            }
            .solve()?;
            let eigenvalues = elbow_model(design, ranges)?
                .vertices
                .iter()
                .enumerate()
                .flat_map(|(j, v)| {
                    let e: Vec<Vec<nalgebra::Complex<f64>>> = (0..v.nvertices())
                        .map(|i| {
                            (&v.a[i] + &v.b[i] * &d.gains[i])
                                .complex_eigenvalues()
                                .iter()
                                .copied()
                                .collect()
                        })
                        .collect();
                    eig_list(&format!("A_i + B F_i at parameter vertex {j}, i = "), &e)
                })
                .collect();
            Ok(DesignOutput {
                f: Some(d.gains.iter().map(to_rows).collect()),
                l: None,
                controller_decay: Some(d.certified_decay),
                observer_decay: None,
                loop_decay: None,
                max_certified_step: None,
                gain_norm_bound: None,
                gamma: d.gamma,
                region: d.region,
                eigenvalues,
            })
        }
    }
}

/// One certificate as written by `lmi check`.
#[derive(Debug, Clone, Serialize)]
pub struct CertificateOutput {
    /// What was certified.
    pub what: String,
    /// Largest certified decay rate.
    pub decay: f64,
    /// Necessary upper bound (slowest vertex eigenvalue).
    pub decay_upper_bound: f64,
    /// The common Lyapunov matrix.
    pub lyapunov: Rows,
    /// Per condition: label, spectral abscissa, decay certified by this `P`.
    pub conditions: Vec<(String, f64, f64)>,
    /// The L2 gain this `P` certifies (robust checks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// The input-bound region (robust checks with `u_max`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region: Option<Region>,
}

fn cert_out(what: &str, c: Certificate) -> CertificateOutput {
    CertificateOutput {
        what: what.into(),
        decay: c.decay,
        decay_upper_bound: c.decay_upper_bound,
        lyapunov: to_rows(&c.lyapunov),
        conditions: c.per_condition,
        gamma: None,
        region: None,
    }
}

/// Two 1 x 2 premise-vertex gains from a check file (`None` for any other shape).
fn shared_gains(f: &[Rows]) -> Option<[[f64; 2]; 2]> {
    let row = |r: &Rows| match r.as_slice() {
        [x] if x.len() == 2 => Some([x[0], x[1]]),
        _ => None,
    };
    match f {
        [a, b] => Some([row(a)?, row(b)?]),
        _ => None,
    }
}

/// The failure `e` of a check over `[lambda_min, 1]`, with the smallest assistance level
/// that the same gains certify at the required decay rate (bisection).
fn smallest_level_note(
    design: &ElbowDesign,
    f: &[[f64; 2]; 2],
    lambda_min: f64,
    e: LmiError,
) -> LmiError {
    let note = match design.smallest_certifiable_assistance(f, lambda_min, design.controller_decay)
    {
        Some(l) => format!(
            "the smallest assistance level these gains certify at {} rad/s is about {l:.4}",
            design.controller_decay
        ),
        None => "not even full assistance is certified".into(),
    };
    match e {
        LmiError::Infeasible { asked, achievable } => LmiError::Infeasible {
            asked,
            achievable: Some(match achievable {
                Some(a) => format!("{a}; {note}"),
                None => note,
            }),
        },
        other => other,
    }
}

/// Run a check file: one certificate per design in it (or the error that explains
/// which condition fails).
pub fn run_check(file: &CheckFile) -> Vec<(String, Result<CertificateOutput, LmiError>)> {
    let ctrl = |a: &[Rows], b: &[Rows], f: &[Rows]| -> Result<CertificateOutput, LmiError> {
        let (a, b, f) = (
            to_matrices("a", a)?,
            to_matrices("b", b)?,
            to_matrices("f", f)?,
        );
        if a.len() != b.len() || a.len() != f.len() {
            return Err(LmiError::InvalidInput(
                "a, b, f need one entry per vertex".into(),
            ));
        }
        certify(&controller_conditions(&a, &b, &f, Pairing::Tanaka))
            .map(|c| cert_out("controller", c))
    };
    let obs = |a: Vec<DMatrix<f64>>, c: &Rows, l: &[Rows]| -> Result<CertificateOutput, LmiError> {
        let (c, l) = (to_matrix("c", c)?, to_matrices("l", l)?);
        if a.len() != l.len() {
            return Err(LmiError::InvalidInput(
                "a and l need one entry per vertex".into(),
            ));
        }
        certify(&observer_conditions(&a, &c, &l)).map(|x| cert_out("observer", x))
    };
    match file {
        CheckFile::Controller { a, b, f } => vec![("controller".into(), ctrl(a, b, f))],
        CheckFile::Observer { a, c, l } => {
            vec![(
                "observer".into(),
                to_matrices("a", a).and_then(|a| obs(a, c, l)),
            )]
        }
        CheckFile::Elbow {
            design,
            f,
            l,
            observer_coupling,
            assistance_min,
        } => {
            let model = match assistance_min {
                None => design.controller_model(),
                Some(l) => design.assisted_controller_problem(*l).map(|p| p.model),
            };
            let controller = model.and_then(|m| {
                let a: Vec<Rows> = m.a.iter().map(to_rows).collect();
                let b: Vec<Rows> = m.b.iter().map(to_rows).collect();
                // Two gains on a model scheduled on the level: the same at every level.
                let f: Vec<Rows> = if f.len() == 2 && m.nvertices() == 4 {
                    [f.to_vec(), f.to_vec()].concat()
                } else {
                    f.to_vec()
                };
                ctrl(&a, &b, &f)
            });
            let controller = match (assistance_min, controller) {
                (Some(l), r) => {
                    let what = format!("controller over the assistance levels [{l}, 1]");
                    let r = r.map(|c| CertificateOutput {
                        what: what.clone(),
                        ..c
                    });
                    match (r, shared_gains(f)) {
                        (Err(e), Some(g)) => Err(smallest_level_note(design, &g, *l, e)),
                        (Ok(c), Some(g)) if c.decay < design.controller_decay => {
                            Err(smallest_level_note(
                                design,
                                &g,
                                *l,
                                LmiError::Infeasible {
                                    asked: format!(
                                        "{what}: decay rate {} rad/s",
                                        design.controller_decay
                                    ),
                                    achievable: Some(format!(
                                        "these gains certify {:.4} rad/s",
                                        c.decay
                                    )),
                                },
                            ))
                        }
                        (r, _) => r,
                    }
                }
                (None, r) => r,
            };
            let coupling = observer_coupling.unwrap_or(design.inv_inertia());
            let p = l.first().and_then(|x| x.first()).map_or(0, |r| r.len());
            let output = if p == 1 {
                ObserverOutput::AngleOnly
            } else {
                ObserverOutput::AngleAndVelocity
            };
            let c = to_rows(&ElbowDesign::output_matrix(output));
            let observer = obs(design.observer_vertices_with(coupling), &c, l);
            vec![
                (
                    "controller".into(),
                    require_decay("controller", controller, design.controller_decay),
                ),
                (
                    "observer".into(),
                    require_decay("observer", observer, design.observer_decay),
                ),
            ]
        }
        CheckFile::RobustElbow {
            design,
            ranges,
            f,
            hinf_gamma,
            u_max,
            initial_errors,
        } => run_robust_check(design, ranges, f, *hinf_gamma, *u_max, initial_errors),
        CheckFile::CoupledElbow {
            design,
            ranges,
            f,
            l,
            observer_output,
            loop_decay,
        } => {
            let cert = (|| {
                let model = coupled_loop(design, ranges, &to_matrices("F", f)?, *observer_output)?;
                certify_coupled(&model, &to_matrices("L", l)?).map(|c| cert_out("coupled loop", c))
            })();
            let cert = match loop_decay {
                Some(need) => require_decay("coupled loop", cert, *need),
                None => cert,
            };
            vec![("coupled loop".into(), cert)]
        }
    }
}

/// A decay certificate, or the failure to meet the rate `need`.
fn require_decay(
    what: &str,
    r: Result<CertificateOutput, LmiError>,
    need: f64,
) -> Result<CertificateOutput, LmiError> {
    r.and_then(|c| {
        if c.decay >= need {
            Ok(c)
        } else {
            Err(LmiError::Infeasible {
                asked: format!("{what} decay rate {need} rad/s"),
                achievable: Some(format!(
                    "these gains certify {:.4} rad/s (necessary bound {:.4})",
                    c.decay, c.decay_upper_bound
                )),
            })
        }
    })
}

/// The robust elbow check: decay rate, L2 gain and (with `u_max`) the region, each over
/// every parameter vertex and Tanaka pair, each with its own Lyapunov matrix.
fn run_robust_check(
    design: &ElbowDesign,
    ranges: &ParameterRanges,
    f: &[Rows],
    hinf_gamma: Option<f64>,
    u_max: Option<f64>,
    initial_errors: &Option<Vec<f64>>,
) -> Vec<(String, Result<CertificateOutput, LmiError>)> {
    let setup = || -> Result<_, LmiError> {
        let model = elbow_model(design, ranges)?;
        let gains = to_matrices("F", f)?;
        let bound = input_bound(u_max, initial_errors)?;
        Ok((model, gains, bound))
    };
    let (model, gains, bound) = match setup() {
        Ok(x) => x,
        Err(e) => return vec![("robust controller".into(), Err(e))],
    };
    let certs = certify_robust(&model, &gains, bound.as_ref());
    let conds: Vec<Condition> = match model.check_gains(&gains) {
        Ok(()) => model.conditions(&gains).into_iter().map(|x| x.1).collect(),
        Err(_) => Vec::new(),
    };
    let with_p = |p: &DMatrix<f64>| CertificateOutput {
        what: String::new(),
        decay: decay_with(&conds, p),
        decay_upper_bound: conds
            .iter()
            .map(|c| -spectral_abscissa(&c.h))
            .fold(f64::INFINITY, f64::min),
        lyapunov: to_rows(p),
        conditions: conds
            .iter()
            .map(|c| {
                let one = [c.clone()];
                (
                    c.label.clone(),
                    spectral_abscissa(&c.h),
                    decay_with(&one, p),
                )
            })
            .collect(),
        gamma: None,
        region: None,
    };
    let mut out = vec![(
        "robust controller".to_string(),
        require_decay(
            "robust controller",
            certs.decay.map(|c| cert_out("robust controller", c)),
            design.controller_decay,
        ),
    )];
    let gamma = certs.gamma.and_then(|(g, p)| match hinf_gamma {
        Some(need) if need > 0.0 && g > need => Err(LmiError::Infeasible {
            asked: format!("L2 gain below {need}"),
            achievable: Some(format!("these gains certify {g:.6e}")),
        }),
        _ => Ok(CertificateOutput {
            what: "robust L2 gain".into(),
            gamma: Some(g),
            ..with_p(&p)
        }),
    });
    out.push(("robust L2 gain".into(), gamma));
    if let Some(r) = certs.region {
        let region = r.and_then(|r| {
            if r.box_scale < 1.0 {
                Err(LmiError::Infeasible {
                    asked: format!(
                        "|u| <= {} from every initial error in the box {:?}",
                        r.u_max, r.initial_errors
                    ),
                    achievable: Some(format!(
                        "the largest certified box is {:.4} times that one",
                        r.box_scale
                    )),
                })
            } else {
                let p = to_matrix("P", &r.lyapunov)?;
                Ok(CertificateOutput {
                    what: "robust input bound".into(),
                    region: Some(r),
                    ..with_p(&p)
                })
            }
        });
        out.push(("robust input bound".into(), region));
    }
    out
}
