//! The hooks of [`fmi2_slave::Model`]: instantiation, initialization, steps.

use super::*;

impl Model for PatientFmu {
    const MAX_STEP: f64 = MAX_STEP;

    type Variables = PatientVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim patient",
            model_identifier: "patient",
            description: "The human's motor control of the elbow: excitations of the six arm26 \
                          muscles from an internal model, delayed feedback and the stretch \
                          reflex, with weakness, spasticity, fatigue, effort adaptation and \
                          motor noise",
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

    fn new(_vars: &PatientVars) -> Self {
        PatientFmu {
            muscles: None,
            patient: None,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        let p = self.fresh(vars, ctx)?;
        vars.set_outputs(p.outputs());
        self.patient = Some(p);
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        match (&self.patient, ctx.mode()) {
            (Some(p), Mode::Step | Mode::Terminated) => vars.set_outputs(p.outputs()),
            // Before initialization is over: a patient that sensed the current inputs
            // forever, with the current parameters.
            _ => {
                let p = self.fresh(vars, ctx)?;
                vars.set_outputs(p.outputs());
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut PatientVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let t = ctx.time();
        let p = self
            .patient
            .as_mut()
            .ok_or_else(|| ModelError::error("patient: do_step before initialization"))?;
        p.step(t, step, &vars.sensed())
            .map_err(|e| ModelError::error(format!("patient: step from t = {t}: {e}")))?;
        vars.set_outputs(p.outputs());
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        self.save(out)
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.restore(input)
    }
}
