//! Assist-as-needed (issue 15): the robot helps only as much as the patient needs, as
//! the human-torque estimate and the tracking error show it, cycle after cycle.
//!
//! Three parts, each a published idea; the numbers are this project's design choices
//! unless a source is named for them:
//!
//! - **error band** ("virtual tunnel", Banala, Kim, Agrawal, Scholz, IEEE TNSRE 2009;
//!   bounded error, Pehlivan, Losey, O'Malley, IEEE T-RO 2016): inside
//!   `|theta_d - theta| <= band` the feedback yields to the patient (it acts on the
//!   excess error only, `e_x = e - clamp(e, -band, band)`, and on `e'` only while
//!   outside); outside, the robot pulls back with the LMI gains.
//! - **assistance level** `lambda in [lambda_min, 1]` scales the robot's whole torque,
//!   `tau_robot = lambda (tau_req - u - tau_h_hat)`, `tau_req = m l^2 th_d'' + m g l
//!   sin(th_d)` the torque the movement needs in the controller's model. It is adapted
//!   once per movement cycle by the error-based rule with a forgetting factor of Emken,
//!   Benitez, Sideris, Bobrow, Reinkensmeyer (J Neurophysiol 97:3997, 2007), as a robot
//!   trainer in Emken, Benitez, Reinkensmeyer (J NeuroEng Rehabil 4:8, 2007),
//!   `lambda_{i+1} = f lambda_i + g e_i`, driven here also by the estimate: with the
//!   patient's share of the needed torque over the cycle,
//!   `c_i = clamp(sum tau_h_hat tau_req / sum tau_req^2, 0, 1)`,
//!   `lambda_{i+1} = clamp(f lambda_i + (1 - f)(1 - c_i) + g e_i, lambda_min, 1)`,
//!   `e_i` the RMS of the excess error over the cycle. So assistance falls as the
//!   patient's capacity grows and rises when it fades (fatigue), and any error outside
//!   the band adds help. The error-only baseline ([`AssistanceSource::ErrorOnly`]) is
//!   Emken's rule alone, `lambda_{i+1} = clamp(f lambda_i + g e_i, lambda_min, 1)`.
//! - **trajectory adaptation**: the amplitude and the speed of the built-in sine are
//!   scaled, between cycles, towards the patient's capacity,
//!   `s_{i+1} = clamp(f s_i + (1 - f)(s_min + (1 - s_min) c_i), s_min, 1)` (error-only:
//!   `1 - lambda_{i+1}` in place of `c_i`), within the therapist's bounds `s_min`. The
//!   amplitude is scaled about the cycle's start, so the trajectory is continuous; its
//!   velocity is too when the cycle starts at rest (phase `3 pi / 2`, as in every
//!   scenario here).
//!
//! Stability: the tracking error obeys `m l^2 e'' = lambda u - m g l (sin th_d - sin th)
//! + d`, `d = (1 - lambda)(tau_req - tau_h) - lambda (tau_h - tau_h_hat)` the torque the
//! robot leaves to the patient plus the estimation error. Its homogeneous part is the
//! TS model with input `lambda B`: the gains are synthesized (or certified) at every
//! vertex of premise x `{lambda_min, 1}` with one Lyapunov matrix
//! (`elbow_lmi::elbow::ElbowDesign::synthesize_assisted`), so the decay rate holds for every
//! level, and also while `lambda` changes. Outside the band, `d` and the band's offset
//! are bounded inputs to that exponentially stable loop, so the error is driven back
//! towards the band (input-to-state); inside it the feedback yields (on the excess
//! error only, no velocity feedback), which the certificate does not cover: there the
//! error is bounded by the band itself, and the band is kept when the patient supplies
//! enough of `d`.

use crate::error::ControllerError;
use crate::premise::Memberships;
use crate::reference::{ReferenceSample, SineReference};
use fmi2_slave::{Field, StateError, StateReader, StateWriter};

/// What drives the assistance level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum AssistanceSource {
    /// The human-torque estimate against the needed torque, and the error outside the
    /// band.
    TorqueEstimate,
    /// The error outside the band only (Emken et al. 2007's robot): the baseline.
    ErrorOnly,
}

