"""The robust elbow design of `lmi` (issue 16), checked from outside with numpy and cvxpy,
independently of the Rust code: `lmi design elbow-lmi/examples/robust-elbow.toml` gives gains for
every forearm with m, l within +-30 % of the paper's, with a certified decay rate, L2 gain
and input-bound region; `lmi check` certifies given gains. Here:

- the parameter vertices are transcribed anew from the model (g/l and 1/(m l^2) at the
  corners of the ranges) and every closed loop built from the printed gains;
- cvxpy (Clarabel) finds a common Lyapunov matrix for the decay rate, and the smallest L2
  gain by the bounded real lemma (textbook form), which must match `lmi check` and lie
  below the design's certified gamma; the check is shown able to fail;
- the design's region (P, level) is verified with numpy (invariance, |F_k x| <= u_max on
  the ellipsoid, the box inside), and simulated blends started at the box's corners keep
  |u| <= u_max.
"""

import json
import os
import subprocess
import tomllib
from pathlib import Path

import cvxpy as cp
import numpy as np

from test_synthesis_fmu import common_lyapunov_status

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "elbow-lmi" / "examples" / "robust-elbow.toml"


def lmi_binary() -> Path:
    """The release `lmi` binary, built if needed."""
    target = os.environ.get("CARGO_TARGET_DIR")
    exe = (Path(target).resolve() if target else ROOT / "target") / "release" / "lmi"
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "elbow-lmi", "--bin", "lmi"], cwd=ROOT, check=True)
    return exe


def run_lmi(cmd, path):
    r = subprocess.run([str(lmi_binary()), cmd, str(path)], capture_output=True, text=True)
    return r.returncode, json.loads(r.stdout), r.stderr


def corners(p):
    """(g/l, 1/(m l^2)) at the corners of their box over the ranges `p` (m_min ...
    l_max, g), in elbow_lmi::robust::elbow_model's order: a box containing every forearm
    of the ranges, and the parameter vertices of every robust and coupled design."""
    return [(gl, b)
            for b in (1 / (p["m_max"] * p["l_max"] ** 2), 1 / (p["m_min"] * p["l_min"] ** 2))
            for gl in (p["g"] / p["l_max"], p["g"] / p["l_min"])]


def parameter_vertices(p):
    """(A_0, A_1, B) at each corner of (g/l, 1/(m l^2)) over the ranges."""
    return [([np.array([[0.0, 1.0], [-gl * z, 0.0]]) for z in (p["z_min"], p["z_max"])],
             np.array([[0.0], [b]]))
            for gl, b in corners(p)]


def conditions(vertices, f):
    """Tanaka's conditions at every parameter vertex, with that vertex's B (= B_w)."""
    fr = [np.asarray(fk, dtype=float).reshape(1, 2) for fk in f]
    hs = []
    for a, b in vertices:
        hs += [(a[i] + b @ fr[i], b) for i in (0, 1)]
        hs.append((0.5 * (a[0] + b @ fr[1] + a[1] + b @ fr[0]), b))
    return hs


