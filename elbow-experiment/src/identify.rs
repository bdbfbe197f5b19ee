//! Parameter identification from a recorded movement: the nominal inertia and gravity
//! torque of a single joint, fitted by least squares, then handed to the FMU
//! parameters of later runs (the paper's "m, l need to be known or identified using
//! movement data").
//!
//! The model is a rigid pendulum driven by a known torque,
//!
//! ```text
//! I θ'' + G sin θ = τ            (I = m l², G = m g l)
//! ```
//!
//! fitted on samples recorded at the communication points t_k of a run in which the
//! unknown torques are small (for the arm: the muscles relaxed while the robot moves
//! the forearm). The co-simulation holds τ_k over [t_k, t_k+1] (zero-order hold), so
//! each step gives one equation, second-order accurate in h and free of any filtering:
//!
//! ```text
//! I (θ'_k+1 − θ'_k) / h + G sin((θ_k + θ_k+1) / 2) = τ_k
//! ```
//!
//! With the gravity `g` the target model assumes, the pendulum's mass and length
//! follow: `l = g I / G`, `m = G² / (g² I)`; the two describe the same I and G.
//!
//! `torque` lists the known torques acting on the joint, summed. On a patient that is
//! the robot's torque alone, with the muscles relaxed; but relaxed muscles are not
//! torque-free (arm26's pull up to 2 N·m through passive fibre force, and resist
//! motion), and their angle-dependent part cannot be told apart from gravity by any
//! movement: both are functions of θ alone. Optional `nuisance` terms model them as a
//! damper (`viscous`: + b θ') and a linear spring (`linear_spring`: + p0 + p1 θ),
//! fitted alongside and reported; they remove most of the bias, not all of it. In a
//! co-simulation against a musculoskeletal model the muscles' moment is known (the
//! plant outputs it, as OpenSim's inverse dynamics would), and adding it to `torque`
//! leaves only the discretization's O(h²) error (`tests/paper.rs` finds arm26's forearm
//! to 0.2 % at 1 ms).

use std::path::Path;

use cosim::identification::{Fit, Fitted, IdentificationSpec, Method};
use cosim::metrics::read_columns;
use cosim::table::Source;
use cosim::{Error, Result};
use serde::{Deserialize, Serialize};

/// The method `model = "rigid_pendulum"` of `[[identification]]`.
#[derive(Clone, Copy, Debug, Default)]
pub struct RigidPendulum;

/// The name of [`RigidPendulum`] in `model = "..."`.
pub const RIGID_PENDULUM: &str = "rigid_pendulum";

/// The quantities an identification provides.
pub const QUANTITIES: [&str; 4] = ["inertia", "gravity_torque", "mass", "length"];

/// The keys of a `rigid_pendulum` identification (besides `name`, `run`, `model` and
/// `assign`, which the stage reads).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PendulumSpec {
    /// Recorded column of the joint angle θ (rad).
    pub angle: String,
    /// Recorded column of the joint velocity θ' (rad/s).
    pub velocity: String,
    /// Recorded columns of the known torques acting on the joint (N·m), summed; a
    /// single name or a list.
    pub torque: Columns,
    /// Unmodelled torques fitted alongside (see the module docs).
    #[serde(default)]
    pub nuisance: Vec<Nuisance>,
    /// Only samples at or after this time (leave out the start transient).
    pub after: Option<f64>,
    /// Only samples before this time.
    pub until: Option<f64>,
    /// The gravity the target model assumes, to turn I and G into m and l (m/s²).
    pub gravity: f64,
}

/// One column name or several.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Columns {
    /// One column.
    One(String),
    /// Several, summed.
    Many(Vec<String>),
}

