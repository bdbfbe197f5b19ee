//! Affine matrix expressions in the decision variables: the algebra LMIs are written in.
//!
//! A [`LinMat`] is a `rows x cols` matrix whose every entry is an affine function of the
//! scalar decision variables `x`:
//!
//! ```text
//! E(x)[r, c] = E0[r, c] + sum_v  E_v[r, c] x_v
//! ```
//!
//! Products with constant matrices (`A E`, `E A`), transposes and sums keep the form, so
//! an LMI such as `A X + B M + X A^T + M^T B^T + 2 alpha X` is written as it reads and
//! then handed to [`crate::sdp::Sdp::psd`]. Entries hold a short list of
//! `(variable, coefficient)` pairs: the matrices here are at most a few tens wide.

use nalgebra::DMatrix;

/// One affine entry: constant plus sparse linear part.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Affine {
    /// Constant term.
    pub constant: f64,
    /// `(variable index, coefficient)`, each variable at most once.
    pub terms: Vec<(usize, f64)>,
}

impl Affine {
    fn add_term(&mut self, var: usize, coef: f64) {
        if coef == 0.0 {
            return;
        }
        if let Some(t) = self.terms.iter_mut().find(|t| t.0 == var) {
            t.1 += coef;
        } else {
            self.terms.push((var, coef));
        }
    }

    fn add_scaled(&mut self, other: &Affine, s: f64) {
        if s == 0.0 {
            return;
        }
        self.constant += s * other.constant;
        for &(v, c) in &other.terms {
            self.add_term(v, s * c);
        }
    }

    /// The affine function `c + sum coef * x_var`.
    pub fn new(constant: f64, terms: &[(usize, f64)]) -> Self {
        let mut a = Affine {
            constant,
            terms: Vec::with_capacity(terms.len()),
        };
        for &(v, c) in terms {
            a.add_term(v, c);
        }
        a
    }

    /// `self + s * other`.
    pub fn plus(&self, other: &Affine, s: f64) -> Affine {
        let mut a = self.clone();
        a.add_scaled(other, s);
        a
    }

    /// Value at the point `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(v, c)| c * x[v]).sum::<f64>()
    }
}

/// A matrix of affine expressions (column-major entries).
#[derive(Debug, Clone, PartialEq)]
pub struct LinMat {
    rows: usize,
    cols: usize,
    entries: Vec<Affine>,
}

