//! What the controller reads of the elbow: an incremental encoder of given resolution,
//! optional white noise, and the velocity a system without a tachometer has, a filtered
//! difference of the measured angle.
//!
//! At each communication point `t_k` (the arm's outputs are sampled there):
//!
//! ```text
//! q       = 2 pi / encoder_counts                            (one count, rad)
//! theta_q = q round(theta / q)                               (encoder_counts > 0; theta itself if 0)
//! theta_m = theta_q + angle_noise xi_k,   xi_k ~ N(0, 1)     (theta_measured)
//! v_k     = (theta_m,k - theta_m,k-1) / (t_k - t_k-1)        (the difference of two readings)
//! w_k     = w_k-1 + (t_k - t_k-1) / (T + t_k - t_k-1) (v_k - w_k-1)   (theta_dot_measured)
//! ```
//!
//! `round` reads the count whose centre is nearest: an encoder zeroed half a count off
//! its first edge (a plain `floor` would add a bias of half a count). The filter is the
//! backward-Euler discretisation of `T w' = v - w`, a first-order low-pass of time
//! constant `T` (`velocity_filter`, s; 0 takes the raw difference): stable for every
//! step, with unit gain at rest. A 4096-count encoder read every 1 ms resolves
//! 1.5e-3 rad, so the raw difference jumps by 1.5 rad/s between readings; the filter
//! trades that for a lag of about `T`. The default `T` = 5 ms gave the least error of
//! the torque estimate on scenarios/robust.toml's centre patient with that encoder
//! (velocity error 0.077 rad/s RMS; 2 ms and 10 ms gave more, see the header of that
//! file's encoder runs); at 20 ms the lag destabilises the paper's loop (decay rate
//! 30 1/s), which its continuous-time design does not account for.
//!
//! The noise comes from SplitMix64 seeded by `seed` (the `noise` crate): a seed gives
//! the same run bit for bit. With the ideal sensor (`encoder_counts = 0`,
//! `angle_noise = 0`) both outputs are the true `theta` and `theta_dot`, exactly: the
//! default, so that connecting the measured outputs changes nothing until a sensor is
//! asked for. At the start the velocity filter holds the true start velocity (the
//! state a master initialises, as the controller's observer starts from it).

use crate::error::ArmError;
use noise::SplitMix64;

/// The sensor's parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorParams {
    /// Counts per revolution of the encoder (0: no quantisation).
    pub encoder_counts: i32,
    /// Standard deviation of the white noise added to each reading (rad).
    pub angle_noise: f64,
    /// Time constant of the velocity filter (s; 0: the raw difference).
    pub velocity_filter: f64,
    /// Seed of the noise generator.
    pub seed: i32,
}

impl Default for SensorParams {
    /// The ideal sensor.
    fn default() -> Self {
        SensorParams {
            encoder_counts: 0,
            angle_noise: 0.0,
            velocity_filter: 0.005,
            seed: 1,
        }
    }
}

impl SensorParams {
    /// Whether the measured outputs are the true ones.
    pub fn is_ideal(&self) -> bool {
        self.encoder_counts == 0 && self.angle_noise == 0.0
    }

