//! The elbow's controller and observer as one loop over a range of forearms
//! (`lmi::coupled`): why the nominal design can diverge on a patient it was not made
//! for, and observer gains that keep the loop stable over the ranges.
//!
//! The law cancels the observer's estimate of the human torque,
//! `tau_r = m0 l0^2 th_d'' - u + m0 g l0 sin(th_d) - tau_h^`, and the observer is the
//! nominal model's (`m0`, `l0`). On a forearm of other `m`, `l` the estimate takes up
//! the torque the nominal model gets wrong, which depends on `tau_r`, which depends on
//! the estimate: the controller and the observer form one loop. It is written here
//! around rest (`th_d = 0`, no human torque), where the plant is
//! `th'' = -(g/l) z th + tau_r / (m l^2)` with `z = sin(th)/th` in the premise's sector,
//! at the corners of `(g/l, 1/(m l^2))` over the ranges (those of
//! [`crate::robust::elbow_model`]), and the observer
//! `x^' = A_o(z) x^ + B_o tau_r + L(z) (y - C x^)` of the nominal model, in the
//! coordinates `(th, th', eps)` with `eps = (th, th', 0, 0, 0) - x^` (so `L` acts on
//! `eps` alone: `y - C x^ = C eps`). The law feeds back `(th, th')`, or with the
//! angle-only observer `(th, th'^)`.
//!
//! The loop's certificate, and observer gains designed for it, hold at rest and for
//! every forearm of the ranges; along a trajectory the mismatch adds exogenous terms
//! (`(m l^2 - m0 l0^2) th_d''` and the like) that this does not bound. At the nominal
//! forearm with `L` of the paper's LMI (19) the loop decays at the observer's rate (the
//! separation principle); at the heavy, long corner of +-30 % with the nominal gains it
//! has an eigenvalue in the right half plane (the tests below), and the co-simulation of
//! that patient diverges (`scenarios/robust.toml`, `nominal_heavy_long`).

use lmi::coupled::CoupledLoop;
use lmi::error::LmiError;
use lmi::ts::TsModel;
use nalgebra::DMatrix;

use crate::elbow::{ElbowDesign, ObserverOutput};
use crate::robust::{elbow_model, ParameterRanges};

/// Observer states: `th^, th'^, tau_h^, tau_h'^, tau_h''^`.
const NO: usize = 5;

