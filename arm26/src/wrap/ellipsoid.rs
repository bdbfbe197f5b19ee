//! `WrapEllipsoid::wrapLine` of OpenSim 4.6, rewritten. The segment wraps only when
//! the straight line crosses the ellipsoid (two intersections inside the segment).
//! Then OpenSim (all quantities scaled by 3 / sum of semi-axes):
//! 1. picks a point c1 on the surface that defines the wrapping plane, by Frans'
//!    axis technique, the "fan" technique (average of closest-point directions of 300
//!    samples of the chord) or a blend of both (`hybrid`), or the chord midpoint;
//! 2. flips c1 to the active half when the quadrant is constrained;
//! 3. finds the tangent points r1, r2 in the plane through p1, p2, c1 by a damped
//!    Gauss-Newton iteration (`calcTangentPoint`);
//! 4. measures the surface path as a polyline of points of the plane curve, sampled
//!    at fixed angle steps about a point of the plane (`CalcDistanceOnEllipsoid`),
//!    and retries the far side when the constrained wrap goes the wrong way.
//!
//! This is a re-implementation of those steps with the same constants and branches,
//! so that path lengths agree with OpenSim's to rounding.

use super::math::{dsign, normalize_or_zero, ROUNDOFF_ERROR};
use super::{WrapAction, WrapResult};
use crate::geom::Vec3;
use crate::osim::{Quadrant, WrapMethod};

const ELLIPSOID_TINY: f64 = 0.000_000_01;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const NUM_FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;

fn sqr(x: f64) -> f64 {
    x * x
}

