//! The whole controller as one FMU instance sees it: parameters, inputs at a
//! communication point, outputs at that point (with direct feedthrough), and the step.
//!
//! Timing contract (what lets a master close the loop without an algebraic loop on the
//! plant side): at communication point `t` the master sets `theta(t)`, `theta_dot(t)`;
//! [`Controller::outputs`] then gives `tau_robot(t)` from those inputs and the observer
//! estimate at `t` (direct feedthrough from `theta`, `theta_dot`, and from the reference
//! inputs when they are used); the estimate outputs depend on the state only.
//! [`Controller::step`] advances the observer from `t` to `t + h` holding `theta(t)`,
//! `theta_dot(t)` and `tau_robot(t)`.

use crate::assist::{Assist, AssistParams, AssistState};
use crate::error::ControllerError;
use crate::gains::Gains;
use crate::law::ControlLaw;
use crate::nominal::NominalModel;
use crate::observer::{State, TsObserver};
use crate::premise::PremiseBounds;
use crate::reference::{ReferenceSample, SineReference};

/// Every parameter of the controller. A saved FMU state carries them in this field
/// order (`fmi2_slave::state_record`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerParams {
    /// Nominal model `m`, `l`, `g`.
    pub model: NominalModel,
    /// Premise sector bounds.
    pub bounds: PremiseBounds,
    /// Built-in sinusoidal reference.
    pub reference: SineReference,
    /// Take `th_d`, `th_d'`, `th_d''` from the reference inputs instead of
    /// [`ControllerParams::reference`].
    pub reference_from_inputs: bool,
    /// Controller and observer gains.
    pub gains: Gains,
    /// Initial observer estimate `(th, th', tau_h, tau_h', tau_h'')`.
    pub observer_start: [f64; 5],
    /// Assist-as-needed (`assistance_mode = 1`); `None`: the paper's law (24).
    pub assist: Option<AssistParams>,
    /// Actuator limit: `|tau_robot|` is saturated at `tau_max` (N.m); `0`: no limit (the
    /// law's torque unchanged, bit for bit).
    pub tau_max: f64,
    /// The observer measures the angle only (`observer_output = 2`): its gains' velocity
    /// column is zero, the `theta_dot` input is not read, and the law feeds back the
    /// observer's velocity `theta_dot_hat` instead.
    pub angle_only: bool,
}

impl ControllerParams {
    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.model.validate()?;
        self.bounds.validate()?;
        self.reference.validate()?;
        self.gains.validate()?;
        if let Some(v) = self.observer_start.iter().find(|v| !v.is_finite()) {
            return Err(ControllerError::Parameter(format!(
                "observer start values must be finite, got {v}"
            )));
        }
        if !(self.tau_max.is_finite() && self.tau_max >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "tau_max must be finite and >= 0 N.m (0: no limit), got {}",
                self.tau_max
            )));
        }
        if let Some(a) = &self.assist {
            a.validate()?;
            if self.reference.omega.is_nan() || self.reference.omega <= 0.0 {
                return Err(ControllerError::Parameter(format!(
                    "assist-as-needed adapts once per cycle of the reference: \
                     reference_omega must be > 0, got {}",
                    self.reference.omega
                )));
            }
        }
        Ok(())
    }
}

/// Inputs at one communication point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerInputs {
    /// Measured elbow angle `th`, rad.
    pub theta: f64,
    /// Measured elbow velocity `th'`, rad/s.
    pub theta_dot: f64,
    /// Reference from the master (used when `reference_from_inputs`).
    pub reference: ReferenceSample,
}

/// Outputs at one communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerOutputs {
    /// Robot torque `tau_r`, N.m.
    pub tau_robot: f64,
    /// Estimated human torque, N.m.
    pub tau_human_hat: f64,
    /// Desired angle used, rad.
    pub theta_d: f64,
    /// Desired angular velocity used, rad/s.
    pub theta_d_dot: f64,
    /// Estimated angle, rad.
    pub theta_hat: f64,
    /// Estimated velocity, rad/s.
    pub theta_dot_hat: f64,
    /// True when the premise left `[z_min, z_max]` and the memberships were clamped.
    pub premise_clamped: bool,
    /// Torque the movement needs in the controller's model,
    /// `m l^2 th_d'' + m g l sin(th_d)`, N.m.
    pub required_torque: f64,
    /// Assistance level (1 for the paper's law).
    pub assistance_level: f64,
    /// True when the law asked for more than `tau_max` and `tau_robot` was saturated.
    pub saturated: bool,
}

/// One controller: law, observer and their parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    params: ControllerParams,
    law: ControlLaw,
    observer: TsObserver,
    assist: Option<Assist>,
}

