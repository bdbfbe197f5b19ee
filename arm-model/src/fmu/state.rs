//! The model's part of an FMU state: what `fmi2GetFMUstate` saves and
//! `fmi2SetFMUstate` / `fmi2DeSerializeFMUstate` restore, every value checked.

use super::*;

impl ArmFmu {
    /// Appends the model's internal state (`fmi2GetFMUstate`, serialization).
    pub(super) fn save(&self, out: &mut StateWriter) {
        out.bool(self.out_of_range);
        match &self.plant {
            None => out.i32(0),
            Some(Plant::PointMass(p)) => {
                out.i32(MODEL_POINT_MASS);
                fmi2_slave::state_record::save(out, p.params());
                out.f64s(&p.state());
            }
            Some(Plant::Muscles(p)) => {
                out.i32(MODEL_ARM26);
                out.f64s(&p.save());
                // The subject the plant was built for (strength.<m>, hand_load_mass).
                fmi2_slave::state_record::save(out, &self.plant_subject);
                // Its path_geometry, as its model says.
                out.i32(if p.model().path_table().is_some() {
                    PATHS_TABLE
                } else {
                    PATHS_EXACT
                });
            }
        }
        // The sensor (present whenever the plant is), with the parameters it was made
        // with.
        if let Some(s) = &self.sensor {
            fmi2_slave::state_record::save(out, s.params());
            let (rng, values) = s.save();
            out.u64(rng);
            out.f64s(&values);
        }
    }

    /// Reads a state written by [`Self::save`], every value checked.
    pub(super) fn restore(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        let out_of_range = input.bool()?;
        self.plant = match input.i32()? {
            0 => None,
            MODEL_POINT_MASS => {
                let params: PointMassParams = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm parameters: {e}")))?;
                let mut plant = PointMassArm::new(params)
                    .map_err(|e| StateError(format!("arm parameters: {e}")))?;
                let x = input.f64_array::<2>()?;
                // theta and theta_dot: the bounds of the arm26 record.
                for ((field, _), &v) in muscle_plant::SAVED_FIELDS[1..3].iter().zip(&x) {
                    field.check(v, None)?;
                }
                plant.set_state(x);
                Some(Plant::PointMass(plant))
            }
            MODEL_ARM26 => {
                let v = input.f64_array::<SAVED_LEN>()?;
                let subject: Subject = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm subject: {e}")))?;
                let paths = input.i32()?;
                let model = self
                    .model_for(&subject, paths)
                    .map_err(|e| StateError(e.message))?;
                self.plant_subject = subject;
                Some(Plant::Muscles(
                    MusclePlant::restore(model, &v).map_err(|e| StateError(e.to_string()))?,
                ))
            }
            other => return Err(StateError(format!("arm state: unknown plant tag {other}"))),
        };
        self.sensor = match self.plant {
            None => None,
            Some(_) => {
                let params: SensorParams = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm sensor: {e}")))?;
                let rng = input.u64()?;
                let values = input.f64_array::<3>()?;
                for (field, &v) in SENSOR_FIELDS.iter().zip(&values) {
                    field.check(v, None)?;
                }
                Some(Sensor::restore(params, rng, values).map_err(|e| StateError(e.to_string()))?)
            }
        };
        self.out_of_range = out_of_range;
        Ok(())
    }
}

/// The bounds of a restored sensor's time and last reading (those of the plant state's
/// time, theta and theta_dot).
const SENSOR_FIELDS: [Field; 3] = [
    Field::new("sensor reading time", f64::MIN, f64::MAX),
    Field::new("theta_measured", -1e3, 1e3),
    Field::new("theta_dot_measured", -1e4, 1e4),
];
