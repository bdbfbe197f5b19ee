//! `WrapCylinder::wrapLine` of OpenSim 4.6, rewritten: the cylinder's axis is its local
//! z axis, it is `length` long centred on z = 0. The algorithm is OpenSim's (not an
//! exact geodesic): preliminary tangent points at the axial height of each end point,
//! the sidedness rules of the quadrant, an apex plane that slides the tangent points
//! along the axis, then a helical surface path of length
//! `sqrt((R theta)^2 + (axial distance)^2)`. When the path has several wrap objects,
//! OpenSim also nudges the tangent points until the helix is tangent to within 0.1
//! degree; that is reproduced too (the display-only sample points are not generated).

use super::math::{
    closest_point_on_line, dist_sq_point_to_line, dsign, intersect_lines, intersect_segment_plane,
    normalize_or_zero, ROUNDOFF_ERROR,
};
use super::{WrapAction, WrapResult};
use crate::geom::Vec3;
use crate::osim::Quadrant;

const MAX_ITERATIONS: usize = 100;
/// cos(0.1 degree): OpenSim's tangency threshold (its comment says "1 degree", the
/// value is 0.1 degree).
const COS_TANGENCY_THRESHOLD: f64 = 0.999_998_476_913_287_7;

/// Wraps the segment `p1`-`p2` (in the cylinder frame) over a cylinder of `radius`
/// and `length`; see the module docs. `single_wrap` is true when the path has only
/// this wrap object (OpenSim then skips the tangency refinement).
pub fn wrap_line(
    p1: &Vec3,
    p2: &Vec3,
    radius: f64,
    length: f64,
    quadrant: Quadrant,
    single_wrap: bool,
) -> (WrapAction, Option<WrapResult>) {
    wrap_line_impl(p1, p2, radius, length, quadrant, single_wrap, true)
}

