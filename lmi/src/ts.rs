//! Takagi-Sugeno convex rewriting by the sector-nonlinearity approach (paper, II-A).
//!
//! A quasi-LPV system `x' = A(z) x + B(z) u` whose non-constant terms are `p` bounded
//! premise variables `z_j in [z_j^0, z_j^1]` is rewritten exactly, on the region where
//! the bounds hold, as the convex blend
//!
//! ```text
//! x' = sum_{i in B^p} w_i(z) (A_i x + B_i u),     B = {0, 1},
//! w_0^j(z) = (z_j^1 - z_j) / (z_j^1 - z_j^0),   w_1^j = 1 - w_0^j          (eq. 2)
//! w_i(z)   = w_{i_1}^1(z_1) ... w_{i_p}^p(z_p)                             (eq. 4)
//! A_i = A(z^i),  z^i = (z_1^{i_1}, ..., z_p^{i_p})
//! ```
//!
//! The rewriting is exact when `A(z)`, `B(z)` are affine in each premise separately
//! (multi-affine), which is how premises are chosen: every non-constant entry of the
//! model is a premise, or a product of premises. Vertex `i = (i_1, ..., i_p)` is stored at
//! index `sum_j i_j 2^(j-1)` (premise 1 is the least significant bit).

use nalgebra::DMatrix;

use crate::error::{check_finite, LmiError};

/// One premise variable and its bounds over the region of interest.
#[derive(Debug, Clone, PartialEq)]
pub struct Premise {
    /// Name, for messages (e.g. `"sin(x)/x"`).
    pub name: String,
    /// Lower bound `z^0`.
    pub min: f64,
    /// Upper bound `z^1`.
    pub max: f64,
}

impl Premise {
    /// A premise `name in [min, max]`.
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> Self {
        Premise {
            name: name.into(),
            min,
            max,
        }
    }

    /// The two memberships `(w_0, w_1)` of eq. (2) at `z` (clamped into `[0, 1]`, so a
    /// value slightly outside the bounds maps to the nearest vertex).
    pub fn memberships(&self, z: f64) -> (f64, f64) {
        let w0 = ((self.max - z) / (self.max - self.min)).clamp(0.0, 1.0);
        (w0, 1.0 - w0)
    }

    fn validate(&self) -> Result<(), LmiError> {
        if !(self.min.is_finite() && self.max.is_finite() && self.min < self.max) {
            return Err(LmiError::InvalidInput(format!(
                "premise {:?}: bounds [{}, {}] must be finite with min < max",
                self.name, self.min, self.max
            )));
        }
        Ok(())
    }
}

/// Premise values at vertex `index` (bit `j` of `index` selects `z_j^0` or `z_j^1`).
pub fn vertex_point(premises: &[Premise], index: usize) -> Vec<f64> {
    premises
        .iter()
        .enumerate()
        .map(|(j, p)| if index >> j & 1 == 0 { p.min } else { p.max })
        .collect()
}

/// All `2^p` products `w_i(z)` of eq. (4), indexed like the vertices. They are
/// non-negative and sum to one.
pub fn weights(premises: &[Premise], z: &[f64]) -> Vec<f64> {
    let mut w = vec![1.0];
    for (p, &zj) in premises.iter().zip(z) {
        let (w0, w1) = p.memberships(zj);
        let mut next = Vec::with_capacity(w.len() * 2);
        next.extend(w.iter().map(|x| x * w0));
        next.extend(w.iter().map(|x| x * w1));
        // reorder so that premise j is bit j: entries [bit j = 0 block, bit j = 1 block]
        // concatenated per level already give index = sum_j i_j 2^j
        w = next;
    }
    w
}

/// A Takagi-Sugeno model: premises and the vertex pairs `(A_i, B_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TsModel {
    /// Premise variables with bounds.
    pub premises: Vec<Premise>,
    /// `A_i`, `n x n`, one per vertex.
    pub a: Vec<DMatrix<f64>>,
    /// `B_i`, `n x m`, one per vertex.
    pub b: Vec<DMatrix<f64>>,
}

impl TsModel {
    /// Build the vertices from the user's `A(z)`, `B(z)` evaluated at every corner of the
    /// premise box.
    pub fn from_fn(
        premises: Vec<Premise>,
        mut model: impl FnMut(&[f64]) -> (DMatrix<f64>, DMatrix<f64>),
    ) -> Result<Self, LmiError> {
        for p in &premises {
            p.validate()?;
        }
        if premises.len() > 16 {
            return Err(LmiError::InvalidInput(format!(
                "{} premises give 2^{} vertices: too many for LMI synthesis",
                premises.len(),
                premises.len()
            )));
        }
        let nv = 1usize << premises.len();
        let (mut a, mut b) = (Vec::with_capacity(nv), Vec::with_capacity(nv));
        for i in 0..nv {
            let (ai, bi) = model(&vertex_point(&premises, i));
            a.push(ai);
            b.push(bi);
        }
        let m = TsModel { premises, a, b };
        m.validate()?;
        Ok(m)
    }

