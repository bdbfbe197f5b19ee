//! The arm26 elbow plant: forearm + six Thelen 2003 muscles + the robot's elbow torque,
//! and its error-controlled integration.
//!
//! State y = (theta, theta', a_1..a_6, l_M1..l_M6), inputs held over a step:
//! robot torque tau_r and excitations u_1..u_6. Equations:
//!
//! * theta'' = (tau_r + tau_h + tau_g(theta)) / I_a, with the human torque
//!   tau_h = sum_i r_i(theta) F_T,i (net muscle moment about the elbow, the quantity
//!   OpenSim's inverse dynamics attributes to the muscles);
//! * a_i' and l_Mi' from [`crate::muscle::Thelen::rates`] at l_MT,i(theta).
//!
//! The fibre dynamics are stiff: d l_M' / d l_M, the tendon stiffness over the
//! force-velocity slope, reaches about -2.5e3 1/s in arm26 (TRIlong at low activation,
//! elbow flexed), so a fixed 10 ms explicit step diverges. [`Arm26Model::advance`]
//! uses a linearly implicit Rosenbrock method (Shampine and Reichelt's second-order
//! W-method with a third-order error estimate, the one of MATLAB's `ode23s`), with a
//! Jacobian built from the model's structure at the start of every step (analytic
//! muscle partials computed with the step's last evaluation, see `Jac`), step size
//! control, and the last step shortened to land exactly on t + h. The Jacobian is a
//! function of the state and inputs only, so a [`State`] is fully described by its
//! numbers: a copy or a restored record continues exactly like the original.

use crate::body::{Forearm, Kinematics};
use crate::error::Error;
use crate::muscle::{MusclePartials, Thelen};
use crate::osim::{OsimModel, ARM26_OSIM};
use crate::path::{MusclePath, PathState, WrapCache};
use crate::path_table::PathTable;
use crate::wrap::PlacedWrap;
use nalgebra::SVector;
use std::sync::Arc;

/// Number of muscles of arm26.
pub const N_MUSCLES: usize = 6;
/// arm26's muscles in the order of its `.osim` file (checked against the file), the order
/// of every per-muscle array of this crate and of the FMUs' `excitation.<m>`,
/// `fiber_length.<m>`, ... variables.
pub const MUSCLES: [&str; N_MUSCLES] =
    ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"];
/// Length of the state vector.
pub const N_STATE: usize = 2 + 2 * N_MUSCLES;

/// The state vector type.
pub type StateVec = SVector<f64, N_STATE>;

/// The plant's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Time (s).
    pub time: f64,
    /// Elbow angle theta = `r_elbow_flex` (rad).
    pub theta: f64,
    /// Elbow angular velocity theta' (rad/s).
    pub theta_dot: f64,
    /// Muscle activations, file order.
    pub activation: [f64; N_MUSCLES],
    /// Fibre lengths (m), file order.
    pub fiber_length: [f64; N_MUSCLES],
    /// Step size the integrator will try first (s); carried so that successive
    /// communication steps do not restart from a tiny step. Any positive value is valid.
    pub step_hint: f64,
    /// Cumulative integrator statistics (diagnostics only).
    pub stats: Stats,
    /// Path geometry at `theta` from the last evaluation, reused by the next
    /// [`Arm26Model::advance`] (the geometry depends on theta only, the inputs change
    /// between calls). Ignored unless its angle equals `theta` exactly; recomputing it
    /// gives the same numbers, so a restored state may leave it at its default.
    pub geometry: GeometryCache,
    /// The last evaluation of the model, at this state (see [`EvalCache`]); the default
    /// is always valid.
    pub last_eval: EvalCache,
}

/// The model's last evaluation in [`Arm26Model::advance`] and the state it was made
/// at. Everything in it but the activation rates and theta'' is independent of the
/// inputs (fibre velocities, tendon forces, their partials, the geometry), so the next
/// call starts from it, recomputing only those, when the state has not changed since:
/// the same numbers as a fresh evaluation, for a sixth of its cost.
/// `EvalCache::default()` holds nothing (the next call evaluates afresh); a caller that
/// restores a [`State`] from storage may use it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalCache {
    at: StateVec,
    eval: Eval,
}

impl Default for EvalCache {
    fn default() -> Self {
        EvalCache {
            at: StateVec::repeat(f64::NAN),
            eval: Eval {
                ydot: StateVec::zeros(),
                tendon_force: [0.0; N_MUSCLES],
                tau_human: 0.0,
                jac: Jac::default(),
                geometry: GeometryCache::default(),
            },
        }
    }
}

/// Musculotendon lengths, moment arms and gravity torque at one angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryCache {
    /// The angle they were computed at (NaN: none).
    pub theta: f64,
    /// l_MT per muscle (m).
    pub length: [f64; N_MUSCLES],
    /// Moment arm per muscle (m).
    pub moment_arm: [f64; N_MUSCLES],
    /// Gravity torque (N m).
    pub tau_gravity: f64,
    /// Its slope d tau_g / d theta (N m / rad), for the integrator's Jacobian.
    pub dtau_gravity: f64,
}

