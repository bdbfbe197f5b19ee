//! Small rigid-transform toolkit (fixed-size nalgebra types, no allocation).

/// 3-vector (m, or unitless directions).
pub type Vec3 = nalgebra::Vector3<f64>;
/// 3x3 matrix (rotations, inertia).
pub type Mat3 = nalgebra::Matrix3<f64>;

/// Rotation about unit `axis` by `angle` (Rodrigues):
/// R = I + sin(angle) K + (1 - cos(angle)) K^2, K the cross-product matrix of `axis`.
pub fn rot_axis(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let k = axis.cross_matrix();
    Mat3::identity() + k * s + k * k * (1.0 - c)
}

/// OpenSim/Simbody body-fixed X-Y-Z rotation: R = Rx(a) Ry(b) Rz(c)
/// (`Rotation::setRotationToBodyFixedXYZ`).
pub fn rot_body_xyz(a: &Vec3) -> Mat3 {
    rot_axis(&Vec3::x(), a.x) * rot_axis(&Vec3::y(), a.y) * rot_axis(&Vec3::z(), a.z)
}

/// A rigid transform X_AB: maps coordinates in frame B to frame A,
/// p_A = R p_B + t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Orientation of B in A.
    pub r: Mat3,
    /// Origin of B in A.
    pub t: Vec3,
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Transform {
            r: Mat3::identity(),
            t: Vec3::zeros(),
        }
    }
    /// From an orientation (body-fixed XYZ angles) and a translation, as OpenSim's
    /// offset frames and wrap objects specify them.
    pub fn from_xyz_translation(xyz: &Vec3, t: &Vec3) -> Self {
        Transform {
            r: rot_body_xyz(xyz),
            t: *t,
        }
    }
    /// p_A = X_AB p_B.
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        self.r * p + self.t
    }
    /// p_B = X_AB^-1 p_A.
    pub fn apply_inv(&self, p: &Vec3) -> Vec3 {
        self.r.transpose() * (p - self.t)
    }
    /// X_AC = X_AB X_BC.
    pub fn compose(&self, bc: &Transform) -> Transform {
        Transform {
            r: self.r * bc.r,
            t: self.r * bc.t + self.t,
        }
    }
    /// X_BA.
    pub fn inverse(&self) -> Transform {
        let rt = self.r.transpose();
        Transform {
            r: rt,
            t: -(rt * self.t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_orthonormal_and_right_handed() {
        let r = rot_body_xyz(&Vec3::new(0.3, -1.2, 2.0));
        assert!((r * r.transpose() - Mat3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        let rz = rot_axis(&Vec3::z(), std::f64::consts::FRAC_PI_2);
        assert!((rz * Vec3::x() - Vec3::y()).norm() < 1e-15);
        let x =
            Transform::from_xyz_translation(&Vec3::new(0.1, 0.2, 0.3), &Vec3::new(1.0, 2.0, 3.0));
        let p = Vec3::new(-0.5, 0.7, 0.2);
        assert!((x.apply_inv(&x.apply(&p)) - p).norm() < 1e-15);
        assert!((x.compose(&x.inverse()).t).norm() < 1e-15);
    }
}