#[allow(clippy::if_same_then_else)] // the candidate choice mirrors OpenSim's branches
fn wrap_line_impl(
    p1: &Vec3,
    p2: &Vec3,
    radius: f64,
    length: f64,
    quadrant: Quadrant,
    single_wrap: bool,
    shortcut: bool,
) -> (WrapAction, Option<WrapResult>) {
    let p0 = Vec3::new(0.0, 0.0, -1.0);
    let dn = Vec3::new(0.0, 0.0, 1.0);
    let r_sq = radius * radius;
    let (constrained, wrap_axis, wrap_sign) = match quadrant {
        Quadrant::All => (false, 0usize, 0i32),
        Quadrant::Half { axis, sign } => (true, axis, sign),
    };
    let mut return_code = WrapAction::Wrapped;
    let mut far_side_wrap = false;
    let mut long_wrap = false;

    if dist_sq_point_to_line(p1, &p0, &dn) < r_sq || dist_sq_point_to_line(p2, &p0, &dn) < r_sq {
        return (WrapAction::InsideRadius, None);
    }
    // Shortcut, exact: the tangent points OpenSim ends with lie at the axial height of
    // their own end point, or (after sliding) within d = |z1 - z2| of the other end's
    // height. When all those heights are beyond the same end of the cylinder, the final
    // length test below answers NoWrap whatever happens in between.
    if shortcut {
        let half = 0.5 * length;
        let d = (p1.z - p2.z).abs();
        if p1.z.min(p2.z) - d > half || p1.z.max(p2.z) + d < -half {
            return (WrapAction::NoWrap, None);
        }
    }
    let cyl_start = Vec3::new(0.0, 0.0, -0.5 * length);
    let cyl_end = Vec3::new(0.0, 0.0, 0.5 * length);
    // OpenSim leaves NaN parameters when the lines are parallel; NaN comparisons fail.
    let (near12, t12, near00, _) = intersect_lines(p1, p2, &cyl_start, &cyl_end).unwrap_or((
        Vec3::repeat(f64::NAN),
        f64::NAN,
        Vec3::repeat(f64::NAN),
        f64::NAN,
    ));
    let crosses = (near12 - near00).norm_squared() < r_sq && t12 > 0.0 && t12 < 1.0;

    if !constrained {
        if crosses {
            return_code = WrapAction::Mandatory;
        } else {
            return (WrapAction::NoWrap, None);
        }
    }

    let (p11, _) = closest_point_on_line(p1, &p0, &dn);
    let (p22, _) = closest_point_on_line(p2, &p0, &dn);

    // Preliminary tangent candidates at the axial height of each end point.
    let cand = |p: &Vec3, pa: &Vec3| -> (Vec3, Vec3, f64) {
        let (vv, pdist) = normalize_or_zero(&(p - pa));
        let sin_theta = radius / pdist;
        let dist = radius * sin_theta;
        let pp = pa + vv * dist;
        let dist2 = (r_sq - dist * dist).sqrt();
        let uu = dn.cross(&vv);
        (pp + uu * dist2, pp - uu * dist2, pdist)
    };
    let (r1a, r1b, p11_dist) = cand(p1, &p11);
    let (r2a, r2b, p22_dist) = cand(p2, &p22);

    let (mut r1, mut r2);
    if constrained {
        let ws = wrap_sign;
        let ax = wrap_axis;
        if dsign(p1[ax]) == ws || dsign(p2[ax]) == ws {
            if crosses {
                return_code = WrapAction::Mandatory;
            } else if dsign(p1[ax]) != dsign(p2[ax]) && dsign(near12[ax]) != ws {
                return_code = WrapAction::Wrapped;
            } else {
                return (WrapAction::NoWrap, None);
            }
        }
        let r1am = r1a - p11;
        let r1bm = r1b - p11;
        let r2am = r2a - p22;
        let r2bm = r2b - p22;
        let alpha = (r1am.dot(&r2bm) / (r1am.norm() * r2bm.norm())).acos();
        let beta = (r1bm.dot(&r2am) / (r1bm.norm() * r2am.norm())).acos();
        let on = |v: &Vec3| dsign(v[ax]) == ws;
        if on(&r1a) && on(&r1b) {
            if on(&r2a) {
                r1 = r1b;
                r2 = r2a;
                far_side_wrap = alpha <= beta;
            } else {
                r1 = r1a;
                r2 = r2b;
                far_side_wrap = alpha > beta;
            }
        } else if on(&r1a) && !on(&r1b) {
            r1 = r1a;
            r2 = r2b;
            far_side_wrap = alpha > beta;
        } else if !on(&r1a) && on(&r1b) {
            r1 = r1b;
            r2 = r2a;
            far_side_wrap = alpha <= beta;
        } else if on(&r2a) {
            r1 = r1b;
            r2 = r2a;
            far_side_wrap = alpha <= beta;
        } else if on(&r2b) {
            r1 = r1a;
            r2 = r2b;
            far_side_wrap = alpha > beta;
        } else {
            // None of the four candidates is on the active side.
            far_side_wrap = true;
            if alpha > beta {
                r1 = r1a;
                r2 = r2b;
            } else {
                r1 = r1b;
                r2 = r2a;
            }
        }
        let sum_musc = (r1 - p1) + (r2 - p2);
        let sum_r = (r1 - p11) + (r2 - p22);
        if sum_r.dot(&sum_musc) < 0.0 {
            long_wrap = true;
        }
    } else {
        let (r1am, _) = normalize_or_zero(&(r1a - p11));
        let (r1bm, _) = normalize_or_zero(&(r1b - p11));
        let (r2am, _) = normalize_or_zero(&(r2a - p22));
        let (r2bm, _) = normalize_or_zero(&(r2b - p22));
        let dot1 = r1am.dot(&r2am);
        let dot2 = r1am.dot(&r2bm);
        let dot3 = r1bm.dot(&r2am);
        let dot4 = r1bm.dot(&r2bm);
        if dot1 > dot2 && dot1 > dot3 && dot1 > dot4 {
            r1 = r1a;
            r2 = r2a;
        } else if dot2 > dot3 && dot2 > dot4 {
            r1 = r1a;
            r2 = r2b;
        } else if dot3 > dot4 {
            r1 = r1b;
            r2 = r2a;
        } else {
            r1 = r1b;
            r2 = r2b;
        }
    }

    // Apex of the wrap: bisect r1 and r2 directions, pick the apex line on the
    // cylinder in the plane through p1, p2 and the axis point below the muscle line.
    let t = p11_dist / (p11_dist + p22_dist);
    let mpt = p1 + (p2 - p1) * t;
    let (axispt, _) = closest_point_on_line(&mpt, &p0, &dn);
    let (l1, _) = normalize_or_zero(&(p1 - axispt));
    let (l2, _) = normalize_or_zero(&(p2 - axispt));
    let (plane_normal, _) = normalize_or_zero(&l1.cross(&l2).normalize());
    let (vert1, _) = normalize_or_zero(&dn.cross(&plane_normal));
    let (vert2, _) = normalize_or_zero(&plane_normal.cross(&dn));
    let apex1 = axispt + vert1 * radius;
    let apex2 = axispt + vert2 * radius;
    let dist1 = (mpt - apex1).norm_squared();
    let dist2 = (mpt - apex2).norm_squared();
    let apex = if far_side_wrap {
        if dist1 < dist2 {
            apex2
        } else {
            apex1
        }
    } else if dist1 < dist2 {
        apex1
    } else {
        apex2
    };

    // Slide r1, r2 along the axis to the plane through p1, p2 and the apex.
    let (uu, _) = normalize_or_zero(&(p1 - apex));
    let (vv, _) = normalize_or_zero(&(p2 - apex));
    let plane_normal = uu.cross(&vv).normalize();
    let d = -p1.dot(&plane_normal);
    let r1p = intersect_segment_plane(&(r1 - dn * 10.0), &(r1 + dn * 10.0), &plane_normal, d);
    let r2p = intersect_segment_plane(&(r2 - dn * 10.0), &(r2 + dn * 10.0), &plane_normal, d);
    if let Some(r1p) = r1p {
        let (r1a, _) = closest_point_on_line(&r1p, &p11, &p22);
        if (r1a - p22).norm_squared() < (p11 - p22).norm_squared() {
            r1 = r1p;
        }
    }
    if let Some(r2p) = r2p {
        let (r2a, _) = closest_point_on_line(&r2p, &p11, &p22);
        if (r2a - p11).norm_squared() < (p22 - p11).norm_squared() {
            r2 = r2p;
        }
    }

    let half = length / 2.0;
    if (r1.z < -half || r1.z > half) && (r2.z < -half || r2.z > half) {
        return (WrapAction::NoWrap, None);
    }
    let wrap_length = spiral_path(p1, p2, long_wrap, single_wrap, &mut r1, &mut r2, radius);
    (
        return_code,
        Some(WrapResult {
            r1,
            r2,
            wrap_length,
        }),
    )
}