/// The elbow's loop over the ranges for the controller gains `f` (`F_0`, `F_1`, 1 x 2,
/// acting on `[e, e']`) and the nominal observer of `design` with `output`, the
/// observer gain left out (see the module documentation).
pub fn coupled_loop(
    design: &ElbowDesign,
    ranges: &ParameterRanges,
    f: &[DMatrix<f64>],
    output: ObserverOutput,
) -> Result<CoupledLoop, LmiError> {
    let plant = elbow_model(design, ranges)?;
    plant.check_gains(f)?;
    let observer = design.observer_problem(output)?;
    let nv = plant.npremise_vertices();
    // The law tau_r = m0 l0^2 th_d'' - u + m0 g l0 sin(th_d) - tau_h^ with u = F_k [e, e'];
    // at rest (th_d = 0) e = -th, e' = -th' (or -th'^ angle only), so
    // tau_r = F_k [th, th'] - tau_h^; in xi = (th, th', x^)
    let law = |k: usize| {
        let mut row = DMatrix::zeros(1, 2 + NO);
        row[(0, 0)] = f[k][(0, 0)];
        match output {
            ObserverOutput::AngleAndVelocity => row[(0, 1)] = f[k][(0, 1)],
            ObserverOutput::AngleOnly => row[(0, 3)] = f[k][(0, 1)],
        }
        row[(0, 4)] = -1.0;
        row
    };
    let mut b_o = DMatrix::zeros(NO, 1);
    b_o[(1, 0)] = design.inv_inertia();
    // (th, th', eps) = T (th, th', x^), T = [[I, 0], [E, -I]], E = [I; 0]; T^-1 = T
    let mut t = DMatrix::<f64>::identity(2 + NO, 2 + NO);
    t[(2, 0)] = 1.0;
    t[(3, 1)] = 1.0;
    for q in 2..2 + NO {
        t[(q, q)] = -1.0;
    }
    // The loop of the pair (i, k) on the plant `v`: plant and observer models of vertex
    // i, both driven by the law of gains k.
    let closed = |v: &TsModel, i: usize, k: usize| {
        let mut m = DMatrix::zeros(2 + NO, 2 + NO);
        m.view_mut((0, 0), (2, 2)).copy_from(&v.a[i]);
        m.view_mut((2, 2), (NO, NO)).copy_from(&observer.a[i]);
        let mut b = DMatrix::zeros(2 + NO, 1);
        b.view_mut((0, 0), (2, 1)).copy_from(&v.b[i]);
        b.view_mut((2, 0), (NO, 1)).copy_from(&b_o);
        m += b * law(k);
        &t * m * &t
    };
    let loops = plant
        .vertices
        .iter()
        .map(|v| {
            (0..nv)
                .map(|i| (0..nv).map(|k| closed(v, i, k)).collect())
                .collect()
        })
        .collect();
    CoupledLoop::new(loops, 2, observer.c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lmi::check::{decay_with, spectral_abscissa};
    use lmi::coupled::{certify_coupled, CoupledObserverProblem};

    fn worst_vertex_abscissa(model: &CoupledLoop, l: &[DMatrix<f64>]) -> f64 {
        model
            .conditions(l)
            .iter()
            .map(|c| spectral_abscissa(&c.h))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The paper design's gains `(F_k, L_k)` as lmi matrices.
    fn paper_gains(d: &ElbowDesign) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        let g = d.synthesize().unwrap();
        let f =
            g.f.iter()
                .map(|r| DMatrix::from_row_slice(1, 2, r))
                .collect();
        let l =
            g.l.iter()
                .map(|m| DMatrix::from_column_slice(5, 2, m.as_slice()))
                .collect();
        (f, l)
    }

    #[test]
    fn the_nominal_loop_separates_at_the_nominal_forearm_and_is_unstable_at_a_heavy_long_one() {
        let d = ElbowDesign::default();
        let (f, l) = paper_gains(&d);
        let point = ParameterRanges::point(d.m, d.l);
        let at_point = coupled_loop(&d, &point, &f, ObserverOutput::AngleAndVelocity).unwrap();
        // separation: the loop's slowest mode is the observer's (15 1/s), a full P
        // certifies about that
        let c = certify_coupled(&at_point, &l).unwrap();
        assert!((c.decay - d.observer_decay).abs() < 0.1, "{c:?}");
        let heavy_long = ParameterRanges {
            m_min: d.m * 1.3,
            m_max: d.m * 1.3,
            l_min: d.l * 1.3,
            l_max: d.l * 1.3,
        };
        let there = coupled_loop(&d, &heavy_long, &f, ObserverOutput::AngleAndVelocity).unwrap();
        let worst = worst_vertex_abscissa(&there, &l);
        assert!(
            worst > 1.0,
            "a frozen loop at the heavy, long corner: {worst}"
        );
        assert!(certify_coupled(&there, &l).is_err());
    }

    #[test]
    fn observer_gains_for_the_coupled_loop_stabilise_every_forearm_of_the_ranges() {
        let d = ElbowDesign::default();
        let (f, l) = paper_gains(&d);
        let ranges = ParameterRanges::around(d.m, d.l, 0.3);
        let model = coupled_loop(&d, &ranges, &f, ObserverOutput::AngleAndVelocity).unwrap();
        let design = CoupledObserverProblem {
            model: model.clone(),
            decay: 5.0,
        }
        .solve()
        .unwrap();
        assert!(design.certified_decay >= 5.0 * (1.0 - 1e-6));
        assert!(
            decay_with(&model.conditions(&design.gains), &design.lyapunov) >= 5.0 * (1.0 - 1e-6)
        );
        assert!(worst_vertex_abscissa(&model, &design.gains) < -5.0 * (1.0 - 1e-6));
        // the paper's observer gains on the same loop: unstable at a corner
        assert!(worst_vertex_abscissa(&model, &l) > 0.0);
    }
}
