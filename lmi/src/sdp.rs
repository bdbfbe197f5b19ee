//! A small semidefinite-program builder on Clarabel.
//!
//! Problems are stated as
//!
//! ```text
//! minimize    c^T x
//! subject to  E_j(x) >= 0   (positive semidefinite), j = 1..J
//!             a_i(x) >= 0   (scalar affine rows),  s_l(x) in SOC (second-order cones)
//! ```
//!
//! with each `E_j` a symmetric [`LinMat`]. Clarabel's standard form is
//! `min q^T x  s.t.  A x + s = b,  s in K`; an LMI `E0 + sum_v x_v E_v >= 0` becomes one
//! PSD-triangle cone with `s = svec(E(x))`, i.e. `b = svec(E0)`, `A[:, v] = -svec(E_v)`,
//! where `svec` stacks the upper triangle column by column and multiplies off-diagonal
//! entries by `sqrt(2)` (Clarabel's convention, which makes `svec` an isometry). A 2x2
//! LMI is the exception: it becomes the equivalent second-order cone (see
//! [`Sdp::solve_with`]).
//!
//! [`Sdp::solve`] checks the solver status: only `Solved` is accepted as a solution and
//! `AlmostSolved` is accepted too but flagged, because the callers re-verify every
//! result by eigenvalues anyway; infeasibility certificates are reported as such.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::linexpr::{Affine, LinMat};

/// Tolerance of [`Sdp::solve`]: every result is re-verified with a margin, so `1e-7` is
/// plenty.
pub const TIGHT_TOLERANCE: f64 = 1e-7;

/// Feasibility tolerances below this get Clarabel's iterative refinement (see
/// [`Sdp::solve_with`]).
pub const REFINE_BELOW: f64 = 1e-6;

/// The decision variables and LMIs of one SDP.
#[derive(Debug, Clone, Default)]
pub struct Sdp {
    nvars: usize,
    cost: Vec<f64>,
    blocks: Vec<LinMat>,
    nonneg: Vec<crate::linexpr::Affine>,
    soc: Vec<Vec<crate::linexpr::Affine>>,
}

/// What Clarabel concluded.
#[derive(Debug, Clone, PartialEq)]
pub enum SdpOutcome {
    /// A solution (`x`, and whether it is only of reduced accuracy).
    Solved {
        /// Values of the decision variables.
        x: Vec<f64>,
        /// Clarabel said `AlmostSolved` rather than `Solved`.
        reduced_accuracy: bool,
        /// Interior-point iterations Clarabel took.
        iterations: u32,
    },
    /// Clarabel found a certificate that the LMIs have no solution.
    Infeasible,
    /// Anything else (iteration limit, numerical error, unbounded...), with the status.
    Failed(String),
}

impl Sdp {
    /// An empty problem.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserve `count` new scalar variables; returns the index of the first.
    pub fn vars(&mut self, count: usize) -> usize {
        let first = self.nvars;
        self.nvars += count;
        self.cost.resize(self.nvars, 0.0);
        first
    }

    /// Reserve a symmetric `n x n` matrix variable.
    pub fn sym(&mut self, n: usize) -> LinMat {
        let first = self.vars(n * (n + 1) / 2);
        LinMat::symmetric(n, first)
    }

    /// Reserve a full `rows x cols` matrix variable.
    pub fn full(&mut self, rows: usize, cols: usize) -> LinMat {
        let first = self.vars(rows * cols);
        LinMat::full(rows, cols, first)
    }

    /// Add `c` to the objective coefficient of variable `var`.
    pub fn cost(&mut self, var: usize, c: f64) {
        self.cost[var] += c;
    }

    /// Add the objective `trace(E)` of a matrix expression.
    pub fn cost_trace(&mut self, e: &LinMat) {
        for i in 0..e.nrows().min(e.ncols()) {
            for (cost, &c) in self.cost.iter_mut().zip(e.coefficients(i, i).1) {
                *cost += c;
            }
        }
    }

    /// Require `E(x)` positive semidefinite. Only the upper triangle of `E` is used, so
    /// `E` must be symmetric by construction (callers build it with [`LinMat::he`] or
    /// symmetric blocks).
    pub fn psd(&mut self, e: LinMat) {
        assert_eq!(e.nrows(), e.ncols(), "an LMI must be square");
        assert!(
            e.width() <= self.nvars,
            "an LMI in variables not reserved here"
        );
        self.blocks.push(e);
    }

    /// Require the scalar affine expression `e(x) >= 0` (a non-negative-orthant row:
    /// far cheaper than a PSD cone, used for bounds on entries).
    pub fn nonneg(&mut self, e: crate::linexpr::Affine) {
        self.nonneg.push(e);
    }

    /// Require `e[0](x) >= ||(e[1](x), ..., e[k](x))||_2` (a second-order cone).
    pub fn soc(&mut self, e: Vec<crate::linexpr::Affine>) {
        assert!(
            !e.is_empty(),
            "a second-order cone needs at least one entry"
        );
        self.soc.push(e);
    }

