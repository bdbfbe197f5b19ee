//! The model's part of an FMU state: what `fmi2GetFMUstate` saves and
//! `fmi2SetFMUstate` / `fmi2DeSerializeFMUstate` restore, every value checked.

use super::*;

impl ControllerFmu {
    /// Appends the model's internal state (`fmi2GetFMUstate`, serialization).
    pub(super) fn save(&self, out: &mut StateWriter) {
        out.bool(self.premise_warned);
        out.bool(self.step_warned);
        out.bool(self.saturation_warned);
        out.f64(self.max_certified_step);
        match &self.controller {
            None => out.bool(false),
            Some(c) => {
                out.bool(true);
                // The parameters the controller was built with (the variables may be
                // restored separately, but the controller must not depend on that).
                fmi2_slave::state_record::save(out, c.params());
                out.f64s(&c.observer_state());
                if let Some(a) = c.assist_state() {
                    a.save(out);
                }
            }
        }
    }

    /// Reads a state written by [`Self::save`], every value checked.
    pub(super) fn restore(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.premise_warned = input.bool()?;
        self.step_warned = input.bool()?;
        self.saturation_warned = input.bool()?;
        self.max_certified_step = MAX_CERTIFIED_STEP_FIELD.check(input.f64()?, None)?;
        self.calculated = Memo::default();
        self.controller = if input.bool()? {
            let params: ControllerParams = fmi2_slave::state_record::restore(input)
                .map_err(|e| StateError(format!("controller parameters: {e}")))?;
            let mut c = Controller::new(params)
                .map_err(|e| StateError(format!("controller parameters: {e}")))?;
            let x = input.f64_array::<5>()?;
            for (field, &v) in OBSERVER_FIELDS.iter().zip(&x) {
                field.check(v, None)?;
            }
            c.set_observer_state(x);
            if c.params().assist.is_some() {
                c.set_assist_state(AssistState::restore(input)?);
            }
            Some(c)
        } else {
            None
        };
        Ok(())
    }
}

/// The saved `max_certified_step` (0 when nothing is certified).
const MAX_CERTIFIED_STEP_FIELD: Field = Field::new("max_certified_step", 0.0, f64::INFINITY);

/// The saved observer estimate `(th, th', tau_h, tau_h', tau_h'')`, in record order, with
/// generous physical bounds (an elbow angle within 1000 rad as the reference check of
/// `law` uses, 1e4 rad/s, 1e6 N.m and its derivatives 1e9 N.m/s, 1e12 N.m/s^2): a
/// restored estimate outside is corrupt, and refused naming the entry.
pub const OBSERVER_FIELDS: [Field; 5] = [
    Field::new("observer theta_hat", -1e3, 1e3),
    Field::new("observer theta_dot_hat", -1e4, 1e4),
    Field::new("observer tau_human_hat", -1e6, 1e6),
    Field::new("observer tau_human_hat'", -1e9, 1e9),
    Field::new("observer tau_human_hat''", -1e12, 1e12),
];