impl Default for GeometryCache {
    fn default() -> Self {
        GeometryCache {
            theta: f64::NAN,
            length: [0.0; N_MUSCLES],
            moment_arm: [0.0; N_MUSCLES],
            tau_gravity: 0.0,
            dtau_gravity: 0.0,
        }
    }
}

/// Integrator counters, cumulative over the life of a [`State`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
}

/// Inputs held constant over one [`Arm26Model::advance`] call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Robot torque on the elbow (N m), positive flexes (a `CoordinateActuator` with
    /// optimal force 1 on `r_elbow_flex`).
    pub tau_robot: f64,
    /// Muscle excitations u in [0, 1], file order.
    pub excitation: [f64; N_MUSCLES],
}

/// Everything the plant reports at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// theta (rad).
    pub theta: f64,
    /// theta' (rad/s).
    pub theta_dot: f64,
    /// theta'' (rad/s^2) under the current inputs.
    pub theta_ddot: f64,
    /// Net muscle moment about the elbow tau_h = sum r_i F_T,i (N m).
    pub tau_human: f64,
    /// Gravity torque about the elbow (N m).
    pub tau_gravity: f64,
    /// Activations.
    pub activation: [f64; N_MUSCLES],
    /// Fibre lengths (m).
    pub fiber_length: [f64; N_MUSCLES],
    /// Tendon forces F_T (N).
    pub tendon_force: [f64; N_MUSCLES],
    /// Moment arms r about the elbow (m).
    pub moment_arm: [f64; N_MUSCLES],
    /// Musculotendon lengths l_MT (m).
    pub mt_length: [f64; N_MUSCLES],
    /// Whether theta is outside the coordinate's nominal range (0..2.269 rad in arm26).
    pub out_of_range: bool,
    /// Fibre velocities l_M' (m/s), lengthening positive: what the muscle spindles sense.
    pub fiber_velocity: [f64; N_MUSCLES],
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance on every state component.
    pub rtol: f64,
    /// Absolute tolerance on theta (rad), theta' (rad/s), activations, and fibre
    /// lengths (in units of each muscle's optimal fibre length).
    pub atol: [f64; 4],
    /// Smallest step before giving up (s).
    pub h_min: f64,
    /// Largest step (s).
    pub h_max: f64,
    /// Most steps per `advance` call.
    pub max_steps: usize,
}

impl Default for Tolerances {
    /// rtol 1e-4; atol 1e-5 rad, 1e-4 rad/s, 1e-4, 1e-4 optimal fibre lengths; steps in
    /// [1e-10, 0.01] s. With these, 1 ms communication steps take about one integrator
    /// step each and the fidelity tests measure an RMS difference of about 5e-7 rad in
    /// theta from OpenSim 4.6 (RK-Merson at accuracy 1e-5).
    fn default() -> Self {
        Tolerances {
            rtol: 1e-4,
            atol: [1e-5, 1e-4, 1e-4, 1e-4],
            h_min: 1e-10,
            h_max: 0.01,
            max_steps: 1_000_000,
        }
    }
}

/// The arm26 plant built from an `.osim` model.
#[derive(Debug, Clone)]
pub struct Arm26Model {
    /// Muscles (file order).
    pub muscles: Vec<Thelen>,
    paths: Vec<MusclePath>,
    wraps: Vec<PlacedWrap>,
    /// Elbow kinematics and forearm mass properties.
    pub forearm: Forearm,
    /// Integrator tolerances (public so callers can tighten or relax them).
    pub tolerances: Tolerances,
    scale: StateVec,
    /// The fast path geometry, if used ([`Arm26Model::with_path_table`]).
    path_table: Option<Arc<PathTable>>,
}

/// Name of the elbow coordinate driven by the plant.
pub const ELBOW: &str = "r_elbow_flex";

impl Default for Arm26Model {
    /// The model from the embedded `reference/arm26.osim`.
    fn default() -> Self {
        Self::from_osim_str(ARM26_OSIM).expect("embedded arm26.osim is valid")
    }
}

/// One evaluation of the model at (y, u): the state derivative, what the outputs need
/// beyond y and the geometry, and (when asked for) the Jacobian there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Eval {
    ydot: StateVec,
    tendon_force: [f64; N_MUSCLES],
    tau_human: f64,
    jac: Jac,
    geometry: GeometryCache,
}

impl Arm26Model {
    /// Builds the plant from `.osim` text (OpenSim 4.x), the elbow being
    /// `r_elbow_flex` and every other coordinate held at its default value.
    pub fn from_osim_str(text: &str) -> Result<Self, Error> {
        Self::from_osim(&OsimModel::parse(text)?)
    }

    /// Builds the plant from an `.osim` file.
    pub fn from_osim_path(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        Self::from_osim(&OsimModel::from_path(path)?)
    }

