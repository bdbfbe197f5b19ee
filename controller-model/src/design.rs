//! Where the gains come from: synthesized by the `lmi` crate from the nominal model, the
//! premise bounds and the requested decay rates, or given by the user and then proven by
//! the same crate's checker. Either way the result carries its certificates (decay rates
//! of the controller and of the observer error, largest stable communication step), so
//! the FMU can expose them and warn when the master's step exceeds what is certified.

use crate::error::ControllerError;
use std::time::{Duration, Instant};

use elbow_lmi::coupled::coupled_loop;
use elbow_lmi::elbow::{ElbowDesign, ObserverOutput};
use elbow_lmi::robust::{elbow_model, ParameterRanges};
use lmi::check::{
    certify, controller_conditions, observer_conditions, spectral_abscissa, Condition,
};
use lmi::coupled::CoupledObserverProblem;
use lmi::error::LmiError;
use lmi::pdc::Pairing;
use lmi::robust::{
    certify_gamma, Attenuation, InputBound, Region, RobustControllerProblem, RobustDesign,
    UncertainModel,
};
use lmi::sampled::max_stable_step;
use nalgebra::{DMatrix, SMatrix};

use crate::gains::Gains;
use crate::nominal::NominalModel;
use crate::premise::PremiseBounds;
use crate::reference::SineReference;

/// Range searched for the largest stable communication step, seconds (see
/// [`lmi::sampled::max_stable_step`]).
pub const STEP_SEARCH: (f64, f64) = (1e-5, 1.0);

/// What a design is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignRequest {
    /// Nominal model `m`, `l`, `g` (the LMIs' vertex matrices).
    pub model: NominalModel,
    /// Premise sector `[z_min, z_max]`.
    pub bounds: PremiseBounds,
    /// Requested decay rate of the tracking error, 1/s.
    pub controller_decay: f64,
    /// Requested decay rate of the observer error, 1/s.
    pub observer_decay: f64,
}

/// How the gains in use were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainSource {
    /// Synthesized from the [`DesignRequest`] (LMIs (6)-(7) and (19)).
    Synthesized,
    /// Set by the user and checked.
    User,
}

/// Gains with what is proven about them.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedGains {
    /// The gains.
    pub gains: Gains,
    /// Where they come from.
    pub source: GainSource,
    /// Largest decay rate (1/s) of the tracking error certified by a common Lyapunov
    /// matrix over all vertex pairs (Tanaka's relaxation); 0 when the checker could not
    /// certify stability (see [`CertifiedGains::warnings`]).
    pub controller_decay: f64,
    /// Largest decay rate (1/s) of the observer error certified by a common Lyapunov
    /// matrix over both vertices; 0 when stability could not be certified.
    pub observer_decay: f64,
    /// Largest communication step (s) for which the sampled-data loop (inputs held over
    /// the step) is stable at every frozen vertex pair, searched in [`STEP_SEARCH`];
    /// `None` when even the smallest step of the search is unstable.
    pub max_certified_step: Option<f64>,
    /// Assist-as-needed only: the PDC gains at the smallest assistance level (those of
    /// [`CertifiedGains::gains`] are at full assistance); [`CertifiedGains::controller_decay`]
    /// is then certified over the whole range of levels.
    pub f_lambda_min: Option<[[f64; 2]; 2]>,
    /// Robust designs: the L2 gain from the disturbance torque (torque-estimation error,
    /// model mismatch) to the angle error certified over the parameter ranges by the
    /// bounded real lemma, rad/(N.m); `None` for the nominal design.
    pub gamma: Option<f64>,
    /// Robust designs with an input bound: the ellipsoid of tracking errors on which the
    /// PDC feedback stays within its bound (Tanaka and Wang's input-constraint LMIs).
    pub region: Option<Region>,
    /// What the checker could not prove (user gains only), one sentence each.
    pub warnings: Vec<String>,
    /// Wall-clock time of the synthesis or check.
    pub elapsed: Duration,
}

