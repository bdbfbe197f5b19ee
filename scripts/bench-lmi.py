"""cvxpy + Clarabel on the same elbow LMIs that `lmi` solves (controller, Tanaka, decay
30; observer, LMI (19), decay 15), in the same balanced coordinates, with the same
margins, regulariser and vertex LMIs (see lmi/src/pdc.rs and
lmi/src/scaling.rs). No re-verification of the gains is timed here (cvxpy returns the
solver's answer as it is); the Rust figures include it.

Then the robust designs of lmi/src/robust.rs on elbow-lmi/examples/robust-elbow.toml
(m, l within +-30 % of the paper's: 4 parameter vertices x 2 premise vertices, decay
30): robust decay alone; with the input bound |u| <= 50 N m on the box |e| <= 0.05 rad,
|e'| <= 0.5 rad/s; with an L2-gain bound gamma (the `beta` form); and the smallest
gamma as lmi finds it, in two stages (the 3-block form with gamma a variable, then a
bisection to 1e-3 relative on the bound of the `beta` form), transcribed here with the
same scalings, margins and regulariser.

Prints one JSON line: medians (seconds) of the whole cvxpy call (modelling + solve) and of
Clarabel's own solve time, per problem, and for the smallest gamma its SDP count and the
gamma found. Used by scripts/bench-lmi.sh.
"""

import json
import statistics
import sys
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from test_robust_lmi import corners  # noqa: E402 (the robust designs' parameter corners)

M, L, G, ZMIN, ZMAX = 1.53, 0.21, 9.81, -0.217, 1.0
EPS = 1e-4


def balance(a_list, b_list, alpha):
    """Geometric balancing, same equations as lmi::scaling::Scaling::balance: the
    scaled matrices and rate."""
    d, g, w = balance_scales(a_list, b_list, alpha)
    at = [np.diag(d) @ a @ np.diag(1 / d) / w for a in a_list]
    bt = [np.diag(d) @ b @ np.diag(1 / g) / w for b in b_list]
    return at, bt, alpha / w


def balance_scales(a_list, b_list, alpha):
    """The state, input and time scales (d, g, omega) of lmi::scaling::Scaling::balance."""
    n, m = a_list[0].shape[0], b_list[0].shape[1]
    rows, rhs = [], []
    mag_a = np.max(np.abs(np.array(a_list)), axis=0)
    mag_b = np.max(np.abs(np.array(b_list)), axis=0)
    for i in range(n):
        for j in range(n):
            if mag_a[i, j] > 0:
                r = np.zeros(n + m + 1)
                r[n + m] = -1
                if i != j:
                    r[i] += 1
                    r[j] -= 1
                rows.append(r)
                rhs.append(-np.log(mag_a[i, j]))
        for j in range(m):
            if mag_b[i, j] > 0:
                r = np.zeros(n + m + 1)
                r[i], r[n + j], r[n + m] = 1, -1, -1
                rows.append(r)
                rhs.append(-np.log(mag_b[i, j]))
    if alpha > 0:
        r = np.zeros(n + m + 1)
        r[n + m] = -1
        rows.append(r)
        rhs.append(-np.log(alpha))
    J, y = np.array(rows), np.array(rhs)
    H = J.T @ J + np.diag([1e-6] * (n + m) + [1e-9])
    s = np.linalg.solve(H, J.T @ y)
    e = lambda v: np.exp(np.clip(v, -30.0, 30.0))
    return e(s[:n]), e(s[n:n + m]), float(e(s[n + m]))


def pdc_problem(a_list, b_list, alpha, tanaka):
    at, bt, al = balance(a_list, b_list, alpha)
    n, m = at[0].shape[0], bt[0].shape[1]
    X = cp.Variable((n, n), symmetric=True)
    # every pair its LMI, every gain its variable: the designs solve the full problem (the
    # one-LMI reduction of input-matched vertices serves lmi's feasibility probes only)
    Ms = [cp.Variable((m, n)) for _ in at]
    pairs = [(i, k) for i in range(len(at))
             for k in (range(i, len(at)) if tanaka else [i])]
    t = cp.Variable()
    I = np.eye(n)

    def he(i, k):
        y = at[i] @ X + bt[i] @ Ms[k]
        return y + y.T + 2 * al * X

    cons = [X >> I]
    for i, k in pairs:
        y = he(i, i) if i == k else he(i, k) + he(k, i)
        cons.append(-y - EPS * I >> 0)
    for Mk in Ms:
        cons.append(cp.norm(cp.vec(Mk, order="F"), 2) <= t)
    return cp.Problem(cp.Minimize(t + 1e-3 * cp.trace(X) / n), cons)