    /// The parameters checked: a message naming the first one out of range.
    pub fn validate(&self) -> Result<(), ArmError> {
        if self.encoder_counts < 0 {
            return Err(ArmError::Parameter(format!(
                "encoder_counts must be >= 0 (0: an ideal angle), got {}",
                self.encoder_counts
            )));
        }
        for (name, v) in [
            ("angle_noise", self.angle_noise),
            ("velocity_filter", self.velocity_filter),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ArmError::Parameter(format!(
                    "{name} must be finite and >= 0, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// One encoder count (rad), or 0 without quantisation.
    pub fn resolution(&self) -> f64 {
        if self.encoder_counts == 0 {
            0.0
        } else {
            std::f64::consts::TAU / f64::from(self.encoder_counts)
        }
    }
}

/// The sensor between two communication points: what it read last and its generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    params: SensorParams,
    rng: SplitMix64,
    /// Time of the last reading.
    time: f64,
    /// The last reading: (theta_measured, theta_dot_measured).
    reading: [f64; 2],
}

impl Sensor {
    /// The sensor at the start time `t0`, reading the start state.
    pub fn new(
        params: SensorParams,
        t0: f64,
        theta: f64,
        theta_dot: f64,
    ) -> Result<Self, ArmError> {
        params.validate()?;
        // Every i32 is a seed: its two's-complement bits.
        let mut rng = SplitMix64::new(params.seed as u32 as u64);
        let angle = Self::read_angle(&params, &mut rng, theta);
        Ok(Sensor {
            params,
            rng,
            time: t0,
            reading: [angle, theta_dot],
        })
    }

    fn read_angle(params: &SensorParams, rng: &mut SplitMix64, theta: f64) -> f64 {
        let q = params.resolution();
        let quantised = if q > 0.0 {
            q * (theta / q).round()
        } else {
            theta
        };
        if params.angle_noise > 0.0 {
            quantised + params.angle_noise * rng.normal()
        } else {
            quantised
        }
    }

    /// Reads the true state at `t` (after the last reading's time): the new
    /// (theta_measured, theta_dot_measured).
    pub fn read(&mut self, t: f64, theta: f64, theta_dot: f64) -> [f64; 2] {
        if self.params.is_ideal() {
            self.time = t;
            self.reading = [theta, theta_dot];
            return self.reading;
        }
        let angle = Self::read_angle(&self.params, &mut self.rng, theta);
        let h = t - self.time;
        let [last_angle, last_velocity] = self.reading;
        let velocity = if h > 0.0 {
            let raw = (angle - last_angle) / h;
            last_velocity + h / (self.params.velocity_filter + h) * (raw - last_velocity)
        } else {
            last_velocity
        };
        self.time = t;
        self.reading = [angle, velocity];
        self.reading
    }

    /// The last reading: (theta_measured, theta_dot_measured).
    pub fn reading(&self) -> [f64; 2] {
        self.reading
    }

    /// The parameters.
    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    /// What evolves, for the FMU state: the generator's state, the time and the last
    /// reading.
    pub fn save(&self) -> (u64, [f64; 3]) {
        (
            self.rng.state,
            [self.time, self.reading[0], self.reading[1]],
        )
    }

    /// The sensor of `params` continued from [`Sensor::save`]'s values.
    pub fn restore(
        params: SensorParams,
        rng_state: u64,
        values: [f64; 3],
    ) -> Result<Self, ArmError> {
        params.validate()?;
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(ArmError::State(format!(
                "sensor state: a value is not finite ({v})"
            )));
        }
        Ok(Sensor {
            params,
            rng: SplitMix64 { state: rng_state },
            time: values[0],
            reading: [values[1], values[2]],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encoder(counts: i32, noise: f64, filter: f64) -> SensorParams {
        SensorParams {
            encoder_counts: counts,
            angle_noise: noise,
            velocity_filter: filter,
            seed: 3,
        }
    }

    #[test]
    fn the_ideal_sensor_reads_the_truth_exactly() {
        let mut s = Sensor::new(SensorParams::default(), 0.0, 0.3, 0.1).unwrap();
        assert_eq!(s.reading(), [0.3, 0.1]);
        assert_eq!(s.read(1e-3, 0.31, -2.0), [0.31, -2.0]);
    }

    #[test]
    fn the_encoder_reads_whole_counts_within_half_a_count() {
        let p = encoder(4096, 0.0, 0.0);
        let q = p.resolution();
        let mut s = Sensor::new(p, 0.0, 0.0, 0.0).unwrap();
        for k in 1..2000 {
            let theta = 0.001234 * k as f64;
            let [m, _] = s.read(k as f64 * 1e-3, theta, 1.234);
            let counts = m / q;
            assert!((counts - counts.round()).abs() < 1e-9, "{counts}");
            assert!((m - theta).abs() <= q / 2.0 * (1.0 + 1e-12), "{m} {theta}");
        }
    }

    #[test]
    fn the_filtered_difference_follows_a_constant_velocity() {
        // 1.234 rad/s through a 4096-count encoder at 1 ms, T = 10 ms: after ten time
        // constants the estimate is within a count per T of the truth.
        let p = encoder(4096, 0.0, 0.01);
        let mut s = Sensor::new(p, 0.0, 0.0, 0.0).unwrap();
        let mut v = 0.0;
        for k in 1..=200 {
            let t = k as f64 * 1e-3;
            v = s.read(t, 1.234 * t, 1.234)[1];
        }
        assert!((v - 1.234).abs() < p.resolution() / 0.01, "{v}");
    }

    #[test]
    fn noise_has_its_standard_deviation_and_a_seed_repeats_it() {
        let p = encoder(0, 1e-3, 0.01);
        let run = |seed| {
            let mut s = Sensor::new(SensorParams { seed, ..p }, 0.0, 0.5, 0.0).unwrap();
            (1..=5000)
                .map(|k| s.read(k as f64 * 1e-3, 0.5, 0.0)[0] - 0.5)
                .collect::<Vec<_>>()
        };
        let a = run(3);
        assert_eq!(a, run(3));
        assert_ne!(a, run(4));
        let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
        assert!((rms / 1e-3 - 1.0).abs() < 0.05, "{rms}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = Sensor::new(encoder(-1, 0.0, 0.0), 0.0, 0.0, 0.0).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.contains("encoder_counts")),
            "{e}"
        );
        let e = Sensor::new(encoder(0, f64::NAN, 0.0), 0.0, 0.0, 0.0).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.contains("angle_noise")),
            "{e}"
        );
        let e = Sensor::new(encoder(0, 0.0, -1.0), 0.0, 0.0, 0.0).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.contains("velocity_filter")),
            "{e}"
        );
    }

    #[test]
    fn a_restored_sensor_continues_bit_for_bit() {
        let p = encoder(1024, 2e-4, 0.005);
        let mut a = Sensor::new(p, 0.0, 0.2, 0.0).unwrap();
        for k in 1..50 {
            a.read(k as f64 * 1e-3, 0.2 + 0.01 * k as f64, 10.0);
        }
        let (rng, v) = a.save();
        let mut b = Sensor::restore(p, rng, v).unwrap();
        for k in 50..100 {
            let t = k as f64 * 1e-3;
            let th = 0.2 + 0.01 * k as f64;
            assert_eq!(a.read(t, th, 10.0), b.read(t, th, 10.0));
        }
    }
}
