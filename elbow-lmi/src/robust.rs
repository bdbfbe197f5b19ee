//! The elbow's uncertainty polytope for `lmi::robust`: the forearm's mass and
//! centre-of-mass distance known only within ranges ([`ParameterRanges`]), and the
//! uncertain tracking-error model over them ([`elbow_model`]), whose parameter vertices
//! are the corners of `(g/l, 1/(m l^2))` (see `lmi::robust` for the conditions).

use lmi::error::LmiError;
use lmi::robust::UncertainModel;
use lmi::ts::{Premise, TsModel};
use nalgebra::DMatrix;

use crate::elbow::ElbowDesign;

/// Ranges of the forearm's mass and centre-of-mass distance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParameterRanges {
    /// Smallest forearm mass (kg).
    pub m_min: f64,
    /// Largest forearm mass (kg).
    pub m_max: f64,
    /// Smallest distance of the centre of mass from the elbow (m).
    pub l_min: f64,
    /// Largest distance of the centre of mass from the elbow (m).
    pub l_max: f64,
}

impl ParameterRanges {
    /// The point ranges `[m, m]`, `[l, l]` (the nominal design's model).
    pub fn point(m: f64, l: f64) -> Self {
        ParameterRanges {
            m_min: m,
            m_max: m,
            l_min: l,
            l_max: l,
        }
    }

    /// `m` and `l` within `+-fraction` of the nominal values.
    pub fn around(m: f64, l: f64, fraction: f64) -> Self {
        ParameterRanges {
            m_min: m * (1.0 - fraction),
            m_max: m * (1.0 + fraction),
            l_min: l * (1.0 - fraction),
            l_max: l * (1.0 + fraction),
        }
    }

    /// Checks `0 < min <= max`, both finite, for `m` and `l`.
    pub fn validate(&self) -> Result<(), LmiError> {
        for (name, lo, hi) in [("m", self.m_min, self.m_max), ("l", self.l_min, self.l_max)] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                return Err(LmiError::InvalidInput(format!(
                    "range of {name}: need 0 < {name}_min <= {name}_max, both finite, got \
                     [{lo}, {hi}]"
                )));
            }
        }
        Ok(())
    }
}

