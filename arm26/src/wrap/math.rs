//! Line/plane helpers with the exact conventions of OpenSim's `WrapMath`, so that the
//! wrap algorithms built on them take the same branches as OpenSim's.

use crate::geom::Vec3;

/// `ROUNDOFF_ERROR` of OpenSim's `SimmMacros.h`.
pub const ROUNDOFF_ERROR: f64 = 0.000_000_000_000_2;
/// `LINE_EPSILON` of OpenSim's `SimmMacros.h`.
pub const LINE_EPSILON: f64 = 0.00001;

/// `DSIGN`: +1 for a >= 0, else -1.
pub fn dsign(a: f64) -> i32 {
    if a >= 0.0 {
        1
    } else {
        -1
    }
}

/// Normalizes `v`, or returns zero when |v| < machine epsilon; also returns |v|.
pub fn normalize_or_zero(v: &Vec3) -> (Vec3, f64) {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        (v / mag, mag)
    } else {
        (Vec3::zeros(), mag)
    }
}

/// Closest point on the line through `line_pt` along `line` to `pt`, and its
/// parameter t in units of |line|.
pub fn closest_point_on_line(pt: &Vec3, line_pt: &Vec3, line: &Vec3) -> (Vec3, f64) {
    let (v1, mag) = normalize_or_zero(&(pt - line_pt));
    let (v2, mag2) = normalize_or_zero(line);
    let t = v1.dot(&v2) * mag;
    (line_pt + v2 * t, t / mag2)
}

/// Squared distance from `point` to the line through `line_pt` along `line`.
pub fn dist_sq_point_to_line(point: &Vec3, line_pt: &Vec3, line: &Vec3) -> f64 {
    let p = line_pt - point;
    let n = line.normalize();
    (p - n * p.dot(&n)).norm_squared()
}

/// Closest points of two lines p1p2 and p3p4: returns (on first, s, on second, t) with s and
/// t parameters along p1->p2 and p3->p4; `None` when the lines are parallel.
pub fn intersect_lines(
    p1: &Vec3,
    p2: &Vec3,
    p3: &Vec3,
    p4: &Vec3,
) -> Option<(Vec3, f64, Vec3, f64)> {
    let (vec1, mag1) = normalize_or_zero(&(p2 - p1));
    let (vec2, mag2) = normalize_or_zero(&(p4 - p3));
    let cross = vec1.cross(&vec2);
    let denom = cross.norm_squared();
    if denom.abs() <= ROUNDOFF_ERROR {
        return None;
    }
    let d = p3 - p1;
    let det = |row1: &Vec3| -> f64 {
        nalgebra::Matrix3::new(
            d.x, d.y, d.z, row1.x, row1.y, row1.z, cross.x, cross.y, cross.z,
        )
        .determinant()
    };
    let t = det(&vec1) / denom;
    let p_int2 = p3 + vec2 * t;
    let s = det(&vec2) / denom;
    let p_int1 = p1 + vec1 * s;
    Some((p_int1, s / mag1, p_int2, t / mag2))
}

/// Intersection of segment pt1-pt2 with the plane n.x + d = 0 (n unit); `None` if the
/// segment is parallel to it or misses it (with OpenSim's LINE_EPSILON slack).
pub fn intersect_segment_plane(pt1: &Vec3, pt2: &Vec3, n: &Vec3, d: f64) -> Option<Vec3> {
    let v = pt2 - pt1;
    let dot = v.dot(n);
    if dot.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - n.dot(pt1)) / dot;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(pt1 + v * t)
}
