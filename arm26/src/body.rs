//! Kinematics and dynamics of the forearm about the elbow, with every other joint
//! held at its coordinate's `default_value` (the shoulder at 0, as in the paper's
//! scenario where the upper arm does not move).
//!
//! With the humerus fixed, the forearm B turns about the fixed unit axis `a`
//! (the elbow's `rotation1` axis, in ground: a_G) through the fixed point O (the
//! elbow's parent offset frame origin):
//!
//! X_GB(theta) = X_G,P * [R(a, s theta + c), 0] * X_B,C^-1
//!
//! where P and C are the joint's parent and child offset frames and s, c the slope
//! and intercept of its `LinearFunction`. The equation of motion is
//!
//! I_a theta'' = tau_robot + tau_muscles + tau_g(theta),
//! I_a = s^2 (a_B' I_cm a_B + m |a_B x (c_B - o_B)|^2),
//! tau_g = s a_G . ((R_GB (c_B - o_B)) x m g),
//!
//! with c_B the centre of mass and o_B the axis point in the body frame, I_cm the
//! inertia about the centre of mass and g gravity. There is no Coriolis term (one
//! rotation about a fixed axis). The elbow is not clamped: OpenSim's forward dynamics
//! does not enforce a coordinate's `range` either (arm26 has `clamped = false`), so
//! theta may leave 0..2.269 rad; [`Forearm::in_range`] tells when it does.

use crate::error::Error;
use crate::geom::{rot_axis, rot_body_xyz, Mat3, Transform, Vec3};
use crate::osim::{AxisFunction, FrameData, JointKind, OsimModel};

/// The elbow's kinematics and the forearm's mass properties.
#[derive(Debug, Clone)]
pub struct Forearm {
    /// Name of the driven coordinate (`r_elbow_flex`).
    pub coordinate: String,
    /// Name of the moving body (`r_ulna_radius_hand`).
    pub body: String,
    /// The coordinate's nominal `range` from the file (rad).
    pub range: [f64; 2],
    /// The coordinate's `default_value` (rad).
    pub default_value: f64,
    /// Unit rotation axis in ground.
    pub axis_g: Vec3,
    /// Slope s of the axis function (angle = s theta + c).
    pub slope: f64,
    /// Intercept c of the axis function.
    pub intercept: f64,
    /// Parent offset frame in ground.
    pub x_gp: Transform,
    /// Body in the child offset frame: X_C,B = X_B,C^-1.
    pub x_cb: Transform,
    /// Unit axis in the parent offset frame (= in the child offset frame).
    pub axis_p: Vec3,
    /// Mass (kg).
    pub mass: f64,
    /// Effective inertia about the axis I_a (kg m^2), including s^2.
    pub inertia_axis: f64,
    /// c_B - o_B: centre of mass relative to the axis point, body frame (m).
    pub com_rel_b: Vec3,
    /// Gravity in ground (m/s^2).
    pub gravity: Vec3,
}

fn frame_transform(f: &FrameData) -> Transform {
    Transform {
        r: rot_body_xyz(&f.orientation),
        t: f.translation,
    }
}

/// The transform X_PC of a held joint at coordinate values `q` (by name), for the
/// function-based spatial transform of a `CustomJoint`. Rotations are composed
/// body-fixed in file order; translations are along their axes in the parent frame.
fn held_joint_transform(
    kind: &JointKind,
    q: &dyn Fn(&str) -> f64,
    jname: &str,
) -> Result<Transform, Error> {
    match kind {
        JointKind::Weld => Ok(Transform::identity()),
        JointKind::Custom(axes) => {
            let val = |i: usize| -> f64 {
                let ax = &axes[i];
                let qv = ax.coordinate.as_deref().map(q).unwrap_or(0.0);
                ax.function.eval(qv)
            };
            let nonzero_rot = (0..3).filter(|&i| val(i) != 0.0).count();
            if nonzero_rot > 1 {
                return Err(Error::Unsupported(format!(
                    "joint `{jname}` held with more than one non-zero rotation"
                )));
            }
            let mut r = Mat3::identity();
            for (i, ax) in axes.iter().enumerate().take(3) {
                r *= rot_axis(&ax.axis.normalize(), val(i));
            }
            let mut t = Vec3::zeros();
            for (i, ax) in axes.iter().enumerate().skip(3) {
                t += ax.axis.normalize() * val(i);
            }
            Ok(Transform { r, t })
        }
    }
}

