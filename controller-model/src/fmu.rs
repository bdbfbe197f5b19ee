//! The controller's FMI 2.0 model: its variable table (the one source of truth for the
//! FMU's interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`].
//! The `fmu-controller` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! Timing (see [`crate::controller`]): `tau_robot` at a communication point depends
//! directly on the inputs set there (`theta`, `theta_dot`, and the reference inputs when
//! `reference_from_inputs` is true) and on the observer state; the estimates depend on
//! the state only. `fmi2DoStep` advances the observer with the inputs held.

use crate::controller::{Controller, ControllerInputs, ControllerParams};
use crate::gains::{Gains, PUBLISHED_F, PUBLISHED_L};
use crate::nominal::NominalModel;
use crate::premise::PremiseBounds;
use crate::reference::{ReferenceSample, SineReference};
use fmi2_slave::{
    Context, DefaultExperiment, Mode, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

/// The model's equations, for the FMU's `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>Reference (built in, unless <code>reference_from_inputs</code>):</p>
<pre>theta_d(t) = reference_amplitude sin(reference_omega t + reference_phase) + reference_offset</pre>
<p>Premise and memberships (vertex 0: <code>z_min</code>, vertex 1: <code>z_max</code>; clamped to [0, 1] with a
warning, once, when z leaves the sector):</p>
<pre>z = sin(theta)/theta,   w0 = (z_max - z)/(z_max - z_min),   w1 = 1 - w0</pre>
<p>Computed-torque law with PDC feedback (eq. 24 of Ibarra, Moussa, Lauber, ACC 2024):</p>
<pre>e = theta_d - theta,   e' = theta_d' - theta_dot
u = w0 (F0[1] e + F0[2] e') + w1 (F1[1] e + F1[2] e')
tau_robot = m l^2 theta_d'' - u + m g l sin(theta_d) - tau_human_hat</pre>
<p>Takagi-Sugeno observer of x = (theta, theta', tau_h, tau_h', tau_h''), measured y = (theta, theta_dot):</p>
<pre>x_hat' = sum_i w_i (A_i x_hat + B tau_robot + L_i (y - C x_hat))
A_i = [[0, 1, 0, 0, 0], [-(g/l) z_i, 0, 1/(m l^2), 0, 0], [0, 0, 0, 1, 0], [0, 0, 0, 0, 1], [0, 0, 0, 0, 0]]
B = (0, 1/(m l^2), 0, 0, 0),   C = [I_2 0],   z_0 = z_min,   z_1 = z_max</pre>
<p>(The paper prints g/l for the entry 1/(m l^2); the published gains meet the decay rate 15 only with 1/(m l^2).)</p>
<p>Integration over a communication step [t, t + h]: the measurement y(t), the premise and tau_robot(t) are held,
the observer is then linear over the step and is advanced exactly,
x_hat(t + h) = Phi x_hat(t) + Gamma with [[Phi, Gamma], [0, 1]] = exp(h [[M, v], [0, 0]]),
M = sum_i w_i (A_i - L_i C), v = B tau_robot + sum_i w_i L_i y: stable for any step.</p>
<p>Outputs at a communication point: tau_robot depends directly on theta, theta_dot (and the reference inputs);
tau_human_hat, theta_hat, theta_dot_hat are the observer estimate.</p>
"#;

fmi2_slave::variables! {
    /// Variables of the controller FMU.
    pub struct ControllerVars {
        theta: f64 {
            vr: 0, name: "theta", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Measured elbow angle",
        },
        theta_dot: f64 {
            vr: 1, name: "theta_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Measured elbow angular velocity",
        },
        theta_d_in: f64 {
            vr: 2, name: "theta_d_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Desired elbow angle, used when reference_from_inputs is true",
        },
        theta_d_dot_in: f64 {
            vr: 3, name: "theta_d_dot_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Desired elbow angular velocity, used when reference_from_inputs is true",
        },
        theta_d_ddot_in: f64 {
            vr: 4, name: "theta_d_ddot_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s2",
            description: "Desired elbow angular acceleration, used when reference_from_inputs is true",
        },
        tau_robot: f64 {
            vr: 10, name: "tau_robot", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Robot torque at the elbow, computed-torque law (24) with PDC feedback",
            depends_on: [
                theta, theta_dot, theta_d_in, theta_d_dot_in, theta_d_ddot_in,
                m, l, g, z_min, z_max, reference_amplitude, reference_omega,
                reference_phase, reference_offset, reference_from_inputs,
                tau_human_hat_start, f0_1, f0_2, f1_1, f1_2,
            ],
        },
        tau_human_hat: f64 {
            vr: 11, name: "tau_human_hat", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Human torque estimated by the Takagi-Sugeno observer",
            depends_on: [tau_human_hat_start],
        },
        theta_d: f64 {
            vr: 12, name: "theta_d", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Desired elbow angle in use",
            depends_on: [
                theta_d_in, reference_amplitude, reference_omega, reference_phase,
                reference_offset, reference_from_inputs,
            ],
        },
        theta_hat: f64 {
            vr: 13, name: "theta_hat", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Elbow angle estimated by the observer",
            depends_on: [theta_hat_start],
        },
        theta_dot_hat: f64 {
            vr: 14, name: "theta_dot_hat", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Elbow angular velocity estimated by the observer",
            depends_on: [theta_dot_hat_start],
        },
        m: f64 {
            vr: 20, name: "m", causality: Parameter, variability: Fixed,
            start: 1.53, unit: "kg",
            description: "Nominal forearm mass of the controller model",
        },
        l: f64 {
            vr: 21, name: "l", causality: Parameter, variability: Fixed,
            start: 0.21, unit: "m",
            description: "Nominal distance from the elbow to the point mass",
        },
        g: f64 {
            vr: 22, name: "g", causality: Parameter, variability: Fixed,
            start: 9.81, unit: "m/s2",
            description: "Gravitational acceleration of the controller model",
        },
        z_min: f64 {
            vr: 23, name: "z_min", causality: Parameter, variability: Fixed,
            start: -0.217,
            description: "Lower sector bound of the premise sin(theta)/theta (vertex 0)",
        },
        z_max: f64 {
            vr: 24, name: "z_max", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Upper sector bound of the premise sin(theta)/theta (vertex 1)",
        },
        reference_amplitude: f64 {
            vr: 25, name: "reference_amplitude", causality: Parameter, variability: Fixed,
            start: 1.57, unit: "rad",
            description: "Amplitude A of theta_d = A sin(w t + phi) + c",
        },
        reference_omega: f64 {
            vr: 26, name: "reference_omega", causality: Parameter, variability: Fixed,
            start: 1.0, unit: "1/s",
            description: "Angular frequency w of theta_d = A sin(w t + phi) + c (rad/s)",
        },
        reference_phase: f64 {
            vr: 27, name: "reference_phase", causality: Parameter, variability: Fixed,
            start: 1.5 * std::f64::consts::PI, unit: "rad",
            description: "Phase phi of theta_d = A sin(w t + phi) + c",
        },
        reference_offset: f64 {
            vr: 28, name: "reference_offset", causality: Parameter, variability: Fixed,
            start: 1.5, unit: "rad",
            description: "Offset c of theta_d = A sin(w t + phi) + c",
        },
        reference_from_inputs: bool {
            vr: 29, name: "reference_from_inputs", causality: Parameter, variability: Fixed,
            start: false,
            description: "Take theta_d and its derivatives from the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in instead of the sine",
        },
        theta_hat_start: f64 {
            vr: 30, name: "theta_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad",
            description: "Initial observer estimate of the elbow angle",
        },
        theta_dot_hat_start: f64 {
            vr: 31, name: "theta_dot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad/s",
            description: "Initial observer estimate of the elbow angular velocity",
        },
        tau_human_hat_start: f64 {
            vr: 32, name: "tau_human_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m",
            description: "Initial observer estimate of the human torque",
        },
        tau_human_dot_hat_start: f64 {
            vr: 33, name: "tau_human_dot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/s",
            description: "Initial observer estimate of the human torque's first derivative",
        },
        tau_human_ddot_hat_start: f64 {
            vr: 34, name: "tau_human_ddot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/s2",
            description: "Initial observer estimate of the human torque's second derivative",
        },
        f0_1: f64 {
            vr: 40, name: "F0[1]", causality: Parameter, variability: Fixed,
            start: PUBLISHED_F[0][0], unit: "N.m/rad",
            description: "PDC gain F0 on the tracking error e (vertex z_min); start: the paper's published gain",
        },
        f0_2: f64 {
            vr: 41, name: "F0[2]", causality: Parameter, variability: Fixed,
            start: PUBLISHED_F[0][1], unit: "N.m.s/rad",
            description: "PDC gain F0 on the tracking error rate e' (vertex z_min); start: the paper's published gain",
        },
        f1_1: f64 {
            vr: 42, name: "F1[1]", causality: Parameter, variability: Fixed,
            start: PUBLISHED_F[1][0], unit: "N.m/rad",
            description: "PDC gain F1 on the tracking error e (vertex z_max); start: the paper's published gain",
        },
        f1_2: f64 {
            vr: 43, name: "F1[2]", causality: Parameter, variability: Fixed,
            start: PUBLISHED_F[1][1], unit: "N.m.s/rad",
            description: "PDC gain F1 on the tracking error rate e' (vertex z_max); start: the paper's published gain",
        },
        l0: [[f64; 2]; 5] {
            vr: 50, name: "L0", causality: Parameter, variability: Fixed,
            start: PUBLISHED_L[0],
            description: "Observer gain L0 (vertex z_min), row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units; start: the paper's published gain",
        },
        l1: [[f64; 2]; 5] {
            vr: 60, name: "L1", causality: Parameter, variability: Fixed,
            start: PUBLISHED_L[1],
            description: "Observer gain L1 (vertex z_max), row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units; start: the paper's published gain",
        },
    }
}

impl ControllerVars {
    /// The controller parameters these variables hold.
    pub fn params(&self) -> ControllerParams {
        ControllerParams {
            model: NominalModel {
                mass: self.m,
                length: self.l,
                gravity: self.g,
            },
            bounds: PremiseBounds {
                z_min: self.z_min,
                z_max: self.z_max,
            },
            reference: SineReference {
                amplitude: self.reference_amplitude,
                omega: self.reference_omega,
                phase: self.reference_phase,
                offset: self.reference_offset,
            },
            reference_from_inputs: self.reference_from_inputs,
            // The seam for the LMI issue: today the gains are parameters (start values:
            // the paper's); synthesising them from m, l, g and the bounds at
            // initialization replaces this one expression.
            gains: Gains::from_arrays(
                [[self.f0_1, self.f0_2], [self.f1_1, self.f1_2]],
                [self.l0, self.l1],
            ),
            observer_start: [
                self.theta_hat_start,
                self.theta_dot_hat_start,
                self.tau_human_hat_start,
                self.tau_human_dot_hat_start,
                self.tau_human_ddot_hat_start,
            ],
        }
    }

    /// The inputs currently set.
    pub fn inputs(&self) -> ControllerInputs {
        ControllerInputs {
            theta: self.theta,
            theta_dot: self.theta_dot,
            reference: ReferenceSample {
                theta: self.theta_d_in,
                theta_dot: self.theta_d_dot_in,
                theta_ddot: self.theta_d_ddot_in,
            },
        }
    }
}

/// The controller FMU's model: the [`Controller`] once initialized, plus whether the
/// out-of-sector premise warning was already given.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerFmu {
    controller: Option<Controller>,
    premise_warned: bool,
}