impl AssistanceSource {
    /// From the FMU parameter `assistance_source` (0: estimate, 1: error only).
    pub fn from_code(code: i32) -> Result<Self, ControllerError> {
        match code {
            0 => Ok(AssistanceSource::TorqueEstimate),
            1 => Ok(AssistanceSource::ErrorOnly),
            _ => Err(ControllerError::Parameter(format!(
                "assistance_source must be 0 (torque estimate) or 1 (error only), got {code}"
            ))),
        }
    }

    /// The FMU parameter's code.
    pub fn code(self) -> i32 {
        match self {
            AssistanceSource::TorqueEstimate => 0,
            AssistanceSource::ErrorOnly => 1,
        }
    }
}

/// The parameters of assist-as-needed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AssistParams {
    /// What drives the level.
    pub source: AssistanceSource,
    /// Smallest assistance level, in `(0, 1]` (the LMIs are solved down to it).
    pub lambda_min: f64,
    /// Level of the first cycle, in `[lambda_min, 1]`.
    pub lambda_start: f64,
    /// Half-width of the error band, rad (>= 0).
    pub band: f64,
    /// Forgetting factor `f` per cycle, in `[0, 1)`.
    pub forgetting: f64,
    /// Gain `g` on the RMS excess error of a cycle, 1/rad (>= 0).
    pub error_gain: f64,
    /// Smallest amplitude scale of the built-in sine, in `(0, 1]` (1: not adapted).
    pub amplitude_scale_min: f64,
    /// Smallest speed scale of the built-in sine, in `(0, 1]` (1: not adapted).
    pub speed_scale_min: f64,
    /// PDC gains at `lambda_min` (per premise vertex, on `[e, e']`); the law's own gains
    /// are those at full assistance.
    pub f_lambda_min: [[f64; 2]; 2],
}

impl AssistParams {
    /// Checks every parameter, naming the FMU parameter at fault.
    pub fn validate(&self) -> Result<(), ControllerError> {
        let within = |name: &str, v: f64, lo: f64, hi: f64, open_lo: bool| {
            let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
            if ok {
                Ok(())
            } else {
                let l = if open_lo { "(" } else { "[" };
                Err(ControllerError::Parameter(format!(
                    "{name} must be in {l}{lo}, {hi}], got {v}"
                )))
            }
        };
        within("lambda_min", self.lambda_min, 0.0, 1.0, true)?;
        within(
            "lambda_start",
            self.lambda_start,
            self.lambda_min,
            1.0,
            false,
        )?;
        within("error_band", self.band, 0.0, f64::MAX, false)?;
        within("forgetting_factor", self.forgetting, 0.0, 1.0, false)?;
        if self.forgetting == 1.0 {
            return Err(ControllerError::Parameter(
                "forgetting_factor must be < 1 (1 never adapts), got 1".into(),
            ));
        }
        within("error_gain", self.error_gain, 0.0, f64::MAX, false)?;
        within(
            "amplitude_scale_min",
            self.amplitude_scale_min,
            0.0,
            1.0,
            true,
        )?;
        within("speed_scale_min", self.speed_scale_min, 0.0, 1.0, true)?;
        if let Some(v) = self.f_lambda_min.iter().flatten().find(|v| !v.is_finite()) {
            return Err(ControllerError::Parameter(format!(
                "gains at lambda_min must be finite, got {v}"
            )));
        }
        Ok(())
    }
}

/// Sums over the current cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
struct CycleSums {
    /// Steps.
    n: f64,
    /// Sum of the excess error squared, rad^2.
    excess2: f64,
    /// Sum of the tracking error squared, rad^2.
    error2: f64,
    /// Sum of `tau_h_hat tau_req`, N^2 m^2.
    human_req: f64,
    /// Sum of `tau_req^2`.
    req2: f64,
    /// Sum of `|tau_h_hat|` and of `|tau_robot|`, N.m.
    abs_human: f64,
    abs_robot: f64,
}

