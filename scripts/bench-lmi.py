"""cvxpy + Clarabel on the same elbow LMIs that `lmi` solves (controller, Tanaka, decay
30; observer, LMI (19), decay 15), in the same balanced coordinates, with the same
margins, regulariser and vertex LMIs (see lmi/src/pdc.rs and
lmi/src/scaling.rs). No re-verification of the gains is timed here (cvxpy returns the
solver's answer as it is); the Rust figures include it.

Prints one JSON line: medians (seconds) of the whole cvxpy call (modelling + solve) and of
Clarabel's own solve time, per problem. Used by scripts/bench-lmi.sh.
"""

import json
import statistics
import sys
import time

import cvxpy as cp
import numpy as np

M, L, G, ZMIN, ZMAX = 1.53, 0.21, 9.81, -0.217, 1.0
EPS = 1e-4


def balance(a_list, b_list, alpha):
    """Geometric balancing, same equations as lmi::scaling::Scaling::balance."""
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
    d, g, w = np.exp(s[:n]), np.exp(s[n:n + m]), np.exp(s[n + m])
    at = [np.diag(d) @ a @ np.diag(1 / d) / w for a in a_list]
    bt = [np.diag(d) @ b @ np.diag(1 / g) / w for b in b_list]
    return at, bt, alpha / w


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
    print(json.dumps({
        "controller_cvxpy": c_total, "controller_clarabel_core": c_core,
        "controller_iterations": c_it,
        "observer_cvxpy": o_total, "observer_clarabel_core": o_core,
        "observer_iterations": o_it,
    }))