impl Controller {
    /// Builds a controller after checking `params`.
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        params.validate()?;
        Ok(Controller {
            params,
            law: ControlLaw {
                model: params.model,
                bounds: params.bounds,
                f: params.gains.f,
            },
            observer: TsObserver::new(
                &params.model,
                params.bounds,
                &params.gains,
                State::from(params.observer_start),
            ),
            assist: params.assist.map(|p| Assist {
                params: p,
                state: AssistState::new(&p, 0.0),
            }),
        })
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Observer estimate.
    pub fn observer_state(&self) -> [f64; 5] {
        (*self.observer.state()).into()
    }

    /// Replaces the observer estimate (FMU state restore).
    pub fn set_observer_state(&mut self, x: [f64; 5]) {
        self.observer.set_state(State::from(x));
    }

    /// The assist-as-needed state (`None` for the paper's law).
    pub fn assist_state(&self) -> Option<&AssistState> {
        self.assist.as_ref().map(|a| &a.state)
    }

    /// Starts assist-as-needed's cycles at the run's start time `t0` (see
    /// [`Assist::begin_at`]); nothing for the paper's law.
    pub fn begin_at(&mut self, t0: f64) {
        let omega = self.params.reference.omega;
        if let Some(a) = &mut self.assist {
            a.begin_at(t0, omega);
        }
    }

    /// Replaces the assist-as-needed state (FMU state restore); ignored for the paper's
    /// law.
    pub fn set_assist_state(&mut self, s: AssistState) {
        if let Some(a) = &mut self.assist {
            a.state = s;
        }
    }

    /// Reference at time `t` for `inputs` (adapted by assist-as-needed, if on).
    pub fn reference(&self, t: f64, inputs: &ControllerInputs) -> ReferenceSample {
        if self.params.reference_from_inputs {
            inputs.reference
        } else if let Some(a) = &self.assist {
            a.reference(&self.params.reference, t)
        } else {
            self.params.reference.at(t)
        }
    }

    /// The velocity the law feeds back: the measured one, or the observer's when it
    /// measures the angle only.
    fn velocity(&self, inputs: &ControllerInputs) -> f64 {
        if self.params.angle_only {
            self.observer.state()[1]
        } else {
            inputs.theta_dot
        }
    }

    /// Outputs at communication point `t` for the inputs set there.
    pub fn outputs(&self, t: f64, inputs: &ControllerInputs) -> ControllerOutputs {
        let r = self.reference(t, inputs);
        let x = self.observer.state();
        let m = &self.params.model;
        let required_torque = m.inertia() * r.theta_ddot + m.gravity_torque() * r.theta.sin();
        let theta_dot = self.velocity(inputs);
        let (tau_robot, premise_clamped, assistance_level) = match &self.assist {
            None => {
                let law = self.law.torque(&r, inputs.theta, theta_dot, x[2]);
                (law.tau_robot, law.memberships.clamped, 1.0)
            }
            Some(a) => {
                // tau_robot = lambda (tau_req - u - tau_h_hat), u on the band's excess.
                let w = self.params.bounds.memberships_of_angle(inputs.theta);
                let u = a.feedback(
                    &self.law.f,
                    &w,
                    r.theta - inputs.theta,
                    r.theta_dot - theta_dot,
                );
                let lambda = a.state.lambda;
                (lambda * (required_torque - u - x[2]), w.clamped, lambda)
            }
        };
        let tau_max = self.params.tau_max;
        let saturated = tau_max > 0.0 && tau_robot.abs() > tau_max;
        let tau_robot = if saturated {
            tau_max.copysign(tau_robot)
        } else {
            tau_robot
        };
        ControllerOutputs {
            tau_robot,
            saturated,
            tau_human_hat: x[2],
            theta_d: r.theta,
            theta_d_dot: r.theta_dot,
            theta_hat: x[0],
            theta_dot_hat: x[1],
            premise_clamped,
            required_torque,
            assistance_level,
        }
    }

    /// Advances from `t` to `t + h` (`h > 0`) with the inputs of `t` held; returns the
    /// outputs at `t` that were held (the robot torque the observer integrated with), or
    /// why the observer could not be advanced (its state is then unchanged).
    pub fn step(
        &mut self,
        t: f64,
        h: f64,
        inputs: &ControllerInputs,
    ) -> Result<ControllerOutputs, crate::expm::ExpmError> {
        let out = self.outputs(t, inputs);
        self.step_from(t, h, inputs, out)
    }