/// The elbow's uncertain tracking-error model: premise `sin(x)/x`, parameters
/// `g/l in [g/l_max, g/l_min]` and `1/(m l^2) in [1/(m_max l_max^2), 1/(m_min l_min^2)]`
/// (corners that coincide, for point ranges, are kept once), disturbance torque
/// `B_w = B`, performance output the angle error `C_z = [1, 0]`. `design.m`, `design.l`
/// (the nominal model) are not used: the ranges say everything.
pub fn elbow_model(
    design: &ElbowDesign,
    ranges: &ParameterRanges,
) -> Result<UncertainModel, LmiError> {
    ranges.validate()?;
    let g = design.g;
    if !(g.is_finite() && g > 0.0) {
        return Err(LmiError::InvalidInput(format!(
            "g must be finite and > 0, got {g}"
        )));
    }
    let mut corners: Vec<(f64, f64)> = Vec::new();
    for b in [
        1.0 / (ranges.m_max * ranges.l_max * ranges.l_max),
        1.0 / (ranges.m_min * ranges.l_min * ranges.l_min),
    ] {
        for gl in [g / ranges.l_max, g / ranges.l_min] {
            if !corners.contains(&(gl, b)) {
                corners.push((gl, b));
            }
        }
    }
    let premise = Premise::new("sin(x)/x", design.z_min, design.z_max);
    let mut vertices = Vec::new();
    let mut bw = Vec::new();
    for &(gl, b) in &corners {
        vertices.push(TsModel::from_fn(vec![premise.clone()], |z| {
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -gl * z[0], 0.0]),
                DMatrix::from_row_slice(2, 1, &[0.0, b]),
            )
        })?);
        bw.push(DMatrix::from_row_slice(2, 1, &[0.0, b]));
    }
    UncertainModel::new(vertices, bw, DMatrix::from_row_slice(1, 2, &[1.0, 0.0]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lmi::robust::*;
    use nalgebra::DVector;

    fn elbow(ranges: ParameterRanges) -> UncertainModel {
        elbow_model(&ElbowDesign::default(), &ranges).unwrap()
    }

    fn nominal() -> ParameterRanges {
        let d = ElbowDesign::default();
        ParameterRanges::point(d.m, d.l)
    }

    fn wide() -> ParameterRanges {
        let d = ElbowDesign::default();
        ParameterRanges::around(d.m, d.l, 0.3)
    }

    #[test]
    fn point_ranges_give_the_nominal_model_and_ranges_four_corners() {
        let d = ElbowDesign::default();
        let m = elbow(nominal());
        assert_eq!(m.vertices.len(), 1);
        assert_eq!(m.vertices[0], d.controller_model().unwrap());
        let w = elbow(wide());
        assert_eq!(w.vertices.len(), 4);
        // the nominal model lies inside the box: its inverse inertia between the corners
        let b: Vec<f64> = w.vertices.iter().map(|v| v.b[0][(1, 0)]).collect();
        let bn = d.inv_inertia();
        assert!(b.iter().any(|&x| x < bn) && b.iter().any(|&x| x > bn));
        let bad = ParameterRanges {
            m_min: 2.0,
            ..nominal()
        };
        let e = elbow_model(&d, &bad).unwrap_err();
        assert!(e.to_string().contains("m_min <= m_max"), "{e}");
    }

    #[test]
    fn robust_gains_hold_at_every_corner_where_the_nominal_ones_may_not() {
        let nominal_gains = ElbowDesign::default()
            .controller_problem()
            .unwrap()
            .solve()
            .unwrap()
            .gains;
        let model = elbow(wide());
        let robust = RobustControllerProblem {
            model: model.clone(),
            decay: 30.0,
            attenuation: None,
            input_bound: None,
        }
        .solve()
        .unwrap();
        assert!(robust.certified_decay >= 30.0 * (1.0 - 1e-6));
        // independent: the checker's bisection over all 4 x 3 conditions
        let cert = certify_robust(&model, &robust.gains, None);
        let d = cert.decay.unwrap();
        assert!(d.decay >= 30.0 * 0.999, "{d:?}");
        assert_eq!(d.per_condition.len(), 12);
        // the nominal gains: at the lightest, shortest corner the decay rate they
        // certify falls below the 30 rad/s they were designed for
        let nd = certify_robust(&model, &nominal_gains, None).decay.unwrap();
        println!(
            "decay over the +-30 % box: nominal gains {:.3}, robust gains {:.3} rad/s",
            nd.decay, d.decay
        );
        assert!(nd.decay < 30.0 * 0.99, "{nd:?}");
    }

    #[test]
    fn the_bounded_real_lemma_certifies_a_gain_the_check_confirms() {
        let model = elbow(wide());
        let bounded = RobustControllerProblem {
            model: model.clone(),
            decay: 30.0,
            attenuation: Some(Attenuation::Bound(2e-3)),
            input_bound: None,
        }
        .solve()
        .unwrap();
        let bg = bounded.gamma.unwrap();
        assert!(bg <= 2e-3 * (1.0 + 1e-6), "{bg}");
        let (g, p) = certify_gamma(&model, &bounded.gains).unwrap();
        assert!(g <= bg * (1.0 + 1e-6), "{g} vs {bg}");
        assert!(gamma_with(&model, &bounded.gains, &p) == g);
        // the L2 gain is at least the peak of |G(j omega)| at any frequency, at every
        // vertex and premise: a lower bound the certificate must respect
        for v in &model.vertices {
            for i in 0..2 {
                let h = &v.a[i] + &v.b[i] * &bounded.gains[i];
                let peak = peak_gain(&h, &v.b[i], &model.cz);
                assert!(peak <= g * (1.0 + 1e-6), "peak {peak} above certified {g}");
            }
        }
        // the nominal gains at the same corners: a larger certified gain than the bound
        // the robust design meets
        let nominal_gains = ElbowDesign::default()
            .controller_problem()
            .unwrap()
            .solve()
            .unwrap()
            .gains;
        let (gn, _) = certify_gamma(&model, &nominal_gains).unwrap();
        println!("L2 gain over the +-30 % box: nominal gains {gn:.4e}, bounded design {g:.4e}");
        assert!(gn > 2e-3, "{gn}");
        // minimising without an input bound is refused with the reason
        let e = RobustControllerProblem {
            model,
            decay: 30.0,
            attenuation: Some(Attenuation::Minimise),
            input_bound: None,
        }
        .solve()
        .unwrap_err();
        assert!(e.to_string().contains("needs an input bound"), "{e}");
    }

    /// `max_omega sigma_max(C (j omega I - H)^-1 B)` on a logarithmic grid.
    fn peak_gain(h: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> f64 {
        use nalgebra::Complex;
        let n = h.nrows();
        (0..400)
            .map(|k| 10f64.powf(-2.0 + 6.0 * k as f64 / 399.0))
            .map(|w| {
                let m = DMatrix::from_fn(n, n, |i, j| {
                    Complex::new(-h[(i, j)], if i == j { w } else { 0.0 })
                });
                let inv = m.try_inverse().unwrap();
                let bc = b.map(|x| Complex::new(x, 0.0));
                let cc = c.map(|x| Complex::new(x, 0.0));
                (cc * inv * bc).map(|z| z.norm()).max()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_input_bound_holds_on_the_stated_region_and_the_smallest_gamma_is_found() {
        let model = elbow(wide());
        let bound = InputBound {
            u_max: 50.0,
            initial_errors: vec![0.05, 0.5],
        };
        let design = RobustControllerProblem {
            model: model.clone(),
            decay: 30.0,
            attenuation: Some(Attenuation::Minimise),
            input_bound: Some(bound.clone()),
        }
        .solve()
        .unwrap();
        let region = design.region.clone().unwrap();
        assert!(region.box_scale >= 1.0, "{region:?}");
        // |F_k x| <= u_max on the ellipsoid's boundary, and the box's corners inside
        let p = &design.lyapunov;
        let chol = p.clone().cholesky().unwrap();
        for k in 0..360 {
            let a = k as f64 * std::f64::consts::PI / 180.0;
            let y = DVector::from_vec(vec![a.cos(), a.sin()]) * region.level.sqrt();
            let x = chol.l().transpose().solve_upper_triangular(&y).unwrap();
            assert!(((x.transpose() * p * &x)[(0, 0)] - region.level).abs() < 1e-9);
            for f in &design.gains {
                assert!((f * &x)[(0, 0)].abs() <= 50.0 * (1.0 + 1e-9));
            }
        }
        // independently, for these gains: a region at least as large, by its own P
        let checked = certify_region(&model, &design.gains, &bound).unwrap();
        assert!(checked.box_scale >= 1.0, "{checked:?}");
        // the smallest gamma: a bound ten times larger is met with a larger certified gain
        let bounded = RobustControllerProblem {
            model: model.clone(),
            decay: 30.0,
            attenuation: Some(Attenuation::Bound(10.0 * design.gamma.unwrap())),
            input_bound: Some(bound.clone()),
        }
        .solve()
        .unwrap();
        let (dg, bg) = (design.gamma.unwrap(), bounded.gamma.unwrap());
        assert!(dg < bg, "{dg} {bg}");
        println!(
            "u_max 50 N m, box (0.05 rad, 0.5 rad/s): min gamma {:.4e} rad/(N m), box scale {:.3}",
            dg, checked.box_scale
        );
        // a box too large for the bound is refused
        let too_big = InputBound {
            u_max: 50.0,
            initial_errors: vec![5.0, 50.0],
        };
        let r = RobustControllerProblem {
            model,
            decay: 30.0,
            attenuation: None,
            input_bound: Some(too_big),
        }
        .solve();
        assert!(matches!(r, Err(LmiError::Infeasible { .. })), "{r:?}");
    }
}
