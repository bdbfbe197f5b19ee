"""The two FMUs coupled by a master loop written on fmpy's FMU2Slave (a master nobody in
this project wrote the FMI layer of), the plant set to the controller's nominal model
(the arm FMU's point-mass plant, model = 2).

Issue figures, over t >= 2 s at a 1 ms communication step: tracking error RMS below
1e-3 rad, and RMS(tau_h - tau_h_hat) / RMS(tau_h) below 1 %.

The last test couples the controller with the arm FMU's default plant, the arm26
muscle model, driven by the paper's excitation profiles (scenarios/data/).
"""

from pathlib import Path

import numpy as np

from fmpy_master import (ARM26, metrics, nominal_arm_parameters,
                         point_mass_forearm_parameters, run_coupled)

MUSCLES = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
EXCITATIONS_CSV = Path(__file__).resolve().parents[2] / "scenarios" / "data" / "paper_excitations.csv"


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
    """With the point mass's defaults (arm26's forearm inertia and gravity torque, not the
    controller's m l^2 and m g l) the model mismatch shows up in the torque estimate
    but the loop stays stable and tracks."""
    r = run_coupled(controller_fmu, arm_fmu, step=1e-3, stop_time=10.0,
                    arm_parameters=point_mass_forearm_parameters())
    m = metrics(r, after=2.0)
    print(f"\ndefault arm, 1 ms: tracking RMS {m['tracking_rms_rad']:.3e} rad, "
          f"torque relative RMS {100 * m['torque_relative_rms']:.2f} %")
    assert np.all(np.isfinite(r.tau_robot))
    assert m["tracking_rms_rad"] < 1e-3
    # The observer attributes the unmodelled inertia and gravity to the human.
    assert m["torque_relative_rms"] > 0.05


def paper_excitations():
    """t -> {excitation.<m>: u}: the CSV's columns linearly interpolated (as the
    orchestrator's table source does)."""
    data = np.genfromtxt(EXCITATIONS_CSV, delimiter=",", names=True)
    assert list(data.dtype.names) == ["time", *MUSCLES]
    t_table = data["time"]
    return lambda t: {f"excitation.{m}": float(np.interp(t, t_table, data[m])) for m in MUSCLES}


def test_muscle_plant_loop_tracks_and_reports_consistent_muscle_outputs(controller_fmu, arm_fmu):
    """The paper's experiment on the arm FMU's default plant (arm26, six Thelen muscles
    driven by the excitations of Fig. 3), coupled with the controller at 1 ms."""
    excite = paper_excitations()
    extra = [f"{q}.{m}" for q in ("activation", "tendon_force", "moment_arm", "fiber_length")
             for m in MUSCLES]
    r = run_coupled(controller_fmu, arm_fmu, step=1e-3, stop_time=20.0,
                    arm_parameters={"model": ARM26}, arm_inputs=excite, arm_outputs=extra)
    for name, column in {**r.columns(), **r.extra}.items():
        assert np.all(np.isfinite(column)), name
    m = metrics(r, after=2.0)
    late = r.time >= 2.0
    err = np.abs(r.theta_d - r.theta)
    print(f"\narm26 plant, 1 ms, t >= 2 s: tracking RMS {m['tracking_rms_rad']:.3e} rad, "
          f"max {err[late].max():.3e} rad, RMS(tau_h - tau_h_hat)/RMS(tau_h) "
          f"{100 * m['torque_relative_rms']:.1f} %")
    # The robot makes the elbow follow th_d (the paper's Fig. 5); the transients where
    # a muscle path leaves its wrap cylinder (tau_h steps by several N.m) stay small.
    assert m["tracking_rms_rad"] < 0.01
    assert err[late].max() < 0.05
    assert r.theta.min() < 0.0 and r.theta.max() > 3.0
    # tau_human is the net muscle moment sum r F_T of the per-muscle outputs.
    moment = sum(r.extra[f"moment_arm.{m}"] * r.extra[f"tendon_force.{m}"] for m in MUSCLES)
    assert np.max(np.abs(moment - r.tau_human)) < 1e-9 * max(1.0, np.max(np.abs(r.tau_human)))
    assert np.sqrt(np.mean(r.tau_human[late] ** 2)) > 0.5
    # Activations follow the excitations through first-order dynamics: close, but lagging.
    for mu in MUSCLES:
        a = r.extra[f"activation.{mu}"]
        u = np.array([excite(t)[f"excitation.{mu}"] for t in r.time])
        assert np.all((a >= 0.01 - 1e-12) & (a <= 1.0)), mu
        gap = np.sqrt(np.mean((a - u) ** 2))
        assert 1e-4 < gap < 0.05, (mu, gap)
    # Flexors flex, extensors extend (OpenSim's moment-arm sign) inside the nominal range.
    inside = (r.theta > 0.1) & (r.theta < 2.2)
    assert np.all(r.extra["moment_arm.BIClong"][inside] > 0)
    assert np.all(r.extra["moment_arm.TRIlong"][inside] < 0)
    # The observer follows the muscles' torque, if less closely than on its own model.
    assert np.corrcoef(r.tau_human[late], r.tau_human_hat[late])[0, 1] > 0.9
