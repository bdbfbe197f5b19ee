"""Fidelity of the Rust arm26 plant (crate `arm26`) against the real OpenSim 4.6.

OpenSim runs arm26 with the shoulder locked at 0 and a CoordinateActuator (optimal
force 1) on r_elbow_flex (see opensim_ref/arm26_ref.py); the Rust side runs the
`replay` example of the arm26 crate on the same inputs. Criteria (issue 5, item 7):

* musculotendon lengths within 1e-5 m and moment arms within 1e-4 m for every muscle
  over theta in [0, 2.5] rad, away from the two path jumps by 0.01 rad;
* 10 s at 1 ms held inputs, human alone and robot-driven (PD on the paper's th_d,
  computed by each side from its own state at each step start): RMS difference of
  theta < 1e-3 rad and of tau_human < 0.02 N m, leaving out 5 ms around each crossing
  of a path jump.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)

# A hard import: the pinned venv has opensim 4.6, and a missing reference must fail CI
# rather than skip it.
import opensim  # noqa: E402,F401

from opensim_ref import arm26_ref as ref  # noqa: E402

PD_GAINS = (60.0, 6.0)  # N m/rad, N m s/rad: robot-driven run
THETA0 = 0.2


def _target_dir():
    return os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))


@pytest.fixture(scope="module")
def replay():
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "arm26", "--example", "replay"],
        cwd=ROOT,
        check=True,
    )
    exe = os.path.join(_target_dir(), "release", "examples", "replay")
    assert os.path.exists(exe), exe
    return exe


@pytest.fixture(scope="module")
def osim():
    return ref.Arm26()


def _find_jumps(osim):
    """Angles where OpenSim's moment arms jump (wrap on/off switches), located by a
    0.001 rad scan over [-0.2, 2.8] then bisection to 1e-7 rad."""
    th = np.arange(-0.2, 2.8, 0.001)
    _, r = osim.geometry(th)
    jumps = []
    for k in np.nonzero(np.abs(np.diff(r, axis=0)).max(axis=1) > 0.002)[0]:
        lo, hi = th[k], th[k + 1]
        r_lo = osim.geometry([lo])[1][0]
        for _ in range(24):
            mid = 0.5 * (lo + hi)
            r_mid = osim.geometry([mid])[1][0]
            if np.abs(r_mid - r_lo).max() > 0.002:
                hi = mid
            else:
                lo, r_lo = mid, r_mid
        jumps.append(0.5 * (lo + hi))
    return jumps


@pytest.fixture(scope="module")
def jumps(osim):
    j = _find_jumps(osim)
    print(f"\npath jumps of OpenSim's moment arms at theta = {[round(float(x), 5) for x in j]} rad")
    return j


def test_path_jumps_are_where_the_issue_says(jumps):
    assert len(jumps) == 2
    assert abs(jumps[0] - (-0.035)) < 0.005 and abs(jumps[1] - 2.534) < 0.005


def test_geometry_matches_opensim(replay, osim, jumps, tmp_path):
    th = np.arange(0.0, 2.5 + 1e-12, 0.002)
    keep = np.ones_like(th, dtype=bool)
    for j in jumps:
        keep &= np.abs(th - j) > 0.01
    th = th[keep]
    np.savetxt(tmp_path / "th.csv", th, fmt="%.17g")
    subprocess.run([replay, "geometry", str(tmp_path / "th.csv"), str(tmp_path / "g.csv")], check=True)
    d = np.loadtxt(tmp_path / "g.csv", delimiter=",", skiprows=1)
    assert np.array_equal(d[:, 0], th)
    L, R = osim.geometry(th)
    dl = np.abs(d[:, 1:7] - L).max(axis=0)
    dr = np.abs(d[:, 7:13] - R).max(axis=0)
    print(f"\ngeometry over {len(th)} angles in [0, 2.5] rad:")
    for i, m in enumerate(ref.MUSCLES):
        print(f"  {m:8s} max |dL| = {dl[i]:.3e} m   max |dr| = {dr[i]:.3e} m")
    assert (dl < 1e-5).all(), dl
    assert (dr < 1e-4).all(), dr


def _run_both(replay, tmp_path, jumps, pd):
    inputs = tmp_path / "inputs.csv"
    ref.write_inputs(str(inputs), 10.0, 1e-3)
    out = tmp_path / "rust.csv"
    args = [replay, "sim", str(inputs), str(out), "--theta0", repr(THETA0)]
    if pd is not None:
        args += ["--pd", repr(pd[0]), repr(pd[1])]
    subprocess.run(args, check=True)
    rs = np.genfromtxt(out, delimiter=",", names=True)
    os_ = ref.run_opensim(10.0, 1e-3, THETA0, pd)
    assert np.allclose(rs["t"], os_["t"], atol=1e-9)
    # Leave out 5 ms around every crossing of a path jump by either trajectory.
    t = os_["t"]
    keep = np.ones_like(t, dtype=bool)
    crossings = []
    for thr in (os_["theta"], rs["theta"]):
        for j in jumps:
            side = np.sign(thr - j)
            for k in np.nonzero(side[1:] != side[:-1])[0]:
                crossings.append(t[k])
                keep &= np.abs(t - t[k]) > 0.005
    e_th = rs["theta"] - os_["theta"]
    e_tau = rs["tau_human"] - os_["tau_human"]
    rms_th = float(np.sqrt(np.mean(e_th[keep] ** 2)))
    rms_tau = float(np.sqrt(np.mean(e_tau[keep] ** 2)))
    return rs, os_, rms_th, rms_tau, keep, sorted(set(round(float(c), 3) for c in crossings))


@pytest.mark.parametrize("case", ["human_alone", "robot_pd"])
def test_dynamics_match_opensim(replay, jumps, tmp_path, case):
    pd = None if case == "human_alone" else PD_GAINS
    rs, os_, rms_th, rms_tau, keep, crossings = _run_both(replay, tmp_path, jumps, pd)
    print(
        f"\n{case}: 10 s, 1 ms held inputs; theta in [{os_['theta'].min():.3f}, {os_['theta'].max():.3f}] rad, "
        f"tau_human in [{os_['tau_human'].min():.2f}, {os_['tau_human'].max():.2f}] N m"
    )
    print(f"  path-jump crossings at t = {crossings} s; {int((~keep).sum())} samples left out")
    print(f"  RMS(theta_rust - theta_opensim)     = {rms_th:.3e} rad  (max {np.abs(rs['theta'] - os_['theta']).max():.3e})")
    print(f"  RMS(tau_h_rust - tau_h_opensim)     = {rms_tau:.3e} N m")
    if pd is not None:
        print(f"  robot torque in [{os_['tau_robot'].min():.2f}, {os_['tau_robot'].max():.2f}] N m")
        # The PD run must actually exercise both path jumps.
        assert len(crossings) >= 2, crossings
    assert rms_th < 1e-3
    assert rms_tau < 0.02