/// The adaptation's state: level, scales, the current cycle and its sums. A saved FMU
/// state carries it in this field order (`fmi2_slave::state_record`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AssistState {
    /// Assistance level `lambda`.
    pub lambda: f64,
    /// Patient's share of the needed torque over the last cycle (0 before the first).
    pub capacity: f64,
    /// Amplitude scale of the built-in sine.
    pub amplitude_scale: f64,
    /// Speed scale of the built-in sine.
    pub speed_scale: f64,
    /// Start of the current cycle, s.
    pub cycle_start: f64,
    /// Tracking RMS of the last cycle, rad.
    pub cycle_tracking_rms: f64,
    /// `sum |tau_h_hat| / (sum |tau_h_hat| + sum |tau_robot|)` over the last cycle.
    pub cycle_human_share: f64,
    /// Time inside the band and time in all, s.
    pub time_in_band: f64,
    /// Time in all, s.
    pub time_total: f64,
    sums: CycleSums,
}

impl AssistState {
    /// The state at the start `t0` of the first cycle.
    pub fn new(p: &AssistParams, t0: f64) -> Self {
        AssistState {
            lambda: p.lambda_start,
            capacity: 0.0,
            amplitude_scale: 1.0,
            speed_scale: 1.0,
            cycle_start: t0,
            cycle_tracking_rms: 0.0,
            cycle_human_share: 0.0,
            time_in_band: 0.0,
            time_total: 0.0,
            sums: CycleSums::default(),
        }
    }

    /// Fraction of the time so far spent inside the band (0 before any step).
    pub fn band_fraction(&self) -> f64 {
        if self.time_total > 0.0 {
            self.time_in_band / self.time_total
        } else {
            0.0
        }
    }

    /// Every field with its physical range: a restored state outside is corrupt, and
    /// refused naming the entry. Each value sits beside its own range, so a new field
    /// cannot be checked against another's.
    fn ranged(&self) -> [(Field, f64); 16] {
        let s = &self.sums;
        let f = Field::new;
        [
            (f("assist lambda", 0.0, 1.0), self.lambda),
            (f("assist capacity", 0.0, 1.0), self.capacity),
            (f("assist amplitude_scale", 0.0, 1.0), self.amplitude_scale),
            (f("assist speed_scale", 0.0, 1.0), self.speed_scale),
            (f("assist cycle_start", -1e12, 1e12), self.cycle_start),
            (
                f("assist cycle_tracking_rms", 0.0, 1e3),
                self.cycle_tracking_rms,
            ),
            (
                f("assist cycle_human_share", 0.0, 1.0),
                self.cycle_human_share,
            ),
            (f("assist time_in_band", 0.0, 1e12), self.time_in_band),
            (f("assist time_total", 0.0, 1e12), self.time_total),
            (f("assist cycle steps", 0.0, 1e15), s.n),
            (f("assist cycle excess^2", 0.0, 1e30), s.excess2),
            (f("assist cycle error^2", 0.0, 1e30), s.error2),
            (
                f("assist cycle tau_h_hat tau_req", -1e30, 1e30),
                s.human_req,
            ),
            (f("assist cycle tau_req^2", 0.0, 1e30), s.req2),
            (f("assist cycle |tau_h_hat|", 0.0, 1e30), s.abs_human),
            (f("assist cycle |tau_robot|", 0.0, 1e30), s.abs_robot),
        ]
    }

    /// Writes the state (FMU state save).
    pub fn save(&self, out: &mut StateWriter) {
        fmi2_slave::state_record::save(out, self);
    }

    /// Reads a state written by [`Self::save`], every entry checked against its range.
    pub fn restore(input: &mut StateReader<'_>) -> Result<Self, StateError> {
        let s: AssistState = fmi2_slave::state_record::restore(input)
            .map_err(|e| StateError(format!("assist state: {e}")))?;
        for (field, x) in s.ranged() {
            field.check(x, None)?;
        }
        if s.time_in_band > s.time_total {
            return Err(StateError(format!(
                "assist time_in_band = {} exceeds time_total = {}",
                s.time_in_band, s.time_total
            )));
        }
        Ok(s)
    }
}

/// The excess of the error `e` over the band `[-band, band]` (0 inside).
pub fn excess(e: f64, band: f64) -> f64 {
    e - e.clamp(-band, band)
}

