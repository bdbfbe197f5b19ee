"""`fmpy simulate` (the command line tool) runs each FMU alone for 20 s at 1 ms.

- The arm alone (no robot torque), its point-mass plant (model = 2), is compared with
  scipy's solve_ivp on the same equation, I theta'' = tau_h(t) - G sin(theta).
- The controller alone is fed from an input CSV holding a plausible elbow trajectory:
  the one the closed loop produced (an open-loop trajectory would not do: the observer
  attributes to the human whatever torque its own output misses, and with no plant in
  the loop that estimate has nothing to converge to). Replaying it, the controller must
  reproduce the loop's estimate, and its torque must be law (24) evaluated on the inputs.
"""

import subprocess
import sys

import numpy as np
from fmpy.util import read_csv
from scipy.integrate import solve_ivp

STOP, STEP = 20.0, 1e-3


def fmpy_simulate(fmu, out_csv, *extra):
    cmd = [sys.executable, "-m", "fmpy.cli", "simulate", str(fmu),
           "--stop-time", str(STOP), "--output-interval", str(STEP),
           "--output-file", str(out_csv), *extra]
    run = subprocess.run(cmd, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Warning" not in run.stdout + run.stderr, run.stdout + run.stderr
    return read_csv(str(out_csv))


def test_arm_alone_matches_scipy(arm_fmu, tmp_path):
    theta0, inertia, gravity_torque = 0.3, 0.0705, 2.727
    r = fmpy_simulate(arm_fmu, tmp_path / "arm.csv",
                      "--start-values", "model", "2", "theta_start", str(theta0))
    assert len(r) == 20001
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), name
    t = r["time"]
    tau_h = 1.2 * np.sin(0.9 * t + 0.4) + 0.6 * np.sin(2.3 * t)
    assert np.max(np.abs(r["tau_human"] - tau_h)) < 1e-12

    def rhs(s, x):
        h = 1.2 * np.sin(0.9 * s + 0.4) + 0.6 * np.sin(2.3 * s)
        return [x[1], (h - gravity_torque * np.sin(x[0])) / inertia]

    ref = solve_ivp(rhs, (0.0, STOP), [theta0, 0.0], method="DOP853", t_eval=t,
                    rtol=1e-12, atol=1e-12)
    assert ref.success
    err = np.max(np.abs(r["theta"] - ref.y[0]))
    err_dot = np.max(np.abs(r["theta_dot"] - ref.y[1]))
    print(f"\narm alone vs scipy DOP853: max |theta error| {err:.2e} rad, "
          f"max |theta_dot error| {err_dot:.2e} rad/s")
    # The free arm swings (it is released at 0.3 rad under a 1.8 N.m peak human torque).
    assert np.ptp(r["theta"]) > 0.3
    assert err < 1e-8 and err_dot < 1e-7


def write_input_csv(path, loop):
    t = loop.time
    d = 1.57 * np.cos(t + 1.5 * np.pi)
    dd = -1.57 * np.sin(t + 1.5 * np.pi)
    cols = {"time": t, "theta": loop.theta, "theta_dot": loop.theta_dot,
            "theta_d_in": loop.theta_d, "theta_d_dot_in": d, "theta_d_ddot_in": dd}
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in cols) + "\n")
        for row in zip(*cols.values()):
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def gains_in_use(controller_fmu):
    """F0, F1 that the controller FMU synthesizes at initialization with its default
    parameters (calculated parameters F0[1] ... F1[2]; the synthesis is deterministic,
    so `fmpy simulate` runs with the same gains)."""
    from fmpy_master import Slave

    s = Slave(controller_fmu, "gains")
    try:
        s.initialize(0.0, STOP, {})
        return np.array(s.fmu.getReal(s.refs(["F0[1]", "F0[2]", "F1[1]", "F1[2]"]))).reshape(2, 2)
    finally:
        s.close()


def law_24(f, theta_d, theta_d_dot, theta_d_ddot, theta, theta_dot, tau_h_hat):
    """tau_r = m l^2 th_d'' - u + m g l sin(th_d) - tau_h_hat, u = sum w_k F_k [e, e'],
    with the FMU's start values and the PDC gains f = [F0, F1], written independently of
    the Rust code."""
    m, l, g = 1.53, 0.21, 9.81
    z_min, z_max = -0.217, 1.0
    z = np.sinc(theta / np.pi)  # numpy's sinc is sin(pi x)/(pi x)
    w0 = np.clip((z_max - z) / (z_max - z_min), 0.0, 1.0)
    w1 = 1.0 - w0
    e, e_dot = theta_d - theta, theta_d_dot - theta_dot
    u = w0 * (f[0, 0] * e + f[0, 1] * e_dot) + w1 * (f[1, 0] * e + f[1, 1] * e_dot)
    return m * l * l * theta_d_ddot - u + m * g * l * np.sin(theta_d) - tau_h_hat


def test_controller_alone_replays_the_closed_loop(controller_fmu, nominal_loop_1ms, tmp_path):
    loop = nominal_loop_1ms
    csv = tmp_path / "controller_input.csv"
    write_input_csv(csv, loop)
    r = fmpy_simulate(controller_fmu, tmp_path / "controller.csv", "--input-file", str(csv))
    assert len(r) == 20001
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), name
    t = r["time"]
    assert np.max(np.abs(r["theta_d"] - (1.57 * np.sin(t + 1.5 * np.pi) + 1.5))) < 1e-12
    # The estimates depend only on past inputs: identical to the loop's.
    assert np.max(np.abs(r["tau_human_hat"] - loop.tau_human_hat)) < 1e-9
    late = t >= 2.0
    rel = np.sqrt(np.sum((r["tau_human_hat"][late] - loop.tau_human[late]) ** 2)
                  / np.sum(loop.tau_human[late] ** 2))
    print(f"\ncontroller alone on the replayed trajectory: "
          f"RMS(tau_h - tau_h_hat)/RMS(tau_h) {100 * rel:.3f} %")
    assert rel < 0.01
    # fmpy applies the inputs of t, steps to t + h, then samples the outputs: at sample
    # k >= 1, tau_robot is law (24) on the reference at t_k and the inputs of t_{k-1}.
    d = 1.57 * np.cos(t + 1.5 * np.pi)
    dd = -1.57 * np.sin(t + 1.5 * np.pi)
    f = gains_in_use(controller_fmu)
    assert not np.allclose(f, [[-358.19, -13.40], [-399.66, -13.87]])  # not the paper's
    expected = law_24(f, r["theta_d"][1:], d[1:], dd[1:], loop.theta[:-1],
                      loop.theta_dot[:-1], r["tau_human_hat"][1:])
    assert np.max(np.abs(r["tau_robot"][1:] - expected)) < 1e-9