impl Columns {
    /// The names.
    pub fn names(&self) -> Vec<&str> {
        match self {
            Columns::One(s) => vec![s.as_str()],
            Columns::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

/// Unmodelled torque terms fitted alongside the rigid body.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Nuisance {
    /// `+ b θ'` (N·m·s/rad).
    Viscous,
    /// `+ p0 + p1 θ` (N·m, N·m/rad).
    LinearSpring,
}

/// The result of a fit.
#[derive(Clone, Debug, Serialize)]
pub struct Pendulum {
    /// I (kg·m²).
    pub inertia: f64,
    /// G = m g l (N·m).
    pub gravity_torque: f64,
    /// m = G² / (g² I) (kg).
    pub mass: f64,
    /// l = g I / G (m).
    pub length: f64,
    /// The gravity used for m and l (m/s²).
    pub gravity: f64,
    /// `viscous`: b (N·m·s/rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// `linear_spring`: p0 (N·m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_offset: Option<f64>,
    /// `linear_spring`: p1 (N·m/rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_stiffness: Option<f64>,
    /// Equations in the fit.
    pub samples: usize,
    /// RMS of the torque residual τ − (I θ'' + G sin θ) (N·m): the unmodelled torque.
    pub residual_rms: f64,
    /// RMS of the driving torque over the same samples (N·m), to judge the residual.
    pub torque_rms: f64,
    /// 1 − SS_res / SS_tot of the torque.
    pub r_squared: f64,
    /// Condition number of the column-scaled regressor (large: the movement does not
    /// separate inertia from gravity; accelerate more).
    pub condition: f64,
}

impl Pendulum {
    /// A quantity by name (see [`QUANTITIES`]).
    pub fn quantity(&self, q: &str) -> Option<f64> {
        match q {
            "inertia" => Some(self.inertia),
            "gravity_torque" => Some(self.gravity_torque),
            "mass" => Some(self.mass),
            "length" => Some(self.length),
            _ => None,
        }
    }

    /// The fit as the identification stage reports it: every quantity, the fields of
    /// `summary.json`, the log line and the terminal lines.
    pub fn fitted(&self) -> Fitted {
        let report = match serde_json::to_value(self).expect("plain values") {
            serde_json::Value::Object(m) => m,
            _ => unreachable!("a struct serializes to an object"),
        };
        Fitted {
            quantities: QUANTITIES
                .iter()
                .map(|&q| (q.to_owned(), self.quantity(q).expect("a quantity")))
                .collect(),
            report,
            note: format!(
                "inertia {:.6} kg·m², gravity torque {:.6} N·m, mass {:.6} kg, length {:.6} m \
                 (residual {:.4} N·m RMS)",
                self.inertia, self.gravity_torque, self.mass, self.length, self.residual_rms
            ),
            summary: format!(
                " ({} samples, condition {:.1}):\n    \
                 inertia {:.6} kg·m², gravity torque {:.6} N·m -> mass {:.6} kg, length {:.6} m (g = {})\n    \
                 residual {:.4} N·m RMS of a {:.4} N·m RMS torque (R² {:.6})\n",
                self.samples, self.condition, self.inertia, self.gravity_torque, self.mass,
                self.length, self.gravity, self.residual_rms, self.torque_rms, self.r_squared
            ),
        }
    }
}

impl PendulumSpec {
    /// Reads the method's keys of an `[[identification]]` and checks them.
    pub fn from_spec(spec: &IdentificationSpec) -> Result<PendulumSpec> {
        let p =
            PendulumSpec::deserialize(toml::Value::Table(spec.options.clone())).map_err(|e| {
                Error::Invalid {
                    context: spec.context(),
                    message: e.message().to_owned(),
                }
            })?;
        p.validate().map_err(|message| Error::Invalid {
            context: spec.context(),
            message,
        })?;
        Ok(p)
    }

    /// Checks what does not need the run: gravity and window.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if !(self.gravity.is_finite() && self.gravity > 0.0) {
            return Err(format!(
                "gravity = {} must be positive and finite",
                self.gravity
            ));
        }
        for (key, bound) in [("after", self.after), ("until", self.until)] {
            if let Some(b) = bound.filter(|b| !b.is_finite()) {
                return Err(format!("{key} = {b} is not a finite time"));
            }
        }
        if let (Some(a), Some(u)) = (self.after, self.until) {
            if u <= a {
                return Err(format!("until = {u} is not after after = {a}"));
            }
        }
        Ok(())
    }

    /// The recorded columns the fit reads: angle, velocity, then the torques.
    pub fn columns(&self) -> Vec<&str> {
        let mut names = vec![self.angle.as_str(), self.velocity.as_str()];
        names.extend(self.torque.names());
        names
    }

    /// Fits on a CSV (a `time` column and the named ones).
    pub fn identify_csv(&self, csv: &Path) -> Result<Pendulum> {
        self.fit_rows(
            Source::Csv(csv),
            &format!("identification on {}", csv.display()),
        )
    }