/// Wraps the segment `p1`-`p2` (ellipsoid frame, unscaled) over the ellipsoid of
/// semi-axes `dims`; see the module docs.
pub fn wrap_line(
    point1: &Vec3,
    point2: &Vec3,
    dims: &Vec3,
    quadrant: Quadrant,
    method: WrapMethod,
) -> (WrapAction, Option<WrapResult>) {
    let (wrap_axis, wrap_sign) = match quadrant {
        Quadrant::All => (0usize, 0i32),
        Quadrant::Half { axis, sign } => (axis, sign),
    };
    let factor = 3.0 / dims.sum();
    let p1 = point1 * factor;
    let p2 = point2 * factor;
    let m = Vec3::zeros();
    let a = dims * factor;
    let mut p1e = -1.0;
    let mut p2e = -1.0;
    for i in 0..3 {
        p1e += sqr((p1[i] - m[i]) / a[i]);
        p2e += sqr((p2[i] - m[i]) / a[i]);
    }
    if p1e < -0.0001 || p2e < -0.0001 {
        return (WrapAction::InsideRadius, None);
    }
    let p1p2 = p1 - p2;
    let (p1m, _) = normalize_or_zero(&(p1 - m));
    let (p2m, _) = normalize_or_zero(&(p2 - m));
    let ppm = p1m.dot(&p2m) - 1.0;
    if ppm.abs() < 0.0001 {
        return (WrapAction::NoWrap, None);
    }
    let f1 = p1p2.component_div(&a);
    let f2 = (p2 - m).component_div(&a);
    let aa = f1.dot(&f1);
    let bb = 2.0 * f1.dot(&f2);
    let cc = f2.dot(&f2) - 1.0;
    let disc = sqr(bb) - 4.0 * aa * cc;
    if disc < 0.0 {
        return (WrapAction::NoWrap, None);
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    if !(0.0 < l1 && l1 < 1.0 && 0.0 < l2 && l2 < 1.0) {
        return (WrapAction::NoWrap, None);
    }
    let mut r1 = p2 + p1p2 * l1;
    let mut r2 = p2 + p1p2 * l2;
    let r1r2 = r2 - r1;

    // Wrapping plane.
    let (mu0, _) = normalize_or_zero(&p1p2);
    let mut mu = mu0.abs();
    let mut t = Vec3::zeros();
    let mut t_sv = [Vec3::zeros(); 3];
    let mut t_c1 = [Vec3::zeros(); 3];
    for i in 0..3 {
        t[i] = (m[i] - r1[i]) / r1r2[i];
        t_sv[i] = r1 + r1r2 * t[i];
        t_c1[i] = find_closest_point(&a, dims, &t_sv[i], Some(i));
    }
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }
    let mut c1 = Vec3::zeros();
    // sv (the point of the chord the plane is built from) only feeds c1 in OpenSim.
    let mut sv = Vec3::zeros();
    let mut fan_weight = f64::NEG_INFINITY;
    if method == WrapMethod::Hybrid || method == WrapMethod::Axial {
        if method == WrapMethod::Hybrid && mu[best] > MU_BLEND_MIN {
            let tb = t[best];
            let s = if !(0.0..=1.0).contains(&tb) {
                0.0
            } else if tb < SV_BOUNDARY_BLEND {
                tb / SV_BOUNDARY_BLEND
            } else if tb > 1.0 - SV_BOUNDARY_BLEND {
                (1.0 - tb) / SV_BOUNDARY_BLEND
            } else {
                1.0
            };
            if s < 1.0 {
                mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
            }
        }
        if method == WrapMethod::Axial || mu[best] > MU_BLEND_MIN {
            c1 = t_c1[best];
            sv = t_sv[best];
        }
        if method == WrapMethod::Hybrid && mu[best] < MU_BLEND_MAX {
            let mut v_sum = Vec3::zeros();
            t_sv[2] = r1 + r1r2 * 0.5;
            for i in 1..NUM_FAN_SAMPLES - 1 {
                let tt = i as f64 / NUM_FAN_SAMPLES as f64;
                t_sv[0] = r1 + r1r2 * tt;
                t_c1[0] = find_closest_point(&a, dims, &t_sv[0], None);
                let (v, _) = normalize_or_zero(&(t_c1[0] - t_sv[0]));
                v_sum += v;
            }
            let (v_sum, _) = normalize_or_zero(&v_sum);
            t_c1[0] = t_sv[2] + v_sum;
            if mu[best] <= MU_BLEND_MIN {
                c1 = find_closest_point(&a, dims, &t_c1[0], None);
                sv = t_sv[2];
                fan_weight = 1.0;
            } else {
                let tt = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                let one_minus = 1.0 - tt;
                t_c1[1] = find_closest_point(&a, dims, &t_c1[0], None);
                t_c1[2] = c1 * tt + t_c1[1] * one_minus;
                sv = sv * tt + t_sv[2] * one_minus;
                c1 = find_closest_point(&a, dims, &t_c1[2], None);
                fan_weight = one_minus;
            }
        }
    } else {
        sv = r1 + (r2 - r1) * 0.5;
        c1 = find_closest_point(&a, dims, &sv, None);
    }
    let _ = sv;
    let use_c1 = if method == WrapMethod::Axial {
        t[best] > 0.0 && t[best] < 1.0
    } else {
        true
    };
    if use_c1 {
        r1 = c1;
        r2 = c1;
    }
    if wrap_sign != 0 {
        let dist = c1[wrap_axis] - m[wrap_axis];
        if dsign(dist) != wrap_sign {
            let orig_c1 = c1;
            c1[wrap_axis] = -c1[wrap_axis];
            r1 = c1;
            r2 = c1;
            if (fan_weight - f64::NEG_INFINITY).abs() <= ROUNDOFF_ERROR {
                fan_weight = 1.0 - (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
            }
            if fan_weight > 1.0 {
                fan_weight = 1.0;
            }
            if fan_weight > 0.0 {
                let bisection = (orig_c1[wrap_axis] + c1[wrap_axis]) / 2.0;
                c1[wrap_axis] += fan_weight * (bisection - c1[wrap_axis]);
                let tc1 = c1;
                c1 = find_closest_point(&a, dims, &tc1, None);
            }
        }
    }
    let p1c1 = p1 - c1;
    let (vs, _) = normalize_or_zero(&p1p2.cross(&p1c1));
    let vs4 = -vs.dot(&c1);
    calc_tangent_point(p1e, &mut r1, &p1, &m, &a, &vs, vs4);
    calc_tangent_point(p2e, &mut r2, &p2, &m, &a, &vs, vs4);

    let mut far_side = false;
    let mut surf = distance_on_ellipsoid(&r1, &r2, &m, &a, &vs, vs4, far_side, factor);
    if wrap_sign != 0 && surf.n_pts > 2 {
        let (r1p1, _) = normalize_or_zero(&(p1 - r1));
        let (r1w1, _) = normalize_or_zero(&(surf.first_interior - r1));
        let (r2p2, _) = normalize_or_zero(&(p2 - r2));
        let (r2w2, _) = normalize_or_zero(&(surf.last_interior - r2));
        if r1p1.dot(&r1w1) > 0.0 || r2p2.dot(&r2w2) > 0.0 {
            far_side = true;
            surf = distance_on_ellipsoid(&r1, &r2, &m, &a, &vs, vs4, far_side, factor);
        }
    }
    (
        WrapAction::Mandatory,
        Some(WrapResult {
            r1: r1 / factor,
            r2: r2 / factor,
            wrap_length: surf.length / factor,
        }),
    )
}

/// `calcTangentPoint`: moves `r1` (in the plane vs.x + vs4 = 0) until p1-r1 is tangent.
fn calc_tangent_point(p1e: f64, r1: &mut Vec3, p1: &Vec3, m: &Vec3, a: &Vec3, vs: &Vec3, vs4: f64) {
    if p1e.abs() < 0.0001 {
        *r1 = *p1;
        return;
    }
    let maxit = 50;
    let maxit2 = 1000;
    let mut alpha = 0.01;
    let nr = |r: &Vec3| -> Vec3 {
        Vec3::new(
            2.0 * (r[0] - m[0]) / sqr(a[0]),
            2.0 * (r[1] - m[1]) / sqr(a[1]),
            2.0 * (r[2] - m[2]) / sqr(a[2]),
        )
    };
    let errs = |r: &Vec3, d1: f64| -> [f64; 4] {
        let nr1 = nr(r);
        let mut e1 = -1.0;
        for i in 0..3 {
            e1 += sqr((r[i] - m[i]) / a[i]);
        }
        [vs.dot(r) + vs4, e1, nr1.dot(r) + d1, nr1.dot(p1) + d1]
    };
    let ssq_of = |e: &[f64; 4]| sqr(e[0]) + sqr(e[1]) + sqr(e[2]) + sqr(e[3]);
    let mut d1 = -nr(r1).dot(r1);
    let mut ee = errs(r1, d1);
    let mut ssqo = ssq_of(&ee);
    let mut ssq = ssqo;
    let mut nit = 0;
    while ssq > ELLIPSOID_TINY && nit < maxit {
        nit += 1;
        let mut dedth = nalgebra::Matrix4::<f64>::zeros();
        for i in 0..3 {
            dedth[(i, 0)] = vs[i];
            dedth[(i, 1)] = 2.0 * (r1[i] - m[i]) / sqr(a[i]);
            dedth[(i, 2)] = 2.0 * (2.0 * r1[i] - m[i]) / sqr(a[i]);
            dedth[(i, 3)] = 2.0 * p1[i] / sqr(a[i]);
        }
        dedth[(3, 2)] = 1.0;
        dedth[(3, 3)] = 1.0;
        let (p1r1, _) = normalize_or_zero(&(p1 - *r1));
        let (p1m, _) = normalize_or_zero(&(p1 - m));
        let pcos = p1r1.dot(&p1m);
        let dd = if pcos > 0.1 {
            1.0 - pcos.powi(100)
        } else {
            1.0
        };
        let mut v = [0.0; 4];
        for (i, vi) in v.iter_mut().enumerate() {
            for (j, e) in ee.iter().enumerate() {
                *vi -= dedth[(i, j)] * e;
            }
        }
        let mut dedth2 = dedth * dedth.transpose();
        let diag = [
            dedth2[(0, 0)],
            dedth2[(1, 1)],
            dedth2[(2, 2)],
            dedth2[(3, 3)],
        ];
        let mut vt = [0.0; 4];
        let mut nit2 = 0;
        while ssq >= ssqo && nit2 < maxit2 {
            for (i, d) in diag.iter().enumerate() {
                dedth2[(i, i)] = d * (1.0 + alpha);
            }
            let inv = dedth2
                .try_inverse()
                .unwrap_or(nalgebra::Matrix4::repeat(f64::NAN));
            for (i, vti) in vt.iter_mut().enumerate() {
                *vti = 0.0;
                for (j, vj) in v.iter().enumerate() {
                    *vti += dd * inv[(i, j)] * vj / 16.0;
                }
            }
            for i in 0..3 {
                r1[i] += vt[i];
            }
            d1 += vt[3];
            ee = errs(r1, d1);
            ssqo = ssq;
            ssq = ssq_of(&ee);
            alpha *= 4.0;
            nit2 += 1;
        }
        alpha /= 8.0;
        let mut fakt = 0.5;
        nit2 = 0;
        while ssq <= ssqo && nit2 < maxit2 {
            fakt *= 2.0;
            for i in 0..3 {
                r1[i] += vt[i] * fakt;
            }
            d1 += vt[3] * fakt;
            ee = errs(r1, d1);
            ssqo = ssq;
            ssq = ssq_of(&ee);
            nit2 += 1;
        }
        for i in 0..3 {
            r1[i] -= vt[i] * fakt;
        }
        d1 -= vt[3] * fakt;
        ee = errs(r1, d1);
        ssq = ssq_of(&ee);
        ssqo = ssq;
    }
}

struct Surface {
    length: f64,
    n_pts: usize,
    first_interior: Vec3,
    last_interior: Vec3,
}

/// `CalcDistanceOnEllipsoid`: polyline length of the plane curve from r1 to r2.
#[allow(clippy::too_many_arguments)]
fn distance_on_ellipsoid(
    r1: &Vec3,
    r2: &Vec3,
    m: &Vec3,
    a: &Vec3,
    vs: &Vec3,
    vs4: f64,
    far_side: bool,
    factor: f64,
) -> Surface {
    let desired = 0.001;
    let len = (r1 - r2).norm() / factor;
    if len < desired {
        return Surface {
            length: len * factor,
            n_pts: 2,
            first_interior: *r2,
            last_interior: *r1,
        };
    }
    let n_seg = ((len / desired) as usize).min(499);
    let n_interior = n_seg - 1;
    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut u = Vec3::zeros();
    u[imax] = 1.0;
    let mu = (-vs.dot(m) - vs4) / vs.dot(&u);
    let a0 = m + u * mu;
    let (ar1, _) = normalize_or_zero(&(r1 - a0));
    let (ar2, _) = normalize_or_zero(&(r2 - a0));
    let phi0 = ar1.dot(&ar2).acos();
    let dphi = if far_side {
        -(2.0 * std::f64::consts::PI - phi0) / n_seg as f64
    } else {
        phi0 / n_seg as f64
    };
    let (vsz, _) = normalize_or_zero(&ar1.cross(&ar2));
    let vsy = vsz.cross(&ar1);
    let mut length = 0.0;
    let mut prev = *r1;
    let mut first = *r2;
    for i in 0..n_interior {
        let phi = (i + 1) as f64 * dphi;
        // r = R0 * Rphi * ux with R0 = [ar1 vsy vsz].
        let r = ar1 * phi.cos() + vsy * phi.sin();
        let f1 = r.component_div(a);
        let f2 = (a0 - m).component_div(a);
        let aa = f1.dot(&f1);
        let bb = 2.0 * f1.dot(&f2);
        let cc = f2.dot(&f2) - 1.0;
        let mu3 = (-bb + (sqr(bb) - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
        let s = a0 + r * mu3;
        if i == 0 {
            first = s;
        }
        length += (s - prev).norm();
        prev = s;
    }
    length += (r2 - prev).norm();
    Surface {
        length,
        n_pts: n_interior + 2,
        first_interior: first,
        last_interior: prev,
    }
}

/// `findClosestPoint` (Eberly): closest point of the ellipsoid of semi-axes `a` to
/// `p`; `special` forces the planar case about that axis. `dims` are the unscaled
/// semi-axes (OpenSim uses them to choose the special-case axis).
fn find_closest_point(a: &Vec3, dims: &Vec3, p: &Vec3, special: Option<usize>) -> Vec3 {
    let (u, v, w) = (p[0], p[1], p[2]);
    let mut special = special;
    if special.is_none() {
        let mut min_sum = f64::INFINITY;
        for i in 0..3 {
            if p[i].abs() <= ROUNDOFF_ERROR {
                let s: f64 = (0..3).filter(|&j| j != i).map(|j| dims[j]).sum();
                if min_sum > s {
                    special = Some(i);
                    min_sum = s;
                }
            }
        }
    }
    match special {
        Some(0) => {
            let (y, z) = closest_point_to_ellipse(a[1], a[2], v, w);
            return Vec3::new(u, y, z);
        }
        Some(1) => {
            let (z, x) = closest_point_to_ellipse(a[2], a[0], w, u);
            return Vec3::new(x, v, z);
        }
        Some(2) => {
            let (x, y) = closest_point_to_ellipse(a[0], a[1], u, v);
            return Vec3::new(x, y, w);
        }
        _ => {}
    }
    let (a2, b2, c2) = (a[0] * a[0], a[1] * a[1], a[2] * a[2]);
    let (a2u2, b2v2, c2w2) = (a2 * u * u, b2 * v * v, c2 * w * w);
    let mut t = if sqr(u / a[0]) + sqr(v / a[1]) + sqr(w / a[2]) < 1.0 {
        0.0
    } else {
        a[0].max(a[1]).max(a[2]) * (u * u + v * v + w * w).sqrt()
    };
    for _ in 0..64 {
        let (pp, q, r) = (t + a2, t + b2, t + c2);
        let (p2, q2, r2) = (pp * pp, q * q, r * r);
        let f = p2 * q2 * r2 - a2u2 * q2 * r2 - b2v2 * p2 * r2 - c2w2 * p2 * q2;
        if f.abs() < 1e-09 {
            return Vec3::new(a2 * u / pp, b2 * v / q, c2 * w / r);
        }
        let (pq, pr, qr, pqr) = (pp * q, pp * r, q * r, pp * q * r);
        let fp = 2.0
            * (pqr * (qr + pr + pq)
                - a2u2 * qr * (q + r)
                - b2v2 * pr * (pp + r)
                - c2w2 * pq * (pp + q));
        t -= f / fp;
    }
    // OpenSim returns -1 and leaves the output untouched (zero-initialized here).
    Vec3::zeros()
}

/// `closestPointToEllipse` (Eberly): closest point of (x/a)^2 + (y/b)^2 = 1 to (u, v).
fn closest_point_to_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let near_x = u.abs() <= ROUNDOFF_ERROR;
    let near_y = v.abs() <= ROUNDOFF_ERROR;
    if near_x && near_y {
        return if a < b {
            (if u < 0.0 { -a } else { a }, v)
        } else {
            (u, if v < 0.0 { -b } else { b })
        };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (1.0 - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (1.0 - xda * xda).abs().sqrt());
    }
    let mut t = if sqr(u / a) + sqr(v / b) < 1.0 {
        0.0
    } else {
        a.max(b) * (u * u + v * v).sqrt()
    };
    let (mut p, mut q) = (t + a2, t + b2);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - a2u2 * q * q - b2v2 * p * p;
        if f.abs() < 1e-09 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_wrap_matches_great_circle() {
        // On a sphere the wrap plane contains the centre: the surface path is a great
        // circle arc between the tangent points.
        let r = 1.0;
        let dims = Vec3::new(r, r, r);
        let p1 = Vec3::new(-3.0, 0.2, 0.0);
        let p2 = Vec3::new(3.0, 0.2, 0.0);
        let (a, res) = wrap_line(&p1, &p2, &dims, Quadrant::All, WrapMethod::Hybrid);
        assert_eq!(a, WrapAction::Mandatory);
        let res = res.unwrap();
        assert!((res.r1.norm() - r).abs() < 1e-3, "{}", res.r1.norm());
        let arc = r * (res.r1.normalize().dot(&res.r2.normalize())).acos();
        assert!(
            (res.wrap_length - arc).abs() < 2e-3 * arc,
            "{} {arc}",
            res.wrap_length
        );
        // Tangency: the radius at r1 is orthogonal to p1 - r1.
        assert!(res.r1.normalize().dot(&(p1 - res.r1).normalize()).abs() < 1e-2);
    }

    #[test]
    fn missing_segment_does_not_wrap() {
        let dims = Vec3::new(1.0, 2.0, 3.0);
        let p1 = Vec3::new(-3.0, 2.5, 0.0);
        let p2 = Vec3::new(3.0, 2.5, 0.0);
        assert_eq!(
            wrap_line(&p1, &p2, &dims, Quadrant::All, WrapMethod::Hybrid).0,
            WrapAction::NoWrap
        );
    }

    #[test]
    fn closest_point_is_on_surface() {
        let a = Vec3::new(1.0, 0.6, 0.4);
        let c = find_closest_point(&a, &a, &Vec3::new(0.7, 0.5, 0.9), None);
        let e = sqr(c.x / a.x) + sqr(c.y / a.y) + sqr(c.z / a.z);
        assert!((e - 1.0).abs() < 1e-6);
    }
}
