//! A small documented example model: a mass on a spring with a damper, pushed by an
//! input force, with a state-feedback force `-K[1] x - K[2] v`.
//!
//! `m x'' = force - k x - d v - K[1] x - K[2] v`
//!
//! It uses every feature of the framework (arrays, all four types, every causality the
//! project needs, units, declared types, dependencies) and is what the framework's own
//! tests run, in process and as a shared library (`examples/oscillator_fmu.rs`).

use crate::model::{Context, DefaultExperiment, Mode, Model, ModelError, ModelInfo};
use crate::state_io::{StateError, StateReader, StateWriter};

crate::variables! {
    /// Variables of the oscillator.
    pub struct OscillatorVars {
        mass: f64 {
            vr: 0, name: "m", causality: Parameter, variability: Fixed,
            start: 1.0, unit: "kg", description: "Mass",
        },
        stiffness: f64 {
            vr: 1, name: "k", causality: Parameter, variability: Fixed,
            start: 4.0, unit: "N/m", description: "Spring stiffness",
        },
        damping: f64 {
            vr: 2, name: "d", causality: Parameter, variability: Tunable,
            start: 0.5, unit: "N.s/m", description: "Damping coefficient",
        },
        feedback: [f64; 2] {
            vr: 3, name: "K", causality: Parameter, variability: Tunable,
            start: [0.0, 0.0], description: "State-feedback gains on position and velocity",
        },
        x0: f64 {
            vr: 5, name: "x0", causality: Parameter, variability: Fixed,
            start: 1.0, unit: "m", declared_type: "Position", description: "Initial position",
        },
        damped: bool {
            vr: 6, name: "damped", causality: Parameter, variability: Tunable,
            start: true, description: "Whether the damper acts",
        },
        force: f64 {
            vr: 7, name: "force", causality: Input, variability: Continuous,
            start: 0.0, unit: "N", description: "External force",
        },
        x: f64 {
            vr: 8, name: "body.x", causality: Output, variability: Continuous,
            unit: "m", declared_type: "Position", description: "Position",
            depends_on: [x0],
        },
        v: f64 {
            vr: 9, name: "body.v", causality: Output, variability: Continuous,
            unit: "m/s", description: "Velocity", depends_on: [],
        },
        a: f64 {
            vr: 10, name: "body.a", causality: Output, variability: Continuous,
            unit: "m/s2", description: "Acceleration",
            depends_on: [force, mass, stiffness, damping, feedback, x0, damped],
        },
        omega: f64 {
            vr: 11, name: "omega", causality: CalculatedParameter, variability: Fixed,
            unit: "rad/s", description: "Undamped natural frequency sqrt(k/m)",
            depends_on: [stiffness, mass],
        },
        steps: i32 {
            vr: 12, name: "steps", causality: Output, variability: Discrete,
            description: "Number of steps taken", depends_on: [],
        },
        status: String {
            vr: 13, name: "status", causality: Local, variability: Discrete,
            description: "Human-readable status",
        },
    }
}

/// Internal state: position, velocity, number of steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Oscillator {
    x: f64,
    v: f64,
    steps: i32,
}

impl Oscillator {
    fn accel(vars: &OscillatorVars, x: f64, v: f64) -> f64 {
        let d = if vars.damped { vars.damping } else { 0.0 };
        let [k1, k2] = vars.feedback;
        (vars.force - vars.stiffness * x - d * v - k1 * x - k2 * v) / vars.mass
    }
}

impl Model for Oscillator {
    type Variables = OscillatorVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Oscillator",
            model_identifier: "oscillator_fmu",
            description: "Damped mass-spring oscillator (fmi2-slave example)",
            author: None,
            version: "1.0",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 1e-2,
                tolerance: None,
            },
        }
    }

    fn new(vars: &OscillatorVars) -> Self {
        Oscillator {
            x: vars.x0,
            v: 0.0,
            steps: 0,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut OscillatorVars,
        _ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        if vars.mass <= 0.0 {
            return Err(ModelError::error(format!(
                "parameter m must be positive, got {}",
                vars.mass
            )));
        }
        self.x = vars.x0;
        self.v = 0.0;
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut OscillatorVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Before initialization ends the state is not set yet: it is x0 at rest.
        let (x, v) = match ctx.mode() {
            Mode::Instantiated | Mode::Initialization => (vars.x0, 0.0),
            _ => (self.x, self.v),
        };
        vars.x = x;
        vars.v = v;
        vars.a = Self::accel(vars, x, v);
        vars.omega = (vars.stiffness / vars.mass).sqrt();
        vars.steps = self.steps;
        vars.status = format!("{} steps", self.steps);
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut OscillatorVars,
        _ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        // Classical RK4 on sub-steps of at most 1 ms: accurate for this stiffness.
        let n = (step / 1e-3).ceil().max(1.0) as usize;
        let h = step / n as f64;
        for _ in 0..n {
            let f = |x: f64, v: f64| (v, Self::accel(vars, x, v));
            let (x, v) = (self.x, self.v);
            let k1 = f(x, v);
            let k2 = f(x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
            let k3 = f(x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
            let k4 = f(x + h * k3.0, v + h * k3.1);
            self.x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            self.v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        if !(self.x.is_finite() && self.v.is_finite()) {
            return Err(ModelError::error("the state diverged"));
        }
        self.steps += 1;
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.f64(self.x);
        out.f64(self.v);
        out.i32(self.steps);
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.x = input.f64()?;
        self.v = input.f64()?;
        self.steps = input.i32()?;
        if self.steps < 0 {
            return Err(StateError(format!("negative step count {}", self.steps)));
        }
        Ok(())
    }
}