    /// Build from explicit vertex matrices (`2^p` of each, premises may be empty for a
    /// single linear model).
    pub fn from_vertices(
        premises: Vec<Premise>,
        a: Vec<DMatrix<f64>>,
        b: Vec<DMatrix<f64>>,
    ) -> Result<Self, LmiError> {
        for p in &premises {
            p.validate()?;
        }
        let m = TsModel { premises, a, b };
        m.validate()?;
        Ok(m)
    }

    fn validate(&self) -> Result<(), LmiError> {
        let nv = 1usize << self.premises.len();
        if self.a.len() != nv || self.b.len() != nv {
            return Err(LmiError::InvalidInput(format!(
                "{} premises need {nv} vertices, got {} A and {} B matrices",
                self.premises.len(),
                self.a.len(),
                self.b.len()
            )));
        }
        let n = self.a[0].nrows();
        let m = self.b[0].ncols();
        if n == 0 || m == 0 {
            return Err(LmiError::InvalidInput("empty state or input".into()));
        }
        for (i, (ai, bi)) in self.a.iter().zip(&self.b).enumerate() {
            if ai.shape() != (n, n) || bi.shape() != (n, m) {
                return Err(LmiError::InvalidInput(format!(
                    "vertex {i}: A is {:?}, B is {:?}; expected ({n}, {n}) and ({n}, {m})",
                    ai.shape(),
                    bi.shape()
                )));
            }
            check_finite(&format!("A_{i}"), ai)?;
            check_finite(&format!("B_{i}"), bi)?;
        }
        Ok(())
    }

    /// State dimension `n`.
    pub fn nx(&self) -> usize {
        self.a[0].nrows()
    }

    /// Input dimension `m`.
    pub fn nu(&self) -> usize {
        self.b[0].ncols()
    }

    /// Number of vertices `2^p`.
    pub fn nvertices(&self) -> usize {
        self.a.len()
    }

    /// The blended `A(z) = sum_i w_i(z) A_i` (equals the model wherever it is
    /// multi-affine in the premises and `z` is within bounds).
    pub fn blend_a(&self, z: &[f64]) -> DMatrix<f64> {
        let w = weights(&self.premises, z);
        self.a
            .iter()
            .zip(&w)
            .fold(DMatrix::zeros(self.nx(), self.nx()), |acc, (ai, wi)| {
                acc + ai * *wi
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_convex_and_reproduce_multi_affine_models() {
        let premises = vec![
            Premise::new("a", -1.0, 2.0),
            Premise::new("b", 0.5, 3.0),
            Premise::new("c", -0.2, 0.3),
        ];
        // A(z) multi-affine: entries z1, z2 z3, z1 z2 z3
        let f = |z: &[f64]| {
            (
                DMatrix::from_row_slice(2, 2, &[z[0], 1.0, z[1] * z[2], z[0] * z[1] * z[2]]),
                DMatrix::from_row_slice(2, 1, &[0.0, 1.0 + z[1]]),
            )
        };
        let ts = TsModel::from_fn(premises.clone(), f).unwrap();
        assert_eq!(ts.nvertices(), 8);
        for z in [[0.3, 1.0, 0.0], [-1.0, 3.0, 0.3], [1.7, 2.2, -0.1]] {
            let w = weights(&premises, &z);
            assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            assert!((ts.blend_a(&z) - f(&z).0).abs().max() < 1e-12);
        }
        // vertex 5 = bits (1, 0, 1): z = (max a, min b, max c)
        assert_eq!(vertex_point(&premises, 5), vec![2.0, 0.5, 0.3]);
    }

    #[test]
    fn bad_bounds_and_shapes_are_rejected() {
        let e = TsModel::from_fn(vec![Premise::new("z", 1.0, 1.0)], |_| {
            (DMatrix::zeros(1, 1), DMatrix::zeros(1, 1))
        });
        assert!(matches!(e, Err(LmiError::InvalidInput(m)) if m.contains("min < max")));
        let e = TsModel::from_vertices(
            vec![],
            vec![DMatrix::zeros(2, 2)],
            vec![DMatrix::zeros(3, 1)],
        );
        assert!(e.is_err());
    }
}