    /// Builds the plant from a parsed model.
    pub fn from_osim(model: &OsimModel) -> Result<Self, Error> {
        let kin = Kinematics::new(model, ELBOW)?;
        if model.muscles.len() != N_MUSCLES {
            return Err(Error::Unsupported(format!(
                "{} muscles; this plant is built for arm26's {N_MUSCLES}",
                model.muscles.len()
            )));
        }
        let mut wraps = Vec::new();
        let mut wrap_bodies = Vec::new();
        for w in &model.wrap_objects {
            let x = if w.body == kin.forearm.body {
                kin.forearm.transform(0.0)
            } else {
                *kin.fixed_transform(&w.body).ok_or_else(|| {
                    Error::Model(format!(
                        "wrap object `{}`: unknown body `{}`",
                        w.name, w.body
                    ))
                })?
            };
            wraps.push(PlacedWrap::new(w, &x));
            wrap_bodies.push(w.body.clone());
        }
        let held = |c: &str| -> Option<f64> {
            model
                .joints
                .iter()
                .flat_map(|j| j.coordinates.iter())
                .find(|x| x.name == c)
                .map(|x| x.default_value)
        };
        let mut paths = Vec::new();
        let mut muscles = Vec::new();
        for m in &model.muscles {
            paths.push(MusclePath::new(m, &kin, &wraps, &wrap_bodies, &held)?);
            muscles.push(Thelen::new(&m.name, &m.params)?);
        }
        let mut scale = StateVec::zeros();
        scale[0] = 1.0;
        scale[1] = 1.0;
        for (i, m) in muscles.iter().enumerate() {
            scale[2 + i] = 1.0;
            scale[2 + N_MUSCLES + i] = m.p.optimal_fiber_length;
        }
        Ok(Arm26Model {
            muscles,
            paths,
            wraps,
            forearm: kin.forearm,
            tolerances: Tolerances::default(),
            scale,
            path_table: None,
        })
    }

    /// This model with its path geometry taken from `table` (built by
    /// [`PathTable::build`] from this model, or from one with the same paths: the
    /// muscle strengths, mass properties and tolerances do not enter it) where the table
    /// answers, exact elsewhere; `None`: exact everywhere (the default).
    pub fn with_path_table(mut self, table: Option<Arc<PathTable>>) -> Self {
        self.path_table = table;
        self
    }

    /// The path table in use, if any.
    pub fn path_table(&self) -> Option<&PathTable> {
        self.path_table.as_deref()
    }

    /// Muscle names in file order.
    pub fn muscle_names(&self) -> [&str; N_MUSCLES] {
        std::array::from_fn(|i| self.muscles[i].name.as_str())
    }

    /// Musculotendon length and moment arm of muscle `i` (`< N_MUSCLES`, else a panic)
    /// at elbow angle `theta`, exact.
    pub fn muscle_path(&self, i: usize, theta: f64) -> PathState {
        let x = self.forearm.transform(theta);
        self.paths[i].eval(
            theta,
            &x,
            &self.forearm,
            &self.wraps,
            &mut WrapCache::default(),
        )
    }

    /// Musculotendon length and moment arm of every muscle at elbow angle `theta`.
    pub fn path_geometry(&self, theta: f64) -> [PathState; N_MUSCLES] {
        let x = self.forearm.transform(theta);
        let mut cache = WrapCache::default();
        std::array::from_fn(|i| {
            self.paths[i].eval(theta, &x, &self.forearm, &self.wraps, &mut cache)
        })
    }

    /// A state at rest at (`theta`, `theta_dot`) with the given activations and the
    /// fibres in equilibrium with their tendons (OpenSim's `equilibrateMuscles`:
    /// fibre-velocity split between tendon and fibre by their stiffnesses, with the
    /// musculotendon lengthening speed -r theta').
    pub fn equilibrate(
        &self,
        theta: f64,
        theta_dot: f64,
        activation: &[f64; N_MUSCLES],
    ) -> Result<State, Error> {
        if !theta.is_finite() || !theta_dot.is_finite() || activation.iter().any(|a| !a.is_finite())
        {
            return Err(Error::Input(
                "equilibrate: non-finite theta, theta_dot or activation".into(),
            ));
        }
        let g = self.path_geometry(theta);
        let mut fiber_length = [0.0; N_MUSCLES];
        for i in 0..N_MUSCLES {
            let (l, _) = self.muscles[i].equilibrium(
                activation[i],
                g[i].length,
                -g[i].moment_arm * theta_dot,
            )?;
            fiber_length[i] = l;
        }
        Ok(State {
            time: 0.0,
            theta,
            theta_dot,
            activation: *activation,
            fiber_length,
            step_hint: 1e-4,
            stats: Stats::default(),
            geometry: GeometryCache::default(),
            last_eval: EvalCache::default(),
        })
    }

    fn to_vec(s: &State) -> StateVec {
        let mut y = StateVec::zeros();
        y[0] = s.theta;
        y[1] = s.theta_dot;
        for i in 0..N_MUSCLES {
            y[2 + i] = s.activation[i];
            y[2 + N_MUSCLES + i] = s.fiber_length[i];
        }
        y
    }