    /// Number of scalar variables.
    pub fn nvars(&self) -> usize {
        self.nvars
    }

    /// Solve with Clarabel (quiet) to the tight tolerance [`TIGHT_TOLERANCE`].
    pub fn solve(&self) -> SdpOutcome {
        self.solve_to(TIGHT_TOLERANCE)
    }

    /// [`Self::solve_with`] with every tolerance at `tolerance`.
    pub fn solve_to(&self, tolerance: f64) -> SdpOutcome {
        self.solve_with(tolerance, tolerance)
    }

    /// Solve with Clarabel (quiet), stopping when the primal and dual residuals are
    /// below `feasibility` (Clarabel's `tol_feas`) and the duality gap, absolute or
    /// relative, below `gap` (`tol_gap_abs`, `tol_gap_rel`). Its infeasibility tolerances
    /// stay at their defaults, so [`SdpOutcome::Infeasible`] means the same at any
    /// tolerance.
    ///
    /// Below [`REFINE_BELOW`] (of `feasibility`) Clarabel refines each solution of its
    /// linear systems iteratively (to `1e-13`, its default); a looser solve skips that (a
    /// fifth of the instructions of the two elbow designs), since its interior-point
    /// iteration stops orders of magnitude above what refinement buys (the callers
    /// re-verify every result and fall back to a tight solve).
    ///
    /// A 2x2 block `[[a, b], [b, c]] >= 0` goes to Clarabel as the second-order cone
    /// `a + c >= ||(a - c, 2 b)||`, the same set (`(a + c)^2 - (a - c)^2 - 4 b^2 = 4 det`)
    /// with the same barrier up to a constant, at a fraction of a PSD cone's cost per
    /// iteration (the PDC controller's LMIs on two states are all 2x2).
    pub fn solve_with(&self, feasibility: f64, gap: f64) -> SdpOutcome {
        let sqrt2 = std::f64::consts::SQRT_2;
        let mut rows = Rows::new(self.nvars);
        let mut cones = Vec::with_capacity(self.blocks.len() + 1);
        for a in &self.nonneg {
            rows.push_affine(a);
        }
        if !self.nonneg.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.nonneg.len()));
        }
        for cone in &self.soc {
            for a in cone {
                rows.push_affine(a);
            }
            cones.push(SupportedConeT::SecondOrderConeT(cone.len()));
        }
        // [[a, b], [b, c]] >= 0  as  (a + c, a - c, 2 b) in the second-order cone
        for e in self.blocks.iter().filter(|e| e.nrows() == 2) {
            let ((a0, a), (b0, b), (c0, c)) = (
                e.coefficients(0, 0),
                e.coefficients(0, 1),
                e.coefficients(1, 1),
            );
            let w = e.width();
            rows.push_with(a0 + c0, w, |v| a[v] + c[v]);
            rows.push_with(a0 - c0, w, |v| a[v] - c[v]);
            rows.push_with(2.0 * b0, w, |v| 2.0 * b[v]);
            cones.push(SupportedConeT::SecondOrderConeT(3));
        }
        for e in self.blocks.iter().filter(|e| e.nrows() != 2) {
            let n = e.nrows();
            for c in 0..n {
                for r in 0..=c {
                    let (c0, coefs) = e.coefficients(r, c);
                    let s = if r == c { 1.0 } else { sqrt2 };
                    rows.push_with(s * c0, e.width(), |v| s * coefs[v]);
                }
            }
            cones.push(SupportedConeT::PSDTriangleConeT(n));
        }
        let (a, b) = rows.into_clarabel();
        let p = CscMatrix::zeros((self.nvars, self.nvars));
        let settings = match DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .tol_gap_abs(gap)
            .tol_gap_rel(gap)
            .tol_feas(feasibility)
            .iterative_refinement_enable(feasibility < REFINE_BELOW)
            .build()
        {
            Ok(s) => s,
            Err(e) => return SdpOutcome::Failed(format!("settings: {e}")),
        };
        let mut solver = match DefaultSolver::new(&p, &self.cost, &a, &b, &cones, settings) {
            Ok(s) => s,
            Err(e) => return SdpOutcome::Failed(format!("setup: {e}")),
        };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => SdpOutcome::Solved {
                x: solver.solution.x.clone(),
                reduced_accuracy: solver.solution.status == SolverStatus::AlmostSolved,
                iterations: solver.info.iterations,
            },
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                SdpOutcome::Infeasible
            }
            other => SdpOutcome::Failed(format!("Clarabel status {other:?}")),
        }
    }
}

/// The rows of Clarabel's `A x + s = b` as they are built, dense and row-major: a row
/// `s = r(x)` of an affine `r(x) = r0 + sum_v r_v x_v` is `b = r0`, `A[row, v] = -r_v`.
struct Rows {
    nvars: usize,
    /// `m x nvars`, row-major: `-r_v` of every row.
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn new(nvars: usize) -> Self {
        Rows {
            nvars,
            a: Vec::new(),
            b: Vec::new(),
        }
    }