impl LinMat {
    /// The zero `rows x cols` expression.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        LinMat {
            rows,
            cols,
            entries: vec![Affine::default(); rows * cols],
        }
    }

    /// A constant matrix.
    pub fn constant(m: &DMatrix<f64>) -> Self {
        let mut e = LinMat::zeros(m.nrows(), m.ncols());
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                e.entries[i + j * m.nrows()].constant = m[(i, j)];
            }
        }
        e
    }

    /// A symmetric `n x n` matrix variable using the `n (n + 1) / 2` variables starting at
    /// `first`, column by column over the upper triangle.
    pub fn symmetric(n: usize, first: usize) -> Self {
        let mut e = LinMat::zeros(n, n);
        for j in 0..n {
            for i in 0..=j {
                let v = first + j * (j + 1) / 2 + i;
                e.entries[i + j * n].add_term(v, 1.0);
                e.entries[j + i * n].terms = e.entries[i + j * n].terms.clone();
            }
        }
        e
    }

    /// A full `rows x cols` matrix variable using `rows * cols` variables from `first`,
    /// column-major.
    pub fn full(rows: usize, cols: usize, first: usize) -> Self {
        let mut e = LinMat::zeros(rows, cols);
        for (k, a) in e.entries.iter_mut().enumerate() {
            a.add_term(first + k, 1.0);
        }
        e
    }

    /// The `n x n` identity times a scalar variable `var` (e.g. `t I`).
    pub fn scalar_identity(n: usize, var: usize, scale: f64) -> Self {
        let mut e = LinMat::zeros(n, n);
        for i in 0..n {
            e.entries[i + i * n].add_term(var, scale);
        }
        e
    }

    /// Diagonal matrix `diag(coeffs) * x_var`.
    pub fn diag_var(coeffs: &[f64], var: usize) -> Self {
        let n = coeffs.len();
        let mut e = LinMat::zeros(n, n);
        for (i, &c) in coeffs.iter().enumerate() {
            e.entries[i + i * n].add_term(var, c);
        }
        e
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// Entry `(i, j)`.
    pub fn at(&self, i: usize, j: usize) -> &Affine {
        &self.entries[i + j * self.rows]
    }

    /// Transpose.
    pub fn t(&self) -> Self {
        let mut e = LinMat::zeros(self.cols, self.rows);
        for j in 0..self.cols {
            for i in 0..self.rows {
                e.entries[j + i * self.cols] = self.at(i, j).clone();
            }
        }
        e
    }

    /// `self + other`.
    pub fn add(&self, other: &LinMat) -> Self {
        self.add_scaled(other, 1.0)
    }

    /// `self + s * other`.
    pub fn add_scaled(&self, other: &LinMat, s: f64) -> Self {
        assert_eq!(
            (self.rows, self.cols),
            (other.rows, other.cols),
            "shape mismatch"
        );
        let mut e = self.clone();
        for (a, b) in e.entries.iter_mut().zip(&other.entries) {
            a.add_scaled(b, s);
        }
        e
    }

    /// `s * self`.
    pub fn scale(&self, s: f64) -> Self {
        LinMat::zeros(self.rows, self.cols).add_scaled(self, s)
    }

    /// `M * self` for a constant `M`.
    pub fn premul(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(m.ncols(), self.rows, "shape mismatch in premul");
        let mut e = LinMat::zeros(m.nrows(), self.cols);
        for j in 0..self.cols {
            for i in 0..m.nrows() {
                let mut acc = Affine::default();
                for l in 0..self.rows {
                    acc.add_scaled(self.at(l, j), m[(i, l)]);
                }
                e.entries[i + j * m.nrows()] = acc;
            }
        }
        e
    }

    /// `self * M` for a constant `M`.
    pub fn postmul(&self, m: &DMatrix<f64>) -> Self {
        self.t().premul(&m.transpose()).t()
    }

    /// `self + self^T` (the "sym" operator, `He(E)`).
    pub fn he(&self) -> Self {
        self.add(&self.t())
    }

    /// Block matrix `[[a, b], [c, d]]`.
    pub fn block2(a: &LinMat, b: &LinMat, c: &LinMat, d: &LinMat) -> Self {
        assert!(a.rows == b.rows && c.rows == d.rows && a.cols == c.cols && b.cols == d.cols);
        let (r, cl) = (a.rows + c.rows, a.cols + b.cols);
        let mut e = LinMat::zeros(r, cl);
        for (blk, r0, c0) in [
            (a, 0, 0),
            (b, 0, a.cols),
            (c, a.rows, 0),
            (d, a.rows, a.cols),
        ] {
            for j in 0..blk.cols {
                for i in 0..blk.rows {
                    e.entries[(r0 + i) + (c0 + j) * r] = blk.at(i, j).clone();
                }
            }
        }
        e
    }

    /// Numerical value at `x`.
    pub fn eval(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| self.at(i, j).eval(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_and_transposes_evaluate_like_matrices() {
        // X symmetric 2x2 from vars 0..3, M 1x2 from vars 3..5
        let x = LinMat::symmetric(2, 0);
        let m = LinMat::full(1, 2, 3);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.5]);
        let e = x.premul(&a).add(&m.premul(&b)).he().add_scaled(&x, 4.0);
        let vals = [2.0, 0.5, 3.0, -1.0, 0.25];
        let xv = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 3.0]);
        let mv = DMatrix::from_row_slice(1, 2, &[-1.0, 0.25]);
        let want = &a * &xv + &b * &mv;
        let want = &want + want.transpose() + &xv * 4.0;
        assert!((e.eval(&vals) - want).abs().max() < 1e-14);
        let p = x.postmul(&a);
        assert!((p.eval(&vals) - &xv * &a).abs().max() < 1e-14);
    }
}
