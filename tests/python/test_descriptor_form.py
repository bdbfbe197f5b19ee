"""Would the descriptor form make the robust elbow design less conservative (issue 16:
"the descriptor form of Guerra, Lauber and colleagues where it gives less conservative
conditions")? Checked here with cvxpy on the robust problem of
elbow-lmi/examples/robust-elbow.toml, written both ways over the same corners:

- standard form (what lmi::robust solves): x' = A_i(g/l) x + B(1/(m l^2)) u, with
  X = P^-1, M_k = F_k X and Tanaka's relaxation at every corner of (g/l, 1/(m l^2));
- descriptor form (Taniguchi, Tanaka, Wang; Guerra and colleagues): E x' = A_i x + B u
  with E = diag(1, m l^2), A_i = [[0, 1], [-(m l^2)(g/l) z_i, 0]] and B = [0, 1] certain,
  through the redundancy x_bar = (x, x'): the Lyapunov matrix
  X_bar = [[X1, 0], [X3, X4]], V = x^T X1^-1 x, and
  He(A_bar X_bar) + 2 alpha diag(X1, 0) < 0 with A_bar = [[0, I], [A_i + B F_k, -E]],
  M_k = F_k X1 (affine in E and in m l^2 (g/l): multi-affine in (g/l, m l^2), so the
  corners of their box suffice, the same corners as the standard form's box of
  (g/l, 1/(m l^2))).

Both carry the input bound |F_k x| <= 50 N m on an ellipsoid holding the box of initial
errors (0.05 rad, 0.5 rad/s). For this plant the two certify the same: the largest decay
rate at +-30 % and +-70 % agree to the bisection's tolerance, and the smallest L2 gain
from the disturbance torque to the angle error in the one-shot 3-block form (the first of
lmi's two stages, with gamma a variable) to 1 %. The extra freedom of the
descriptor form (X3, X4) buys nothing here: the uncertain input matrix is a scalar on the
input's channel, and the input bound, not the uncertainty's shape, limits the design. So
lmi keeps the standard form (README, robust design).
"""

import itertools

import cvxpy as cp
import numpy as np

from test_robust_lmi import corners as robust_corners

M, L, G, ZMIN, ZMAX = 1.53, 0.21, 9.81, -0.217, 1.0
U_MAX, BOX = 50.0, (0.05, 0.5)
PAIRS = ((0, 0), (0, 1), (1, 1))
EPS = 1e-6


def corners(f):
    """The corners of the box of (g/l, 1/(m l^2)) over m, l within +-f of the paper's,
    as lmi::robust takes them (test_robust_lmi.corners). The descriptor form takes the
    same box in (g/l, m l^2)."""
    return robust_corners(dict(m_min=M * (1 - f), m_max=M * (1 + f), l_min=L * (1 - f),
                               l_max=L * (1 + f), g=G))


def input_bound(x, ms):
    cons = [cp.bmat([[x, mk.T], [mk, U_MAX ** 2 * np.eye(1)]]) >> 0 for mk in ms]
    for s1, s2 in itertools.product((-1, 1), (-1, 1)):
        c = np.array([[s1 * BOX[0]], [s2 * BOX[1]]])
        cons.append(cp.bmat([[np.eye(1), c.T], [c, x]]) >> 0)
    return cons


def brl(h, bw, cz_x, gamma, n):
    """The bounded real lemma's block for He(...) = h."""
    q = bw.shape[1]
    return cp.bmat([[h, bw, cz_x.T],
                    [bw.T, -gamma * np.eye(q), np.zeros((q, 1))],
                    [cz_x, np.zeros((1, q)), -gamma * np.eye(1)]])


def solve(form, f, alpha, minimise_gamma=False):
    """(status, gamma) of the robust problem in `form` ("standard" or "descriptor")."""
    x1 = cp.Variable((2, 2), symmetric=True)
    ms = [cp.Variable((1, 2)) for _ in range(2)]
    gamma = cp.Variable() if minimise_gamma else None
    cons = [x1 >> 1e-6 * np.eye(2)] + input_bound(x1, ms)
    cz = np.array([[1.0, 0.0]])
    if form == "descriptor":
        x3, x4 = cp.Variable((2, 2)), cp.Variable((2, 2))
    for gl, b in corners(f):
        if form == "standard":
            a = [np.array([[0, 1], [-gl * z, 0]]) for z in (ZMIN, ZMAX)]
            bb = np.array([[0], [b]])

            def he(i, k):
                y = a[i] @ x1 + bb @ ms[k]
                return y + y.T

            decay_p, n, bw, cz_x = x1, 2, bb, cz @ x1
        else:
            inertia = 1 / b
            e = np.diag([1.0, inertia])
            a = [np.array([[0, 1], [-inertia * gl * z, 0]]) for z in (ZMIN, ZMAX)]
            bb = np.array([[0], [1.0]])

            def he(i, k):
                y = cp.bmat([[x3, x4], [a[i] @ x1 + bb @ ms[k] - e @ x3, -e @ x4]])
                return y + y.T

            decay_p = cp.bmat([[x1, np.zeros((2, 2))], [np.zeros((2, 2)), np.zeros((2, 2))]])
            n, bw = 4, np.vstack([np.zeros((2, 1)), bb])
            cz_x = cp.hstack([cz @ x1, np.zeros((1, 2))])
        for i, k in PAIRS:
            h = he(i, i) if i == k else 0.5 * (he(i, k) + he(k, i))
            cons.append(-(h + 2 * alpha * decay_p) >> EPS * np.eye(n))
            if gamma is not None:
                cons.append(-brl(h, bw, cz_x, gamma, n) >> EPS * np.eye(n + 2))
    prob = cp.Problem(cp.Minimize(gamma if gamma is not None else 0), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return "solver error", None
    return prob.status, (float(gamma.value) if gamma is not None and gamma.value is not None
                         else None)


def largest_decay(form, f, hi=200.0, tol=0.5):
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if solve(form, f, mid)[0] == cp.OPTIMAL:
            lo = mid
        else:
            hi = mid
    return lo


def test_the_descriptor_form_certifies_what_the_standard_form_does():
    for f in (0.3, 0.7):
        standard, descriptor = largest_decay("standard", f), largest_decay("descriptor", f)
        print(f"+-{f:.0%}: largest decay with |u| <= {U_MAX} N m: standard {standard:.2f}, "
              f"descriptor {descriptor:.2f} 1/s")
        assert standard > 20.0
        assert abs(standard - descriptor) <= 0.5, (f, standard, descriptor)
    (s_status, s_gamma), (d_status, d_gamma) = (
        solve("standard", 0.3, 30.0, True), solve("descriptor", 0.3, 30.0, True))
    assert s_status == d_status == cp.OPTIMAL, (s_status, d_status)
    print(f"+-30 %, decay 30: smallest L2 gain standard {s_gamma:.5e}, descriptor {d_gamma:.5e}")
    assert abs(s_gamma - d_gamma) <= 0.01 * s_gamma, (s_gamma, d_gamma)
