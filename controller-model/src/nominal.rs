//! The controller's belief about the elbow: eq. (23) of the paper,
//! `tau_r = m l^2 th'' + m g l sin(th) - tau_h`.

use crate::error::ControllerError;

/// Nominal point-mass model of the forearm that the controller and observer are built on.
///
/// The true plant differs from it (arm26's forearm is not a point mass at 0.21 m); that
/// mismatch is part of the experiment, so these are parameters, not constants.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NominalModel {
    /// Mass of the forearm `m`, kg.
    pub mass: f64,
    /// Distance `l` from the elbow to the point mass, m.
    pub length: f64,
    /// Gravitational acceleration `g`, m/s2.
    pub gravity: f64,
}

impl NominalModel {
    /// Inertia about the elbow, `m l^2` (kg.m2).
    pub fn inertia(&self) -> f64 {
        self.mass * self.length * self.length
    }

    /// Peak gravity torque, `m g l` (N.m).
    pub fn gravity_torque(&self) -> f64 {
        self.mass * self.gravity * self.length
    }

    /// `g / l`, the stiffness of the linearised pendulum per unit inertia (1/s2).
    pub fn gravity_over_length(&self) -> f64 {
        self.gravity / self.length
    }

    /// Checks that the model is physical: finite, `m > 0`, `l > 0`, `g >= 0`.
    pub fn validate(&self) -> Result<(), ControllerError> {
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(ControllerError::Parameter(format!(
                "m must be finite and > 0 kg, got {}",
                self.mass
            )));
        }
        if !(self.length.is_finite() && self.length > 0.0) {
            return Err(ControllerError::Parameter(format!(
                "l must be finite and > 0 m, got {}",
                self.length
            )));
        }
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "g must be finite and >= 0 m/s2, got {}",
                self.gravity
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_quantities() {
        let m = NominalModel {
            mass: 2.0,
            length: 0.5,
            gravity: 10.0,
        };
        assert_eq!(m.inertia(), 0.5);
        assert_eq!(m.gravity_torque(), 10.0);
        assert_eq!(m.gravity_over_length(), 20.0);
        assert!(m.validate().is_ok());
    }

    #[test]
    fn rejects_unphysical_values() {
        let good = NominalModel {
            mass: 1.0,
            length: 1.0,
            gravity: 9.81,
        };
        for bad in [
            NominalModel { mass: 0.0, ..good },
            NominalModel {
                length: -1.0,
                ..good
            },
            NominalModel {
                gravity: f64::NAN,
                ..good
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?} accepted");
        }
    }
}