    /// [`Controller::step`] given `out = self.outputs(t, inputs)`, already computed (the
    /// FMU computes the outputs for the master's get before the step, with the same time,
    /// inputs and state): the step does not compute them again. Crate-private: the
    /// precondition is checked in debug builds only.
    pub(crate) fn step_from(
        &mut self,
        t: f64,
        h: f64,
        inputs: &ControllerInputs,
        out: ControllerOutputs,
    ) -> Result<ControllerOutputs, crate::expm::ExpmError> {
        #[cfg(debug_assertions)]
        {
            // Every output the step reads, by bits (tau_robot alone could agree when
            // saturated at tau_max).
            let bits = |o: &ControllerOutputs| {
                [o.tau_robot, o.theta_d, o.required_torque, o.tau_human_hat].map(f64::to_bits)
            };
            debug_assert_eq!(
                bits(&out),
                bits(&self.outputs(t, inputs)),
                "step_from given outputs of another time, input or state"
            );
        }
        // Angle only: the velocity input is not read (its gain column is zero anyway).
        let measured_velocity = if self.params.angle_only {
            0.0
        } else {
            inputs.theta_dot
        };
        self.observer
            .step([inputs.theta, measured_velocity], out.tau_robot, h)?;
        if let Some(a) = &mut self.assist {
            a.step(
                t,
                h,
                self.params.reference.omega,
                out.theta_d - inputs.theta,
                out.required_torque,
                out.tau_human_hat,
                out.tau_robot,
            );
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The FMU's start values (paper scenario).
    pub(crate) fn paper_params() -> ControllerParams {
        ControllerParams {
            model: NominalModel {
                mass: 1.53,
                length: 0.21,
                gravity: 9.81,
            },
            bounds: PremiseBounds {
                z_min: -0.217,
                z_max: 1.0,
            },
            reference: SineReference {
                amplitude: 1.57,
                omega: 1.0,
                phase: 1.5 * PI,
                offset: 1.5,
            },
            reference_from_inputs: false,
            gains: Gains::published(),
            observer_start: [0.0; 5],
            assist: None,
            tau_max: 0.0,
            angle_only: false,
        }
    }

    #[test]
    fn tau_max_saturates_the_torque_and_the_observer_sees_the_saturated_one() {
        let inputs = ControllerInputs {
            theta: -0.3,
            theta_dot: 0.5,
            ..Default::default()
        };
        let free = Controller::new(paper_params()).unwrap();
        let unlimited = free.outputs(0.1, &inputs);
        assert!(!unlimited.saturated);
        let limit = 0.5 * unlimited.tau_robot.abs();
        let mut c = Controller::new(ControllerParams {
            tau_max: limit,
            ..paper_params()
        })
        .unwrap();
        let out = c.outputs(0.1, &inputs);
        assert!(out.saturated);
        assert_eq!(out.tau_robot, limit.copysign(unlimited.tau_robot));
        // below the limit nothing changes, to the bit
        let wide = Controller::new(ControllerParams {
            tau_max: 2.0 * unlimited.tau_robot.abs(),
            ..paper_params()
        })
        .unwrap()
        .outputs(0.1, &inputs);
        assert!(!wide.saturated);
        assert_eq!(wide.tau_robot.to_bits(), unlimited.tau_robot.to_bits());
        // the observer integrates the torque applied, not the one asked for
        let mut f = free.clone();
        let held = c.step(0.1, 1e-3, &inputs).unwrap();
        f.step(0.1, 1e-3, &inputs).unwrap();
        assert_eq!(held.tau_robot, out.tau_robot);
        assert_ne!(c.observer_state(), f.observer_state());
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let e = Controller::new(ControllerParams {
                tau_max: bad,
                ..paper_params()
            })
            .unwrap_err();
            assert!(
                matches!(&e, ControllerError::Parameter(m) if m.contains("tau_max")),
                "{e}"
            );
        }
    }

    #[test]
    fn bad_parameters_are_refused_with_their_name() {
        let mut p = paper_params();
        p.model.length = 0.0;
        assert!(Controller::new(p)
            .unwrap_err()
            .to_string()
            .contains("l must be"));
        let mut p = paper_params();
        p.bounds.z_min = 2.0;
        assert!(Controller::new(p)
            .unwrap_err()
            .to_string()
            .contains("z_min < z_max"));
    }

    #[test]
    fn reference_source_switch() {
        let mut p = paper_params();
        let inputs = ControllerInputs {
            theta: 0.0,
            theta_dot: 0.0,
            reference: ReferenceSample {
                theta: 0.3,
                theta_dot: 0.1,
                theta_ddot: -0.2,
            },
        };
        let c = Controller::new(p).unwrap();
        assert!((c.outputs(0.0, &inputs).theta_d - (1.5 - 1.57)).abs() < 1e-12);
        p.reference_from_inputs = true;
        let c = Controller::new(p).unwrap();
        assert_eq!(c.outputs(0.0, &inputs).theta_d, 0.3);
    }

    #[test]
    fn tau_robot_feeds_through_from_the_inputs_and_the_estimate_does_not() {
        let c = Controller::new(paper_params()).unwrap();
        let a = ControllerInputs::default();
        let b = ControllerInputs {
            theta: 0.1,
            theta_dot: 0.2,
            ..a
        };
        let (oa, ob) = (c.outputs(0.5, &a), c.outputs(0.5, &b));
        assert_ne!(oa.tau_robot, ob.tau_robot);
        assert_eq!(oa.tau_human_hat, ob.tau_human_hat);
        assert_eq!(oa.theta_hat, ob.theta_hat);
    }

    /// Sampled-data loop at communication step `h` against the nominal plant, as a
    /// master would run it: outputs at t, plant input set, both stepped. The plant is
    /// RK4 with 0.1 ms substeps and tau_r held. Returns (tracking RMS, relative torque
    /// estimate RMS) after 2 s.
    fn coupled(h: f64, t_end: f64, gains: Gains) -> (f64, f64) {
        let p = ControllerParams {
            gains,
            ..paper_params()
        };
        let mut c = Controller::new(p).unwrap();
        let (inertia, gt) = (p.model.inertia(), p.model.gravity_torque());
        let tau_h = |t: f64| 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
        let mut x = [0.0_f64, 0.0];
        let steps = (t_end / h).round() as usize;
        let sub = (h / 1e-4).round().max(1.0) as usize;
        let dt = h / sub as f64;
        let (mut e2, mut d2, mut s2, mut n) = (0.0, 0.0, 0.0, 0usize);
        for k in 0..steps {
            let t = k as f64 * h;
            let inputs = ControllerInputs {
                theta: x[0],
                theta_dot: x[1],
                ..Default::default()
            };
            let out = c.outputs(t, &inputs);
            if t >= 2.0 {
                e2 += (out.theta_d - x[0]).powi(2);
                d2 += (tau_h(t) - out.tau_human_hat).powi(2);
                s2 += tau_h(t).powi(2);
                n += 1;
            }
            let u = out.tau_robot;
            c.step(t, h, &inputs).unwrap();
            let f = |s: f64, x: [f64; 2]| [x[1], (u + tau_h(s) - gt * x[0].sin()) / inertia];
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
        }
        ((e2 / n as f64).sqrt(), (d2 / s2).sqrt())
    }

    #[test]
    fn coupled_nominal_loop_meets_the_issue_figures_at_1_ms() {
        let (tracking, torque) = coupled(1e-3, 20.0, Gains::published());
        eprintln!("1 ms: tracking RMS {tracking:.3e} rad, torque relative RMS {torque:.3e}");
        assert!(tracking < 1e-3, "tracking RMS {tracking}");
        assert!(torque < 0.01, "torque relative RMS {torque}");
    }

    #[test]
    fn coupled_nominal_loop_stays_stable_at_10_ms() {
        let (tracking, torque) = coupled(1e-2, 20.0, Gains::published());
        eprintln!("10 ms: tracking RMS {tracking:.3e} rad, torque relative RMS {torque:.3e}");
        assert!(tracking < 1e-3, "tracking RMS {tracking}");
        assert!(torque < 0.1, "torque relative RMS {torque}");
    }

    fn synthesized() -> Gains {
        let p = paper_params();
        crate::design::DesignRequest {
            model: p.model,
            bounds: p.bounds,
            controller_decay: 30.0,
            observer_decay: 15.0,
        }
        .synthesize()
        .unwrap()
        .gains
    }

    #[test]
    fn synthesized_gains_meet_the_issue_figures_at_1_ms() {
        let (tracking, torque) = coupled(1e-3, 20.0, synthesized());
        eprintln!(
            "synthesized, 1 ms: tracking RMS {tracking:.3e} rad, torque relative RMS {torque:.3e}"
        );
        assert!(tracking < 1e-3, "tracking RMS {tracking}");
        assert!(torque < 0.01, "torque relative RMS {torque}");
    }

    #[test]
    fn synthesized_gains_stay_stable_at_10_ms() {
        let (tracking, torque) = coupled(1e-2, 20.0, synthesized());
        eprintln!(
            "synthesized, 10 ms: tracking RMS {tracking:.3e} rad, torque relative RMS {torque:.3e}"
        );
        assert!(tracking < 1e-3, "tracking RMS {tracking}");
        assert!(torque < 0.1, "torque relative RMS {torque}");
    }
}