fn invalid(message: String) -> ModelError {
    ModelError::error(format!("controller parameters refused: {message}"))
}

impl Model for ControllerFmu {
    type Variables = ControllerVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim elbow controller",
            model_identifier: "controller",
            description: "LMI-based computed-torque controller with PDC feedback and a \
                          Takagi-Sugeno observer of the human torque for an elbow \
                          exoskeleton (Ibarra, Moussa, Lauber, ACC 2024, section IV)",
            author: Some("exo-cosim contributors"),
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 20.0,
                step_size: 1e-3,
                tolerance: None,
            },
        }
    }

    fn new(_vars: &ControllerVars) -> Self {
        ControllerFmu {
            controller: None,
            premise_warned: false,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ControllerVars,
        _ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        self.controller = Some(Controller::new(vars.params()).map_err(invalid)?);
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Before initialization is over the parameters may still change: compute the
        // outputs from a controller built from their current values (observer at its
        // start estimate), which is what the first step will start from.
        let fresh;
        let controller = match (&self.controller, ctx.mode()) {
            (Some(c), Mode::Step | Mode::Terminated) => c,
            _ => {
                fresh = Controller::new(vars.params()).map_err(invalid)?;
                &fresh
            }
        };
        let out = controller.outputs(ctx.time(), &vars.inputs());
        vars.tau_robot = out.tau_robot;
        vars.tau_human_hat = out.tau_human_hat;
        vars.theta_d = out.theta_d;
        vars.theta_hat = out.theta_hat;
        vars.theta_dot_hat = out.theta_dot_hat;
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let controller = self
            .controller
            .as_mut()
            .ok_or_else(|| ModelError::error("controller: do_step before initialization"))?;
        let inputs = vars.inputs();
        let held = controller.step(ctx.time(), step, &inputs);
        if held.premise_clamped && !self.premise_warned {
            self.premise_warned = true;
            ctx.warn(&format!(
                "t = {}: premise sin(theta)/theta = {} with theta = {} rad is outside \
                 [z_min, z_max] = [{}, {}]; memberships clamped to the nearest vertex, \
                 the LMI guarantee does not cover this state (warned once)",
                ctx.time(),
                crate::premise::sinc(inputs.theta),
                inputs.theta,
                vars.z_min,
                vars.z_max
            ));
        }
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.bool(self.premise_warned);
        match &self.controller {
            None => out.bool(false),
            Some(c) => {
                out.bool(true);
                // The parameters the controller was built with (the variables may be
                // restored separately, but the controller must not depend on that).
                write_params(out, c.params());
                out.f64s(&c.observer_state());
            }
        }
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.premise_warned = input.bool()?;
        self.controller = if input.bool()? {
            let params = read_params(input)?;
            let mut c = Controller::new(params)
                .map_err(|e| StateError(format!("controller parameters: {e}")))?;
            let x = input.f64_array::<5>()?;
            if let Some(v) = x.iter().find(|v| !v.is_finite()) {
                return Err(StateError(format!(
                    "observer state value {v} is not finite"
                )));
            }
            c.set_observer_state(x);
            Some(c)
        } else {
            None
        };
        Ok(())
    }
}