/// Body transforms in ground with every joint held, plus the elbow's description.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// X_G,B of each fixed body (ground included as identity), by name.
    pub fixed: Vec<(String, Transform)>,
    /// The moving forearm.
    pub forearm: Forearm,
}

impl Kinematics {
    /// Builds the kinematics for `coordinate` (the elbow) from the model; all other
    /// coordinates are held at their `default_value`.
    pub fn new(model: &OsimModel, coordinate: &str) -> Result<Self, Error> {
        let defaults = |name: &str| -> f64 {
            model
                .joints
                .iter()
                .flat_map(|j| j.coordinates.iter())
                .find(|c| c.name == name)
                .map(|c| c.default_value)
                .unwrap_or(0.0)
        };
        let elbow = model
            .joints
            .iter()
            .find(|j| j.coordinates.iter().any(|c| c.name == coordinate))
            .ok_or_else(|| Error::Model(format!("no joint has coordinate `{coordinate}`")))?;
        let coord = elbow
            .coordinates
            .iter()
            .find(|c| c.name == coordinate)
            .unwrap();
        let axes = match &elbow.kind {
            JointKind::Custom(a) => a,
            JointKind::Weld => {
                return Err(Error::Model(format!("joint `{}` is a weld", elbow.name)))
            }
        };
        // The coordinate must drive exactly rotation1 through a linear function, the
        // other five axes being zero constants.
        let mut slope = 0.0;
        let mut intercept = 0.0;
        for (i, ax) in axes.iter().enumerate() {
            match (&ax.coordinate, &ax.function, i) {
                (
                    Some(c),
                    AxisFunction::Linear {
                        slope: s,
                        intercept: b,
                    },
                    0,
                ) if c == coordinate => {
                    slope = *s;
                    intercept = *b;
                }
                (None, AxisFunction::Constant(v), _) if *v == 0.0 => {}
                (Some(c), AxisFunction::Constant(v), _) if c != coordinate && *v == 0.0 => {}
                _ => {
                    return Err(Error::Unsupported(format!(
                        "joint `{}`: only a single rotation1 driven linearly by `{coordinate}`",
                        elbow.name
                    )))
                }
            }
        }
        if slope == 0.0 {
            return Err(Error::Model(format!("joint `{}`: zero slope", elbow.name)));
        }
        // Walk the tree from ground, holding every joint but the elbow.
        let mut fixed: Vec<(String, Transform)> =
            vec![("ground".to_string(), Transform::identity())];
        let mut progressed = true;
        while progressed {
            progressed = false;
            for j in &model.joints {
                if j.name == elbow.name || fixed.iter().any(|(n, _)| *n == j.child.body) {
                    continue;
                }
                if let Some((_, x_gparent)) = fixed.iter().find(|(n, _)| *n == j.parent.body) {
                    let x_pj = held_joint_transform(&j.kind, &defaults, &j.name)?;
                    let x_gb = x_gparent
                        .compose(&frame_transform(&j.parent))
                        .compose(&x_pj)
                        .compose(&frame_transform(&j.child).inverse());
                    fixed.push((j.child.body.clone(), x_gb));
                    progressed = true;
                }
            }
        }
        let (_, x_gparent) = fixed
            .iter()
            .find(|(n, _)| *n == elbow.parent.body)
            .ok_or_else(|| {
                Error::Model(format!(
                    "elbow parent body `{}` not connected to ground",
                    elbow.parent.body
                ))
            })?;
        if model
            .joints
            .iter()
            .any(|j| j.parent.body == elbow.child.body)
        {
            return Err(Error::Unsupported(format!(
                "bodies attached below `{}` (only one moving body)",
                elbow.child.body
            )));
        }
        let body = model
            .bodies
            .iter()
            .find(|b| b.name == elbow.child.body)
            .ok_or_else(|| Error::Model(format!("no body `{}`", elbow.child.body)))?;
        let x_gp = x_gparent.compose(&frame_transform(&elbow.parent));
        let x_bc = frame_transform(&elbow.child);
        let x_cb = x_bc.inverse();
        let axis_p = axes[0].axis.normalize();
        let axis_g = x_gp.r * axis_p;
        let axis_b = x_bc.r * axis_p;
        let com_rel_b = body.mass_center - x_bc.t;
        let i = &body.inertia;
        let icm = Mat3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]);
        let inertia_axis = slope
            * slope
            * (axis_b.dot(&(icm * axis_b)) + body.mass * axis_b.cross(&com_rel_b).norm_squared());
        Ok(Kinematics {
            fixed,
            forearm: Forearm {
                coordinate: coordinate.to_string(),
                body: body.name.clone(),
                range: coord.range,
                default_value: coord.default_value,
                axis_g,
                slope,
                intercept,
                x_gp,
                x_cb,
                axis_p,
                mass: body.mass,
                inertia_axis,
                com_rel_b,
                gravity: model.gravity,
            },
        })
    }

    /// X_G,B of a fixed body, by name.
    pub fn fixed_transform(&self, body: &str) -> Option<&Transform> {
        self.fixed.iter().find(|(n, _)| n == body).map(|(_, x)| x)
    }
}

