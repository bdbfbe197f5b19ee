//! The muscle paths' lengths and moment arms as piecewise Chebyshev interpolants in the
//! elbow angle: the fast path geometry.
//!
//! arm26 has one degree of freedom, so each musculotendon length `l_MT(theta)` and moment
//! arm `r(theta)` is a function of the angle alone, smooth between the angles where a
//! wrap starts or stops touching its path. The exact geometry ([`Arm26Model::path_geometry`]:
//! via points, wrap cylinders and ellipsoids, as OpenSim computes them) is two thirds of
//! a step's instructions, and the integrator evaluates it twice per step. A table built
//! once from it answers the same question with one Clenshaw recurrence per function.
//!
//! The table covers the joint's nominal range widened by [`MARGIN`] on each side (the
//! elbow is not clamped, and the paper's trajectory leaves the nominal range). It starts
//! from spans of at most [`MAX_WIDTH`]; on each piece it interpolates a muscle's length
//! and moment arm at the `DEGREE + 1` Chebyshev-Lobatto points and checks the
//! interpolant against the exact geometry half-way between them. A piece whose error
//! exceeds [`TOLERANCE`] is halved while it is wider than twice [`MIN_WIDTH`]; a piece
//! still failing then (a wrap's onset, where the moment arm jumps) is marked exact, and
//! so is a whole span whose pieces need more than [`MAX_FITS`] fits. There and outside
//! the table [`PathTable::eval`] answers `None`: the caller computes the exact geometry.
//! The check points are not the interpolation points, so the error measured there bounds
//! the interpolation error of smooth pieces to within a small factor (Trefethen,
//! "Approximation Theory and Approximation Practice", 2013, ch. 8: the Chebyshev
//! coefficients of an analytic function decay geometrically, so the error between nodes
//! is of the order of the first neglected coefficient); [`PathTable::max_error`] reports
//! the largest error found, and the tests measure the error at random angles.

use crate::model::Arm26Model;
use crate::path::PathState;
use crate::N_MUSCLES;

/// Polynomial degree per piece.
pub const DEGREE: usize = 16;
/// Largest interpolation error accepted at a piece's check points, for both the length
/// and the moment arm (m): 1e-13 m is about 4e-13 of arm26's shortest musculotendon
/// length and 1e-11 of its smallest moment arm in the range.
pub const TOLERANCE: f64 = 1e-13;
/// Widest piece (rad).
pub const MAX_WIDTH: f64 = 0.25;
/// Narrowest piece (rad): a failing piece no wider than twice this is computed exactly.
/// A wrap's onset makes arm26's triceps and brachialis moment arms jump (by up to
/// 1.8 cm), so the piece around each onset, 1 to 2 mrad wide, is computed exactly.
pub const MIN_WIDTH: f64 = 1e-3;
/// How far beyond the coordinate's nominal range the table reaches (rad).
pub const MARGIN: f64 = 1.0;
/// Most fits tried on one span of [`MAX_WIDTH`]: a span that needs more is computed
/// exactly. arm26's TRIlong, whose ellipsoid wrap is OpenSim's polyline approximation
/// of the surface path, has small jumps (up to 1e-9 m in length, 1e-7 m in moment
/// arm) every few hundredths of a radian above 1.24 rad; each costs about 16 fits.
pub const MAX_FITS: usize = 512;

/// The table of one muscle: piece `k` is `[breaks[k], breaks[k + 1]]`, with Chebyshev
/// coefficients of `(l_MT, r)` (`coef[j]`, degree `j`, the first and last halved) or
/// `None` where it is computed exactly.
#[derive(Debug, Clone)]
struct MuscleTable {
    breaks: Vec<f64>,
    pieces: Vec<Option<Box<Coefficients>>>,
}

type Coefficients = [[f64; 2]; DEGREE + 1];

/// The table of one model's path geometry (see the module documentation).
#[derive(Clone)]
pub struct PathTable {
    /// Per muscle (`None`: computed exactly everywhere).
    muscles: [Option<MuscleTable>; N_MUSCLES],
    range: [f64; 2],
    max_error: f64,
}

impl std::fmt::Debug for PathTable {
    /// Its size and accuracy, not its thousands of coefficients.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PathTable")
            .field("range", &self.range)
            .field("pieces", &self.pieces())
            .field("max_error", &self.max_error)
            .finish()
    }
}