fn write_params(out: &mut StateWriter, p: &ControllerParams) {
    out.f64s(&[p.model.mass, p.model.length, p.model.gravity]);
    out.f64s(&[p.bounds.z_min, p.bounds.z_max]);
    let r = &p.reference;
    out.f64s(&[r.amplitude, r.omega, r.phase, r.offset]);
    out.bool(p.reference_from_inputs);
    out.f64s(&[
        p.gains.f[0][0],
        p.gains.f[0][1],
        p.gains.f[1][0],
        p.gains.f[1][1],
    ]);
    for l in &p.gains.l {
        out.f64s(l.as_slice());
    }
    out.f64s(&p.observer_start);
}

fn read_params(input: &mut StateReader<'_>) -> Result<ControllerParams, StateError> {
    let [mass, length, gravity] = input.f64_array::<3>()?;
    let [z_min, z_max] = input.f64_array::<2>()?;
    let [amplitude, omega, phase, offset] = input.f64_array::<4>()?;
    let reference_from_inputs = input.bool()?;
    let [f00, f01, f10, f11] = input.f64_array::<4>()?;
    let mut gains = Gains::from_arrays([[f00, f01], [f10, f11]], [[[0.0; 2]; 5]; 2]);
    for l in gains.l.iter_mut() {
        // Column-major, as nalgebra stores it and as it was written.
        l.as_mut_slice().copy_from_slice(&input.f64_array::<10>()?);
    }
    Ok(ControllerParams {
        model: NominalModel {
            mass,
            length,
            gravity,
        },
        bounds: PremiseBounds { z_min, z_max },
        reference: SineReference {
            amplitude,
            omega,
            phase,
            offset,
        },
        reference_from_inputs,
        gains,
        observer_start: input.f64_array::<5>()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_slave::{Logger, Variables};

    #[test]
    fn table_obeys_the_standard_and_names_gains_structurally() {
        let table = ControllerVars::table();
        assert_eq!(table.check(), Ok(()));
        for name in [
            "F0[1]", "F0[2]", "F1[1]", "F1[2]", "L0[1,1]", "L0[5,2]", "L1[3,2]",
        ] {
            assert!(table.by_name(name).is_some(), "{name} missing");
        }
        // L1[5,1] is the paper's 203100.27, in row-major order.
        let v = table.by_name("L1[5,1]").unwrap();
        assert_eq!(
            v.get(&ControllerVars::default()),
            fmi2_slave::Value::Real(203100.27)
        );
    }

    #[test]
    fn start_values_are_the_paper_scenario() {
        let p = ControllerVars::default().params();
        assert_eq!(p.gains, Gains::published());
        assert_eq!(p.model.mass, 1.53);
        assert_eq!(p.bounds.z_min, -0.217);
        assert!(!p.reference_from_inputs);
        assert!(p.validate().is_ok());
    }

    fn init(vars: &mut ControllerVars, logger: &Logger) -> ControllerFmu {
        let mut m = ControllerFmu::new(vars);
        let ctx = Context::new(0.0, Mode::Initialization, logger);
        m.exit_initialization(vars, &ctx).unwrap();
        m
    }

    #[test]
    fn hooks_compute_outputs_and_step() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            theta: 0.1,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let mut direct = Controller::new(vars.params()).unwrap();
        assert_eq!(
            vars.tau_robot,
            direct.outputs(0.0, &vars.inputs()).tau_robot
        );
        assert!((vars.theta_d - (1.5 - 1.57)).abs() < 1e-12);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        direct.step(0.0, 1e-3, &vars.inputs());
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let expected = direct.outputs(1e-3, &vars.inputs());
        assert_eq!(vars.theta_hat, expected.theta_hat);
        assert_eq!(vars.tau_human_hat, expected.tau_human_hat);
        assert_ne!(vars.theta_hat, 0.0, "the observer did not move");
    }

    #[test]
    fn bad_parameter_is_refused_at_exit_initialization() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            l: -0.2,
            ..Default::default()
        };
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert!(err.message.contains("l must be"), "{}", err.message);
    }

    #[test]
    fn saved_state_restores_the_observer_and_parameters() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            theta: 0.3,
            f1_1: -401.0,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        for _ in 0..10 {
            m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        }
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut restored = ControllerFmu::new(&ControllerVars::default());
        let mut r = StateReader::new(&bytes);
        restored.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(restored, m);
        // Truncated data is an error, not a panic.
        let mut r = StateReader::new(&bytes[..bytes.len() - 3]);
        assert!(ControllerFmu::new(&vars).restore_state(&mut r).is_err());
    }

    #[test]
    fn declared_input_dependencies_cover_the_observed_ones() {
        // Perturb each input at a communication point and see which outputs move; each
        // move must be declared in ModelStructure (depends_on), and the estimates must
        // not move at all (no direct feedthrough).
        let logger = Logger::silent("test");
        let base = ControllerVars {
            theta: 0.2,
            theta_dot: -0.1,
            reference_from_inputs: true,
            theta_d_in: 0.5,
            ..Default::default()
        };
        let mut vars = base.clone();
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        let outputs = |v: &mut ControllerVars, m: &mut ControllerFmu| {
            m.calculate_values(v, &ctx).unwrap();
            [
                ("tau_robot", v.tau_robot),
                ("tau_human_hat", v.tau_human_hat),
                ("theta_d", v.theta_d),
                ("theta_hat", v.theta_hat),
                ("theta_dot_hat", v.theta_dot_hat),
            ]
        };
        let reference = outputs(&mut vars, &mut m);
        let table = ControllerVars::table();
        for input in table
            .variables()
            .iter()
            .filter(|v| v.causality == fmi2_slave::Causality::Input)
        {
            let mut v = base.clone();
            let old = match input.get(&v) {
                fmi2_slave::Value::Real(x) => x,
                other => panic!("{other:?}"),
            };
            assert!(input.set(&mut v, fmi2_slave::Value::Real(old + 0.01)));
            for ((name, before), (_, after)) in reference.iter().zip(outputs(&mut v, &mut m)) {
                if after != *before {
                    let declared = table.by_name(name).unwrap().depends_on.unwrap();
                    assert!(
                        declared.contains(&input.field),
                        "{name} depends on {} but does not declare it",
                        input.name
                    );
                }
            }
        }
    }

    #[test]
    fn out_of_sector_premise_is_warned_once() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(!m.premise_warned);
        // sin(x)/x = -0.21723 at x = 4.4934, below z_min = -0.217.
        vars.theta = 4.4934;
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(m.premise_warned);
    }
}