    fn from_vec(y: &StateVec, s: &mut State) {
        s.theta = y[0];
        s.theta_dot = y[1];
        for i in 0..N_MUSCLES {
            s.activation[i] = y[2 + i];
            s.fiber_length[i] = y[2 + N_MUSCLES + i];
        }
    }

    fn geometry_at(&self, theta: f64) -> GeometryCache {
        let x = self.forearm.transform(theta);
        let fa = &self.forearm;
        // d tau_g / d theta = s a . ((s a x c_G) x m g).
        let c_g = x.r * fa.com_rel_b;
        let dtau_gravity = fa.slope
            * fa.axis_g
                .dot(&(fa.axis_g.cross(&c_g) * fa.slope).cross(&(fa.gravity * fa.mass)));
        let mut g = GeometryCache {
            theta,
            tau_gravity: fa.gravity_torque(&x),
            dtau_gravity,
            ..Default::default()
        };
        let mut cache = WrapCache::default();
        let table = self.path_table.as_deref();
        for i in 0..N_MUSCLES {
            let p = match table.and_then(|t| t.eval(i, theta)) {
                Some(p) => p,
                None => self.paths[i].eval(theta, &x, fa, &self.wraps, &mut cache),
            };
            g.length[i] = p.length;
            g.moment_arm[i] = p.moment_arm;
        }
        g
    }

    /// The evaluation at y, with the Jacobian when `P`.
    fn eval<const P: bool>(&self, y: &StateVec, u: &Inputs) -> Eval {
        let g = self.geometry_at(y[0]);
        self.eval_with::<P>(y, u, &g)
    }

    /// The evaluation at y given the geometry at y[0]; with `P` also the structured
    /// Jacobian (see [`Jac`]) from the muscles' analytic partials. The angle enters the
    /// muscles through l_MT only, with d l_MT / d theta = -r; the change of r itself
    /// with theta is left out (a W-method keeps its order with an approximate
    /// Jacobian).
    fn eval_with<const P: bool>(&self, y: &StateVec, u: &Inputs, g: &GeometryCache) -> Eval {
        let mut ydot = StateVec::zeros();
        let mut jac = Jac::default();
        let ia = self.forearm.inertia_axis;
        let mut tendon_force = [0.0; N_MUSCLES];
        let mut tau_h = 0.0;
        let mut w_t = g.dtau_gravity / ia;
        for i in 0..N_MUSCLES {
            let (a, l) = (y[2 + i], y[2 + N_MUSCLES + i]);
            let m = &self.muscles[i];
            let (r, d): (_, MusclePartials) = if P {
                m.rates_partials(a, l, u.excitation[i], g.length[i])
            } else {
                (
                    m.rates(a, l, u.excitation[i], g.length[i]),
                    Default::default(),
                )
            };
            ydot[2 + i] = r.activation_rate;
            ydot[2 + N_MUSCLES + i] = r.fiber_velocity;
            let arm = g.moment_arm[i];
            tau_h += arm * r.tendon_force;
            tendon_force[i] = r.tendon_force;
            if P {
                jac.a_a[i] = d.activation_rate_a;
                jac.l_a[i] = d.fiber_velocity_a;
                jac.l_l[i] = d.fiber_velocity_l;
                jac.l_t[i] = -arm * d.fiber_velocity_lmt;
                jac.w_l[i] = arm * d.tendon_force_l / ia;
                w_t += -arm * arm * d.tendon_force_lmt / ia;
            }
        }
        jac.w_t = w_t;
        ydot[0] = y[1];
        ydot[1] = (u.tau_robot + tau_h + g.tau_gravity) / ia;
        Eval {
            ydot,
            tendon_force,
            tau_human: tau_h,
            jac,
            geometry: *g,
        }
    }

    /// `e`, an evaluation with the Jacobian at y under other inputs, brought to `u`:
    /// bit for bit what `eval_with::<true>` at y under `u` gives (the activation rates,
    /// their partials and theta'' are the only parts that depend on the inputs, and they
    /// are computed by the same expressions).
    fn with_inputs(&self, e: &Eval, y: &StateVec, u: &Inputs) -> Eval {
        let mut e = *e;
        for i in 0..N_MUSCLES {
            let (r, d) = self.muscles[i].activation_rate_partial(y[2 + i], u.excitation[i]);
            e.ydot[2 + i] = r;
            e.jac.a_a[i] = d;
        }
        e.ydot[0] = y[1];
        e.ydot[1] =
            (u.tau_robot + e.tau_human + e.geometry.tau_gravity) / self.forearm.inertia_axis;
        e
    }

    /// The outputs at y from its evaluation.
    fn outputs_of(&self, y: &StateVec, e: &Eval) -> Outputs {
        let g = &e.geometry;
        Outputs {
            theta: y[0],
            theta_dot: y[1],
            theta_ddot: e.ydot[1],
            tau_human: e.tau_human,
            tau_gravity: g.tau_gravity,
            activation: std::array::from_fn(|i| y[2 + i]),
            fiber_length: std::array::from_fn(|i| y[2 + N_MUSCLES + i]),
            tendon_force: e.tendon_force,
            moment_arm: g.moment_arm,
            mt_length: g.length,
            out_of_range: !self.forearm.in_range(y[0]),
            fiber_velocity: std::array::from_fn(|i| e.ydot[2 + N_MUSCLES + i]),
        }
    }