/// One assist-as-needed controller's adaptation: parameters and state.
#[derive(Debug, Clone, PartialEq)]
pub struct Assist {
    /// Parameters.
    pub params: AssistParams,
    /// State.
    pub state: AssistState,
}

impl Assist {
    /// Length of the current cycle for the reference angular frequency `omega` (> 0).
    pub fn cycle_length(&self, omega: f64) -> f64 {
        std::f64::consts::TAU / (omega * self.state.speed_scale)
    }

    /// The adapted built-in reference at `t` (in the current cycle): phase advanced at
    /// the scaled speed from the cycle's start, amplitude scaled about the start point.
    pub fn reference(&self, r: &SineReference, t: f64) -> ReferenceSample {
        let (a, sigma) = (self.state.amplitude_scale, self.state.speed_scale);
        let w = r.omega * sigma;
        let psi = r.phase + w * (t - self.state.cycle_start);
        let (s, c) = psi.sin_cos();
        let start = r.phase.sin();
        ReferenceSample {
            theta: r.offset + r.amplitude * start + a * r.amplitude * (s - start),
            theta_dot: a * r.amplitude * w * c,
            theta_ddot: -a * r.amplitude * w * w * s,
        }
    }

    /// PDC feedback on the band's excess: `u = sum_j v_j(lambda) sum_i w_i F_ji x_e`,
    /// `x_e = (e_x, e')` outside the band and 0 inside; `f_full` the gains at full
    /// assistance.
    pub fn feedback(&self, f_full: &[[f64; 2]; 2], w: &Memberships, e: f64, e_dot: f64) -> f64 {
        let p = &self.params;
        let ex = excess(e, p.band);
        if ex == 0.0 {
            return 0.0;
        }
        let v1 = if p.lambda_min < 1.0 {
            ((self.state.lambda - p.lambda_min) / (1.0 - p.lambda_min)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let mut u = 0.0;
        for (i, wi) in w.w.iter().enumerate() {
            let f0 = (1.0 - v1) * p.f_lambda_min[i][0] + v1 * f_full[i][0];
            let f1 = (1.0 - v1) * p.f_lambda_min[i][1] + v1 * f_full[i][1];
            u += wi * (f0 * ex + f1 * e_dot);
        }
        u
    }

    /// Starts the adaptation at `t0`, for a run that starts later than the cycles'
    /// origin: the current cycle is the one that holds `t0` (its start the sine's last
    /// cycle boundary, so the reference stays mode 0's), not one from the origin to `t0`
    /// that the first step would close at once.
    pub fn begin_at(&mut self, t0: f64, omega: f64) {
        let st = &mut self.state;
        let len = std::f64::consts::TAU / (omega * st.speed_scale);
        let k = ((t0 - st.cycle_start) / len).floor();
        if k >= 1.0 {
            st.cycle_start += k * len;
        }
    }

    /// Accounts one communication step `[t, t + h]` with the values held over it, and at
    /// the end of a cycle adapts the level and the trajectory for the next one (the
    /// cycle's end is kept exactly, not rounded to the step, so the phase is continuous).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        t: f64,
        h: f64,
        omega: f64,
        e: f64,
        tau_req: f64,
        tau_h_hat: f64,
        tau_robot: f64,
    ) {
        let p = self.params;
        let st = &mut self.state;
        let ex = excess(e, p.band);
        let s = &mut st.sums;
        s.n += 1.0;
        s.excess2 += ex * ex;
        s.error2 += e * e;
        s.human_req += tau_h_hat * tau_req;
        s.req2 += tau_req * tau_req;
        s.abs_human += tau_h_hat.abs();
        s.abs_robot += tau_robot.abs();
        st.time_total += h;
        if ex == 0.0 {
            st.time_in_band += h;
        }
        let end = st.cycle_start + self.cycle_length(omega);
        if t + h < end {
            return;
        }
        let st = &mut self.state;
        let s = st.sums;
        let capacity = if s.req2 > 0.0 {
            (s.human_req / s.req2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let excess_rms = (s.excess2 / s.n).sqrt();
        let f = p.forgetting;
        let (lambda, patient) = match p.source {
            AssistanceSource::TorqueEstimate => (
                f * st.lambda + (1.0 - f) * (1.0 - capacity) + p.error_gain * excess_rms,
                capacity,
            ),
            AssistanceSource::ErrorOnly => (f * st.lambda + p.error_gain * excess_rms, 0.0),
        };
        st.lambda = lambda.clamp(p.lambda_min, 1.0);
        let patient = match p.source {
            AssistanceSource::TorqueEstimate => patient,
            AssistanceSource::ErrorOnly => 1.0 - st.lambda,
        };
        let scale =
            |s: f64, min: f64| (f * s + (1.0 - f) * (min + (1.0 - min) * patient)).clamp(min, 1.0);
        st.amplitude_scale = scale(st.amplitude_scale, p.amplitude_scale_min);
        st.speed_scale = scale(st.speed_scale, p.speed_scale_min);
        st.capacity = capacity;
        st.cycle_tracking_rms = (s.error2 / s.n).sqrt();
        let total = s.abs_human + s.abs_robot;
        st.cycle_human_share = if total > 0.0 {
            s.abs_human / total
        } else {
            0.0
        };
        st.cycle_start = end;
        st.sums = CycleSums::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(source: AssistanceSource) -> AssistParams {
        AssistParams {
            source,
            lambda_min: 0.1,
            lambda_start: 1.0,
            band: 0.2,
            forgetting: 0.6,
            error_gain: 4.0,
            amplitude_scale_min: 1.0,
            speed_scale_min: 1.0,
            f_lambda_min: [[-1200.0, -40.0]; 2],
        }
    }

    /// An adaptation at its start, cycles from t = 0.
    fn fresh(p: AssistParams) -> Assist {
        Assist {
            params: p,
            state: AssistState::new(&p, 0.0),
        }
    }

    /// Runs `cycles` cycles of 1000 steps with the patient supplying `share` of the
    /// needed torque and an error `e`.
    fn run(a: &mut Assist, cycles: usize, share: f64, e: f64) {
        let omega = 1.0;
        for _ in 0..cycles {
            let start = a.state.cycle_start;
            let h = a.cycle_length(omega) / 1000.0;
            let mut k = 0;
            while a.state.cycle_start == start {
                let t = start + k as f64 * h;
                let req = t.sin() * 2.0;
                a.step(t, h, omega, e, req, share * req, (1.0 - share) * req);
                k += 1;
            }
        }
    }

    /// A run that starts at t = 10 s (1.59 cycles of 2 pi after the origin) closes its
    /// first cycle at the sine's next boundary, 4 pi, not at once.
    #[test]
    fn a_late_start_begins_in_the_cycle_that_holds_it() {
        let p = params(AssistanceSource::TorqueEstimate);
        let mut a = fresh(p);
        let r = SineReference {
            amplitude: 1.0,
            omega: 1.0,
            phase: 0.3,
            offset: 1.0,
        };
        let before = a.reference(&r, 10.0);
        a.begin_at(10.0, 1.0);
        a.step(10.0, 1e-3, 1.0, 0.5, 1.0, 0.2, 0.8);
        assert_eq!(a.state.cycle_start, std::f64::consts::TAU);
        assert_eq!(a.state.cycle_tracking_rms, 0.0, "no cycle closed");
        assert_eq!(a.state.lambda, 1.0);
        let after = a.reference(&r, 10.0);
        assert!((after.theta - before.theta).abs() < 1e-14);
        // It closes at 4 pi.
        let mut t = 10.001;
        while a.state.cycle_start == std::f64::consts::TAU {
            a.step(t, 1e-3, 1.0, 0.5, 1.0, 0.2, 0.8);
            t += 1e-3;
        }
        assert!((t - 2.0 * std::f64::consts::TAU).abs() < 2e-3, "{t}");
        assert!(a.state.cycle_tracking_rms > 0.0);
    }

    #[test]
    fn the_level_follows_the_patients_share_and_the_error_adds_help() {
        let p = params(AssistanceSource::TorqueEstimate);
        let mut a = fresh(p);
        run(&mut a, 30, 1.0, 0.0);
        assert_eq!(a.state.lambda, 0.1, "a capable patient gets the least help");
        assert!((a.state.capacity - 1.0).abs() < 1e-12);
        run(&mut a, 30, 0.3, 0.0);
        assert!((a.state.lambda - 0.7).abs() < 1e-6, "{}", a.state.lambda);
        // An error of 0.25 rad, 0.05 outside the band, adds g e / (1 - f) = 0.5.
        run(&mut a, 30, 0.3, 0.25);
        assert!((a.state.lambda - 1.0).abs() < 1e-12, "{}", a.state.lambda);
        assert!(a.state.band_fraction() < 1.0);
    }

    #[test]
    fn the_error_only_baseline_forgets_without_error() {
        let p = params(AssistanceSource::ErrorOnly);
        let mut a = fresh(p);
        run(&mut a, 3, 0.0, 0.0);
        // No error: the level decays geometrically whatever the patient does.
        assert!(
            (a.state.lambda - 0.6_f64.powi(3)).abs() < 1e-12,
            "{}",
            a.state.lambda
        );
        run(&mut a, 40, 0.0, 0.21);
        // Fixed point g e_x / (1 - f) = 4 * 0.01 / 0.4 = 0.1: the floor.
        assert!((a.state.lambda - 0.1).abs() < 1e-9, "{}", a.state.lambda);
    }

    #[test]
    fn the_trajectory_is_continuous_across_an_adaptation() {
        let mut p = params(AssistanceSource::TorqueEstimate);
        p.amplitude_scale_min = 0.5;
        p.speed_scale_min = 0.5;
        let mut a = fresh(p);
        let r = SineReference {
            amplitude: 1.0,
            omega: 1.0,
            phase: 1.5 * std::f64::consts::PI,
            offset: 1.15,
        };
        // Unadapted, it is the sine.
        for t in [0.0, 1.0, 3.0] {
            let (x, y) = (a.reference(&r, t), r.at(t));
            assert!((x.theta - y.theta).abs() < 1e-12 && (x.theta_dot - y.theta_dot).abs() < 1e-12);
        }
        let before = a.reference(&r, a.cycle_length(1.0) - 1e-9);
        run(&mut a, 1, 0.0, 0.0);
        assert!(a.state.amplitude_scale < 1.0 && a.state.speed_scale < 1.0);
        let after = a.reference(&r, a.state.cycle_start);
        assert!(
            (before.theta - after.theta).abs() < 1e-8,
            "{before:?} {after:?}"
        );
        assert!((before.theta_dot - after.theta_dot).abs() < 1e-8);
    }

    #[test]
    fn a_saved_state_restores_and_a_bad_one_is_refused_by_name() {
        let p = params(AssistanceSource::TorqueEstimate);
        let mut a = fresh(p);
        run(&mut a, 2, 0.4, 0.3);
        let mut w = StateWriter::new();
        a.state.save(&mut w);
        let bytes = w.into_bytes();
        let mut r = StateReader::new(&bytes);
        assert_eq!(AssistState::restore(&mut r).unwrap(), a.state);
        let mut bad = a.state;
        bad.lambda = 1.5;
        let mut w = StateWriter::new();
        bad.save(&mut w);
        let bytes = w.into_bytes();
        let e = AssistState::restore(&mut StateReader::new(&bytes)).unwrap_err();
        assert!(e.0.contains("assist lambda"), "{}", e.0);
        // Each value is checked against its own range: the last of the sums too.
        let mut bad = a.state;
        bad.sums.abs_robot = -1.0;
        let mut w = StateWriter::new();
        bad.save(&mut w);
        let bytes = w.into_bytes();
        let e = AssistState::restore(&mut StateReader::new(&bytes)).unwrap_err();
        assert!(e.0.starts_with("assist cycle |tau_robot| = -1"), "{}", e.0);
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut p = params(AssistanceSource::TorqueEstimate);
        p.lambda_min = 0.0;
        assert!(p.validate().unwrap_err().to_string().contains("lambda_min"));
        let mut p = params(AssistanceSource::TorqueEstimate);
        p.lambda_start = 0.05;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lambda_start"));
        let mut p = params(AssistanceSource::TorqueEstimate);
        p.forgetting = 1.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("forgetting_factor"));
        assert!(AssistanceSource::from_code(2).is_err());
    }
}
