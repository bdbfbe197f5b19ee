"""The loop of the elbow controller and its nominal observer over a range of forearms
(`lmi::coupled`, `elbow_lmi::coupled`, issue 16), checked from outside with numpy and
cvxpy, independently of the Rust code.

The loop is built anew here from the physics, in the plain coordinates
xi = (th, th', x^) (lmi works in (th, th', eps)): around rest, the plant of a forearm
(m, l) is th'' = -(g/l) z th + tau_r / (m l^2), the law tau_r = F_k (th, th') - tau_h^
(u = F_k (e, e') with e = -th), the observer the nominal model's
x^' = A_o(z) x^ + B_o tau_r + L_k (y - C x^), and the premise pair (i, k) pairs the
model's vertex i with the gains' vertex k, Tanaka's relaxation over the pairs at every
corner of (g/l, 1/(m l^2)). Then:

- with the paper's design (`lmi design elbow-lmi/examples/elbow.toml`) the loop at the
  nominal forearm has the observer's slowest mode, -15 1/s (the separation principle;
  a common Lyapunov matrix proves 14 1/s), and at
  the heavy, long corner of +-30 % a frozen vertex loop has an eigenvalue in the right
  half plane, so no Lyapunov matrix exists and `lmi check` of
  coupled-elbow-check.toml fails;
- the observer gains `lmi design elbow-lmi/examples/coupled-observer.toml` prints make
  every corner's loop decay at 5 1/s: cvxpy finds a common Lyapunov matrix (a full one,
  in the plain coordinates) and `lmi check` agrees;
- the controller FMU with the ranges and coupled_observer_decay = 10 synthesizes gains
  whose loop cvxpy certifies at that rate.
"""

import tomllib
from pathlib import Path

import numpy as np

# the loop is affine in (g/l, 1/(m l^2)), so the corners of their box suffice
from test_robust_lmi import corners, run_lmi
from test_synthesis_fmu import F_NAMES, L_NAMES, common_lyapunov_status
from test_synthesis_fmu import controller  # noqa: F401 (the fixture: one Instance per call)

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "elbow-lmi" / "examples"


def loop(p, gl, b, f, l, i, k):
    """The loop matrix of the pair (i, k) on the forearm (gl, b), xi = (th, th', x^)."""
    z = (p["z_min"], p["z_max"])[i]
    gl0, b0 = p["g"] / p["l"], 1 / (p["m"] * p["l"] ** 2)
    law = np.zeros((1, 7))
    law[0, :2] = f[k]
    law[0, 4] = -1.0  # - tau_h^
    a = np.zeros((7, 7))
    a[0, 1] = 1.0
    a[1, 0] = -gl * z
    a[1] += b * law[0]
    ao = np.zeros((5, 5))
    ao[0, 1], ao[1, 0], ao[1, 2], ao[2, 3], ao[3, 4] = 1, -gl0 * z, b0, 1, 1
    c = np.zeros((2, 5))
    c[0, 0] = c[1, 1] = 1.0
    a[2:, 2:] = ao - l[k] @ c
    a[2:, :2] += l[k]  # L_k y, y = (th, th')
    bo = np.zeros((5, 1))
    bo[1, 0] = b0
    a[2:] += bo @ law
    return a


def conditions(p, f, l):
    hs = []
    for gl, b in corners(p):
        hs.append(loop(p, gl, b, f, l, 0, 0))
        hs.append(loop(p, gl, b, f, l, 1, 1))
        hs.append(0.5 * (loop(p, gl, b, f, l, 0, 1) + loop(p, gl, b, f, l, 1, 0)))
    return hs


def gains(design):
    f = [np.asarray(fk, dtype=float).reshape(2) for fk in design["F"]]
    l = [np.asarray(lk, dtype=float).reshape(5, 2) for lk in design["L"]]
    return f, l