impl Forearm {
    /// X_G,B(theta): the forearm frame in ground.
    pub fn transform(&self, theta: f64) -> Transform {
        let rj = Transform {
            r: rot_axis(&self.axis_p, self.slope * theta + self.intercept),
            t: Vec3::zeros(),
        };
        self.x_gp.compose(&rj).compose(&self.x_cb)
    }

    /// Point O of the axis in ground.
    pub fn axis_point(&self) -> Vec3 {
        self.x_gp.t
    }

    /// Gravity torque about the elbow, tau_g(theta) (N m), given X_GB(theta).
    pub fn gravity_torque(&self, x_gb: &Transform) -> f64 {
        let c_g = x_gb.r * self.com_rel_b;
        self.slope * self.axis_g.dot(&c_g.cross(&(self.gravity * self.mass)))
    }

    /// Whether theta is inside the coordinate's nominal range (closed interval).
    pub fn in_range(&self, theta: f64) -> bool {
        theta >= self.range[0] && theta <= self.range[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::osim::ARM26_OSIM;

    #[test]
    fn forearm_from_file() {
        let m = OsimModel::parse(ARM26_OSIM).unwrap();
        let k = Kinematics::new(&m, "r_elbow_flex").unwrap();
        let f = &k.forearm;
        assert_eq!(f.body, "r_ulna_radius_hand");
        assert_eq!(f.range, [0.0, 2.26892803]);
        // Inertia about the axis: between Izz and Izz + m d^2 (axis nearly z).
        let d = 0.181479;
        assert!(f.inertia_axis > 0.019 + f.mass * d * d * 0.99);
        assert!(f.inertia_axis < 0.0201 + f.mass * d * d);
        // Hanging forearm (theta = 0): gravity torque near zero; at 90 deg the
        // forearm is horizontal and gravity extends the elbow with m g d.
        let x0 = f.transform(0.0);
        assert!(f.gravity_torque(&x0).abs() < 0.1);
        let x90 = f.transform(std::f64::consts::FRAC_PI_2);
        let tg = f.gravity_torque(&x90);
        assert!(
            (tg + f.mass * 9.8066 * d).abs() < 0.05 * f.mass * 9.8066 * d,
            "{tg}"
        );
        // The axis point stays fixed under rotation.
        let o_b = k.forearm.x_cb.inverse().t;
        let _ = o_b;
        assert!((x90.apply(&Vec3::zeros()) - f.axis_point()).norm() < 1e-12);
    }

    #[test]
    fn unknown_coordinate_is_an_error() {
        let m = OsimModel::parse(ARM26_OSIM).unwrap();
        assert!(Kinematics::new(&m, "knee")
            .unwrap_err()
            .to_string()
            .contains("knee"));
    }
}
