//! Wrap objects as OpenSim 4.6 computes them (`WrapObject::wrapPathSegment` and the
//! shape-specific `wrapLine`). A wrap object turns one straight path segment P-S
//! into P -> r1, a surface path r1 -> r2 of length `wrap_length`, r2 -> S.

pub mod cylinder;
pub mod ellipsoid;
pub mod math;

use crate::geom::{Transform, Vec3};
use crate::osim::{Quadrant, WrapMethod, WrapObjectData, WrapShape};

/// Outcome codes of OpenSim's `WrapObject::WrapAction`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapAction {
    /// The segment does not touch the object.
    NoWrap,
    /// One end of the segment is inside the object.
    InsideRadius,
    /// The segment may wrap (constrained objects only); the shortest such is kept.
    Wrapped,
    /// The segment crosses the object: it must wrap.
    Mandatory,
}

/// Tangent points and surface length of one wrap, in the wrap object's body frame
/// (here expressed in ground, since the wrap bodies are fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapResult {
    /// First tangent point.
    pub r1: Vec3,
    /// Second tangent point.
    pub r2: Vec3,
    /// Length of the path on the surface between r1 and r2.
    pub wrap_length: f64,
}

/// A wrap object placed in ground (its body is fixed relative to ground when the
/// shoulder is held).
#[derive(Debug, Clone)]
pub struct PlacedWrap {
    /// Name, from the file.
    pub name: String,
    /// Shape.
    pub shape: WrapShape,
    /// Quadrant.
    pub quadrant: Quadrant,
    /// `active` flag.
    pub active: bool,
    /// X_G_W: wrap frame in ground.
    pub x_gw: Transform,
}

impl PlacedWrap {
    /// Places `data` in ground given its body's transform X_G_B.
    pub fn new(data: &WrapObjectData, x_gb: &Transform) -> Self {
        let x_bw = Transform::from_xyz_translation(&data.xyz_body_rotation, &data.translation);
        PlacedWrap {
            name: data.name.clone(),
            shape: data.shape,
            quadrant: data.quadrant,
            active: data.active,
            x_gw: x_gb.compose(&x_bw),
        }
    }

    /// `WrapObject::wrapPathSegment`: wraps the ground segment p1-p2; returns the
    /// action and, when it wrapped, the tangent points in ground.
    pub fn wrap_segment(
        &self,
        p1: &Vec3,
        p2: &Vec3,
        method: WrapMethod,
        single_wrap: bool,
    ) -> (WrapAction, Option<WrapResult>) {
        let a = self.x_gw.apply_inv(p1);
        let b = self.x_gw.apply_inv(p2);
        let (action, res) = match self.shape {
            WrapShape::Cylinder { radius, length } => {
                cylinder::wrap_line(&a, &b, radius, length, self.quadrant, single_wrap)
            }
            WrapShape::Ellipsoid { dimensions } => {
                ellipsoid::wrap_line(&a, &b, &dimensions, self.quadrant, method)
            }
        };
        let res = res.map(|r| WrapResult {
            r1: self.x_gw.apply(&r.r1),
            r2: self.x_gw.apply(&r.r2),
            wrap_length: r.wrap_length,
        });
        (action, res)
    }
}