    /// A row with constant `r0` and coefficient `coef(v)` for each variable `v` below
    /// `width` (the others have none).
    fn push_with(&mut self, r0: f64, width: usize, coef: impl Fn(usize) -> f64) {
        let start = self.a.len();
        self.a.resize(start + self.nvars, 0.0);
        self.b.push(r0);
        for (v, x) in self.a[start..start + width].iter_mut().enumerate() {
            *x = -coef(v);
        }
    }

    fn push_affine(&mut self, r: &Affine) {
        let start = self.a.len();
        self.a.resize(start + self.nvars, 0.0);
        self.b.push(r.constant);
        for &(v, c) in &r.terms {
            self.a[start + v] = -c;
        }
    }

    /// `A` in compressed columns (zeros dropped) and `b`.
    fn into_clarabel(self) -> (CscMatrix<f64>, Vec<f64>) {
        let (n, m) = (self.nvars, self.b.len());
        let mut colptr = Vec::with_capacity(n + 1);
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        colptr.push(0);
        for v in 0..n {
            for r in 0..m {
                let x = self.a[r * n + v];
                if x != 0.0 {
                    rowval.push(r);
                    nzval.push(x);
                }
            }
            colptr.push(rowval.len());
        }
        (CscMatrix::new(m, n, colptr, rowval, nzval), self.b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// `min t  s.t.  t I - S >= 0`, whose optimum is `lambda_max(S)`.
    fn lambda_max_by_sdp(s: &DMatrix<f64>) -> f64 {
        let n = s.nrows();
        let mut sdp = Sdp::new();
        let t = sdp.vars(1);
        sdp.cost(t, 1.0);
        sdp.psd(LinMat::scalar_identity(n, t, 1.0).add_scaled(&LinMat::constant(s), -1.0));
        let SdpOutcome::Solved { x, .. } = sdp.solve() else {
            panic!("not solved");
        };
        x[t]
    }

    /// Largest eigenvalue of a symmetric matrix as an SDP with known optimum. Size 5
    /// exercises Clarabel's BLAS/LAPACK path (cones of size >= 4), i.e. the linalg
    /// crates.
    #[test]
    fn lambda_max_sdp_matches_eigenvalues() {
        let s = DMatrix::from_fn(5, 5, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 + (i + j) as f64 * 0.1
        });
        let s = &s + s.transpose();
        let (got, lmax) = (lambda_max_by_sdp(&s), s.symmetric_eigenvalues().max());
        assert!(
            (got - lmax).abs() < 1e-6 * lmax.abs().max(1.0),
            "{got} vs {lmax}"
        );
    }

    /// Nearest correlation-like problem with a closed form: `min trace(X)` subject to
    /// `X >= S` has optimum `X = S` when `S` is PSD... use `X >= S` and `X >= I`:
    /// for diagonal `S` the optimum is `max(S_ii, 1)` on the diagonal.
    #[test]
    fn two_cones_diagonal_optimum() {
        let d = [0.5, 2.0, 3.0, 0.1, 1.5, 4.0];
        let s = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&d));
        let mut sdp = Sdp::new();
        let x = sdp.sym(6);
        sdp.cost_trace(&x);
        sdp.psd(x.add_scaled(&LinMat::constant(&s), -1.0));
        sdp.psd(x.add_scaled(&LinMat::constant(&DMatrix::identity(6, 6)), -1.0));
        let SdpOutcome::Solved { x: v, .. } = sdp.solve() else {
            panic!("not solved");
        };
        let xv = x.eval(&v);
        let want: f64 = d.iter().map(|&di| di.max(1.0)).sum();
        assert!((xv.trace() - want).abs() < 1e-5, "{} vs {want}", xv.trace());
    }

    /// A 2x2 block goes to Clarabel as a second-order cone: the same optimum
    /// (`lambda_max` of a 2x2 matrix, with an off-diagonal entry so that the cone's
    /// `2 b` matters).
    #[test]
    fn two_by_two_block_as_a_second_order_cone_keeps_the_optimum() {
        let s = DMatrix::from_row_slice(2, 2, &[1.0, 2.5, 2.5, -3.0]);
        let (got, lmax) = (lambda_max_by_sdp(&s), s.symmetric_eigenvalues().max());
        assert!((got - lmax).abs() < 1e-6 * lmax.abs(), "{got} vs {lmax}");
    }

    #[test]
    fn infeasible_lmi_is_reported() {
        // X >= I and X <= 0.5 I, as second-order cones (2x2) and as PSD cones (4x4)
        for n in [2, 4] {
            let mut sdp = Sdp::new();
            let x = sdp.sym(n);
            let eye = LinMat::constant(&DMatrix::identity(n, n));
            sdp.psd(x.add_scaled(&eye, -1.0));
            sdp.psd(eye.scale(0.5).add_scaled(&x, -1.0));
            assert_eq!(sdp.solve(), SdpOutcome::Infeasible, "size {n}");
        }
    }
}