impl PathTable {
    /// Builds the table from `model`'s exact path geometry (an empty table, every path
    /// exact, for a coordinate range that is not finite).
    pub fn build(model: &Arm26Model) -> Self {
        let [lo, hi] = model.forearm.range;
        let range = [lo - MARGIN, hi + MARGIN];
        let mut max_error: f64 = 0.0;
        let finite = range.iter().all(|x| x.is_finite()) && range[0] < range[1];
        let muscles = std::array::from_fn(|i| {
            if !finite {
                return None;
            }
            let exact = |theta: f64| {
                let p = model.muscle_path(i, theta);
                [p.length, p.moment_arm]
            };
            let mut t = MuscleTable {
                breaks: vec![range[0]],
                pieces: Vec::new(),
            };
            let n = ((range[1] - range[0]) / MAX_WIDTH).ceil().max(1.0) as usize;
            for k in 0..n {
                let a = range[0] + (range[1] - range[0]) * k as f64 / n as f64;
                let b = if k + 1 == n {
                    range[1]
                } else {
                    range[0] + (range[1] - range[0]) * (k + 1) as f64 / n as f64
                };
                let (pieces, mut err, mut fits) = (t.pieces.len(), 0.0, 0);
                if t.add(&exact, a, b, &mut err, &mut fits) {
                    max_error = max_error.max(err);
                } else {
                    // Over budget: the whole span is computed exactly.
                    t.pieces.truncate(pieces);
                    t.breaks.truncate(pieces + 1);
                    t.pieces.push(None);
                    t.breaks.push(b);
                }
            }
            // A muscle with no interpolated piece is computed exactly everywhere.
            t.pieces.iter().any(Option::is_some).then_some(t)
        });
        PathTable {
            muscles,
            range,
            max_error,
        }
    }

    /// `(l_MT, r)` of muscle `i` (`< N_MUSCLES`, else a panic) at `theta`, or `None`
    /// where it is computed exactly: outside the table, in an exact piece, for a muscle
    /// without a table.
    #[inline]
    pub fn eval(&self, i: usize, theta: f64) -> Option<PathState> {
        let t = self.muscles[i].as_ref()?;
        // Also false for NaN.
        if !(theta >= self.range[0] && theta <= self.range[1]) {
            return None;
        }
        let k = (t.breaks.partition_point(|&b| b <= theta) - 1).min(t.pieces.len() - 1);
        let coef = t.pieces[k].as_deref()?;
        let (a, b) = (t.breaks[k], t.breaks[k + 1]);
        let [length, moment_arm] = clenshaw(coef, (2.0 * theta - a - b) / (b - a));
        Some(PathState { length, moment_arm })
    }

    /// The angles it covers (rad).
    pub fn range(&self) -> [f64; 2] {
        self.range
    }

    /// Per muscle: its pieces, and how many of them are computed exactly (`None`: the
    /// muscle is computed exactly everywhere).
    pub fn pieces(&self) -> [Option<(usize, usize)>; N_MUSCLES] {
        std::array::from_fn(|i| {
            self.muscles[i].as_ref().map(|t| {
                let exact = t.pieces.iter().filter(|p| p.is_none()).count();
                (t.pieces.len(), exact)
            })
        })
    }

    /// The largest error found at the check points of the interpolated pieces (m).
    pub fn max_error(&self) -> f64 {
        self.max_error
    }
}

impl MuscleTable {
    /// Fits `[a, b]` (splitting it as needed) and appends its pieces, with the largest
    /// check-point error in `max`; `false` once `fits` exceeds [`MAX_FITS`].
    fn add(
        &mut self,
        exact: &impl Fn(f64) -> [f64; 2],
        a: f64,
        b: f64,
        max: &mut f64,
        fits: &mut usize,
    ) -> bool {
        *fits += 1;
        if *fits > MAX_FITS {
            return false;
        }
        let coef = fit(a, b, exact);
        let mut err: f64 = 0.0;
        for k in 0..DEGREE {
            let x = (std::f64::consts::PI * (k as f64 + 0.5) / DEGREE as f64).cos();
            let want = exact(0.5 * (a + b) + 0.5 * (b - a) * x);
            let got = clenshaw(&coef, x);
            for f in 0..2 {
                err = err.max((got[f] - want[f]).abs());
            }
        }
        if err <= TOLERANCE {
            *max = max.max(err);
            self.pieces.push(Some(Box::new(coef)));
            self.breaks.push(b);
            true
        } else if b - a > 2.0 * MIN_WIDTH {
            let m = 0.5 * (a + b);
            self.add(exact, a, m, max, fits) && self.add(exact, m, b, max, fits)
        } else {
            self.pieces.push(None);
            self.breaks.push(b);
            true
        }
    }
}

/// Chebyshev coefficients of the interpolant of `f` at the Lobatto points of `[a, b]`
/// (`x_k = cos(pi k / N)`), the first and last halved for [`clenshaw`].
fn fit(a: f64, b: f64, f: &impl Fn(f64) -> [f64; 2]) -> Coefficients {
    let n = DEGREE;
    let values: Vec<[f64; 2]> = (0..=n)
        .map(|k| {
            let x = (std::f64::consts::PI * k as f64 / n as f64).cos();
            // The end points exactly, so that neighbouring pieces meet at the same angle.
            let theta = match k {
                0 => b,
                k if k == n => a,
                _ => 0.5 * (a + b) + 0.5 * (b - a) * x,
            };
            f(theta)
        })
        .collect();
    let mut coef = [[0.0; 2]; DEGREE + 1];
    for (j, c) in coef.iter_mut().enumerate() {
        for (k, v) in values.iter().enumerate() {
            let w = if k == 0 || k == n { 0.5 } else { 1.0 };
            let t = (std::f64::consts::PI * (j * k) as f64 / n as f64).cos();
            for i in 0..2 {
                c[i] += w * t * v[i];
            }
        }
        let scale = if j == 0 || j == n {
            1.0 / n as f64
        } else {
            2.0 / n as f64
        };
        for ci in c.iter_mut() {
            *ci *= scale;
        }
    }
    coef
}