    /// [`Self::identify_csv`] on a run's rows (a CSV or a table), its own errors under
    /// `context` (those of reading the rows name them themselves).
    fn fit_rows(&self, rows: Source<'_>, context: &str) -> Result<Pendulum> {
        let invalid = |message| Error::Invalid {
            context: context.to_owned(),
            message,
        };
        self.validate().map_err(invalid)?;
        let (time, data) = read_columns(rows, &self.columns())?;
        let torque: Vec<f64> = (0..time.len())
            .map(|i| data[2..].iter().map(|c| c[i]).sum())
            .collect();
        fit_rigid_pendulum(
            &time,
            &data[0],
            &data[1],
            &torque,
            &Window {
                after: self.after.unwrap_or(f64::NEG_INFINITY),
                until: self.until.unwrap_or(f64::INFINITY),
            },
            &self.nuisance,
            self.gravity,
        )
        .map_err(invalid)
    }
}

impl Method for RigidPendulum {
    fn name(&self) -> &'static str {
        RIGID_PENDULUM
    }

    fn quantities(&self) -> &'static [&'static str] {
        &QUANTITIES
    }

    fn configure(&self, spec: &IdentificationSpec) -> Result<Box<dyn Fit>> {
        Ok(Box::new(PendulumFit {
            name: spec.name.clone(),
            spec: PendulumSpec::from_spec(spec)?,
        }))
    }
}

/// A configured `rigid_pendulum` identification.
struct PendulumFit {
    name: String,
    spec: PendulumSpec,
}

impl Fit for PendulumFit {
    fn columns(&self) -> Vec<String> {
        self.spec.columns().into_iter().map(str::to_owned).collect()
    }

    fn fit(&self, rows: Source<'_>) -> Result<Fitted> {
        let context = format!("identification {:?} on {rows}", self.name);
        Ok(self.spec.fit_rows(rows, &context)?.fitted())
    }
}

/// Largest spread of the time steps in the window, relative to the longest, for the
/// samples to count as equally spaced: far above the rounding of `t0 + k h` written in
/// shortest round-trip form (about 1e-10 of h for a 1000 s run at 1 ms), far below any
/// clock jitter that matters.
pub const MAX_STEP_SPREAD: f64 = 1e-6;

/// Largest RMS difference between the angle's change per step and the mean velocity
/// over the step, relative to the velocity's RMS, for the velocity column to count as
/// the angle's rate. The trapezoid rule makes it O(h²) for a recorded movement (1e-4 and
/// less at 10 ms); beyond 10 % the columns do not describe one movement.
pub const MAX_VELOCITY_MISMATCH: f64 = 0.1;

/// The samples used: `after <= t_k` and `t_k+1 < until`.
#[derive(Clone, Copy, Debug)]
pub struct Window {
    /// First time.
    pub after: f64,
    /// Times at or after this are left out.
    pub until: f64,
}

impl Window {
    /// Every sample.
    pub const ALL: Window = Window {
        after: f64::NEG_INFINITY,
        until: f64::INFINITY,
    };
}

