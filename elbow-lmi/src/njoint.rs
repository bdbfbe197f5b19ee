//! The n-joint formulation of section III: tracking-error and observer models for
//! `M(q) q'' + N(q, q') = tau_r + tau_h`.
//!
//! **Tracking error** (`e = q_d - q`, `e_bar = (e, e')`), with the computed-torque law
//! (10) and `N(q_d, q_d') - N(q, q') = N_1(x) e + N_2(x) e'`:
//!
//! ```text
//! e_bar' = A(x) e_bar + B(x) (u + tau_h - tau_h^)                                (11)
//! A(x) = [[0, I], [-M^-1 N_1, -M^-1 N_2]],   B(x) = [[0], [M^-1]]
//! ```
//!
//! **Observer** (state `x_o = (q, q', tau_h, tau_h', tau_h'')`, `tau_h''' = 0`), with
//! `N(q, q') = N_q q + N_q' q'`:
//!
//! ```text
//! x_o' = A_o x_o + B_o tau_r                                                      (15)
//! A_o = [[0, I, 0, 0, 0],
//!        [-M^-1 N_q, -M^-1 N_q', M^-1, 0, 0],
//!        [0, 0, 0, I, 0], [0, 0, 0, 0, I], [0, 0, 0, 0, 0]],
//! y = (q, q') or y = q                                                            (16)
//! ```
//!
//! (the paper's printed (15) lost the first block row; this is the system it derives.)
//!
//! The caller supplies the premises and, for a premise point `z`, the blocks
//! `M^-1(z)`, `N_1(z)`, `N_2(z)` (resp. `N_q`, `N_q'`). The convex rewriting is exact when
//! every block entry of `A` and `B` is affine in each premise separately, which holds
//! when `M^-1` and the `N` blocks depend on *different* premises (their product is then
//! multi-affine): take the entries of `M^-1` as premises and the sector functions of `N`
//! (e.g. `(sin q_d - sin q)/(q_d - q)`) as others.

use nalgebra::DMatrix;

use lmi::error::LmiError;
use lmi::ts::{vertex_point, Premise, TsModel};

/// The blocks of the joint-space model at one premise point.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBlocks {
    /// `M^-1` (`n x n`).
    pub minv: DMatrix<f64>,
    /// Coefficient of the position (error) in `N`: `N_1` or `N_q` (`n x n`).
    pub n_pos: DMatrix<f64>,
    /// Coefficient of the velocity (error) in `N`: `N_2` or `N_q'` (`n x n`).
    pub n_vel: DMatrix<f64>,
}

fn check_blocks(n: usize, b: &JointBlocks) -> Result<(), LmiError> {
    for (name, m) in [
        ("M^-1", &b.minv),
        ("N (position)", &b.n_pos),
        ("N (velocity)", &b.n_vel),
    ] {
        if m.shape() != (n, n) {
            return Err(LmiError::InvalidInput(format!(
                "{name} is {:?}, expected ({n}, {n})",
                m.shape()
            )));
        }
    }
    Ok(())
}

/// The tracking-error TS model (11)-(12) for `n` joints.
pub fn tracking_error_model(
    n: usize,
    premises: Vec<Premise>,
    mut blocks: impl FnMut(&[f64]) -> JointBlocks,
) -> Result<TsModel, LmiError> {
    let mut err = None;
    let model = TsModel::from_fn(premises, |z| {
        let b = blocks(z);
        if let Err(e) = check_blocks(n, &b) {
            err = Some(e);
            return (DMatrix::zeros(2 * n, 2 * n), DMatrix::zeros(2 * n, n));
        }
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        a.view_mut((n, 0), (n, n))
            .copy_from(&(-(&b.minv * &b.n_pos)));
        a.view_mut((n, n), (n, n))
            .copy_from(&(-(&b.minv * &b.n_vel)));
        let mut bb = DMatrix::zeros(2 * n, n);
        bb.view_mut((n, 0), (n, n)).copy_from(&b.minv);
        (a, bb)
    })?;
    match err {
        Some(e) => Err(e),
        None => Ok(model),
    }
}

/// The observer vertex matrices `A_oi` of (15) for `n` joints (`5n x 5n` each).
pub fn observer_vertices(
    n: usize,
    premises: &[Premise],
    mut blocks: impl FnMut(&[f64]) -> JointBlocks,
) -> Result<Vec<DMatrix<f64>>, LmiError> {
    let nv = 1usize << premises.len();
    let eye = DMatrix::<f64>::identity(n, n);
    (0..nv)
        .map(|i| {
            let b = blocks(&vertex_point(premises, i));
            check_blocks(n, &b)?;
            let mut a = DMatrix::zeros(5 * n, 5 * n);
            a.view_mut((0, n), (n, n)).copy_from(&eye);
            a.view_mut((n, 0), (n, n))
                .copy_from(&(-(&b.minv * &b.n_pos)));
            a.view_mut((n, n), (n, n))
                .copy_from(&(-(&b.minv * &b.n_vel)));
            a.view_mut((n, 2 * n), (n, n)).copy_from(&b.minv);
            a.view_mut((2 * n, 3 * n), (n, n)).copy_from(&eye);
            a.view_mut((3 * n, 4 * n), (n, n)).copy_from(&eye);
            Ok(a)
        })
        .collect()
}

/// Output matrix (16): `(q, q')` when `velocity` is true, `q` alone otherwise.
pub fn observer_output(n: usize, velocity: bool) -> DMatrix<f64> {
    let p = if velocity { 2 * n } else { n };
    DMatrix::from_fn(p, 5 * n, |i, j| if i == j { 1.0 } else { 0.0 })
}
