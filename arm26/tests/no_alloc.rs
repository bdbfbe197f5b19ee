//! The step loop must not allocate: a counting global allocator checks that
//! `Arm26Model::advance` and `Arm26Model::outputs` make no heap allocation over 3 s of
//! 1 ms steps that cross both path jumps (PD robot torque on the paper's th_d).

use arm26::{Arm26Model, Inputs};

#[global_allocator]
static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;

#[test]
fn stepping_does_not_allocate() {
    let model = Arm26Model::default();
    let mut s = model.equilibrate(-0.1, 0.0, &[0.03; 6]).unwrap();
    let mut theta_min = s.theta;
    let mut theta_max = f64::NEG_INFINITY;
    // The counter itself must see an allocation made on this thread.
    let probe = testkit::alloc::on_this_thread(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(probe, 1, "counting allocator not active");
    let n = testkit::alloc::on_this_thread(|| {
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let w = t + 1.5 * std::f64::consts::PI;
            let (thd, thd_dot) = (1.57 * w.sin() + 1.5, 1.57 * w.cos());
            let c = 0.5 - 0.5 * t.cos();
            let u = Inputs {
                tau_robot: 60.0 * (thd - s.theta) + 6.0 * (thd_dot - s.theta_dot),
                excitation: [
                    0.01 + 0.02 * (1.0 - c),
                    0.02,
                    0.02,
                    0.02 + 0.12 * c,
                    0.02 + 0.12 * c,
                    0.05,
                ],
            };
            let out = model.advance(&mut s, 1e-3, &u).unwrap();
            let again = model.outputs(&s, &u);
            assert_eq!(out.tau_human, again.tau_human);
            theta_min = theta_min.min(s.theta);
            theta_max = theta_max.max(s.theta);
        }
    });
    // The run must have crossed the lower path jump (-0.034) and the upper one (2.534)
    // for the check to cover the wrap switching code.
    assert!(
        theta_min < -0.04 && theta_max > 2.6,
        "{theta_min} {theta_max}"
    );
    assert_eq!(n, 0, "{n} heap allocations during 3000 steps");
}