def controller():
    a = [np.array([[0, 1], [-G / L * z, 0]]) for z in (ZMIN, ZMAX)]
    b = [np.array([[0], [1 / (M * L * L)]])] * 2
    return pdc_problem(a, b, 30.0, tanaka=True)


def observer():
    a = []
    for z in (ZMIN, ZMAX):
        ao = np.zeros((5, 5))
        ao[0, 1], ao[1, 0], ao[1, 2], ao[2, 3], ao[3, 4] = 1, -G / L * z, 1 / (M * L * L), 1, 1
        a.append(ao)
    c = np.zeros((2, 5))
    c[0, 0] = c[1, 1] = 1
    return pdc_problem([x.T for x in a], [c.T] * 2, 15.0, tanaka=False)


# robust-elbow.toml: the paper's design point, m and l within +-30 %
M_RANGE, L_RANGE = (1.071, 1.989), (0.147, 0.273)
U_MAX, INITIAL_ERRORS = 50.0, (0.05, 0.5)
#: lmi::robust's BOX_MARGIN: the box's corners enlarged so that the solver's tolerance
#: cannot leave the box itself outside the region
BOX_MARGIN = 1e-5


def robust_model():
    """elbow_lmi::robust::elbow_model: per parameter vertex (g/l, 1/(m l^2)) the two
    premise vertices (A_i, B_i) and B_w = B; C_z = [1, 0]."""
    ranges = dict(m_min=M_RANGE[0], m_max=M_RANGE[1], l_min=L_RANGE[0], l_max=L_RANGE[1], g=G)
    vertices = []
    for gl, b in corners(ranges):
        a = [np.array([[0, 1], [-gl * z, 0]]) for z in (ZMIN, ZMAX)]
        bb = np.array([[0], [b]])
        vertices.append((a, [bb, bb], bb))
    return vertices, np.array([[1.0, 0.0]])


def robust_problem(decay=30.0, bound=True, gamma="none"):
    """lmi::robust::RobustControllerProblem::solve_once: gamma "none", "minimise" (the
    3-block form, gamma a variable) or a number (the beta form). Returns the cvxpy
    problem and a function giving the physical gamma of its solution (None without)."""
    vertices, cz = robust_model()
    all_a = [a for v in vertices for a in v[0]]
    all_b = [b for v in vertices for b in v[1]]
    d, g, w = balance_scales(all_a, all_b, decay)
    h = np.array(INITIAL_ERRORS)
    if bound:  # rescale_for_box: the box's widest half-width 1 in scaled units
        kappa = 1 / np.max(h * d)
        d, g = d * kappa, g * kappa
    n, m = 2, 1
    # io_scaling
    bw = [np.diag(d) @ v[2] / w for v in vertices]
    czs = cz @ np.diag(1 / d)
    gw = max(np.max(np.abs(b)) for b in bw) or 1.0
    gz = 1 / np.max(np.abs(czs)) if np.max(np.abs(czs)) > 0 else 1.0
    bw = [b / gw for b in bw]
    czs = czs * gz
    alpha = decay * (1 + 1e-4) / w
    X = cp.Variable((n, n), symmetric=True)
    Ms = [cp.Variable((m, n)) for _ in range(2)]
    floor = 1e-3 * np.min(h * d) ** 2 if bound else 1.0
    margin = EPS * min(floor, 1.0)
    cons = [X - floor * np.eye(n) >> 0]
    v = cp.Variable() if gamma == "minimise" else None
    beta = cp.Variable() if isinstance(gamma, float) else None
    xczt = X @ czs.T
    pairs = [(0, 0), (0, 1), (1, 1)]
    for (a, b, _), bwj in zip(vertices, bw):
        at = [np.diag(d) @ ai @ np.diag(1 / d) / w for ai in a]
        bt = [np.diag(d) @ bi @ np.diag(1 / g) / w for bi in b]

        def he(i, k):
            y = at[i] @ X + bt[i] @ Ms[k]
            return y + y.T

        for i, k in pairs:
            hik = he(i, i) if i == k else 0.5 * (he(i, k) + he(k, i))
            cons.append(-(hik + 2 * alpha * X) - margin * np.eye(n) >> 0)
            if v is not None:
                blk = cp.bmat([[hik, bwj, xczt],
                               [bwj.T, -v * np.eye(1), np.zeros((1, 1))],
                               [xczt.T, np.zeros((1, 1)), -v * np.eye(1)]])
                cons.append(-blk - margin * np.eye(n + 2) >> 0)
            elif beta is not None:
                gt = gamma * gz / gw
                blk = cp.bmat([[hik + beta * (bwj @ bwj.T) / gt ** 2, xczt],
                               [xczt.T, -beta * np.eye(1)]])
                cons.append(-blk - margin * np.eye(n + 1) >> 0)
    if bound:
        ut = U_MAX * g[0]
        for Mk in Ms:
            cons.append(cp.bmat([[X, Mk.T], [Mk, ut * ut * np.eye(1)]]) >> 0)
        for sx in (-1, 1):
            for sv in (-1, 1):
                c = np.array([[sx * h[0] * d[0]], [sv * h[1] * d[1]]]) * (1 + BOX_MARGIN)
                cons.append(cp.bmat([[np.eye(1), c.T], [c, X]]) >> 0)
    if v is not None:
        cost = v
    else:  # pdc::add_gain_regulariser
        t = cp.Variable()
        for Mk in Ms:
            cons.append(cp.norm(cp.vec(Mk, order="F"), 2) <= t)
        cost = t + 1e-3 * cp.trace(X) / n
    problem = cp.Problem(cp.Minimize(cost), cons)
    return problem, (lambda: v.value * gw / gz) if v is not None else (lambda: None)