impl DesignRequest {
    /// Checks the request, naming the FMU parameter at fault.
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.model.validate()?;
        self.bounds.validate()?;
        for (name, v) in [
            ("controller_decay_rate", self.controller_decay),
            ("observer_decay_rate", self.observer_decay),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControllerError::Parameter(format!(
                    "{name} must be finite and >= 0 1/s, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// The `lmi` crate's elbow problem for this request.
    pub fn elbow(&self) -> ElbowDesign {
        ElbowDesign {
            m: self.model.mass,
            l: self.model.length,
            g: self.model.gravity,
            z_min: self.bounds.z_min,
            z_max: self.bounds.z_max,
            controller_decay: self.controller_decay,
            observer_decay: self.observer_decay,
        }
    }

    /// Synthesizes controller and observer gains (every gain re-verified by the `lmi`
    /// checker before it is returned) and the largest stable communication step. An
    /// infeasible request gives the solver's message: what was asked and what is
    /// achievable.
    pub fn synthesize(&self) -> Result<CertifiedGains, ControllerError> {
        self.synthesize_for(ObserverOutput::AngleAndVelocity)
    }

    /// As [`Self::synthesize`] with an observer that measures the angle only
    /// ([`ObserverOutput::AngleOnly`], `observer_output = 2`): its 5x1 gains are the first
    /// column of `L0`, `L1` (the second is 0, so the observer of [`crate::observer`]
    /// with `C = [I_2 0]` is exactly the angle-only one), and the largest certified step
    /// is that of the loop whose law feeds back the observer's velocity.
    pub fn synthesize_angle_only(&self) -> Result<CertifiedGains, ControllerError> {
        self.synthesize_for(ObserverOutput::AngleOnly)
    }

    fn synthesize_for(&self, output: ObserverOutput) -> Result<CertifiedGains, ControllerError> {
        self.validate()?;
        let start = Instant::now();
        let elbow = self.elbow();
        let g = elbow
            .synthesize_with(output)
            .map_err(|e| ControllerError::Design(format!("gain synthesis failed: {e}")))?;
        let gains = Gains { f: g.f, l: g.l };
        gains.validate().map_err(|e| {
            ControllerError::Design(format!("gain synthesis returned unusable gains: {e}"))
        })?;
        if output == ObserverOutput::AngleOnly
            && gains
                .l
                .iter()
                .any(|l| l.column(1).iter().any(|&x| x != 0.0))
        {
            return Err(ControllerError::Design(
                "the angle-only synthesis returned a velocity gain".into(),
            ));
        }
        self.eigenvalue_guard(&gains, g.controller_decay, g.observer_decay)
            .map_err(|e| {
                ControllerError::Design(format!(
                    "gain synthesis returned gains whose certificate an eigenvalue check \
                     contradicts ({e}); the solver is not trustworthy for these parameters"
                ))
            })?;
        let lp = elbow
            .sampled_loop(&gains.f, &gains.l, output)
            .map_err(|e| ControllerError::Design(format!("sampled-data check failed: {e}")))?;
        Ok(CertifiedGains {
            gains,
            source: GainSource::Synthesized,
            controller_decay: g.controller_decay,
            observer_decay: g.observer_decay,
            max_certified_step: max_stable_step(&lp, STEP_SEARCH.0, STEP_SEARCH.1),
            f_lambda_min: None,
            gamma: None,
            region: None,
            warnings: Vec::new(),
            elapsed: start.elapsed(),
        })
    }

    /// Proves what can be proven about user-given `gains` on this request's model: the
    /// largest certified decay rates and the largest stable step. Gains the checker
    /// cannot certify are still returned (the user asked for them), with a warning per
    /// failed proof and a certified decay rate of 0; the requested decay rates are not
    /// used.
    pub fn certify_user(&self, gains: Gains) -> Result<CertifiedGains, ControllerError> {
        self.validate()?;
        gains.validate()?;
        let start = Instant::now();
        let elbow = self.elbow();
        let model = elbow
            .controller_model()
            .map_err(|e| ControllerError::Design(format!("gain check failed: {e}")))?;
        let f: Vec<DMatrix<f64>> = gains
            .f
            .iter()
            .map(|r| DMatrix::from_row_slice(1, 2, r))
            .collect();
        let l: Vec<DMatrix<f64>> = gains
            .l
            .iter()
            .map(|li| DMatrix::from_fn(5, 2, |i, j| li[(i, j)]))
            .collect();
        let mut warnings = Vec::new();
        let mut decay = |what: &str, conds: &[Condition]| match certify(conds) {
            Ok(c) => c.decay,
            Err(e) => {
                warnings.push(format!(
                    "the user's {what} gains are not certified stable on the nominal \
                     model: {e}"
                ));
                0.0
            }
        };
        let controller_decay = decay(
            "controller",
            &controller_conditions(&model.a, &model.b, &f, Pairing::Tanaka),
        );
        let observer_decay = decay(
            "observer",
            &observer_conditions(
                &elbow.observer_vertices_with(elbow.inv_inertia()),
                &ElbowDesign::output_matrix(ObserverOutput::AngleAndVelocity),
                &l,
            ),
        );
        let (mut controller_decay, mut observer_decay) = (controller_decay, observer_decay);
        let guard = if warnings.is_empty() {
            self.eigenvalue_guard(&gains, controller_decay, observer_decay)
        } else {
            Ok(()) // a failed certificate already says why
        };
        if let Err(e) = guard {
            warnings.push(format!(
                "the certificate of the user's gains is contradicted by an eigenvalue \
                 check ({e}); no decay rate is certified"
            ));
            (controller_decay, observer_decay) = (0.0, 0.0);
        }
        let lp = elbow
            .sampled_loop(&gains.f, &gains.l, ObserverOutput::AngleAndVelocity)
            .map_err(|e| ControllerError::Design(format!("gain check failed: {e}")))?;
        Ok(CertifiedGains {
            gains,
            source: GainSource::User,
            controller_decay,
            observer_decay,
            max_certified_step: max_stable_step(&lp, STEP_SEARCH.0, STEP_SEARCH.1),
            f_lambda_min: None,
            gamma: None,
            region: None,
            warnings,
            elapsed: start.elapsed(),
        })
    }

    /// The assist-as-needed design: the observer as [`Self::synthesize`], the controller
    /// synthesized over the assistance levels `[lambda_min, 1]`
    /// ([`ElbowDesign::synthesize_assisted`]: gains at both ends, the decay rate
    /// certified over the whole range). The largest stable step is the smaller of the
    /// loops at both ends (at level `lambda` the loop is the plain one with gains
    /// `lambda F`). An infeasible `lambda_min` gives the smallest certifiable level.
    pub fn synthesize_assisted(&self, lambda_min: f64) -> Result<CertifiedGains, ControllerError> {
        let start = Instant::now();
        let mut d = self.synthesize()?;
        let a = self.elbow().synthesize_assisted(lambda_min).map_err(|e| {
            ControllerError::Design(format!("assist-as-needed gain synthesis failed: {e}"))
        })?;
        d.gains.f = a.f[1];
        d.f_lambda_min = Some(a.f[0]);
        d.controller_decay = a.controller_decay;
        d.max_certified_step = self.assisted_step(&d.gains, &a.f[0], lambda_min)?;
        d.elapsed = start.elapsed();
        Ok(d)
    }

    /// User gains for assist-as-needed: the same `F` at every level, certified over
    /// `[lambda_min, 1]`; if that fails, a warning names the smallest level they
    /// certify at the requested decay rate.
    pub fn certify_user_assisted(
        &self,
        gains: Gains,
        lambda_min: f64,
    ) -> Result<CertifiedGains, ControllerError> {
        let mut d = self.certify_user(gains)?;
        let elbow = self.elbow();
        let conds = elbow
            .assisted_conditions(&gains.f, lambda_min)
            .map_err(|e| ControllerError::Design(format!("gain check failed: {e}")))?;
        d.f_lambda_min = Some(gains.f);
        d.controller_decay = match certify(&conds) {
            Ok(c) => c.decay,
            Err(e) => {
                let level = elbow
                    .smallest_certifiable_assistance(&gains.f, lambda_min, 0.0)
                    .map_or("none".to_string(), |l| format!("{l:.4}"));
                d.warnings.push(format!(
                    "the user's controller gains are not certified stable over the \
                     assistance levels [{lambda_min}, 1]: {e}; smallest certifiable \
                     lambda_min: {level}"
                ));
                0.0
            }
        };
        d.max_certified_step = self.assisted_step(&gains, &gains.f, lambda_min)?;
        Ok(d)
    }

    fn assisted_step(
        &self,
        gains: &Gains,
        f_lambda_min: &[[f64; 2]; 2],
        lambda_min: f64,
    ) -> Result<Option<f64>, ControllerError> {
        let scaled = f_lambda_min.map(|r| r.map(|x| x * lambda_min));
        let mut step: Option<f64> = Some(f64::INFINITY);
        for f in [gains.f, scaled] {
            let lp = self
                .elbow()
                .sampled_loop(&f, &gains.l, ObserverOutput::AngleAndVelocity)
                .map_err(|e| ControllerError::Design(format!("gain check failed: {e}")))?;
            step = match (step, max_stable_step(&lp, STEP_SEARCH.0, STEP_SEARCH.1)) {
                (Some(a), Some(b)) => Some(a.min(b)),
                _ => None,
            };
        }
        Ok(step)
    }

    /// A necessary condition of a certified decay rate `alpha`, checked independently of
    /// the Lyapunov certificate: every vertex closed loop (`A_i + B F_i`,
    /// `A_oi - L_i C`) has all its eigenvalues at real part `<= -alpha` (within 1e-3
    /// relative, the certificates' own tolerance). Names the first violation.
    pub fn eigenvalue_guard(
        &self,
        gains: &Gains,
        controller_decay: f64,
        observer_decay: f64,
    ) -> Result<(), ControllerError> {
        let elbow = self.elbow();
        let model = elbow
            .controller_model()
            .map_err(|e| ControllerError::Design(e.to_string()))?;
        let c = ElbowDesign::output_matrix(ObserverOutput::AngleAndVelocity);
        let ao = elbow.observer_vertices_with(elbow.inv_inertia());
        for (i, (fi, li)) in gains.f.iter().zip(&gains.l).enumerate() {
            let f = DMatrix::from_row_slice(1, 2, fi);
            let l = DMatrix::from_fn(5, 2, |r, k| li[(r, k)]);
            for (what, h, alpha) in [
                (
                    format!("A_{i} + B F_{i}"),
                    &model.a[i] + &model.b[i] * f,
                    controller_decay,
                ),
                (format!("A_o{i} - L_{i} C"), &ao[i] - l * &c, observer_decay),
            ] {
                let abscissa = spectral_abscissa(&h);
                let limit = -alpha * (1.0 - 1e-3);
                if abscissa.is_nan() || abscissa > limit {
                    return Err(ControllerError::Design(format!(
                        "{what} has an eigenvalue with real part {abscissa:.6e}, but a \
                         decay rate of {alpha:.6} 1/s needs at most {:.6}",
                        -alpha
                    )));
                }
            }
        }
        Ok(())
    }

    /// Spectral radius of the sampled-data loop of `gains` at communication step `h`
    /// (largest over the frozen vertex pairs; above 1 means unstable), for messages.
    pub fn spectral_radius(
        &self,
        gains: &Gains,
        h: f64,
        output: ObserverOutput,
    ) -> Result<f64, ControllerError> {
        let lp = self
            .elbow()
            .sampled_loop(&gains.f, &gains.l, output)
            .map_err(|e| ControllerError::Design(e.to_string()))?;
        Ok(lp.spectral_radius(h))
    }
}

/// What a robust design asks beyond a [`DesignRequest`] (whose `model` stays the
/// nominal one of the feedforward and the observer): the ranges of the forearm's
/// parameters, the L2-gain request and the input bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustRequest {
    /// `m in [m_min, m_max]`, `l in [l_min, l_max]` (the polytope of `lmi::robust`).
    pub ranges: ParameterRanges,
    /// `> 0`: the certified L2 gain must be below it; `0`: minimised when there is an
    /// input bound (without one high gain makes it as small as wished, so it is then
    /// only certified for the decay-rate design).
    pub hinf_gamma: f64,
    /// `> 0`: the observer gains are designed for the loop of the law and the nominal
    /// observer over the ranges at this decay rate (`lmi::coupled`); `0`: the nominal
    /// observer of LMI (19).
    pub coupled_observer_decay: f64,
    /// Bound on the PDC feedback `u` (N.m) left by `tau_max` after the feedforward
    /// ([`feedback_bound`]); `None`: no input bound.
    pub feedback_max: Option<f64>,
    /// Half-widths of the box of initial tracking errors `[e, e']` (rad, rad/s) that must
    /// lie in the region of the input bound.
    pub initial_errors: [f64; 2],
}

impl RobustRequest {
    /// `lmi::robust`'s attenuation request.
    pub fn attenuation(&self) -> Option<Attenuation> {
        if self.hinf_gamma > 0.0 {
            Some(Attenuation::Bound(self.hinf_gamma))
        } else if self.feedback_max.is_some() {
            Some(Attenuation::Minimise)
        } else {
            None
        }
    }

    /// `lmi::robust`'s input bound.
    pub fn input_bound(&self) -> Option<InputBound> {
        self.feedback_max.map(|u_max| InputBound {
            u_max,
            initial_errors: self.initial_errors.to_vec(),
        })
    }

    fn validate(&self) -> Result<(), ControllerError> {
        if !(self.hinf_gamma.is_finite() && self.hinf_gamma >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "hinf_gamma must be finite and >= 0 rad/(N.m) (0: minimise), got {}",
                self.hinf_gamma
            )));
        }
        for (name, v) in [
            ("initial_error_max", self.initial_errors[0]),
            ("initial_error_rate_max", self.initial_errors[1]),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControllerError::Parameter(format!(
                    "{name} must be finite and > 0, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// Words for what the FMU was asked, by parameter name.
    fn asked(&self, decay: f64) -> String {
        let r = &self.ranges;
        let mut s = format!(
            "controller_decay_rate = {decay} 1/s for every m in [{}, {}] kg, l in [{}, {}] m",
            r.m_min, r.m_max, r.l_min, r.l_max
        );
        if self.hinf_gamma > 0.0 {
            s += &format!(", L2 gain below hinf_gamma = {}", self.hinf_gamma);
        }
        if let Some(u) = self.feedback_max {
            s += &format!(
                ", PDC feedback within {u:.6} N.m (tau_max less the feedforward reserve) from every \
                 initial error |e| <= {} rad, |e'| <= {} rad/s",
                self.initial_errors[0], self.initial_errors[1]
            );
        }
        s
    }
}

/// The peak of the feedforward `|m l^2 th_d'' + m g l sin(th_d)|` of the law over the
/// built-in sine (nominal model): with `s = sin(omega t + phase)`, `th_d = A s + c` and
/// `th_d'' = -A omega^2 s`, the maximum over `s in [-1, 1]` of `|G sin(A s + c) - I A
/// omega^2 s|`, sampled at 4001 points plus the Lipschitz bound of the samples' spacing
/// (`(I A omega^2 + G |A|) / 4000`), so never below the true peak.
pub fn feedforward_peak(model: &NominalModel, reference: &SineReference) -> f64 {
    let (i, g) = (model.inertia(), model.gravity_torque());
    let (a, w, c) = (reference.amplitude, reference.omega, reference.offset);
    const N: usize = 4000;
    let f = |s: f64| (g * (a * s + c).sin() - i * a * w * w * s).abs();
    let sampled = (0..=N)
        .map(|k| f(-1.0 + 2.0 * k as f64 / N as f64))
        .fold(0.0, f64::max);
    sampled + (i * (a * w * w).abs() + g * a.abs()) / N as f64
}

/// The bound left to the PDC feedback `u` by `|tau_robot| <= tau_max`:
/// `tau_max - feedforward_reserve`, where the reserve is the largest
/// `|m l^2 th_d'' + m g l sin(th_d) - tau_human_hat|` the law can ask for (the
/// FMU's `feedforward_reserve`, by default [`feedforward_peak`]). Refused, with both
/// numbers, when nothing is left.
pub fn feedback_bound(tau_max: f64, feedforward_reserve: f64) -> Result<f64, ControllerError> {
    let u = tau_max - feedforward_reserve;
    if u > 0.0 && u.is_finite() {
        Ok(u)
    } else {
        Err(ControllerError::Parameter(format!(
            "tau_max = {tau_max} N.m leaves nothing to the feedback: the feedforward \
             m l^2 theta_d'' + m g l sin(theta_d) - tau_human_hat is reserved \
             {feedforward_reserve:.6} N.m (feedforward_reserve, or by default the peak over \
             the built-in sine); tau_max must exceed that"
        )))
    }
}

fn rows_to_f(gains: &[DMatrix<f64>]) -> [[f64; 2]; 2] {
    [0, 1].map(|k| [gains[k][(0, 0)], gains[k][(0, 1)]])
}

impl DesignRequest {
    /// The uncertain tracking-error model of `robust` (the polytope of `lmi::robust`).
    pub fn uncertain_model(
        &self,
        robust: &RobustRequest,
    ) -> Result<UncertainModel, ControllerError> {
        elbow_model(&self.elbow(), &robust.ranges)
            .map_err(|e| ControllerError::Design(format!("robust design: {e}")))
    }

    /// The robust design: the controller from `lmi::robust` (decay rate at every corner
    /// of the parameter polytope and premise vertex, Tanaka's relaxation; the L2 gain
    /// bounded or minimised by the bounded real lemma; with a feedback bound, Tanaka and
    /// Wang's input-constraint LMIs on an ellipsoid containing the box of initial
    /// errors), every certificate re-verified from `P` by `lmi`; the observer as
    /// [`Self::synthesize`] (nominal model); the largest stable step of the nominal
    /// loop. Without an attenuation request the L2 gain of the decay-rate design is
    /// certified afterwards ([`certify_gamma`]). An infeasible request is refused naming
    /// what cannot be met and, where a further solve finds it, what can.
    pub fn synthesize_robust(
        &self,
        robust: &RobustRequest,
    ) -> Result<CertifiedGains, ControllerError> {
        self.validate()?;
        robust.validate()?;
        let start = Instant::now();
        let model = self.uncertain_model(robust)?;
        let problem = RobustControllerProblem {
            model: model.clone(),
            decay: self.controller_decay,
            attenuation: robust.attenuation(),
            input_bound: robust.input_bound(),
        };
        let design = match problem.solve() {
            Ok(d) => d,
            Err(LmiError::Infeasible { .. }) => {
                return Err(ControllerError::Design(format!(
                    "robust gain synthesis infeasible: {} cannot be met; {}",
                    robust.asked(self.controller_decay),
                    self.robust_diagnosis(&problem)
                )))
            }
            Err(e) => {
                return Err(ControllerError::Design(format!(
                    "robust gain synthesis failed: {e}"
                )))
            }
        };
        let gamma = match design.gamma {
            Some(g) => g,
            None => {
                certify_gamma(&model, &design.gains)
                    .map_err(|e| {
                        ControllerError::Design(format!(
                            "robust gain synthesis: the L2 gain of the gains found: {e}"
                        ))
                    })?
                    .0
            }
        };
        let elbow = self.elbow();
        let (observer_gains, observer_decay) = if robust.coupled_observer_decay > 0.0 {
            self.coupled_observer(robust, &design.gains)?
        } else {
            let obs = elbow
                .observer_problem(ObserverOutput::AngleAndVelocity)
                .and_then(|p| p.solve())
                .map_err(|e| ControllerError::Design(format!("gain synthesis failed: {e}")))?;
            (obs.gains, obs.certified_decay)
        };
        let mut l = [SMatrix::<f64, 5, 2>::zeros(); 2];
        for (li, g) in l.iter_mut().zip(&observer_gains) {
            *li = SMatrix::from_fn(|i, j| g[(i, j)]);
        }
        let gains = Gains {
            f: rows_to_f(&design.gains),
            l,
        };
        gains.validate().map_err(|e| {
            ControllerError::Design(format!(
                "robust gain synthesis returned unusable gains: {e}"
            ))
        })?;
        // The nominal model lies inside the polytope: its eigenvalues must agree.
        self.eigenvalue_guard(&gains, design.certified_decay, observer_decay)
            .map_err(|e| {
                ControllerError::Design(format!(
                    "robust gain synthesis returned gains whose certificate an eigenvalue \
                     check contradicts ({e}); the solver is not trustworthy for these parameters"
                ))
            })?;
        let lp = elbow
            .sampled_loop(&gains.f, &gains.l, ObserverOutput::AngleAndVelocity)
            .map_err(|e| ControllerError::Design(format!("gain check failed: {e}")))?;
        let RobustDesign {
            certified_decay,
            region,
            ..
        } = design;
        Ok(CertifiedGains {
            gains,
            source: GainSource::Synthesized,
            controller_decay: certified_decay,
            observer_decay,
            max_certified_step: max_stable_step(&lp, STEP_SEARCH.0, STEP_SEARCH.1),
            f_lambda_min: None,
            gamma: Some(gamma),
            region,
            warnings: Vec::new(),
            elapsed: start.elapsed(),
        })
    }

    /// Observer gains for the loop of the law (gains `f`) and the nominal observer over
    /// the ranges (`lmi::coupled`), with the loop's certified decay rate; an infeasible
    /// rate is refused with the largest feasible one.
    fn coupled_observer(
        &self,
        robust: &RobustRequest,
        f: &[DMatrix<f64>],
    ) -> Result<(Vec<DMatrix<f64>>, f64), ControllerError> {
        let model = coupled_loop(
            &self.elbow(),
            &robust.ranges,
            f,
            ObserverOutput::AngleAndVelocity,
        )
        .map_err(|e| ControllerError::Design(format!("coupled observer design: {e}")))?;
        let d = CoupledObserverProblem {
            model,
            decay: robust.coupled_observer_decay,
        }
        .solve()
        .map_err(|e| {
            ControllerError::Design(format!(
                "coupled observer design (coupled_observer_decay = {} 1/s over the ranges) \
                 failed: {e}",
                robust.coupled_observer_decay
            ))
        })?;
        Ok((d.gains, d.certified_decay))
    }

    /// What of an infeasible robust `problem` can be met, found by further solves: the
    /// decay rate alone over the ranges (else the largest feasible one), then the input
    /// bound without the L2 gain (else the smallest feasible feedback bound), then the
    /// smallest L2 gain under the input bound.
    fn robust_diagnosis(&self, problem: &RobustControllerProblem) -> String {
        let with = |decay: f64, attenuation, input_bound| RobustControllerProblem {
            model: problem.model.clone(),
            decay,
            attenuation,
            input_bound,
        };
        let decay = problem.decay;
        if with(decay, None, None).solve().is_err() {
            // largest feasible decay rate over the ranges, bisected to 1e-3 relative
            let (mut lo, mut hi) = (0.0, decay);
            if with(0.0, None, None).solve().is_err() {
                return "not even stability (decay rate 0) can be certified over these \
                        ranges with one Lyapunov matrix"
                    .into();
            }
            while hi - lo > 1e-3 * hi {
                let mid = 0.5 * (lo + hi);
                if with(mid, None, None).solve().is_ok() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return format!(
                "the largest decay rate feasible over these ranges is about {lo:.4} 1/s \
                 (controller_decay_rate)"
            );
        }
        let Some(bound) = &problem.input_bound else {
            return match problem.attenuation {
                Some(Attenuation::Bound(_)) => {
                    let g = with(decay, None, None)
                        .solve()
                        .ok()
                        .and_then(|d| certify_gamma(&problem.model, &d.gains).ok());
                    match g {
                        Some((g, _)) => format!(
                            "the decay rate alone is feasible; its gains certify an L2 gain \
                             of {g:.4e} rad/(N.m) (a larger hinf_gamma)"
                        ),
                        None => "the decay rate alone is feasible (a larger hinf_gamma)".into(),
                    }
                }
                _ => "the decay rate alone is feasible".into(),
            };
        };
        if with(decay, None, Some(bound.clone())).solve().is_err() {
            // the smallest feedback bound that makes the box feasible, by doubling then
            // bisection (to 1e-3 relative)
            let feasible = |u: f64| {
                with(
                    decay,
                    None,
                    Some(InputBound {
                        u_max: u,
                        ..bound.clone()
                    }),
                )
                .solve()
                .is_ok()
            };
            let mut hi = bound.u_max * 2.0;
            while !feasible(hi) {
                hi *= 2.0;
                if hi > bound.u_max * 1e6 {
                    return "the input bound is not feasible for any tau_max up to 1e6 times \
                            the one asked: reduce initial_error_max, initial_error_rate_max \
                            or controller_decay_rate"
                        .into();
                }
            }
            let mut lo = hi / 2.0;
            while hi - lo > 1e-3 * hi {
                let mid = 0.5 * (lo + hi);
                if feasible(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return format!(
                "the box of initial errors needs a feedback bound of about {hi:.4} N.m, \
                 i.e. tau_max larger by {:.4} N.m (or a smaller box or decay rate)",
                hi - bound.u_max
            );
        }
        match with(decay, Some(Attenuation::Minimise), Some(bound.clone())).solve() {
            Ok(d) => format!(
                "the input bound alone is feasible; with it the smallest certifiable L2 gain \
                 is {:.4e} rad/(N.m) (hinf_gamma = 0 minimises)",
                d.gamma.unwrap_or(f64::NAN)
            ),
            Err(_) => "the input bound alone is feasible (a larger hinf_gamma)".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_request() -> DesignRequest {
        DesignRequest {
            model: NominalModel {
                mass: 1.53,
                length: 0.21,
                gravity: 9.81,
            },
            bounds: PremiseBounds {
                z_min: -0.217,
                z_max: 1.0,
            },
            controller_decay: 30.0,
            observer_decay: 15.0,
        }
    }

    #[test]
    fn synthesized_gains_meet_the_requested_decay_rates() {
        let d = paper_request().synthesize().unwrap();
        assert_eq!(d.source, GainSource::Synthesized);
        assert!(d.controller_decay >= 30.0 * 0.999, "{}", d.controller_decay);
        assert!(d.observer_decay >= 15.0 * 0.999, "{}", d.observer_decay);
        assert!(d.warnings.is_empty());
        // Not the paper's gains: the design is ours.
        assert_ne!(d.gains, Gains::published());
        // Stable at the default 1 ms step.
        let h = d.max_certified_step.unwrap();
        assert!(h > 1e-3, "{h}");
        let r = paper_request();
        assert!(
            r.spectral_radius(&d.gains, 1e-3, ObserverOutput::AngleAndVelocity)
                .unwrap()
                < 1.0
        );
        assert!(
            r.spectral_radius(&d.gains, h * 1.05, ObserverOutput::AngleAndVelocity)
                .unwrap()
                >= 1.0
        );
        // An independent certificate of the synthesized gains agrees.
        let again = r.certify_user(d.gains).unwrap();
        assert!(again.controller_decay >= 30.0 * 0.99);
        assert!(again.observer_decay >= 15.0 * 0.99);
    }

    #[test]
    fn infeasible_request_says_what_was_asked_and_what_is_achievable() {
        let r = DesignRequest {
            observer_decay: 1e5,
            ..paper_request()
        };
        let e = r.synthesize().unwrap_err();
        assert!(matches!(e, ControllerError::Design(_)), "{e:?}");
        let e = e.to_string();
        assert!(e.contains("infeasible"), "{e}");
        assert!(e.contains("100000"), "{e}");
        assert!(e.contains("largest feasible decay rate"), "{e}");
    }

    #[test]
    fn gains_contradicting_their_certificate_are_refused() {
        // Premise bounds of +-1e7: the lmi crate at commit 1c7f356 returned observer
        // gains with eigenvalues in the right half-plane and a certificate of 15 1/s
        // (fixed in 53616f3, which now reports a numerical failure); either way the FMU
        // must refuse them.
        let r = DesignRequest {
            bounds: PremiseBounds {
                z_min: -1e7,
                z_max: 1e7,
            },
            ..paper_request()
        };
        match r.synthesize() {
            Err(e) => assert!(
                ["eigenvalue", "infeasible", "numerical failure"]
                    .iter()
                    .any(|w| e.to_string().contains(w)),
                "{e}"
            ),
            Ok(d) => r
                .eigenvalue_guard(&d.gains, d.controller_decay, d.observer_decay)
                .unwrap(),
        }
        // The guard itself: the paper's gains meet 15 1/s (observer) but not 100.
        let g = Gains::published();
        assert!(paper_request().eigenvalue_guard(&g, 30.0, 15.0).is_ok());
        let e = paper_request()
            .eigenvalue_guard(&g, 30.0, 100.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("A_o0 - L_0 C"), "{e}");
    }

    #[test]
    fn bad_request_names_the_parameter() {
        let r = DesignRequest {
            controller_decay: f64::NAN,
            ..paper_request()
        };
        assert!(r
            .synthesize()
            .unwrap_err()
            .to_string()
            .contains("controller_decay_rate"));
        let r = DesignRequest {
            bounds: PremiseBounds {
                z_min: 1.0,
                z_max: 0.5,
            },
            ..paper_request()
        };
        assert!(r
            .synthesize()
            .unwrap_err()
            .to_string()
            .contains("z_min < z_max"));
    }

    #[test]
    fn the_papers_gains_are_certified_as_user_gains() {
        let d = paper_request().certify_user(Gains::published()).unwrap();
        assert_eq!(d.source, GainSource::User);
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        // The paper's controller certifies about 31.7 1/s; its observer reaches 15
        // with 1/(m l^2) in the model (the lmi crate's fixture tests).
        assert!(d.controller_decay > 30.0, "{}", d.controller_decay);
        assert!(d.observer_decay >= 15.0 * 0.99, "{}", d.observer_decay);
        assert!(d.max_certified_step.unwrap() > 1e-3);
    }

    #[test]
    fn unstable_user_gains_are_warned_not_certified() {
        // Zero feedback: the z_min vertex (inverted pendulum) is unstable.
        let mut g = Gains::published();
        g.f = [[0.0; 2]; 2];
        let d = paper_request().certify_user(g).unwrap();
        assert_eq!(d.controller_decay, 0.0);
        assert_eq!(d.warnings.len(), 1);
        assert!(d.warnings[0].contains("controller"), "{}", d.warnings[0]);
        assert!(d.warnings[0].contains("not Hurwitz"), "{}", d.warnings[0]);
    }
}
