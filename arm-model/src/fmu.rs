//! The arm's FMI 2.0 model: its variable table (one source of truth for the FMU's
//! interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`]. The
//! `fmu-arm` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! The plant is the point-mass elbow of [`crate::point_mass`]; the outputs (`theta`,
//! `theta_dot`, `tau_human` at the current communication point) depend on the state
//! only, never directly on the input `tau_robot`, so a master can read them first and
//! feed the controller. The muscle plant of arm26 will keep these names.

use crate::human_torque::{HumanTorqueProfile, SineTerm};
use crate::point_mass::{PointMassArm, PointMassParams};
use fmi2_slave::{
    Context, DefaultExperiment, Mode, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

/// The model's equations, for the FMU's `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>Point-mass elbow (eq. 23 of Ibarra, Moussa, Lauber, ACC 2024):</p>
<pre>inertia theta'' = tau_robot + tau_human(t) - gravity_torque sin(theta)
theta(t0) = theta_start,   theta'(t0) = theta_dot_start
tau_human(t) = human_amplitude[1] sin(human_omega[1] t + human_phase[1])
             + human_amplitude[2] sin(human_omega[2] t + human_phase[2])</pre>
<p>Integration over a communication step [t, t + h]: classical Runge-Kutta 4 with ceil(h / 1 ms) equal substeps
landing exactly on t + h; tau_robot is held over the step, tau_human is evaluated at every stage time.</p>
<p>Outputs theta, theta_dot and tau_human at a communication point depend on the state and time only (no direct
feedthrough from tau_robot).</p>
"#;

fmi2_slave::variables! {
    /// Variables of the arm FMU.
    pub struct ArmVars {
        tau_robot: f64 {
            vr: 0, name: "tau_robot", causality: Input, variability: Continuous,
            start: 0.0, unit: "N.m",
            description: "Robot (exoskeleton) torque at the elbow, held over each step",
        },
        theta: f64 {
            vr: 10, name: "theta", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Elbow angle",
            depends_on: [theta_start],
        },
        theta_dot: f64 {
            vr: 11, name: "theta_dot", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Elbow angular velocity",
            depends_on: [theta_dot_start],
        },
        tau_human: f64 {
            vr: 12, name: "tau_human", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Torque the human applies at the elbow",
            depends_on: [human_amplitude, human_omega, human_phase],
        },
        inertia: f64 {
            vr: 20, name: "inertia", causality: Parameter, variability: Fixed,
            start: 0.0705, unit: "kg.m2",
            description: "Forearm inertia about the elbow I (default: arm26's forearm)",
        },
        gravity_torque: f64 {
            vr: 21, name: "gravity_torque", causality: Parameter, variability: Fixed,
            start: 2.727, unit: "N.m",
            description: "Peak gravity torque G of I theta'' = tau_robot + tau_human - G sin(theta) (default: arm26's forearm)",
        },
        theta_start: f64 {
            vr: 22, name: "theta_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad",
            description: "Elbow angle at the start time",
        },
        theta_dot_start: f64 {
            vr: 23, name: "theta_dot_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad/s",
            description: "Elbow angular velocity at the start time",
        },
        human_amplitude: [f64; 2] {
            vr: 30, name: "human_amplitude", causality: Parameter, variability: Fixed,
            start: [1.2, 0.6], unit: "N.m",
            description: "Amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)",
        },
        human_omega: [f64; 2] {
            vr: 32, name: "human_omega", causality: Parameter, variability: Fixed,
            start: [0.9, 2.3], unit: "1/s",
            description: "Angular frequencies w_k of the human torque terms (rad/s)",
        },
        human_phase: [f64; 2] {
            vr: 34, name: "human_phase", causality: Parameter, variability: Fixed,
            start: [0.4, 0.0], unit: "rad",
            description: "Phases p_k of the human torque terms",
        },
    }
}

impl ArmVars {
    /// The point-mass parameters these variables hold.
    pub fn point_mass_params(&self) -> PointMassParams {
        let term = |k: usize| SineTerm {
            amplitude: self.human_amplitude[k],
            omega: self.human_omega[k],
            phase: self.human_phase[k],
        };
        PointMassParams {
            inertia: self.inertia,
            gravity_torque: self.gravity_torque,
            theta_start: self.theta_start,
            theta_dot_start: self.theta_dot_start,
            human: HumanTorqueProfile {
                terms: [term(0), term(1)],
            },
        }
    }
}

/// The arm FMU's model: the plant once initialized.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmFmu {
    plant: Option<PointMassArm>,
}

fn invalid(message: String) -> ModelError {
    ModelError::error(format!("arm parameters refused: {message}"))
}

impl Model for ArmFmu {
    type Variables = ArmVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim elbow arm",
            model_identifier: "arm",
            description: "Forearm about the elbow as a point mass (eq. 23 of Ibarra, \
                          Moussa, Lauber, ACC 2024) driven by the robot torque and a \
                          parametric human torque",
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