/// `sum_j coef[j] T_j(x)` for both functions (Clenshaw's recurrence).
#[inline]
fn clenshaw(coef: &Coefficients, x: f64) -> [f64; 2] {
    let (mut b1, mut b2) = ([0.0; 2], [0.0; 2]);
    for c in coef[1..].iter().rev() {
        let b0 = [
            c[0] + 2.0 * x * b1[0] - b2[0],
            c[1] + 2.0 * x * b1[1] - b2[1],
        ];
        b2 = b1;
        b1 = b0;
    }
    [
        coef[0][0] + x * b1[0] - b2[0],
        coef[0][1] + x * b1[1] - b2[1],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_exact_geometry_at_random_angles() {
        let model = Arm26Model::default();
        let table = PathTable::build(&model);
        assert!(table.max_error() <= TOLERANCE);
        let [lo, hi] = table.range();
        // A fixed-seed LCG: the same angles every run.
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut worst: f64 = 0.0;
        let mut answered = [0; N_MUSCLES];
        let n = 20_000;
        for _ in 0..n {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let theta = lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64);
            let g = model.path_geometry(theta);
            for i in 0..N_MUSCLES {
                if let Some(p) = table.eval(i, theta) {
                    answered[i] += 1;
                    worst = worst.max((p.length - g[i].length).abs());
                    worst = worst.max((p.moment_arm - g[i].moment_arm).abs());
                }
            }
        }
        eprintln!(
            "path table: pieces (all, exact) per muscle {:?}, check-point error {:.2e} m, \
             error at {n} random angles {worst:.2e} m, answered per muscle {answered:?}",
            table.pieces(),
            table.max_error()
        );
        assert!(worst <= 2.0 * TOLERANCE, "{worst:e}");
        // Every muscle is answered from the table at all but the angles next to a
        // wrap's onset (and TRIlong's jumps): 98 % for TRIlong, 99.9 % or more else.
        for (i, &a) in answered.iter().enumerate() {
            assert!(a > n * 97 / 100, "{}: {a}", crate::MUSCLES[i]);
        }
    }

    #[test]
    fn outside_its_range_and_for_nan_the_table_answers_nothing() {
        let model = Arm26Model::default();
        let table = PathTable::build(&model);
        let [lo, hi] = table.range();
        // BIClong: a smooth path over the whole range.
        assert!(table.eval(3, lo - 1e-9).is_none());
        assert!(table.eval(3, hi + 1e-9).is_none());
        assert!(table.eval(3, f64::NAN).is_none());
        assert!(table.eval(3, lo).is_some() && table.eval(3, hi).is_some());
    }

    /// The paper's tracking movement (bench_step's scenario: its excitations, a PD
    /// robot torque on th_d = 1.5 + 1.57 sin(t + 3 pi / 2), which leaves the nominal
    /// range) for 10 s with the exact paths and with the table.
    #[test]
    fn a_run_on_the_table_follows_the_exact_run() {
        let exact = Arm26Model::default();
        let table = exact
            .clone()
            .with_path_table(Some(std::sync::Arc::new(PathTable::build(&exact))));
        let excitation = |t: f64| {
            let s = 0.5 - 0.5 * f64::cos(t);
            let (flex, ext) = (0.02 + 0.12 * s, 0.01 + 0.02 * (1.0 - s));
            [ext, ext, ext, flex, flex, flex]
        };
        let mut a = exact.equilibrate(0.2, 0.0, &excitation(0.0)).unwrap();
        let mut b = a;
        let (mut worst, mut worst_dot): (f64, f64) = (0.0, 0.0);
        for k in 0..10_000 {
            let t = k as f64 * 1e-3;
            let w = t + 1.5 * std::f64::consts::PI;
            let (thd, thd_dot) = (1.57 * w.sin() + 1.5, 1.57 * w.cos());
            let input = |s: &crate::State| crate::Inputs {
                tau_robot: 60.0 * (thd - s.theta) + 6.0 * (thd_dot - s.theta_dot),
                excitation: excitation(t),
            };
            let (ua, ub) = (input(&a), input(&b));
            exact.advance(&mut a, 1e-3, &ua).unwrap();
            table.advance(&mut b, 1e-3, &ub).unwrap();
            worst = worst.max((a.theta - b.theta).abs());
            worst_dot = worst_dot.max((a.theta_dot - b.theta_dot).abs());
        }
        eprintln!(
            "exact and table runs: max |d theta| {worst:.2e} rad, max |d theta'| {worst_dot:.2e} rad/s; \
             steps {:?} and {:?}",
            (a.stats.accepted, a.stats.rejected),
            (b.stats.accepted, b.stats.rejected)
        );
        assert!(worst < 1e-13, "{worst:e}");
        // The same integration: the same accepted and rejected steps.
        assert_eq!(
            (a.stats.accepted, a.stats.rejected),
            (b.stats.accepted, b.stats.rejected)
        );
    }
}
