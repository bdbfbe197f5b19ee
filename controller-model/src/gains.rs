//! Controller gains `F_k` (PDC, eq. 5) and observer gains `L_i` (eq. 17), one per vertex
//! of the premise sector.
//!
//! Where they come from is deliberately outside this module: the FMU synthesizes them at
//! initialization ([`crate::design`]) or takes the user's. The paper's published gains
//! ([`Gains::published`]) are test fixtures only, never a default.

use crate::error::ControllerError;
use nalgebra::SMatrix;

/// The paper's `F0`, `F1` (see [`Gains::published`]).
pub const PUBLISHED_F: [[f64; 2]; 2] = [[-358.19, -13.40], [-399.66, -13.87]];

/// The paper's `L0`, `L1`, row-major (see [`Gains::published`]).
pub const PUBLISHED_L: [[[f64; 2]; 5]; 2] = [
    [
        [15.50, 14.52],
        [-23.89, 175.71],
        [-165.98, 942.79],
        [-4540.56, 25778.87],
        [-41922.10, 237940.50],
    ],
    [
        [15.49, -64.53],
        [117.67, 175.71],
        [804.13, 942.79],
        [21997.70, 25778.87],
        [203100.27, 237940.50],
    ],
];

/// Gains of the PDC controller and the TS observer, indexed by vertex (0: `z_min`,
/// 1: `z_max`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gains {
    /// `F_k = [F_k(1), F_k(2)]`, acting on `[e, e']` (N.m/rad, N.m.s/rad).
    pub f: [[f64; 2]; 2],
    /// `L_i`, 5x2: observer correction of `(th, th', tau_h, tau_h', tau_h'')` from the
    /// output error `(th - th_hat, th' - th_hat')`.
    #[serde(with = "columns")]
    pub l: [SMatrix<f64, 5, 2>; 2],
}

/// The observer gains as their columns, as nalgebra stores them (for saved states).
mod columns {
    use nalgebra::SMatrix;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    type L = [SMatrix<f64, 5, 2>; 2];

    pub fn serialize<S: Serializer>(l: &L, s: S) -> Result<S::Ok, S::Error> {
        let mut a = [[0.0; 10]; 2];
        for (a, l) in a.iter_mut().zip(l) {
            a.copy_from_slice(l.as_slice());
        }
        a.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<L, D::Error> {
        Ok(<[[f64; 10]; 2]>::deserialize(d)?.map(|c| SMatrix::from_column_slice(&c)))
    }
}

impl Gains {
    /// The gains published in the paper (section IV), computed by its authors with
    /// MATLAB's LMI toolbox for m = 1.53 kg, l = 0.21 m, g = 9.81, premise bounds
    /// [-0.217, 1] and observer decay rate 15: a test fixture (and what a user may set as
    /// `F0_user` ... `L1_user` to reproduce the paper); not valid for other nominal models.
    pub fn published() -> Self {
        Gains::from_arrays(PUBLISHED_F, PUBLISHED_L)
    }

    /// Gains from plain arrays: `f[k]`, and `l[k][i][j]` = `L_k(i+1, j+1)` (row-major,
    /// the layout of the FMU parameters `L0[i,j]`).
    pub fn from_arrays(f: [[f64; 2]; 2], l: [[[f64; 2]; 5]; 2]) -> Self {
        Gains {
            f,
            l: l.map(|rows| SMatrix::<f64, 5, 2>::from_fn(|i, j| rows[i][j])),
        }
    }

    /// Checks that every gain is finite.
    pub fn validate(&self) -> Result<(), ControllerError> {
        for (k, f) in self.f.iter().enumerate() {
            for (j, v) in f.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ControllerError::Parameter(format!(
                        "gain F{k}[{}] must be finite, got {v}",
                        j + 1
                    )));
                }
            }
        }
        for (k, l) in self.l.iter().enumerate() {
            for i in 0..5 {
                for j in 0..2 {
                    let v = l[(i, j)];
                    if !v.is_finite() {
                        return Err(ControllerError::Parameter(format!(
                            "gain L{k}[{},{}] must be finite, got {v}",
                            i + 1,
                            j + 1
                        )));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_layout() {
        let g = Gains::published();
        assert!(g.validate().is_ok());
        // Row-major transcription: L1[5,1] is the 203100.27 of the paper.
        assert_eq!(g.l[1][(4, 0)], 203100.27);
        assert_eq!(g.l[0][(0, 1)], 14.52);
        assert_eq!(g.f[1][1], -13.87);
    }

    #[test]
    fn non_finite_gain_is_named() {
        let mut g = Gains::published();
        g.l[1][(2, 1)] = f64::NAN;
        assert_eq!(
            g.validate().unwrap_err(),
            ControllerError::Parameter("gain L1[3,2] must be finite, got NaN".into())
        );
        let mut g = Gains::published();
        g.f[0][0] = f64::INFINITY;
        assert!(g
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("gain F0[1]"));
    }
}