    /// Outputs at `state` under `inputs` (one evaluation of the model).
    pub fn outputs(&self, state: &State, inputs: &Inputs) -> Outputs {
        let y = Self::to_vec(state);
        let e = if state.geometry.theta == state.theta {
            self.eval_with::<false>(&y, inputs, &state.geometry)
        } else {
            self.eval::<false>(&y, inputs)
        };
        self.outputs_of(&y, &e)
    }

    /// Solves (I - g J) x = b for the structured J.
    fn solve(j: &Jac, g: f64, b: &StateVec) -> StateVec {
        let mut x = StateVec::zeros();
        // Activations: (1 - g J_aa) x_a = b_a.
        for i in 0..N_MUSCLES {
            x[2 + i] = b[2 + i] / (1.0 - g * j.a_a[i]);
        }
        // Fibres: x_l = c + d x_theta.
        let mut c = [0.0; N_MUSCLES];
        let mut d = [0.0; N_MUSCLES];
        for i in 0..N_MUSCLES {
            let den = 1.0 - g * j.l_l[i];
            c[i] = (b[2 + N_MUSCLES + i] + g * j.l_a[i] * x[2 + i]) / den;
            d[i] = g * j.l_t[i] / den;
        }
        // Velocity row: x_w = bb + cc x_theta.
        let mut bb = b[1];
        let mut cc = g * j.w_t;
        for i in 0..N_MUSCLES {
            bb += g * j.w_l[i] * c[i];
            cc += g * j.w_l[i] * d[i];
        }
        // Angle row: x_theta - g x_w = b_theta.
        let xt = (b[0] + g * bb) / (1.0 - g * cc);
        x[0] = xt;
        x[1] = bb + cc * xt;
        for i in 0..N_MUSCLES {
            x[2 + N_MUSCLES + i] = c[i] + d[i] * xt;
        }
        x
    }

    fn err_norm(&self, e: &StateVec, y0: &StateVec, y1: &StateVec) -> f64 {
        let t = &self.tolerances;
        let mut m: f64 = 0.0;
        for k in 0..N_STATE {
            let atol = match k {
                0 => t.atol[0],
                1 => t.atol[1],
                k if k < 2 + N_MUSCLES => t.atol[2],
                _ => t.atol[3] * self.scale[k],
            };
            let sc = atol + t.rtol * y0[k].abs().max(y1[k].abs());
            m = m.max((e[k] / sc).abs());
        }
        m
    }

    /// Advances `state` from `state.time` by `h` (> 0) under `inputs` held constant,
    /// landing exactly on `state.time + h`, and returns the outputs there. On error
    /// `state` is left as it was (the integration runs on local copies, the state is
    /// written once at the end).
    pub fn advance(&self, state: &mut State, h: f64, inputs: &Inputs) -> Result<Outputs, Error> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Error::Input(format!(
                "advance: step {h} must be positive and finite"
            )));
        }
        if !inputs.tau_robot.is_finite() || inputs.excitation.iter().any(|u| !u.is_finite()) {
            return Err(Error::Input(
                "advance: non-finite robot torque or excitation".into(),
            ));
        }
        let tol = self.tolerances;
        let t_end = state.time + h;
        let mut t = state.time;
        let mut y = Self::to_vec(state);
        let mut hs = state.step_hint.clamp(tol.h_min, tol.h_max).min(h);
        let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
        let e32 = 6.0 + std::f64::consts::SQRT_2;
        // The Jacobian used by a step is the one at its start, from f0: after a
        // rejection the retry (same start) uses it again.
        let mut f0 = if state.last_eval.at == y {
            self.with_inputs(&state.last_eval.eval, &y, inputs)
        } else if state.geometry.theta == state.theta {
            self.eval_with::<true>(&y, inputs, &state.geometry)
        } else {
            self.eval::<true>(&y, inputs)
        };
        let mut steps = 0;
        let mut hint = hs;
        let mut stats = state.stats;
        while t < t_end {
            steps += 1;
            if steps > tol.max_steps {
                return Err(Error::Integration(format!(
                    "more than {} steps at t = {t}",
                    tol.max_steps
                )));
            }
            let last = t + hs >= t_end - 1e-12 * t_end.abs().max(1.0);
            let hh = if last { t_end - t } else { hs };
            let g = hh * d;
            let jac = &f0.jac;
            let k1 = Self::solve(jac, g, &f0.ydot);
            // The stage's path geometry is computed afresh although it is most of its
            // cost (a third of the step): taken from the step start's, linearised as
            // the Jacobian is (l_MT - r dtheta, r held), it moved theta by 3e-5 rad RMS
            // on bench_step's 10 s scenario, against 5e-7 rad from OpenSim. Nearly all
            // of that is the held r (with r exact and l_MT linearised: 4e-8 rad), and r
            // needs the whole path (issue 20; measured with examples/replay).
            let f1 = self.eval::<false>(&(y + k1 * (0.5 * hh)), inputs);
            let k2 = Self::solve(jac, g, &(f1.ydot - k1)) + k1;
            let y1 = y + k2 * hh;
            // With the Jacobian: if the step is accepted this is the next step's f0.
            let f2 = self.eval::<true>(&y1, inputs);
            let k3 = Self::solve(
                jac,
                g,
                &(f2.ydot - (k2 - f1.ydot) * e32 - (k1 - f0.ydot) * 2.0),
            );
            let err = (k1 - k2 * 2.0 + k3) * (hh / 6.0);
            let en = self.err_norm(&err, &y, &y1);
            let finite = y1.iter().all(|v| v.is_finite()) && en.is_finite();
            if finite && en <= 1.0 {
                stats.accepted += 1;
                t = if last { t_end } else { t + hh };
                y = y1;
                f0 = f2;
                let fac = if en > 0.0 {
                    (0.8 * en.powf(-1.0 / 3.0)).clamp(0.2, 5.0)
                } else {
                    5.0
                };
                if !last {
                    hint = hh;
                }
                hs = (hh * fac).clamp(tol.h_min, tol.h_max);
                if last {
                    hint = hint.max(hs.min(hint * 5.0));
                }
            } else {
                stats.rejected += 1;
                let fac = if finite {
                    (0.8 * en.powf(-1.0 / 3.0)).clamp(0.1, 0.5)
                } else {
                    0.25
                };
                hs = hh * fac;
                if hs < tol.h_min {
                    return Err(Error::Integration(format!(
                        "step size {hs:.3e} below minimum at t = {t} (error norm {en:.3e})"
                    )));
                }
            }
        }
        Self::from_vec(&y, state);
        state.stats = stats;
        state.geometry = f0.geometry;
        state.last_eval = EvalCache { at: y, eval: f0 };
        state.time = t_end;
        state.step_hint = hint;
        Ok(self.outputs_of(&y, &f0))
    }
}