/// `WrapCylinder::_make_spiral_path`: helix length from r1 to r2, with the tangency
/// refinement of r1/r2 when the path has several wrap objects.
fn spiral_path(
    p1: &Vec3,
    p2: &Vec3,
    long_wrap: bool,
    single_wrap: bool,
    r1: &mut Vec3,
    r2: &mut Vec3,
    radius: f64,
) -> f64 {
    let sense = if long_wrap { -1.0 } else { 1.0 };
    let mut iterations = 0;
    loop {
        // The axis is the z axis: the closest axis points are (0, 0, z), the radial
        // vectors have no z component.
        let axial = r2.z - r1.z;
        let (ux, uy, vx, vy) = (r1.x, r1.y, r2.x, r2.y);
        let mut theta = (ux * vy - uy * vx).atan2(ux * vx + uy * vy);
        if long_wrap {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let x = radius * theta;
        let len = (x * x + axial * axial).sqrt();
        if single_wrap {
            return len;
        }
        let n = ((len / 0.002) as i64).max(1);
        if n < 2 || iterations >= MAX_ITERATIONS {
            return len;
        }
        // Rotation about the cylinder axis (z) by sense t theta, then along it.
        let spiral = |t: f64, r1: &Vec3| {
            let (s, c) = (sense * t * theta).sin_cos();
            Vec3::new(c * r1.x - s * r1.y, s * r1.x + c * r1.y, r1.z + t * axial)
        };
        let t = 1.0 / n as f64;
        let w1 = spiral(t, r1);
        let adj1 = adjust_tangent_point(p1, r1, &w1);
        // As in OpenSim, the second sample uses r1 as just adjusted.
        let w2 = spiral(1.0 - t, r1);
        let adj2 = adjust_tangent_point(p2, r2, &w2);
        if adj1 || adj2 {
            iterations += 1;
            continue;
        }
        return len;
    }
}

/// `WrapCylinder::_adjust_tangent_point`: slides r1 along the axis when the line
/// pt1-r1 and the helix start differ in slope by more than the threshold.
///
/// OpenSim's generic vector code is specialized to what this needs, with the same
/// operations in the same order, so the results are the same to the bit (a test keeps
/// the generic version to check): only the z components of the two unit directions
/// enter the slope test, and the second line of the intersection is the surface line
/// through r1 along the axis (direction (0, 0, +-1) exactly), which leaves r1's x and y
/// unchanged.
fn adjust_tangent_point(pt1: &Vec3, r1: &mut Vec3, w1: &Vec3) -> bool {
    // Angles of p1 -> r1 and r1 -> w1 with the axis (z).
    let pr_z = unit_z(&(*r1 - pt1));
    let rw_z = unit_z(&(w1 - *r1));
    // OpenSim tests |acos(pr.z) - acos(rw.z)| > threshold; with both angles in
    // [0, pi] that is cos(alpha - omega) < cos(threshold), computed without acos.
    let cos_diff =
        pr_z * rw_z + ((1.0 - pr_z * pr_z).max(0.0) * (1.0 - rw_z * rw_z).max(0.0)).sqrt();
    if cos_diff < COS_TANGENCY_THRESHOLD {
        // Intersect the line p1-w1 with the surface line through r1 along the axis
        // (OpenSim's intersect_lines(p1, w1, p1a, w1a), p1a = (r1.x, r1.y, p1.z),
        // w1a = (r1.x, r1.y, w1.z); see `intersect_lines`).
        let (vec1, _) = normalize_or_zero(&(w1 - pt1));
        let dz = w1.z - pt1.z;
        // |(0, 0, dz)| = |dz| exactly, so its unit vector is (0, 0, sign) or zero.
        let s = if dz.abs() >= f64::EPSILON {
            dz / dz.abs()
        } else {
            0.0
        };
        // vec1 x (0, 0, s), and the 3x3 determinant of rows (p1a - p1, vec1, cross) as
        // nalgebra expands it, with the zero entries dropped (p1a - p1 and the cross
        // product have no z component).
        let (cx, cy) = (vec1.y * s, -(vec1.x * s));
        let denom = cx * cx + cy * cy;
        if denom.abs() <= ROUNDOFF_ERROR {
            *r1 = Vec3::repeat(f64::NAN);
        } else {
            let (dx, dy) = (r1.x - pt1.x, r1.y - pt1.y);
            let det = dx * -(cy * vec1.z) - dy * -(cx * vec1.z);
            let t = det / denom;
            let z = pt1.z + s * t;
            r1.z += (z - r1.z) * 1.5;
        }
        true
    } else {
        false
    }
}

/// The z component of `v` normalized as [`normalize_or_zero`] does.
fn unit_z(v: &Vec3) -> f64 {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        v.z / mag
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_crossing_wraps_around_a_half_turn() {
        // Points on opposite sides of a unit cylinder at equal distance, through the axis:
        // the wrap length is R * (pi - 2 acos(R/d)) in the perpendicular plane.
        let r = 1.0;
        let d = 3.0;
        let p1 = Vec3::new(-d, 0.01, 0.0);
        let p2 = Vec3::new(d, 0.01, 0.0);
        let (a, res) = wrap_line(&p1, &p2, r, 10.0, Quadrant::All, true);
        assert_eq!(a, WrapAction::Mandatory);
        let res = res.unwrap();
        let expect = r * (std::f64::consts::PI - 2.0 * (r / d).acos());
        // p1/p2 slightly off the axis plane: tangent angle changes at O(1e-2).
        assert!(
            (res.wrap_length - expect).abs() < 0.05,
            "{} vs {expect}",
            res.wrap_length
        );
        // Tangent points are on the surface.
        assert!((res.r1.xy().norm() - r).abs() < 1e-12);
        let total = (res.r1 - p1).norm() + res.wrap_length + (p2 - res.r2).norm();
        assert!(total > (p2 - p1).norm());
    }

    /// The early NoWrap shortcut never changes the outcome of the full algorithm.
    #[test]
    fn shortcut_is_exact() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut hits = 0;
        let mut shortcut_taken = 0;
        for k in 0..20000 {
            let p1 = Vec3::new(rnd() * 0.1, rnd() * 0.1, rnd() * 0.2);
            let p2 = Vec3::new(rnd() * 0.1, rnd() * 0.1, rnd() * 0.2);
            let q = match k % 3 {
                0 => Quadrant::All,
                1 => Quadrant::Half { axis: 0, sign: 1 },
                _ => Quadrant::Half { axis: 1, sign: -1 },
            };
            let a = wrap_line_impl(&p1, &p2, 0.02, 0.05, q, k % 2 == 0, true);
            let b = wrap_line_impl(&p1, &p2, 0.02, 0.05, q, k % 2 == 0, false);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{p1:?} {p2:?}");
            let short = {
                let d = (p1.z - p2.z).abs();
                p1.z.min(p2.z) - d > 0.025 || p1.z.max(p2.z) + d < -0.025
            };
            if short && a.0 == WrapAction::NoWrap {
                shortcut_taken += 1;
            }
            if b.1.is_some() {
                hits += 1;
            }
        }
        assert!(shortcut_taken > 1000, "{shortcut_taken}");
        assert!(hits > 100, "{hits}");
    }

    /// OpenSim's `_adjust_tangent_point` written with the generic helpers, as the
    /// specialized one was before: both give the same bits.
    fn adjust_generic(pt1: &Vec3, r1: &mut Vec3, w1: &Vec3) -> bool {
        let (pr, _) = normalize_or_zero(&(*r1 - pt1));
        let (rw, _) = normalize_or_zero(&(w1 - *r1));
        let cos_diff =
            pr.z * rw.z + ((1.0 - pr.z * pr.z).max(0.0) * (1.0 - rw.z * rw.z).max(0.0)).sqrt();
        if cos_diff < COS_TANGENCY_THRESHOLD {
            let p1a = Vec3::new(r1.x, r1.y, pt1.z);
            let w1a = Vec3::new(r1.x, r1.y, w1.z);
            if let Some((_, _, p1aw1a_int, _)) = intersect_lines(pt1, w1, &p1a, &w1a) {
                *r1 += (p1aw1a_int - *r1) * 1.5;
            } else {
                *r1 = Vec3::repeat(f64::NAN);
            }
            true
        } else {
            false
        }
    }

    #[test]
    fn specialized_adjustment_is_bit_identical() {
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut adjusted = 0;
        for k in 0..20000 {
            let p1 = Vec3::new(rnd() * 0.1, rnd() * 0.1, rnd() * 0.1);
            let a = rnd() * 3.2;
            let mut r1 = Vec3::new(0.02 * a.cos(), 0.02 * a.sin(), rnd() * 0.05);
            // Some helix points close to r1 (the near-tangent case), some degenerate.
            let w1 = match k % 4 {
                0 => r1 + Vec3::new(rnd(), rnd(), rnd()) * 1e-3,
                1 => Vec3::new(r1.x + rnd() * 1e-3, r1.y + rnd() * 1e-3, p1.z),
                _ => Vec3::new(rnd() * 0.1, rnd() * 0.1, rnd() * 0.1),
            };
            let mut r2 = r1;
            let a1 = adjust_tangent_point(&p1, &mut r1, &w1);
            let a2 = adjust_generic(&p1, &mut r2, &w1);
            assert_eq!(a1, a2);
            assert_eq!(
                (r1.x.to_bits(), r1.y.to_bits(), r1.z.to_bits()),
                (r2.x.to_bits(), r2.y.to_bits(), r2.z.to_bits()),
                "{p1:?} {w1:?}"
            );
            adjusted += a1 as usize;
        }
        assert!(adjusted > 5000, "{adjusted}");
    }

    #[test]
    fn misses_and_inside() {
        let p1 = Vec3::new(-3.0, 2.0, 0.0);
        let p2 = Vec3::new(3.0, 2.0, 0.0);
        assert_eq!(
            wrap_line(&p1, &p2, 1.0, 1.0, Quadrant::All, true).0,
            WrapAction::NoWrap
        );
        let p1 = Vec3::new(0.5, 0.0, 0.0);
        assert_eq!(
            wrap_line(&p1, &p2, 1.0, 1.0, Quadrant::All, true).0,
            WrapAction::InsideRadius
        );
    }
}
