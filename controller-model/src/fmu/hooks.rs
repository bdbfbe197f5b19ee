//! The hooks of [`fmi2_slave::Model`]: instantiation, initialization, steps.

use super::*;

impl Model for ControllerFmu {
    const MAX_STEP: f64 = MAX_STEP;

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
            saturation_warned: false,
            max_certified_step: 0.0,
            step_warned: false,
            pending: None,
            reused: false,
            calculated: Memo::default(),
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Cheap checks first: a bad reference or start value is refused before any solve.
        vars.check_switches().map_err(invalid)?;
        vars.params().validate().map_err(invalid)?;
        let design = self.design(vars).map_err(invalid)?;
        self.pending = None;
        vars.use_design(&design);
        for w in &design.warnings {
            ctx.warn(w);
        }
        if design.source == GainSource::Synthesized {
            let ignored = vars.nonzero_user_gains();
            if !ignored.is_empty() {
                ctx.warn(&format!(
                    "{} set but synthesize_gains is true: the user gains are ignored \
                     (set synthesize_gains = false to use them)",
                    ignored.join(", ")
                ));
            }
        }
        ctx.log(
            LogCategory::Events,
            &format!(
                "gains {} in {:.3} ms{}: certified decay rates {:.4} 1/s (controller), \
                 {:.4} 1/s ({}); largest stable communication step {} s",
                match design.source {
                    GainSource::Synthesized => "synthesized",
                    GainSource::User => "from the user, checked",
                },
                design.elapsed.as_secs_f64() * 1e3,
                if self.reused {
                    " (by an earlier instance in this process with the same design \
                     parameters: reused)"
                } else {
                    ""
                },
                design.controller_decay,
                design.observer_decay,
                if vars.coupled_observer_decay > 0.0 {
                    "observer: the loop of law and observer at every corner of the ranges"
                } else {
                    "observer"
                },
                vars.max_certified_step,
            ),
        );
        self.reused = false;
        if let Some(g) = design.gamma {
            let r = vars.ranges();
            let mut msg = format!(
                "robust design over m in [{}, {}] kg, l in [{}, {}] m: certified L2 gain \
                 {g:.6e} rad/(N.m) from the disturbance torque to the angle error \
                 (bounded real lemma)",
                r.m_min, r.m_max, r.l_min, r.l_max
            );
            if let Some(region) = &design.region {
                msg += &format!(
                    "; |u| <= {:.6} N.m of PDC feedback (tau_max = {} N.m less the \
                     feedforward reserve) on the ellipsoid e^T P e <= {:.6e}, which holds \
                     the box of initial errors (|e| <= {} rad, |e'| <= {} rad/s) scaled by \
                     {:.4} (Tanaka and Wang's input-constraint LMIs)",
                    region.u_max,
                    vars.tau_max,
                    region.level,
                    region.initial_errors[0],
                    region.initial_errors[1],
                    region.box_scale
                );
            }
            ctx.log(LogCategory::Events, &msg);
        }
        let mut controller = Controller::new(vars.params()).map_err(invalid)?;
        controller.begin_at(ctx.time());
        self.controller = Some(controller);
        self.calculated = Memo::default();
        self.max_certified_step = vars.max_certified_step;
        self.step_warned = false;
        self.saturation_warned = false;
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Before initialization is over the parameters may still change: compute the
        // calculated parameters (the gains, synthesized once per set of design
        // parameters) and the outputs from a controller built from their current values
        // (observer at its start estimate), which is what the first step will start from.
        let fresh;
        let controller = match (&self.controller, ctx.mode()) {
            (Some(c), Mode::Step | Mode::Terminated) => c,
            _ => {
                vars.check_switches().map_err(invalid)?;
                let design = self.design(vars).map_err(invalid)?;
                vars.use_design(&design);
                fresh = Controller::new(vars.params()).map_err(invalid)?;
                &fresh
            }
        };
        let inputs = vars.inputs();
        let out = controller.outputs(ctx.time(), &inputs);
        vars.tau_robot = out.tau_robot;
        vars.tau_human_hat = out.tau_human_hat;
        vars.theta_d = out.theta_d;
        vars.theta_d_dot = out.theta_d_dot;
        vars.theta_hat = out.theta_hat;
        vars.theta_dot_hat = out.theta_dot_hat;
        vars.assistance_level = out.assistance_level;
        vars.required_torque = out.required_torque;
        let a = controller.assist_state();
        vars.patient_capacity = a.map_or(0.0, |a| a.capacity);
        vars.band_time_fraction = a.map_or(0.0, |a| a.band_fraction());
        vars.cycle_tracking_rms = a.map_or(0.0, |a| a.cycle_tracking_rms);
        vars.cycle_human_share = a.map_or(0.0, |a| a.cycle_human_share);
        // The step that follows a get at this time and these inputs holds these outputs.
        self.calculated =
            Memo((ctx.mode() == Mode::Step).then(|| Calculated::new(ctx.time(), &inputs, out)));
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let calculated = self.calculated.0.take();
        let controller = self
            .controller
            .as_mut()
            .ok_or_else(|| ModelError::error("controller: do_step before initialization"))?;
        if step > self.max_certified_step && !self.step_warned {
            self.step_warned = true;
            let p = controller.params();
            let request = DesignRequest {
                model: p.model,
                bounds: p.bounds,
                controller_decay: vars.controller_decay_rate,
                observer_decay: vars.observer_decay_rate,
            };
            let output = if p.angle_only {
                ObserverOutput::AngleOnly
            } else {
                ObserverOutput::AngleAndVelocity
            };
            let rho = match request.spectral_radius(&p.gains, step, output) {
                Ok(r) => format!("{r:.6}"),
                Err(e) => format!("not computed: {e}"),
            };
            ctx.warn(&format!(
                "t = {}: communication step h = {step} s exceeds max_certified_step = {} s, \
                 the largest step for which the sampled-data loop of the gains in use \
                 (inputs held over the step, every vertex pair) is certified stable; \
                 spectral radius at this h: {rho} (1 or more: unstable) (warned once)",
                ctx.time(),
                self.max_certified_step
            ));
        }
        let inputs = vars.inputs();
        let t = ctx.time();
        let out = match calculated.and_then(|c| c.at(t, &inputs)) {
            Some(out) => out,
            None => controller.outputs(t, &inputs),
        };
        let held = controller.step_from(t, step, &inputs, out).map_err(|e| {
            ModelError::error(format!(
                "t = {}: observer step over h = {step} s: {e} (state unchanged)",
                ctx.time()
            ))
        })?;
        if held.saturated && !self.saturation_warned {
            self.saturation_warned = true;
            ctx.warn(&format!(
                "t = {}: the law asked for tau_robot beyond tau_max = {} N.m; tau_robot \
                 saturated at {} N.m (warned once, at the first saturation)",
                ctx.time(),
                vars.tau_max,
                held.tau_robot
            ));
        }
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
        self.save(out)
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.restore(input)
    }
}