/// Non-zero partial derivatives of the state derivative (per muscle i):
/// d theta'/d theta' = 1 (exact), d theta''/d theta = `w_t`,
/// d theta''/d l_i = `w_l`, d a_i'/d a_i = `a_a`, d l_i'/d a_i = `l_a`,
/// d l_i'/d l_i = `l_l`, d l_i'/d theta = `l_t`. (Thelen's fibre velocity does not
/// depend on theta', activation on anything but itself and the excitation, nor the
/// tendon force, hence theta'', on the activations.)
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Jac {
    w_t: f64,
    w_l: [f64; N_MUSCLES],
    a_a: [f64; N_MUSCLES],
    l_a: [f64; N_MUSCLES],
    l_l: [f64; N_MUSCLES],
    l_t: [f64; N_MUSCLES],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pd_inputs(t: f64, s: &State) -> Inputs {
        let w = t + 1.5 * std::f64::consts::PI;
        let (thd, thd_dot) = (1.57 * w.sin() + 1.5, 1.57 * w.cos());
        Inputs {
            tau_robot: 60.0 * (thd - s.theta) + 6.0 * (thd_dot - s.theta_dot),
            excitation: [0.02, 0.02, 0.02, 0.1, 0.1, 0.1],
        }
    }

    #[test]
    fn equilibrium_at_rest_has_still_fibres() {
        let m = Arm26Model::default();
        for theta in [0.3, 1.2, 2.2] {
            let s = m
                .equilibrate(theta, 0.0, &[0.05, 0.1, 0.2, 0.3, 0.4, 0.5])
                .unwrap();
            let g = m.path_geometry(theta);
            for (i, gi) in g.iter().enumerate() {
                let r = m.muscles[i].rates(s.activation[i], s.fiber_length[i], 0.1, gi.length);
                assert!(
                    r.fiber_velocity.abs() < 1e-6,
                    "{} at {theta}: {}",
                    m.muscles[i].name,
                    r.fiber_velocity
                );
            }
        }
    }

    #[test]
    fn lands_on_communication_points_for_any_step() {
        // Tight tolerances, so that differences between communication steps reflect
        // the landing logic and not the (tolerance-sized) integration error.
        let mut m = Arm26Model::default();
        m.tolerances.rtol = 1e-8;
        m.tolerances.atol = [1e-9; 4];
        let s0 = m.equilibrate(1.6, 0.0, &[0.05; 6]).unwrap();
        let u = Inputs {
            tau_robot: 1.0,
            excitation: [0.05, 0.05, 0.05, 0.2, 0.2, 0.2],
        };
        let mut finals = Vec::new();
        for (n, h) in [(1usize, 0.2), (20, 0.01), (200, 0.001), (7, 0.2 / 7.0)] {
            let mut s = s0;
            for _ in 0..n {
                m.advance(&mut s, h, &u).unwrap();
            }
            assert!((s.time - 0.2).abs() < 1e-15, "{}", s.time);
            finals.push(s);
        }
        for s in &finals[1..] {
            assert!(
                (s.theta - finals[0].theta).abs() < 1e-7,
                "{} {}",
                s.theta,
                finals[0].theta
            );
            for i in 0..N_MUSCLES {
                assert!((s.fiber_length[i] - finals[0].fiber_length[i]).abs() < 1e-8);
            }
        }
    }

    /// Fixed steps (tolerance never binding): the error against a tight-tolerance
    /// reference falls like h^2 (the W-method's order). Measured in the asymptotic
    /// range: with the analytic Jacobian the error of this run changes sign near
    /// h = 1.2 ms (-2.6e-7, -7.4e-8, -1.9e-8 rad at the three steps below).
    #[test]
    fn second_order_convergence() {
        let mut reference = Arm26Model::default();
        reference.tolerances.rtol = 1e-12;
        reference.tolerances.atol = [1e-14; 4];
        let s0 = reference.equilibrate(1.6, 0.0, &[0.1; 6]).unwrap();
        let u = Inputs {
            tau_robot: 0.5,
            excitation: [0.1, 0.1, 0.1, 0.25, 0.25, 0.25],
        };
        let t_end = 0.05;
        let mut r = s0;
        reference.advance(&mut r, t_end, &u).unwrap();
        let mut errs = Vec::new();
        for h in [2.5e-4, 1.25e-4, 6.25e-5] {
            let mut m = Arm26Model::default();
            m.tolerances.rtol = 1e9;
            m.tolerances.atol = [1e9; 4];
            m.tolerances.h_max = h;
            let mut s = s0;
            s.step_hint = h;
            m.advance(&mut s, t_end, &u).unwrap();
            errs.push((s.theta - r.theta).abs());
        }
        let o1 = (errs[0] / errs[1]).log2();
        let o2 = (errs[1] / errs[2]).log2();
        assert!(errs[2] < 1e-7, "{errs:?}");
        assert!(o1 > 1.6 && o2 > 1.6, "observed orders {o1} {o2} ({errs:?})");
    }

    /// With the muscles made negligible (F_iso = 1e-9 N) the forearm is a pendulum
    /// about the elbow: E = I theta'^2 / 2 - m g . c_G(theta) is conserved.
    #[test]
    fn pendulum_conserves_energy() {
        let text = ARM26_OSIM
            .split("<max_isometric_force>")
            .enumerate()
            .map(|(i, part)| {
                if i == 0 {
                    part.to_string()
                } else {
                    let end = part.find('<').unwrap();
                    format!("<max_isometric_force>1e-9{}", &part[end..])
                }
            })
            .collect::<String>();
        let mut m = Arm26Model::from_osim_str(&text).unwrap();
        m.tolerances.rtol = 1e-9;
        m.tolerances.atol = [1e-10; 4];
        let f = m.forearm.clone();
        let energy = |s: &State| {
            let x = f.transform(s.theta);
            let c = x.r * f.com_rel_b;
            0.5 * f.inertia_axis * s.theta_dot * s.theta_dot - f.mass * f.gravity.dot(&c)
        };
        let mut s = m.equilibrate(1.2, 0.0, &[0.01; 6]).unwrap();
        let e0 = energy(&s);
        let u = Inputs {
            tau_robot: 0.0,
            excitation: [0.01; 6],
        };
        let mut min_theta = s.theta;
        for _ in 0..200 {
            m.advance(&mut s, 0.01, &u).unwrap();
            min_theta = min_theta.min(s.theta);
            assert!(
                (energy(&s) - e0).abs() < 1e-6 * e0.abs().max(1.0),
                "{} vs {e0}",
                energy(&s)
            );
        }
        // It swung through the bottom to the other side (no joint clamp).
        assert!(min_theta < -1.0, "{min_theta}");
    }

    /// Starting from the kept evaluation gives the same bits as starting afresh, with
    /// inputs changing at every call.
    #[test]
    fn kept_evaluation_changes_nothing() {
        let m = Arm26Model::default();
        let mut a = m
            .equilibrate(0.2, 0.0, &[0.02, 0.02, 0.02, 0.1, 0.1, 0.1])
            .unwrap();
        let mut b = a;
        for k in 0..400 {
            let t = k as f64 * 1e-3;
            let mut u = pd_inputs(t, &a);
            u.excitation[k % N_MUSCLES] = 0.05 + 0.3 * (k as f64 * 0.1).sin().abs();
            let oa = m.advance(&mut a, 1e-3, &u).unwrap();
            b.last_eval = EvalCache::default();
            b.geometry = GeometryCache::default();
            let ob = m.advance(&mut b, 1e-3, &u).unwrap();
            assert_eq!(oa, ob, "step {k}");
            assert_eq!(a.last_eval, b.last_eval);
            assert_eq!(
                (a.theta, a.fiber_length, a.step_hint),
                (b.theta, b.fiber_length, b.step_hint)
            );
        }
    }

    /// An integration failure (here: too many steps) leaves the state as it was.
    #[test]
    fn failed_advance_leaves_the_state_untouched() {
        let mut m = Arm26Model::default();
        let u = Inputs {
            tau_robot: 0.5,
            excitation: [0.1; 6],
        };
        let mut s = m.equilibrate(1.0, 0.0, &[0.1; 6]).unwrap();
        m.advance(&mut s, 1e-3, &u).unwrap();
        let before = s;
        m.tolerances.max_steps = 3;
        let err = m.advance(&mut s, 0.5, &u).unwrap_err();
        assert!(matches!(err, Error::Integration(_)), "{err}");
        assert_eq!(s, before);
        // And it still continues from there as if nothing had happened.
        m.tolerances = Tolerances::default();
        let mut fresh = before;
        assert_eq!(
            m.advance(&mut s, 1e-3, &u).unwrap(),
            m.advance(&mut fresh, 1e-3, &u).unwrap()
        );
    }

    #[test]
    fn range_flag_and_bad_inputs() {
        let m = Arm26Model::default();
        let u = Inputs {
            tau_robot: 0.0,
            excitation: [0.01; 6],
        };
        let s = m.equilibrate(2.4, 0.0, &[0.01; 6]).unwrap();
        assert!(m.outputs(&s, &u).out_of_range);
        let s = m.equilibrate(1.0, 0.0, &[0.01; 6]).unwrap();
        assert!(!m.outputs(&s, &u).out_of_range);
        let mut s2 = s;
        assert!(matches!(m.advance(&mut s2, 0.0, &u), Err(Error::Input(_))));
        assert!(matches!(
            m.advance(&mut s2, f64::NAN, &u),
            Err(Error::Input(_))
        ));
        let bad = Inputs {
            tau_robot: f64::INFINITY,
            ..u
        };
        assert!(matches!(
            m.advance(&mut s2, 1e-3, &bad),
            Err(Error::Input(_))
        ));
        // (Debug text: the unset geometry cache holds NaN, which is != itself.)
        assert_eq!(
            format!("{s2:?}"),
            format!("{s:?}"),
            "a rejected call leaves the state untouched"
        );
        assert!(m.equilibrate(f64::NAN, 0.0, &[0.01; 6]).is_err());
        // Degenerate but finite requests answer (Ok or a named Err), never panic.
        for a in [0.0, 1.0, 2.0] {
            if let Err(e) = m.equilibrate(1.0, 5.0, &[a; 6]) {
                assert!(e.to_string().contains("muscle"), "{e}");
            }
        }
    }

    /// OpenSim's moment arm is the force-based one; it equals -dL/dtheta where the
    /// path is a true taut string: straight paths (BIClong, BICshort: their only wrap
    /// is fixed on the upper arm) and TRIlong, whose tangent points OpenSim refines to
    /// 0.1 degree (several wraps). Single-wrap paths (TRIlat, TRImed, BRA on the TRI
    /// cylinder) keep OpenSim's unrefined tangent points, so the two differ there by up
    /// to 1e-4 m (this is OpenSim's behaviour, reproduced; see the fidelity test).
    #[test]
    fn moment_arm_is_minus_dl_dtheta_away_from_jumps() {
        let m = Arm26Model::default();
        let mut worst = [0.0f64; N_MUSCLES];
        for th in [0.3, 0.9, 1.4, 1.9, 2.3] {
            let h = 1e-6;
            let g = m.path_geometry(th);
            let gp = m.path_geometry(th + h);
            let gm = m.path_geometry(th - h);
            for i in 0..N_MUSCLES {
                let d = -(gp[i].length - gm[i].length) / (2.0 * h);
                worst[i] = worst[i].max((g[i].moment_arm - d).abs());
            }
        }
        assert!(worst[3] < 1e-8 && worst[4] < 1e-8, "{worst:?}");
        assert!(worst[0] < 2e-5, "{worst:?}");
        assert!(worst.iter().all(|w| *w < 1e-4), "{worst:?}");
        // Flexors have positive moment arms, extensors negative (OpenSim's sign).
        let g = m.path_geometry(1.0);
        assert!(g[0].moment_arm < 0.0 && g[3].moment_arm > 0.0 && g[5].moment_arm > 0.0);
    }

    #[test]
    fn robot_pd_tracks_and_human_torque_is_reported() {
        let m = Arm26Model::default();
        let mut s = m
            .equilibrate(0.2, 0.0, &[0.02, 0.02, 0.02, 0.1, 0.1, 0.1])
            .unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let u = pd_inputs(t, &s);
            let o = m.advance(&mut s, 1e-3, &u).unwrap();
            let tau: f64 = (0..N_MUSCLES)
                .map(|i| o.moment_arm[i] * o.tendon_force[i])
                .sum();
            assert!((tau - o.tau_human).abs() < 1e-12);
            if t > 1.0 {
                let w = s.time + 1.5 * std::f64::consts::PI;
                worst = worst.max((1.57 * w.sin() + 1.5 - s.theta).abs());
            }
        }
        assert!(worst < 0.2, "{worst}");
    }
}