def smallest_gamma():
    """lmi's two stages: the 3-block form, then a bisection to 1e-3 relative on the beta
    form's bound. Returns (gamma, SDPs solved, Clarabel's total solve time)."""
    p, gamma_of = robust_problem(gamma="minimise")
    p.solve(solver=cp.CLARABEL)
    if p.status != cp.OPTIMAL:
        sys.exit(f"cvxpy status {p.status} (robust, stage 1)")
    lo, hi, solves, core = 0.0, gamma_of(), 1, p.solver_stats.solve_time
    while hi - lo > 1e-3 * hi:
        mid = 0.5 * (lo + hi)
        q, _ = robust_problem(gamma=mid)
        q.solve(solver=cp.CLARABEL)
        solves += 1
        core += q.solver_stats.solve_time
        if q.status == cp.OPTIMAL:
            hi = mid
        else:
            lo = mid
    return hi, solves, core


ROBUST = {
    "robust_decay": lambda: robust_problem(bound=False)[0],
    "robust_bound": lambda: robust_problem()[0],
    # a bound the design meets (about 1.2 times the smallest, see smallest_gamma)
    "robust_gamma": lambda: robust_problem(gamma=ROBUST_GAMMA_BOUND)[0],
}
#: the L2-gain bound of the one-SDP "robust_gamma" problem (both sides solve it)
ROBUST_GAMMA_BOUND = 3e-3


def bench(make, reps):
    total, core, iters = [], [], 0
    for _ in range(reps):
        t0 = time.perf_counter()
        p = make()
        p.solve(solver=cp.CLARABEL)
        total.append(time.perf_counter() - t0)
        if p.status != cp.OPTIMAL:
            sys.exit(f"cvxpy status {p.status}")
        core.append(p.solver_stats.solve_time)
        iters = p.solver_stats.num_iters
    return statistics.median(total), statistics.median(core), iters


if __name__ == "__main__":
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    c_total, c_core, c_it = bench(controller, reps)
    o_total, o_core, o_it = bench(observer, reps)
    out = {
        "controller_cvxpy": c_total, "controller_clarabel_core": c_core,
        "controller_iterations": c_it,
        "observer_cvxpy": o_total, "observer_clarabel_core": o_core,
        "observer_iterations": o_it,
    }
    for name, make in ROBUST.items():
        total, core, it = bench(make, reps)
        out |= {f"{name}_cvxpy": total, f"{name}_clarabel_core": core,
                f"{name}_iterations": it}
    runs, cores = [], []
    for _ in range(max(3, reps // 10)):
        t0 = time.perf_counter()
        gamma, solves, core = smallest_gamma()
        runs.append(time.perf_counter() - t0)
        cores.append(core)
    out |= {"robust_min_gamma_cvxpy": statistics.median(runs),
            "robust_min_gamma_clarabel_core": statistics.median(cores),
            "robust_min_gamma_solves": solves, "robust_min_gamma_gamma": gamma}
    print(json.dumps(out))
