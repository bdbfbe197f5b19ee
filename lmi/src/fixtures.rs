//! Test problems: a pendulum's tracking error and its torque observer, with the
//! numbers of the paper's elbow (section IV: m = 1.53 kg, l = 0.21 m, g = 9.81 m/s²,
//! the premise `sin(x)/x` in [-0.217, 1]). The elbow problem itself is `elbow-lmi`'s;
//! these are its matrices written out, so this crate's tests need no other crate.

use nalgebra::DMatrix;

use crate::controller::{ControllerProblem, Objective};
use crate::observer::ObserverProblem;
use crate::ts::{Premise, TsModel};

const M: f64 = 1.53;
const L: f64 = 0.21;
const G: f64 = 9.81;
const Z: (f64, f64) = (-0.217, 1.0);

/// `A_i = [[0, 1], [-(g/l) z_i, 0]]`, `B = [0, 1/(m l²)]^T`, feasibility at `decay`.
pub fn pendulum_controller(decay: f64) -> ControllerProblem {
    let (gl, b) = (G / L, 1.0 / (M * L * L));
    let model = TsModel::from_fn(vec![Premise::new("sin(x)/x", Z.0, Z.1)], |z| {
        (
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -gl * z[0], 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, b]),
        )
    })
    .expect("a valid TS model");
    ControllerProblem {
        model,
        decay,
        gain_bound: None,
        disk: None,
        objective: Objective::Feasibility,
    }
}

/// The observer of `(θ, θ', τ, τ', τ'')` with `τ''' = 0`, angle and velocity measured.
pub fn pendulum_observer(decay: f64) -> ObserverProblem {
    let a = [Z.0, Z.1]
        .iter()
        .map(|&z| {
            let mut a = DMatrix::zeros(5, 5);
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -G / L * z;
            a[(1, 2)] = 1.0 / (M * L * L);
            a[(2, 3)] = 1.0;
            a[(3, 4)] = 1.0;
            a
        })
        .collect();
    ObserverProblem {
        a,
        c: DMatrix::from_row_slice(2, 5, &[1., 0., 0., 0., 0., 0., 1., 0., 0., 0.]),
        decay,
    }
}
