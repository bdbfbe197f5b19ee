//! The hooks of [`fmi2_slave::Model`]: instantiation, initialization, steps.

use super::*;

impl Model for ArmFmu {
    const MAX_STEP: f64 = MAX_STEP;

    type Variables = ArmVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim elbow arm",
            model_identifier: "arm",
            description: "Forearm about the elbow driven by the robot torque: OpenSim's arm26 \
                          with six Thelen 2003 muscles driven by excitations (default, the \
                          plant of Ibarra, Moussa, Lauber, ACC 2024), or the point mass of \
                          their eq. 23 with a parametric human torque (model = 2)",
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
        ArmFmu {
            arm26: None,
            subject_model: None,
            plant_subject: Subject::default(),
            plant: None,
            sensor: None,
            out_of_range: false,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        let plant = self.start_plant(vars, ctx)?;
        Self::write_outputs(&plant, vars, ctx.time());
        let sensor = Self::start_sensor(vars, ctx)?;
        vars.set_reading(sensor.reading());
        self.sensor = Some(sensor);
        self.plant_subject = vars.subject();
        self.out_of_range = false;
        self.plant = Some(plant);
        self.check_range(ctx, ctx.time());
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        match (&self.plant, &self.sensor, ctx.mode()) {
            (Some(p), Some(s), Mode::Step | Mode::Terminated) => {
                Self::write_outputs(p, vars, ctx.time());
                vars.set_reading(s.reading());
            }
            // Before initialization is over the parameters may still change: the
            // outputs are those of a plant and a sensor at the start state with the
            // current values.
            _ => {
                let fresh = self.start_plant(vars, ctx)?;
                Self::write_outputs(&fresh, vars, ctx.time());
                let sensor = Self::start_sensor(vars, ctx)?;
                vars.set_reading(sensor.reading());
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let t = ctx.time();
        // The true state at t + step, which the sensor reads.
        let [theta, theta_dot] = match self.plant.as_mut() {
            None => return Err(ModelError::error("arm: do_step before initialization")),
            Some(Plant::PointMass(p)) => {
                p.step(t, step, vars.tau_robot);
                let [theta, theta_dot] = p.state();
                if !(theta.is_finite() && theta_dot.is_finite()) {
                    return Err(ModelError::error(format!(
                        "arm: the state is no longer finite after the step from t = {t} \
                         (tau_robot = {})",
                        vars.tau_robot
                    )));
                }
                [theta, theta_dot]
            }
            Some(Plant::Muscles(p)) => {
                let u = vars.arm26_inputs();
                muscle_plant::check_excitations(&u.excitation)
                    .map_err(|e| ModelError::error(format!("arm: at t = {t}: {e}")))?;
                let out = p.step(t, step, &u).map_err(|e| {
                    let msg = format!("arm: step from t = {t} by {step} s: {e}");
                    match e {
                        // The state is still at t: a master may retry (smaller step).
                        arm26::Error::Integration(_) => ModelError::discard(msg),
                        _ => ModelError::error(msg),
                    }
                })?;
                vars.set_arm26_outputs(&out);
                [out.theta, out.theta_dot]
            }
        };
        let sensor = self
            .sensor
            .as_mut()
            .ok_or_else(|| ModelError::error("arm: do_step before initialization"))?;
        let reading = sensor.read(t + step, theta, theta_dot);
        vars.set_reading(reading);
        self.check_range(ctx, t + step);
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        self.save(out)
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.restore(input)
    }
}

impl ArmFmu {
    /// Logs a warning when theta (arm26 plant) has just left its nominal range.
    fn check_range(&mut self, ctx: &Context<'_>, time: f64) {
        let Some(Plant::Muscles(p)) = &self.plant else {
            return;
        };
        let theta = p.state().theta;
        let range = p.model().forearm.range;
        let outside = !p.model().forearm.in_range(theta);
        if outside && !self.out_of_range {
            // Allocates (the message), once per excursion only.
            ctx.warn(&format!(
                "arm: theta = {theta:.4} rad at t = {} s is outside the nominal range {}..{} rad \
                 of r_elbow_flex; the elbow is not clamped (as in OpenSim), the simulation \
                 continues (logged once per excursion)",
                time, range[0], range[1]
            ));
        }
        self.out_of_range = outside;
    }
}
