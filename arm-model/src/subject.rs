//! A subject other than arm26's: muscles weakened (atrophy) and a load held in the
//! hand, so that populations of patients can be drawn from one model.
//!
//! - `strength.<m>` scales muscle m's maximal isometric force F_iso (1: arm26's);
//! - `hand_load_mass` (kg) is a point mass at the forearm's end, the `r_radius_styloid`
//!   marker of arm26's file ([`HAND_POINT`]): it adds m_h to the forearm's mass, moves its
//!   centre of mass, and adds s^2 m_h |a x (p - o)|^2 to its inertia about the elbow axis
//!   (a the axis, o its point, p the load, all in the forearm's frame).
//!
//! With every strength 1 and no load, the model is arm26's unchanged (not recomputed:
//! the same numbers bit for bit).

use crate::error::ArmError;
use arm26::geom::Vec3;
use arm26::{Arm26Model, N_MUSCLES};

/// Where the hand load sits, in the forearm body `r_ulna_radius_hand` (m): the location
/// of the marker `r_radius_styloid` in `reference/arm26.osim`.
pub const HAND_POINT: [f64; 3] = [-0.0011, -0.23559, 0.0943];

/// The subject's parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Subject {
    /// Scale of each muscle's maximal isometric force, arm26 file order.
    pub strength: [f64; N_MUSCLES],
    /// Point mass in the hand (kg).
    pub hand_load_mass: f64,
}

impl Default for Subject {
    /// arm26 as it is.
    fn default() -> Self {
        Subject {
            strength: [1.0; N_MUSCLES],
            hand_load_mass: 0.0,
        }
    }
}

impl Subject {
    /// Whether this is arm26 unchanged.
    pub fn is_arm26(&self) -> bool {
        *self == Subject::default()
    }

    /// Checks the values, naming the first bad one (`names` are the muscles').
    pub fn validate(&self, names: &[&str; N_MUSCLES]) -> Result<(), ArmError> {
        if let Some((s, m)) = self
            .strength
            .iter()
            .zip(names)
            .find(|(s, _)| !(**s > 0.0 && s.is_finite()))
        {
            return Err(ArmError::Parameter(format!(
                "strength.{m} = {s} must be positive and finite"
            )));
        }
        if !(self.hand_load_mass >= 0.0 && self.hand_load_mass.is_finite()) {
            return Err(ArmError::Parameter(format!(
                "hand_load_mass = {} must be >= 0 and finite",
                self.hand_load_mass
            )));
        }
        Ok(())
    }

    /// arm26 changed to this subject.
    pub fn apply(&self, base: &Arm26Model) -> Arm26Model {
        let mut m = base.clone();
        for (mu, s) in m.muscles.iter_mut().zip(self.strength) {
            mu.p.max_isometric_force *= s;
        }
        if self.hand_load_mass > 0.0 {
            let f = &mut m.forearm;
            let mh = self.hand_load_mass;
            let p_b = Vec3::new(HAND_POINT[0], HAND_POINT[1], HAND_POINT[2]);
            // The elbow axis through o in the body frame (X_C,B maps body to child frame).
            let x_bc = f.x_cb.inverse();
            let o_b = x_bc.t;
            let a_b = x_bc.r * f.axis_p;
            let d = p_b - o_b;
            f.inertia_axis += f.slope * f.slope * mh * a_b.cross(&d).norm_squared();
            f.com_rel_b = (f.com_rel_b * f.mass + d * mh) / (f.mass + mh);
            f.mass += mh;
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hand_load_adds_its_gravity_torque_and_inertia() {
        let base = Arm26Model::default();
        let load = Subject {
            hand_load_mass: 1.0,
            ..Subject::default()
        }
        .apply(&base);
        let th = std::f64::consts::FRAC_PI_2;
        let g0 = base.forearm.gravity_torque(&base.forearm.transform(th));
        let g1 = load.forearm.gravity_torque(&load.forearm.transform(th));
        // Horizontal forearm: 1 kg at about 0.24 m from the elbow adds about 2.3 N m.
        let extra = g0 - g1;
        assert!((2.0..2.6).contains(&extra), "{extra}");
        let di = load.forearm.inertia_axis - base.forearm.inertia_axis;
        assert!((0.05..0.07).contains(&di), "{di}");
    }

    #[test]
    fn strength_scales_the_force_and_defaults_change_nothing() {
        let base = Arm26Model::default();
        let same = Subject::default().apply(&base);
        for (a, b) in base.muscles.iter().zip(&same.muscles) {
            assert_eq!(a.p, b.p);
        }
        let weak = Subject {
            strength: [0.5; N_MUSCLES],
            ..Subject::default()
        };
        let w = weak.apply(&base);
        assert_eq!(
            w.muscles[3].p.max_isometric_force,
            0.5 * base.muscles[3].p.max_isometric_force
        );
        assert!(weak.validate(&base.muscle_names()).is_ok());
        let bad = Subject {
            strength: [1.0, 1.0, 0.0, 1.0, 1.0, 1.0],
            ..Subject::default()
        };
        let e = bad.validate(&base.muscle_names()).unwrap_err();
        assert!(
            matches!(&e, ArmError::Parameter(m) if m.contains("strength.TRImed")),
            "{e}"
        );
    }
}