def test_the_paper_design_separates_at_its_forearm_and_is_unstable_at_the_heavy_long_corner():
    rc, paper, err = run_lmi("design", EXAMPLES / "elbow.toml")
    assert rc == 0, err
    f, l = gains(paper)
    spec = tomllib.loads((EXAMPLES / "coupled-elbow-check.toml").read_text())
    point = dict(spec, m_min=spec["m"], m_max=spec["m"], l_min=spec["l"], l_max=spec["l"])
    hs = conditions(point, f, l)
    slowest = max(np.linalg.eigvals(h).real.max() for h in hs)
    assert abs(slowest + 15.0) < 0.05, slowest
    assert common_lyapunov_status(hs, 14.0, verify_inaccurate=True) == "optimal"
    hs = conditions(spec, f, l)
    # the first corner is the heavy, long one; hs[:2] its frozen vertex loops
    heavy_long = [np.linalg.eigvals(h).real.max() for h in hs[:3]]
    print(f"paper design: slowest mode at the nominal forearm {slowest:.3f} 1/s; at the "
          f"heavy, long corner of +-30 % the frozen vertex loops' largest real part "
          f"{max(heavy_long[:2]):.3f} 1/s")
    assert max(heavy_long) > 1.0, heavy_long
    assert common_lyapunov_status(hs, 0.0) in ("infeasible", "infeasible_inaccurate")
    # the file holds the same gains, and lmi check refuses them
    assert np.allclose(np.asarray(spec["F"], dtype=float).reshape(2, 2), np.array(f))
    rc, out, err = run_lmi("check", EXAMPLES / "coupled-elbow-check.toml")
    assert rc != 0 and "not Hurwitz" in out[0]["error"], (rc, out, err)


def test_coupled_observer_gains_make_every_corner_decay_at_the_requested_rate():
    spec = tomllib.loads((EXAMPLES / "coupled-observer.toml").read_text())
    rc, design, err = run_lmi("design", EXAMPLES / "coupled-observer.toml")
    assert rc == 0, err
    assert design["loop_decay"] >= spec["loop_decay"] * (1 - 1e-6)
    f = [np.asarray(fk, dtype=float).reshape(2) for fk in spec["F"]]
    l = [np.asarray(lk, dtype=float).reshape(5, 2) for lk in design["L"]]
    hs = conditions(spec, f, l)
    worst = max(np.linalg.eigvals(h).real.max() for h in hs)
    assert worst < -spec["loop_decay"], worst
    assert common_lyapunov_status(hs, spec["loop_decay"] * (1 - 1e-3), verify_inaccurate=True) == "optimal"
    # a rate beyond the loop's slowest frozen mode cannot be certified
    assert common_lyapunov_status(hs, -worst * 1.05) in ("infeasible", "infeasible_inaccurate")
    # lmi check of the same gains, stored in coupled-observer-check.toml
    check = tomllib.loads((EXAMPLES / "coupled-observer-check.toml").read_text())
    assert np.allclose(np.asarray(check["L"], dtype=float), np.asarray(design["L"], dtype=float),
                       rtol=1e-6, atol=1e-9)
    rc, out, err = run_lmi("check", EXAMPLES / "coupled-observer-check.toml")
    assert rc == 0, (out, err)
    assert out[0]["decay"] >= spec["loop_decay"], out


def test_the_controller_fmus_coupled_observer_meets_its_certificate(controller):
    """The controller FMU with the ranges and coupled_observer_decay = 10 (through fmpy):
    its gains, read from F0[1] ... L1[5,2], make the loop built here decay at 10 1/s at
    every corner, which cvxpy proves; the FMU's LMI (19) observer on the same controller
    gains does not."""
    ranges = dict(m_min=0.7 * 1.53, m_max=1.3 * 1.53, l_min=0.7 * 0.21, l_max=1.3 * 0.21)
    spec = dict(m=1.53, l=0.21, g=9.81, z_min=-0.217, z_max=1.0, **ranges)
    fmu = controller("coupled")
    fmu.initialize(dict(ranges, coupled_observer_decay=10.0))
    f = [np.array(fmu.get(row)) for row in F_NAMES]
    l = [np.array([fmu.get(row) for row in rows]) for rows in L_NAMES]
    decay = fmu.get(["observer_decay_certified"])[0]
    assert decay >= 10.0 * (1 - 1e-6), decay
    hs = conditions(spec, f, l)
    assert max(np.linalg.eigvals(h).real.max() for h in hs) < -10.0
    assert common_lyapunov_status(hs, 10.0 * (1 - 1e-3), verify_inaccurate=True) == "optimal"
    plain = controller("robust")
    plain.initialize(ranges)
    assert np.allclose([plain.get(row) for row in F_NAMES], f)
    l19 = [np.array([plain.get(row) for row in rows]) for rows in L_NAMES]
    assert common_lyapunov_status(conditions(spec, f, l19), 10.0) in (
        "infeasible", "infeasible_inaccurate")
