"""The two FMUs coupled by a master loop written on fmpy's FMU2Slave (a master nobody in
this project wrote the FMI layer of), the plant set to the controller's nominal model.

Issue figures, over t >= 2 s at a 1 ms communication step: tracking error RMS below
1e-3 rad, and RMS(tau_h - tau_h_hat) / RMS(tau_h) below 1 %.
"""

import numpy as np

from fmpy_master import metrics, nominal_arm_parameters, run_coupled


def test_nominal_loop_at_1_ms_meets_the_issue_figures(nominal_loop_1ms):
    r = nominal_loop_1ms
    assert len(r.time) == 20001 and r.time[-1] == 20.0
    for name, column in r.columns().items():
        assert np.all(np.isfinite(column)), name
    m = metrics(r, after=2.0)
    print(f"\n1 ms, t >= 2 s: tracking RMS {m['tracking_rms_rad']:.3e} rad, "
          f"RMS(tau_h - tau_h_hat)/RMS(tau_h) {100 * m['torque_relative_rms']:.3f} %")
    assert m["tracking_rms_rad"] < 1e-3
    assert m["torque_relative_rms"] < 0.01
    # The loop really did something: the elbow swept the paper's trajectory (about
    # -0.07 to 3.07 rad) and the human torque was far from zero.
    assert r.theta.min() < 0.0 and r.theta.max() > 3.0
    assert np.sqrt(np.mean(r.tau_human ** 2)) > 0.5
    # And it starts off: the observer starts from a zero estimate, tau_h(0) = 1.2 sin(0.4).
    assert abs(r.tau_human[0] - r.tau_human_hat[0]) > 0.4


def test_loop_at_10_ms_stays_stable(controller_fmu, arm_fmu):
    """10 ms is past the step where explicit Euler makes the observer diverge: the exact
    discretisation must keep the loop stable, and still tracking."""
    r = run_coupled(controller_fmu, arm_fmu, step=1e-2, stop_time=20.0,
                    arm_parameters=nominal_arm_parameters())
    for name, column in r.columns().items():
        assert np.all(np.isfinite(column)), name
    m = metrics(r, after=2.0)
    late = r.time >= 10.0
    print(f"\n10 ms, t >= 2 s: tracking RMS {m['tracking_rms_rad']:.3e} rad, "
          f"RMS(tau_h - tau_h_hat)/RMS(tau_h) {100 * m['torque_relative_rms']:.3f} %")
    assert m["tracking_rms_rad"] < 1e-3
    assert m["torque_relative_rms"] < 0.1
    # Not slowly diverging either: the last 10 s are no worse than the whole.
    assert np.max(np.abs(r.tau_human[late] - r.tau_human_hat[late])) < 0.5


def test_default_arm_is_not_the_nominal_model_and_the_loop_still_tracks(controller_fmu, arm_fmu):
    """With the arm's defaults (arm26's forearm inertia and gravity torque, not the
    controller's m l^2 and m g l) the model mismatch shows up in the torque estimate
    but the loop stays stable and tracks."""
    r = run_coupled(controller_fmu, arm_fmu, step=1e-3, stop_time=10.0)
    m = metrics(r, after=2.0)
    print(f"\ndefault arm, 1 ms: tracking RMS {m['tracking_rms_rad']:.3e} rad, "
          f"torque relative RMS {100 * m['torque_relative_rms']:.2f} %")
    assert np.all(np.isfinite(r.tau_robot))
    assert m["tracking_rms_rad"] < 1e-3
    # The observer attributes the unmodelled inertia and gravity to the human.
    assert m["torque_relative_rms"] > 0.05