def smallest_l2_gain(hs, cz):
    """min g: P > 0, [[H^T P + P H + C^T C, P B], [B^T P, -g^2]] <= 0 for every (H, B)."""
    p = cp.Variable((2, 2), symmetric=True)
    t = cp.Variable()
    cons = [p >> 1e-9 * np.eye(2)]
    for h, b in hs:
        m = cp.bmat([[h.T @ p + p @ h + cz.T @ cz, p @ b], [b.T @ p, -cp.reshape(t, (1, 1), order='F')]])
        cons.append((m + m.T) / 2 << 0)
    prob = cp.Problem(cp.Minimize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob.status, np.sqrt(t.value) if t.value is not None else None


def l2_gain_feasible(hs, cz, gamma):
    p = cp.Variable((2, 2), symmetric=True)
    cons = [p >> 1e-9 * np.eye(2)]
    for h, b in hs:
        m = cp.bmat([[h.T @ p + p @ h + cz.T @ cz, p @ b], [b.T @ p, -gamma ** 2 * np.eye(1)]])
        cons.append((m + m.T) / 2 << -1e-12 * np.eye(3))
    prob = cp.Problem(cp.Minimize(cp.trace(p)), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob.status


def test_robust_design_certificates_hold_independently(tmp_path):
    spec = tomllib.loads(EXAMPLE.read_text())
    rc, design, err = run_lmi("design", EXAMPLE)
    assert rc == 0, err
    f = np.array(design["F"], dtype=float).reshape(2, 2)
    gamma_design = design["gamma"]
    region = design["region"]
    vertices = parameter_vertices(spec)
    hs = conditions(vertices, f)
    cz = np.array([[1.0, 0.0]])
    alpha = spec["controller_decay"]

    # decay rate at every parameter vertex: a common P by cvxpy, and none beyond the
    # slowest vertex pole
    hmat = [h for h, _ in hs]
    assert common_lyapunov_status(hmat, alpha * 0.999) == cp.OPTIMAL
    slowest = min(-np.max(np.linalg.eigvals(h).real) for h in hmat)
    assert common_lyapunov_status(hmat, 1.05 * slowest) == cp.INFEASIBLE

    # L2 gain: cvxpy's smallest, against lmi check's and the design's
    status, gamma_cvx = smallest_l2_gain(hs, cz)
    assert status == cp.OPTIMAL
    check = dict(spec, kind="robust_elbow", F=design["F"], hinf_gamma=gamma_design * 1.001)
    path = tmp_path / "check.json"
    path.write_text(json.dumps(check))
    rc, certs, err = run_lmi("check", path)
    assert rc == 0, err
    by_what = {c["what"]: c for c in certs}
    gamma_check = by_what["robust L2 gain"]["gamma"]
    box_check = by_what["robust input bound"]["region"]["box_scale"]
    print(f"\nrobust gains F = {f.tolist()}\nL2 gain: design {gamma_design:.5e}, "
          f"lmi check {gamma_check:.5e}, cvxpy {gamma_cvx:.5e}; box scale by lmi check "
          f"{box_check:.4f}")
    assert abs(gamma_check - gamma_cvx) <= 1e-2 * gamma_cvx
    assert gamma_cvx <= gamma_design * (1 + 1e-6)
    assert l2_gain_feasible(hs, cz, 1.001 * gamma_check) == cp.OPTIMAL
    assert l2_gain_feasible(hs, cz, 0.95 * gamma_cvx) in (cp.INFEASIBLE,
                                                          cp.INFEASIBLE_INACCURATE)
    # a lower bound on any L2 gain: the frequency response peak at each frozen vertex
    for a, b in vertices:
        for i in (0, 1):
            h = a[i] + b @ f[i].reshape(1, 2)
            peak = max(abs((cz @ np.linalg.solve(1j * w * np.eye(2) - h, b))[0, 0])
                       for w in np.logspace(-2, 4, 400))
            assert peak <= gamma_cvx * (1 + 1e-6)

    # the region: P proves V non-increasing everywhere, |F_k x| <= u_max on
    # {x^T P x <= level}, and the box of initial errors lies inside
    p, level, u_max = np.array(region["lyapunov"]), region["level"], spec["u_max"]
    for h in hmat:
        assert np.max(np.linalg.eigvalsh(h.T @ p + p @ h)) < 0
    pinv = np.linalg.inv(p)
    for fk in f:
        assert level * fk @ pinv @ fk <= u_max ** 2 * (1 + 1e-6)
    h0, h1 = spec["initial_errors"]
    corners = [np.array([h0, s * h1]) for s in (1, -1)]
    assert all(c @ p @ c <= level * (1 + 1e-6) for c in corners)
    assert box_check >= 1.0

    # simulated blends (premise weights switching at random every 5 ms, every parameter
    # vertex) from the box's corners: |u| never exceeds u_max
    rng = np.random.default_rng(16)
    peak_u = 0.0
    dt = 5e-5
    for a, b in vertices:
        for c in corners + [-x for x in corners]:
            x = c.copy()
            for k in range(8000):
                if k % 100 == 0:
                    w = rng.uniform()
                wts = (1 - w, w)
                u = sum(wts[i] * f[i] @ x for i in (0, 1))
                peak_u = max(peak_u, abs(u))
                ablend = wts[0] * a[0] + wts[1] * a[1]
                x = x + dt * (ablend @ x + b[:, 0] * u)
            assert np.linalg.norm(x) < 1e-3 * np.linalg.norm(c)
    print(f"simulated peak |u| from the box's corners: {peak_u:.3f} N m (bound {u_max})")
    assert peak_u <= u_max
