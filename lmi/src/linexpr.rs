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
//! then handed to [`crate::sdp::Sdp::psd`]. A [`LinMat`] stores every entry's
//! coefficients densely (the matrices here are at most a few tens wide, over at most a
//! few hundred variables); a scalar [`Affine`] keeps only its non-zero terms.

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

    /// Value at the point `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(v, c)| c * x[v]).sum::<f64>()
    }
}

/// A matrix of affine expressions, stored densely: entry `(i, j)` holds its constant and
/// the coefficients of the variables `x_0 .. x_{width-1}` it may involve, in one flat
/// column-major array.
///
/// Dense because the LMIs are small and their entries involve most of the variables of
/// their block (a product `A X` mixes a whole column of `X`): one allocation per
/// expression instead of one per entry, and a product with a constant matrix is plain
/// scaled additions of coefficient rows. The sums run over the same terms in the same
/// order as a sparse representation would, so the coefficients are the same numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct LinMat {
    rows: usize,
    cols: usize,
    /// Variables `0..width` may have non-zero coefficients.
    width: usize,
    /// Entry `k = i + j rows` occupies `data[k (width + 1) ..][.. width + 1]`: its
    /// constant, then the coefficient of each variable.
    data: Vec<f64>,
}

impl LinMat {
    /// The zero `rows x cols` expression.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self::zeros_wide(rows, cols, 0)
    }

    fn zeros_wide(rows: usize, cols: usize, width: usize) -> Self {
        LinMat {
            rows,
            cols,
            width,
            data: vec![0.0; rows * cols * (width + 1)],
        }
    }

    /// Length of one entry's slice (constant and coefficients).
    fn stride(&self) -> usize {
        self.width + 1
    }

    /// The constant and coefficients of entry `k` (column-major index).
    fn entry(&self, k: usize) -> &[f64] {
        let s = self.stride();
        &self.data[k * s..(k + 1) * s]
    }

    fn entry_mut(&mut self, k: usize) -> &mut [f64] {
        let s = self.stride();
        &mut self.data[k * s..(k + 1) * s]
    }

    /// A constant matrix.
    pub fn constant(m: &DMatrix<f64>) -> Self {
        let mut e = LinMat::zeros(m.nrows(), m.ncols());
        // column-major on both sides, width 0: one value per entry
        e.data.copy_from_slice(m.as_slice());
        e
    }

    /// A symmetric `n x n` matrix variable using the `n (n + 1) / 2` variables starting at
    /// `first`, column by column over the upper triangle.
    pub fn symmetric(n: usize, first: usize) -> Self {
        let mut e = LinMat::zeros_wide(n, n, first + n * (n + 1) / 2);
        for j in 0..n {
            for i in 0..=j {
                let v = first + j * (j + 1) / 2 + i;
                e.entry_mut(i + j * n)[1 + v] = 1.0;
                e.entry_mut(j + i * n)[1 + v] = 1.0;
            }
        }
        e
    }

    /// A full `rows x cols` matrix variable using `rows * cols` variables from `first`,
    /// column-major.
    pub fn full(rows: usize, cols: usize, first: usize) -> Self {
        let mut e = LinMat::zeros_wide(rows, cols, first + rows * cols);
        for k in 0..rows * cols {
            e.entry_mut(k)[1 + first + k] = 1.0;
        }
        e
    }

    /// The `n x n` identity times a scalar variable `var` (e.g. `t I`).
    pub fn scalar_identity(n: usize, var: usize, scale: f64) -> Self {
        LinMat::diag_var(&vec![scale; n], var)
    }

    /// Diagonal matrix `diag(coeffs) * x_var`.
    pub fn diag_var(coeffs: &[f64], var: usize) -> Self {
        let n = coeffs.len();
        let mut e = LinMat::zeros_wide(n, n, var + 1);
        for (i, &c) in coeffs.iter().enumerate() {
            e.entry_mut(i + i * n)[1 + var] = c;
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

    /// Variables `0..width()` may appear in the entries (the others do not).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Entry `(i, j)` as its constant and the coefficients of `x_0 .. x_{width-1}`.
    pub fn coefficients(&self, i: usize, j: usize) -> (f64, &[f64]) {
        let e = self.entry(i + j * self.rows);
        (e[0], &e[1..])
    }

    /// Entry `(i, j)` as a sparse [`Affine`] (its non-zero coefficients).
    pub fn at(&self, i: usize, j: usize) -> Affine {
        let (constant, coefs) = self.coefficients(i, j);
        Affine {
            constant,
            terms: coefs
                .iter()
                .enumerate()
                .filter(|&(_, &c)| c != 0.0)
                .map(|(v, &c)| (v, c))
                .collect(),
        }
    }

    /// The same expression with room for variables `0..width` (`width >= self.width`).
    fn widened(&self, width: usize) -> Self {
        if width == self.width {
            return self.clone();
        }
        let mut e = LinMat::zeros_wide(self.rows, self.cols, width);
        let (s, t) = (self.stride(), e.stride());
        for (dst, src) in e.data.chunks_exact_mut(t).zip(self.data.chunks_exact(s)) {
            dst[..s].copy_from_slice(src);
        }
        e
    }

    /// Transpose.
    pub fn t(&self) -> Self {
        let mut e = LinMat::zeros_wide(self.cols, self.rows, self.width);
        for j in 0..self.cols {
            for i in 0..self.rows {
                e.entry_mut(j + i * self.cols)
                    .copy_from_slice(self.entry(i + j * self.rows));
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
        let mut e = self.widened(self.width.max(other.width));
        if s != 0.0 {
            let (t, o) = (e.stride(), other.stride());
            for (dst, src) in e.data.chunks_exact_mut(t).zip(other.data.chunks_exact(o)) {
                axpy(&mut dst[..o], s, src);
            }
        }
        e
    }

    /// `s * self`.
    pub fn scale(&self, s: f64) -> Self {
        let mut e = self.clone();
        for x in &mut e.data {
            *x *= s;
        }
        e
    }

    /// `M * self` for a constant `M`.
    pub fn premul(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(m.ncols(), self.rows, "shape mismatch in premul");
        let mut e = LinMat::zeros_wide(m.nrows(), self.cols, self.width);
        for j in 0..self.cols {
            for i in 0..m.nrows() {
                let dst = e.entry_mut(i + j * m.nrows());
                for l in 0..self.rows {
                    axpy(dst, m[(i, l)], self.entry(l + j * self.rows));
                }
            }
        }
        e
    }

    /// `self * M` for a constant `M`.
    pub fn postmul(&self, m: &DMatrix<f64>) -> Self {
        assert_eq!(self.cols, m.nrows(), "shape mismatch in postmul");
        let mut e = LinMat::zeros_wide(self.rows, m.ncols(), self.width);
        for j in 0..m.ncols() {
            for i in 0..self.rows {
                let dst = e.entry_mut(i + j * self.rows);
                for l in 0..self.cols {
                    axpy(dst, m[(l, j)], self.entry(i + l * self.rows));
                }
            }
        }
        e
    }

    /// `self + self^T` (the "sym" operator, `He(E)`).
    pub fn he(&self) -> Self {
        assert_eq!(self.rows, self.cols, "He(E) of a non-square expression");
        let n = self.rows;
        let mut e = self.clone();
        for j in 0..n {
            for i in 0..n {
                axpy(e.entry_mut(i + j * n), 1.0, self.entry(j + i * n));
            }
        }
        e
    }

    /// Block matrix `[[a, b], [c, d]]`.
    pub fn block2(a: &LinMat, b: &LinMat, c: &LinMat, d: &LinMat) -> Self {
        assert!(a.rows == b.rows && c.rows == d.rows && a.cols == c.cols && b.cols == d.cols);
        let (r, cl) = (a.rows + c.rows, a.cols + b.cols);
        let width = a.width.max(b.width).max(c.width).max(d.width);
        let mut e = LinMat::zeros_wide(r, cl, width);
        for (blk, r0, c0) in [
            (a, 0, 0),
            (b, 0, a.cols),
            (c, a.rows, 0),
            (d, a.rows, a.cols),
        ] {
            for j in 0..blk.cols {
                for i in 0..blk.rows {
                    let src = blk.entry(i + j * blk.rows);
                    e.entry_mut((r0 + i) + (c0 + j) * r)[..src.len()].copy_from_slice(src);
                }
            }
        }
        e
    }

    /// Numerical value at `x` (which must cover the variables `0..width()`).
    pub fn eval(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| {
            let (c, coefs) = self.coefficients(i, j);
            c + coefs.iter().zip(x).map(|(a, b)| a * b).sum::<f64>()
        })
    }
}

/// `dst += s * src` over `src.len()` leading entries of `dst`; nothing when `s == 0`.
fn axpy(dst: &mut [f64], s: f64, src: &[f64]) {
    if s == 0.0 {
        return;
    }
    for (d, &v) in dst.iter_mut().zip(src) {
        *d += s * v;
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

    #[test]
    fn expressions_of_different_widths_combine() {
        // x: vars 0..3 (width 3); m: vars 3..5 (width 5); a constant has width 0
        let x = LinMat::symmetric(2, 0);
        let m = LinMat::full(2, 2, 3);
        let c = LinMat::constant(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]));
        assert_eq!((x.width(), m.width(), c.width()), (3, 7, 0));
        let e = c.add_scaled(&x, 2.0).add(&m).scale(-0.5);
        assert_eq!(e.width(), 7);
        let vals = [1.0, -2.0, 0.5, 3.0, 4.0, 5.0, 6.0];
        let xv = DMatrix::from_row_slice(2, 2, &[1.0, -2.0, -2.0, 0.5]);
        let mv = DMatrix::from_row_slice(2, 2, &[3.0, 5.0, 4.0, 6.0]);
        let cv = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let want = (&cv + &xv * 2.0 + &mv) * -0.5;
        assert!((e.eval(&vals) - &want).abs().max() < 1e-14);
        // He and the block matrix keep every entry's variables
        let he = m.he();
        assert!((he.eval(&vals) - (&mv + mv.transpose())).abs().max() < 1e-14);
        let blk = LinMat::block2(&x, &m, &c, &e);
        assert_eq!((blk.nrows(), blk.ncols(), blk.width()), (4, 4, 7));
        let bv = blk.eval(&vals);
        assert_eq!(bv.view((0, 2), (2, 2)), mv);
        assert!((bv.view((2, 2), (2, 2)) - &want).abs().max() < 1e-14);
        // the sparse view of an entry lists its non-zero coefficients only
        let entry = e.at(0, 1);
        assert_eq!(entry.constant, -1.0);
        assert_eq!(entry.terms, vec![(1, -1.0), (5, -0.5)]);
    }
}