/// Least-squares fit of `I θ'' + G sin θ (+ nuisance) = τ` on the samples of `window`
/// (see the module docs for the discretization). Errors name the problem: too few
/// samples, non-finite values, a movement that cannot separate the terms, or a
/// non-physical result.
pub fn fit_rigid_pendulum(
    time: &[f64],
    angle: &[f64],
    velocity: &[f64],
    torque: &[f64],
    window: &Window,
    nuisance: &[Nuisance],
    gravity: f64,
) -> std::result::Result<Pendulum, String> {
    let n = time.len();
    if angle.len() != n || velocity.len() != n || torque.len() != n {
        return Err("columns of different lengths".into());
    }
    let viscous = nuisance.contains(&Nuisance::Viscous);
    let spring = nuisance.contains(&Nuisance::LinearSpring);
    let names: Vec<&str> = ["acceleration", "sin θ"]
        .into_iter()
        .chain(viscous.then_some("θ'"))
        .chain(spring.then_some("1"))
        .chain(spring.then_some("θ"))
        .collect();
    let k = names.len();
    let mut x: Vec<f64> = Vec::new(); // row-major regressors
    let mut y: Vec<f64> = Vec::new();
    for i in 0..n.saturating_sub(1) {
        if time[i] < window.after || time[i + 1] >= window.until {
            continue;
        }
        let h = time[i + 1] - time[i];
        let vals = [
            angle[i],
            angle[i + 1],
            velocity[i],
            velocity[i + 1],
            torque[i],
        ];
        if let Some(v) = vals.iter().find(|v| !v.is_finite()) {
            return Err(format!("non-finite value {v} at t = {}", time[i]));
        }
        if h <= 0.0 || !h.is_finite() {
            return Err(format!("time does not increase at t = {}", time[i]));
        }
        let mid = 0.5 * (angle[i] + angle[i + 1]);
        x.push((velocity[i + 1] - velocity[i]) / h);
        x.push(mid.sin());
        if viscous {
            x.push(0.5 * (velocity[i] + velocity[i + 1]));
        }
        if spring {
            x.push(1.0);
            x.push(mid);
        }
        y.push(torque[i]);
    }
    let m = y.len();
    // The equations hold for any step, but only if the time column is where the
    // samples were taken: a recording on a jittered clock gives wrong accelerations
    // (28 % off the inertia for a jitter of a third of a step) with a good-looking fit.
    // Co-simulation CSVs are on the grid t0 + k h, equal steps to rounding.
    let steps: Vec<(f64, f64)> = (0..n.saturating_sub(1))
        .filter(|&i| time[i] >= window.after && time[i + 1] < window.until)
        .map(|i| (time[i], time[i + 1] - time[i]))
        .collect();
    if let (Some(short), Some(long)) = (
        steps.iter().min_by(|a, b| a.1.total_cmp(&b.1)),
        steps.iter().max_by(|a, b| a.1.total_cmp(&b.1)),
    ) {
        if long.1 - short.1 > MAX_STEP_SPREAD * long.1 {
            return Err(format!(
                "the time column is not uniformly sampled: steps from {} s (at t = {}) to {} s \
                 (at t = {}); the fit needs the samples at equal steps, as a co-simulation \
                 records them (resample the recording on a uniform grid first)",
                short.1, short.0, long.1, long.0
            ));
        }
    }
    if m < 10 * k {
        return Err(format!(
            "{m} samples in the window; at least {} are needed",
            10 * k
        ));
    }
    // Scale the columns to unit RMS so the conditioning reported is the movement's,
    // not the units'.
    let a = nalgebra::DMatrix::from_row_slice(m, k, &x);
    let scale: Vec<f64> = (0..k)
        .map(|j| (a.column(j).norm_squared() / m as f64).sqrt())
        .collect();
    if let Some(j) = scale.iter().position(|&c| c == 0.0) {
        return Err(match j {
            0 => "the joint does not accelerate in the window: inertia cannot be identified".into(),
            1 => "sin θ is zero throughout the window: the gravity torque cannot be identified"
                .into(),
            _ => format!("regressor {:?} is zero throughout the window", names[j]),
        });
    }
    let mut scaled = a.clone();
    for (j, c) in scale.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / c);
    }
    let svd = scaled.svd(true, true);
    let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
    let condition = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    if condition.is_nan() || condition >= 1e6 {
        return Err(format!(
            "the movement does not separate the terms {names:?} (condition number {condition:.3e}); \
             move faster, over a wider range, or with more than one frequency"
        ));
    }
    let yv = nalgebra::DVector::from_vec(y);
    let p = svd.solve(&yv, 0.0)?;
    let p: Vec<f64> = p.iter().zip(&scale).map(|(p, c)| p / c).collect();
    let resid = &yv - &a * nalgebra::DVector::from_column_slice(&p);
    let ss_res = resid.norm_squared();
    let mean_y = yv.mean();
    let ss_tot = yv.iter().map(|v| (v - mean_y).powi(2)).sum::<f64>();
    let r_squared = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        f64::NAN
    };
    // The velocity must be the angle's rate: a constant angle (no excitation) or a
    // velocity column that is not the angle's fits I and G to noise.
    let (mut mismatch, mut speed) = (0.0, 0.0);
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n.saturating_sub(1) {
        if time[i] < window.after || time[i + 1] >= window.until {
            continue;
        }
        let mean_velocity = 0.5 * (velocity[i] + velocity[i + 1]);
        let rate = (angle[i + 1] - angle[i]) / (time[i + 1] - time[i]);
        mismatch += (rate - mean_velocity).powi(2);
        speed += mean_velocity.powi(2);
        lowest = lowest.min(angle[i]).min(angle[i + 1]);
        highest = highest.max(angle[i]).max(angle[i + 1]);
    }
    if highest == lowest {
        return Err(format!(
            "the angle is constant ({lowest} rad) in the window: no movement to identify from \
             (a fit would have R² {r_squared:.3})"
        ));
    }
    let relative = (mismatch / speed).sqrt();
    if relative.is_nan() || relative > MAX_VELOCITY_MISMATCH {
        return Err(format!(
            "the velocity column is not the angle's rate: the angle's change per step differs \
             from the mean velocity by {:.1} % RMS (the angle spans {} rad); check the angle \
             and velocity columns (a fit would have R² {r_squared:.3})",
            100.0 * relative,
            highest - lowest
        ));
    }
    let (inertia, gravity_torque) = (p[0], p[1]);
    if !(inertia > 0.0 && gravity_torque > 0.0) {
        return Err(format!(
            "non-physical fit: inertia {inertia:.6e} kg·m², gravity torque {gravity_torque:.6e} N·m \
             (both must be positive; is a torque acting on the joint missing from `torque`, \
             or does the movement excite too little acceleration?)"
        ));
    }
    let mut next = 2;
    let mut take = |on: bool| {
        on.then(|| {
            next += 1;
            p[next - 1]
        })
    };
    let damping = take(viscous);
    let spring_offset = take(spring);
    let spring_stiffness = take(spring);
    Ok(Pendulum {
        inertia,
        gravity_torque,
        mass: gravity_torque.powi(2) / (gravity.powi(2) * inertia),
        length: gravity * inertia / gravity_torque,
        gravity,
        damping,
        spring_offset,
        spring_stiffness,
        samples: m,
        residual_rms: (ss_res / m as f64).sqrt(),
        torque_rms: (yv.norm_squared() / m as f64).sqrt(),
        r_squared,
        condition,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pendulum simulated finely (RK4 at h/100) under a torque held over each step
    /// of h: the discretization of the fit is exact to O(h²), so I and G come back to
    /// a few parts in 1e6 (measured: 2.7e-6 and 3e-7 at h = 1 ms).
    fn simulate(i: f64, g_t: f64, h: f64, n: usize, tau: impl Fn(f64) -> f64) -> [Vec<f64>; 4] {
        let (mut th, mut om) = (0.4, 0.0);
        let mut out: [Vec<f64>; 4] = Default::default();
        for k in 0..n {
            let t = k as f64 * h;
            let u = tau(t);
            out[0].push(t);
            out[1].push(th);
            out[2].push(om);
            out[3].push(u);
            let dt = h / 100.0;
            let f = |th: f64| (u - g_t * f64::sin(th)) / i;
            for _ in 0..100 {
                let (k1t, k1o) = (om, f(th));
                let (k2t, k2o) = (om + 0.5 * dt * k1o, f(th + 0.5 * dt * k1t));
                let (k3t, k3o) = (om + 0.5 * dt * k2o, f(th + 0.5 * dt * k2t));
                let (k4t, k4o) = (om + dt * k3o, f(th + dt * k3t));
                th += dt / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
                om += dt / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
            }
        }
        out
    }

    #[test]
    fn recovers_inertia_and_gravity_torque_of_a_pendulum() {
        let (i, g_t) = (0.0706, 2.73);
        // Peak drive 2.2 N·m < G: the pendulum swings, it does not go over the top.
        let [t, th, om, tau] = simulate(i, g_t, 1e-3, 6000, |t| {
            1.5 + 0.5 * (3.0 * t).sin() + 0.2 * (7.0 * t).sin()
        });
        assert!(th.iter().all(|q| (-0.5..1.6).contains(q)));
        let id = fit_rigid_pendulum(
            &t,
            &th,
            &om,
            &tau,
            &Window {
                after: 0.5,
                until: f64::INFINITY,
            },
            &[],
            9.81,
        )
        .unwrap();
        assert!((id.inertia / i - 1.0).abs() < 1e-5, "{id:?}");
        assert!((id.gravity_torque / g_t - 1.0).abs() < 1e-5, "{id:?}");
        // m and l reproduce I and G.
        assert!((id.mass * id.length.powi(2) / id.inertia - 1.0).abs() < 1e-12);
        assert!((id.mass * 9.81 * id.length / id.gravity_torque - 1.0).abs() < 1e-12);
        assert!(id.r_squared > 0.999_999, "{id:?}");
    }

    #[test]
    fn nuisance_terms_recover_a_hidden_spring_and_damper() {
        // The known torque u drives I θ'' = u - G sin θ - (k0 + k1 θ) - b θ': the
        // spring and damper stand for relaxed muscles. Two frequencies, so θ'' is not
        // a linear function of θ and inertia is separable from the spring.
        let (i, g_t, b, k0, k1) = (0.07, 2.7, 0.25, -1.5, 1.7);
        let h = 1e-3;
        let (mut th, mut om) = (1.0, 0.0);
        let (mut t, mut q, mut w, mut u) = (vec![], vec![], vec![], vec![]);
        for n in 0..8000 {
            let tn = n as f64 * h;
            let drive = 2.5 + 1.5 * (2.0 * tn).sin() + 0.6 * (7.0 * tn).sin();
            t.push(tn);
            q.push(th);
            w.push(om);
            u.push(drive);
            let dt = h / 100.0;
            for _ in 0..100 {
                // Semi-implicit Euler at h/100: its error and the fit's O(h²) one stay
                // below the tolerances below by a factor of five or more.
                let acc = (drive - g_t * f64::sin(th) - (k0 + k1 * th) - b * om) / i;
                om += dt * acc;
                th += dt * om;
            }
        }
        let all = [Nuisance::Viscous, Nuisance::LinearSpring];
        let id = fit_rigid_pendulum(&t, &q, &w, &u, &Window::ALL, &all, 9.81).unwrap();
        // measured: inertia 2e-5 and G 3e-6 relative, b 1.3e-5, k0 and k1 3e-6 absolute
        assert!((id.inertia / i - 1.0).abs() < 1e-4, "{id:?}");
        assert!((id.gravity_torque / g_t - 1.0).abs() < 1e-4, "{id:?}");
        assert!((id.damping.unwrap() - b).abs() < 1e-4, "{id:?}");
        assert!((id.spring_stiffness.unwrap() - k1).abs() < 1e-4, "{id:?}");
        assert!((id.spring_offset.unwrap() - k0).abs() < 1e-4, "{id:?}");
        // Without them the same data give a biased rigid body.
        let biased = fit_rigid_pendulum(&t, &q, &w, &u, &Window::ALL, &[], 9.81).unwrap();
        assert!(
            (biased.gravity_torque / g_t - 1.0).abs() > 0.05,
            "the hidden spring should bias a fit without nuisance terms: {biased:?}"
        );
    }

    #[test]
    fn a_constant_velocity_movement_cannot_separate_inertia() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
        let th: Vec<f64> = t.iter().map(|t| 0.5 + t).collect();
        let om = vec![1.0; 100];
        let tau: Vec<f64> = th.iter().map(|th| 2.0 * th.sin()).collect();
        let e = fit_rigid_pendulum(&t, &th, &om, &tau, &Window::ALL, &[], 9.81).unwrap_err();
        assert!(e.contains("does not accelerate"), "{e}");
    }

    #[test]
    fn bad_inputs_are_named() {
        let t: Vec<f64> = (0..5).map(|k| k as f64).collect();
        let v = vec![1.0; 5];
        let e = fit_rigid_pendulum(&t, &v, &v, &v, &Window::ALL, &[], 9.81).unwrap_err();
        assert!(e.contains("at least 20"), "{e}");
        let t: Vec<f64> = (0..50).map(|k| k as f64 * 1e-3).collect();
        let mut th: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
        th[20] = f64::NAN;
        let v = vec![1.0; 50];
        let e = fit_rigid_pendulum(&t, &th, &v, &v, &Window::ALL, &[], 9.81).unwrap_err();
        assert!(e.contains("non-finite value NaN"), "{e}");
        let spec: IdentificationSpec = toml::from_str(
            "name = \"x\"\nrun = \"r\"\nmodel = \"rigid_pendulum\"\nangle = \"a\"\n\
             velocity = \"v\"\ntorque = \"t\"\ngravity = -9.81\n",
        )
        .unwrap();
        let e = RigidPendulum.configure(&spec).err().unwrap().to_string();
        assert!(
            e.contains("identification \"x\"") && e.contains("gravity = -9.81"),
            "{e}"
        );
        let typo: IdentificationSpec = toml::from_str(
            "name = \"x\"\nrun = \"r\"\nmodel = \"rigid_pendulum\"\nangle = \"a\"\n\
             velocity = \"v\"\ntorque = \"t\"\ngravity = 9.81\nnuisanse = []\n",
        )
        .unwrap();
        let e = RigidPendulum.configure(&typo).err().unwrap().to_string();
        assert!(e.contains("unknown field `nuisanse`"), "{e}");
    }

    #[test]
    fn a_torque_of_the_wrong_sign_is_non_physical() {
        let (i, g_t) = (0.07, 2.7);
        let [t, th, om, tau] = simulate(i, g_t, 1e-3, 3000, |t| 2.0 + (5.0 * t).sin());
        let neg: Vec<f64> = tau.iter().map(|x| -x).collect();
        let e = fit_rigid_pendulum(&t, &th, &om, &neg, &Window::ALL, &[], 9.81).unwrap_err();
        assert!(e.contains("non-physical"), "{e}");
    }
}
