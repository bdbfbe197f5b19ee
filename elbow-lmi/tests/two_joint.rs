//! Section III on a planar 2-joint arm (shoulder and elbow) hanging under gravity:
//! `M(q) = [[a1 + 2 a2 cos q2, a3 + a2 cos q2], [a3 + a2 cos q2, a3]]`,
//! `G(q) = g [k1 sin q1 + k2 sin(q1 + q2), k2 sin(q1 + q2)]` (angles from the downward
//! vertical), Coriolis terms neglected in this test (slow motion), so `N_2 = N_q' = 0`.

use elbow_lmi::njoint::{observer_output, observer_vertices, tracking_error_model, JointBlocks};
use lmi::check::{certify, controller_conditions, observer_conditions};
use lmi::controller::{ControllerProblem, Objective};
use lmi::observer::ObserverProblem;
use lmi::pdc::Pairing;
use lmi::ts::Premise;
use nalgebra::{DMatrix, Matrix2};

struct Arm {
    a1: f64,
    a2: f64,
    a3: f64,
    k1: f64,
    k2: f64,
    g: f64,
}

impl Arm {
    fn new() -> Self {
        let (m1, l1, lc1, i1) = (2.0, 0.30, 0.15, 0.025);
        let (m2, lc2, i2) = (1.5, 0.18, 0.02);
        Arm {
            a1: i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2),
            a2: m2 * l1 * lc2,
            a3: i2 + m2 * lc2 * lc2,
            k1: m1 * lc1 + m2 * l1,
            k2: m2 * lc2,
            g: 9.81,
        }
    }
    fn minv(&self, q2: f64) -> Matrix2<f64> {
        let c = q2.cos();
        Matrix2::new(
            self.a1 + 2.0 * self.a2 * c,
            self.a3 + self.a2 * c,
            self.a3 + self.a2 * c,
            self.a3,
        )
        .try_inverse()
        .unwrap()
    }
    /// `N_1` for sector values `s1 = (sin qd1 - sin q1)/e1`, `s12 = (sin(qd1+qd2) - sin(q1+q2))/(e1+e2)`.
    fn n1(&self, s1: f64, s12: f64) -> DMatrix<f64> {
        let (k1, k2, g) = (self.k1, self.k2, self.g);
        DMatrix::from_row_slice(
            2,
            2,
            &[
                g * (k1 * s1 + k2 * s12),
                g * k2 * s12,
                g * k2 * s12,
                g * k2 * s12,
            ],
        )
    }
}

/// Premises: `c = cos q2` and `zeta = 1 / det M(q2)` over `q2 in [0.1, 2.4]`, so that
/// `M^-1 = zeta adj(M(c))` is affine in each (and positive definite at every vertex), and
/// two sector functions in `[-1, 1]`.
fn premises(arm: &Arm) -> Vec<Premise> {
    let (c_lo, c_hi) = ((2.4f64).cos(), (0.1f64).cos());
    let det = |c: f64| arm.a1 * arm.a3 - arm.a3 * arm.a3 - arm.a2 * arm.a2 * c * c;
    // det is concave in c with its maximum at c = 0 (inside the range)
    let zeta_lo = 1.0 / det(0.0);
    let zeta_hi = 1.0 / det(c_lo).min(det(c_hi));
    vec![
        Premise::new("cos q2", c_lo, c_hi),
        Premise::new("1/det M", zeta_lo, zeta_hi),
        Premise::new("sector1", -1.0, 1.0),
        Premise::new("sector12", -1.0, 1.0),
    ]
}

fn blocks(arm: &Arm, z: &[f64]) -> JointBlocks {
    let (c, zeta) = (z[0], z[1]);
    let adj = DMatrix::from_row_slice(
        2,
        2,
        &[
            arm.a3,
            -(arm.a3 + arm.a2 * c),
            -(arm.a3 + arm.a2 * c),
            arm.a1 + 2.0 * arm.a2 * c,
        ],
    );
    JointBlocks {
        minv: adj * zeta,
        n_pos: arm.n1(z[2], z[3]),
        n_vel: DMatrix::zeros(2, 2),
    }
}

#[test]
fn two_joint_tracking_model_is_exact_and_pdc_gains_are_certified() {
    let arm = Arm::new();
    let prem = premises(&arm);
    let model = tracking_error_model(2, prem.clone(), |z| blocks(&arm, z)).unwrap();
    assert_eq!(model.nvertices(), 16);
    assert_eq!((model.nx(), model.nu()), (4, 2));
    // the TS blend reproduces A(x) exactly at states inside the region
    let points: [(f64, f64, f64, f64); 3] = [
        (0.3, 1.0, 0.5, 1.2),
        (-0.4, 2.0, 0.1, 1.7),
        (1.0, 0.5, 0.9, 0.8),
    ];
    for (q1, q2, qd1, qd2) in points {
        let m = arm.minv(q2);
        let s1 = (qd1.sin() - q1.sin()) / (qd1 - q1);
        let s12 = ((qd1 + qd2).sin() - (q1 + q2).sin()) / (qd1 + qd2 - q1 - q2);
        let c = q2.cos();
        let z = [
            c,
            1.0 / (arm.a1 * arm.a3 - arm.a3 * arm.a3 - arm.a2 * arm.a2 * c * c),
            s1,
            s12,
        ];
        let direct = {
            let mut a = DMatrix::zeros(4, 4);
            a[(0, 2)] = 1.0;
            a[(1, 3)] = 1.0;
            let mm = DMatrix::from_fn(2, 2, |i, j| m[(i, j)]);
            a.view_mut((2, 0), (2, 2))
                .copy_from(&(-(mm * arm.n1(s1, s12))));
            a
        };
        let err = (model.blend_a(&z) - &direct).abs().max();
        assert!(err < 1e-9 * direct.abs().max(), "blend error {err}");
    }
    let design = ControllerProblem {
        model: model.clone(),
        decay: 1.0,
        gain_bound: None,
        disk: None,
        objective: Objective::Feasibility,
    }
    .solve()
    .unwrap();
    assert!(design.certified_decay >= 1.0);
    let cert = certify(&controller_conditions(
        &model.a,
        &model.b,
        &design.gains,
        Pairing::Tanaka,
    ))
    .unwrap();
    assert!(cert.decay >= 1.0 * 0.999, "{}", cert.decay);
}

#[test]
fn two_joint_observer_with_angles_and_velocities() {
    let arm = Arm::new();
    let prem = premises(&arm);
    // observer premises: sin(q1)/q1 and sin(q1+q2)/(q1+q2) in [-0.217, 1]
    let mut oprem = prem[..2].to_vec();
    oprem.push(Premise::new("sinc(q1)", -0.217, 1.0));
    oprem.push(Premise::new("sinc(q1+q2)", -0.217, 1.0));
    let a = observer_vertices(2, &oprem, |z| blocks(&arm, z)).unwrap();
    assert_eq!(a.len(), 16);
    let c = observer_output(2, true);
    let d = ObserverProblem {
        a: a.clone(),
        c: c.clone(),
        decay: 3.0,
    }
    .solve()
    .unwrap();
    assert!(d.certified_decay >= 3.0);
    let cert = certify(&observer_conditions(&a, &c, &d.gains)).unwrap();
    assert!(cert.decay >= 3.0 * 0.999);
}
