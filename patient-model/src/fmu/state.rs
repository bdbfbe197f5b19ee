//! The model's part of an FMU state: what `fmi2GetFMUstate` saves and
//! `fmi2SetFMUstate` / `fmi2DeSerializeFMUstate` restore, every value checked.

use super::*;

impl PatientFmu {
    /// Appends the model's internal state (`fmi2GetFMUstate`, serialization).
    pub(super) fn save(&self, out: &mut StateWriter) {
        out.u32(STATE_TAG);
        let Some(p) = &self.patient else {
            out.bool(false);
            return;
        };
        out.bool(true);
        let s = p.state();
        let q = p.params();
        // The parameters the state was made with (a master may change start values
        // between saving and restoring; the state carries its own).
        fmi2_slave::state_record::save(out, q);
        out.f64(s.time);
        out.f64(s.effort);
        out.u64(s.rng.state);
        out.f64s(&s.noise_draw);
        out.f64s(&s.previous_excitation);
        fmi2_slave::state_record::save(out, &s.fatigue);
        out.u32(s.history.samples().count() as u32);
        for sample in s.history.samples() {
            out.f64(sample.time);
            out.f64s(&sample.values);
        }
    }

    /// Reads a state written by [`Self::save`], every value checked.
    pub(super) fn restore(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        if input.u32()? != STATE_TAG {
            return Err(StateError("not a patient FMU state".into()));
        }
        if !input.bool()? {
            self.patient = None;
            return Ok(());
        }
        let params: PatientParams = fmi2_slave::state_record::restore(input)
            .map_err(|e| StateError(format!("patient parameters: {e}")))?;
        let time = input.f64()?;
        let effort = input.f64()?;
        let rng = SplitMix64 {
            state: input.u64()?,
        };
        let noise_draw: [f64; N_MUSCLES] = input.f64_array()?;
        let previous_excitation: [f64; N_MUSCLES] = input.f64_array()?;
        let fatigue: [Compartments; N_MUSCLES] = fmi2_slave::state_record::restore(input)
            .map_err(|e| StateError(format!("patient fatigue: {e}")))?;
        let n = input.u32()? as usize;
        // Each sample takes 8 (1 + N_SENSED) bytes: refuse a count the data cannot hold
        // before allocating for it.
        if n == 0 || n > input.remaining() / (8 * (1 + N_SENSED)) {
            return Err(StateError(format!("patient state: bad history length {n}")));
        }
        let mut samples = Vec::with_capacity(n);
        for _ in 0..n {
            let time = input.f64()?;
            let values: [f64; N_SENSED] = input.f64_array()?;
            samples.push(Sample { time, values });
        }
        let f = &STATE_FIELDS;
        f.time.check(time, None)?;
        f.effort.check(effort, None)?;
        for (i, &v) in previous_excitation.iter().enumerate() {
            f.excitation.check(v, Some(i))?;
        }
        for (i, c) in fatigue.iter().enumerate() {
            for v in [c.active, c.fatigued, c.resting] {
                f.compartment.check(v, Some(i))?;
            }
        }
        if let Some(i) = noise_draw.iter().position(|v| !v.is_finite()) {
            return Err(StateError(format!(
                "noise draw[{i}] = {:?} is not finite",
                noise_draw[i]
            )));
        }
        for s in &samples {
            f.time.check(s.time, None)?;
            for (i, &v) in s.values.iter().enumerate() {
                f.sensed.check(v, Some(i))?;
            }
        }
        let span = params.feedback_delay.max(params.reflex_delay);
        let history = History::from_samples(samples, span)
            .ok_or_else(|| StateError("patient state: history times do not increase".into()))?;
        let state = PatientState {
            time,
            history,
            fatigue,
            effort,
            rng,
            noise_draw,
            previous_excitation,
        };
        let muscles = self.muscles().map_err(|e| StateError(e.message))?;
        self.patient = Some(
            Patient::restore(params, muscles, state)
                .map_err(|e| StateError(format!("patient state: {e}")))?,
        );
        Ok(())
    }
}

/// Tag written before a saved patient, so that a record of another FMU is refused.
const STATE_TAG: u32 = 0x5041_5431; // "PAT1"

/// The values of a restored state that have a physical range, checked with their name
/// before the state is used (a state with a right checksum may still be corrupt).
pub const STATE_FIELDS: StateFields = StateFields {
    effort: Field::new("effort", 0.0, 1.0),
    compartment: Field::new("fatigue compartment", 0.0, 1.0),
    excitation: Field::new("previous excitation", 0.0, 1.0),
    time: Field::new("time", -1e12, 1e12),
    sensed: Field::new("sensed history value", -1e6, 1e6),
};

/// The ranges of [`STATE_FIELDS`].
pub struct StateFields {
    /// Voluntary effort level.
    pub effort: Field,
    /// Each of the active, fatigued and resting fractions of a muscle's motor units.
    pub compartment: Field,
    /// The excitations sent before the current ones.
    pub excitation: Field,
    /// Times (of the outputs and of the history samples).
    pub time: Field,
    /// Sensed angles, velocities, fibre lengths and velocities in the delay history.
    pub sensed: Field,
}