    fn new(_vars: &ArmVars) -> Self {
        ArmFmu { plant: None }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ArmVars,
        _ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        self.plant = Some(PointMassArm::new(vars.point_mass_params()).map_err(invalid)?);
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Before initialization is over the parameters may still change: the outputs are
        // those of a plant at its start state with the current parameters.
        let fresh;
        let plant = match (&self.plant, ctx.mode()) {
            (Some(p), Mode::Step | Mode::Terminated) => p,
            _ => {
                fresh = PointMassArm::new(vars.point_mass_params()).map_err(invalid)?;
                &fresh
            }
        };
        let [theta, theta_dot] = plant.state();
        vars.theta = theta;
        vars.theta_dot = theta_dot;
        vars.tau_human = plant.tau_human(ctx.time());
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let plant = self
            .plant
            .as_mut()
            .ok_or_else(|| ModelError::error("arm: do_step before initialization"))?;
        plant.step(ctx.time(), step, vars.tau_robot);
        let [theta, theta_dot] = plant.state();
        if !(theta.is_finite() && theta_dot.is_finite()) {
            return Err(ModelError::error(format!(
                "arm: the state is no longer finite after the step from t = {} \
                 (tau_robot = {})",
                ctx.time(),
                vars.tau_robot
            )));
        }
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        match &self.plant {
            None => out.bool(false),
            Some(p) => {
                out.bool(true);
                let q = p.params();
                out.f64s(&[
                    q.inertia,
                    q.gravity_torque,
                    q.theta_start,
                    q.theta_dot_start,
                ]);
                for t in &q.human.terms {
                    out.f64s(&[t.amplitude, t.omega, t.phase]);
                }
                out.f64s(&p.state());
            }
        }
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.plant = if input.bool()? {
            let [inertia, gravity_torque, theta_start, theta_dot_start] = input.f64_array::<4>()?;
            let mut term = || -> Result<SineTerm, StateError> {
                let [amplitude, omega, phase] = input.f64_array::<3>()?;
                Ok(SineTerm {
                    amplitude,
                    omega,
                    phase,
                })
            };
            let terms = [term()?, term()?];
            let mut plant = PointMassArm::new(PointMassParams {
                inertia,
                gravity_torque,
                theta_start,
                theta_dot_start,
                human: HumanTorqueProfile { terms },
            })
            .map_err(|e| StateError(format!("arm parameters: {e}")))?;
            let x = input.f64_array::<2>()?;
            if let Some(v) = x.iter().find(|v| !v.is_finite()) {
                return Err(StateError(format!("arm state value {v} is not finite")));
            }
            plant.set_state(x);
            Some(plant)
        } else {
            None
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_slave::{Logger, Variables};

    #[test]
    fn table_obeys_the_standard() {
        let table = ArmVars::table();
        assert_eq!(table.check(), Ok(()));
        assert_eq!(table.by_vr(31).unwrap().name, "human_amplitude[2]");
        assert!(table.by_name("tau_robot").is_some());
    }

    #[test]
    fn start_values_give_the_issue_profile() {
        let p = ArmVars::default().point_mass_params();
        for t in [0.0_f64, 1.3, 7.0] {
            let expected = 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
            assert!((p.human.at(t) - expected).abs() < 1e-15);
        }
        assert_eq!((p.inertia, p.gravity_torque), (0.0705, 2.727));
    }

    #[test]
    fn hooks_step_the_plant_and_report_human_torque_at_the_current_time() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            theta_start: 0.4,
            ..Default::default()
        };
        let mut m = ArmFmu::new(&vars);
        m.exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        vars.tau_robot = 1.0;
        m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.01)
            .unwrap();
        m.calculate_values(&mut vars, &Context::new(0.01, Mode::Step, &logger))
            .unwrap();
        let mut direct = PointMassArm::new(vars.point_mass_params()).unwrap();
        direct.step(0.0, 0.01, 1.0);
        assert_eq!([vars.theta, vars.theta_dot], direct.state());
        assert_eq!(vars.tau_human, direct.tau_human(0.01));
        assert_ne!(vars.theta, 0.4);
    }

    #[test]
    fn saved_state_round_trips_and_truncation_is_an_error() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            inertia: 0.05,
            ..Default::default()
        };
        let mut m = ArmFmu::new(&vars);
        m.exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.1)
            .unwrap();
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut back = ArmFmu::new(&ArmVars::default());
        let mut r = StateReader::new(&bytes);
        back.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(back, m);
        let mut r = StateReader::new(&bytes[..bytes.len() - 1]);
        assert!(ArmFmu::new(&vars).restore_state(&mut r).is_err());
    }

    #[test]
    fn bad_parameter_is_refused() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            inertia: -1.0,
            ..Default::default()
        };
        let err = ArmFmu::new(&vars)
            .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap_err();
        assert!(err.message.contains("inertia"), "{}", err.message);
    }
}
