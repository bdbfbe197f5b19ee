//! The stretch reflex: Feldman's lambda model (Feldman 1986, J Mot Behav 18:17; Levin
//! and Feldman 1994, Brain Res 657:23 for spasticity), per muscle, on the fibre length
//! and velocity the spindles sense after the spinal delay.
//!
//! With p the muscle's stretch as a fraction of its fibre-length range over the
//! elbow's anatomical range (0 at its shortest, 1 at its longest) and p' its rate, the
//! reflex excitation is
//!
//! ```text
//! u_r = k [p + mu p' - rho]^+          (lambda* = rho - mu p': the dynamic threshold)
//! rho = rho_h + s (rho_s - rho_h),     k = k_h + s (k_s - k_h),   s = spasticity in [0, 1]
//! ```
//!
//! In healthy subjects the tonic stretch reflex threshold lies beyond the biomechanical
//! range (Levin and Feldman 1994): rho_h > 1 with a margin for the velocity term, so the
//! reflex never fires in the anatomical range even at 4 rad/s. Spasticity moves it
//! inside the range (rho_s < 1) and raises the gain, so the faster the stretch the
//! earlier the threshold is crossed and the larger the resistance: the velocity
//! dependence that defines spasticity (Lance 1980).

/// Reflex parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReflexParams {
    /// Threshold rho_h of a healthy subject (fraction of the fibre-length range).
    pub threshold_healthy: f64,
    /// Threshold rho_s at full spasticity.
    pub threshold_spastic: f64,
    /// Gain k_h of a healthy subject (excitation per unit of range).
    pub gain_healthy: f64,
    /// Gain k_s at full spasticity.
    pub gain_spastic: f64,
    /// Velocity sensitivity mu of the threshold (s).
    pub velocity_gain: f64,
    /// Spasticity s in [0, 1].
    pub spasticity: f64,
}

impl ReflexParams {
    /// The threshold rho at this spasticity.
    pub fn threshold(&self) -> f64 {
        self.threshold_healthy + self.spasticity * (self.threshold_spastic - self.threshold_healthy)
    }

    /// The gain k at this spasticity.
    pub fn gain(&self) -> f64 {
        self.gain_healthy + self.spasticity * (self.gain_spastic - self.gain_healthy)
    }

    /// The reflex excitation in [0, 1] at stretch `p` and stretch rate `p_dot` (1/s).
    pub fn excitation(&self, p: f64, p_dot: f64) -> f64 {
        (self.gain() * (p + self.velocity_gain * p_dot - self.threshold()).max(0.0)).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(spasticity: f64) -> ReflexParams {
        ReflexParams {
            threshold_healthy: 1.5,
            threshold_spastic: 0.4,
            gain_healthy: 1.0,
            gain_spastic: 3.0,
            velocity_gain: 0.1,
            spasticity,
        }
    }

    #[test]
    fn healthy_never_fires_in_range_and_spastic_grows_with_velocity() {
        let healthy = params(0.0);
        for p in [0.0, 0.5, 1.0] {
            assert_eq!(healthy.excitation(p, 4.0 / 2.27), 0.0);
        }
        let spastic = params(1.0);
        let slow = spastic.excitation(0.5, 0.5 / 2.27);
        let fast = spastic.excitation(0.5, 4.0 / 2.27);
        assert!(fast > slow && slow > 0.0, "{slow} {fast}");
        assert_eq!(
            spastic.excitation(0.0, -5.0),
            0.0,
            "shortening does not fire"
        );
    }
}
