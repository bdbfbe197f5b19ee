"""The controller FMU synthesizes its own gains at fmi2ExitInitializationMode (issue 4,
items 5 and 7): checked here from outside, through fmpy, independently of the Rust code.

- The gains it exposes (calculated parameters F0[1] ... L1[5,2]) are checked with numpy
  eigenvalues at every vertex pair and with a common Lyapunov matrix found by cvxpy
  (Clarabel) for the requested decay rates; the check is shown able to fail.
- The closed loop on the point-mass nominal plant with these gains meets the issue's
  figures, as it does with the paper's gains set by the user.
- An infeasible request fails fmi2ExitInitializationMode with the solver's message; a
  communication step beyond the certified one is warned once, with both numbers.
"""

import re
import shutil
import time
from ctypes import byref

import cvxpy as cp
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, free)
from fmpy.logging import addLoggerProxy

FMI2_WARNING, FMI2_ERROR = 1, 3

# The paper's published gains (section IV): a fixture, set as user gains below.
PAPER_F = [[-358.19, -13.40], [-399.66, -13.87]]
PAPER_L = [
    [[15.50, 14.52], [-23.89, 175.71], [-165.98, 942.79], [-4540.56, 25778.87],
     [-41922.10, 237940.50]],
    [[15.49, -64.53], [117.67, 175.71], [804.13, 942.79], [21997.70, 25778.87],
     [203100.27, 237940.50]],
]


class Instance:
    """One FMU instance addressed by names, with its log messages collected."""

    def __init__(self, path, name="instance"):
        self.md = read_model_description(str(path), validate=False)
        self.unzip_dir = extract(str(path))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.messages = []

        def log(_env, _name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(log)
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(cb))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(callbacks=cb, loggingOn=True)

    def set(self, values):
        for name, value in values.items():
            v = self.var[name]
            if v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def get(self, names):
        return np.array(self.fmu.getReal([self.var[n].valueReference for n in names]))

    def initialize(self, parameters=None, stop_time=20.0):
        """Sets the parameters and leaves initialization mode; returns the wall time of
        fmi2ExitInitializationMode (s)."""
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        self.set(parameters or {})
        t0 = time.perf_counter()
        self.fmu.exitInitializationMode()
        return time.perf_counter() - t0

    def warnings(self):
        return [m for s, _, m in self.messages if s == FMI2_WARNING]

    def close(self):
        try:
            self.fmu.terminate()
        except FMICallException:
            pass  # an instance in the error state cannot terminate
        self.fmu.freeInstance()
        shutil.rmtree(self.unzip_dir, ignore_errors=True)


@pytest.fixture
def controller(controller_fmu):
    instances = []

    def make(name="controller"):
        instances.append(Instance(controller_fmu, name))
        return instances[-1]

    yield make
    for i in instances:
        i.close()


F_NAMES = [[f"F{k}[{j}]" for j in (1, 2)] for k in (0, 1)]
L_NAMES = [[[f"L{k}[{i},{j}]" for j in (1, 2)] for i in range(1, 6)] for k in (0, 1)]


def read_gains(c):
    f = np.array([c.get(row) for row in F_NAMES])
    l = np.array([[c.get(row) for row in rows] for rows in L_NAMES])
    return f, l


def user_gain_parameters(f, l):
    p = {"synthesize_gains": False}
    for k in (0, 1):
        for j in (0, 1):
            p[f"F{k}_user[{j + 1}]"] = f[k][j]
        for i in range(5):
            for j in (0, 1):
                p[f"L{k}_user[{i + 1},{j + 1}]"] = l[k][i][j]
    return p


def vertex_models(m, l, g, z_min, z_max):
    """Independent transcription of the paper's vertex matrices (section IV), with
    1/(m l^2) in the observer's row 2, column 3."""
    b = np.array([[0.0], [1.0 / (m * l * l)]])
    a = [np.array([[0.0, 1.0], [-(g / l) * z, 0.0]]) for z in (z_min, z_max)]
    ao = []
    for z in (z_min, z_max):
        x = np.zeros((5, 5))
        x[0, 1], x[1, 0], x[1, 2], x[2, 3], x[3, 4] = 1.0, -(g / l) * z, 1.0 / (m * l * l), 1.0, 1.0
        ao.append(x)
    c = np.hstack([np.eye(2), np.zeros((2, 3))])
    return a, b, ao, c


def common_lyapunov_status(hs, alpha, verify_inaccurate=False):
    """Is there P = P^T > 0 with H^T P + P H + 2 alpha P < 0 for every H? cvxpy with
    Clarabel, after a common diagonal similarity that balances the matrices (the
    observer's gains reach 1e5; the similarity does not change feasibility).
    `verify_inaccurate`: a P that Clarabel returns as "optimal_inaccurate" still proves
    the rate if it meets the inequalities, checked here by eigenvalues (then "optimal")."""
    n = hs[0].shape[0]
    s = np.sum([np.abs(h) for h in hs], axis=0) + np.eye(n)
    d = np.ones(n)
    for _ in range(50):  # Osborne-style balancing of the summed magnitudes
        for i in range(n):
            r = sum(s[i, j] * d[j] / d[i] for j in range(n) if j != i)
            col = sum(s[j, i] * d[i] / d[j] for j in range(n) if j != i)
            if r > 0 and col > 0:
                d[i] *= np.sqrt(r / col)
    t = np.diag(d)
    tinv = np.diag(1.0 / d)
    hb = [tinv @ h @ t for h in hs]
    scale = max(np.max(np.abs(h)) for h in hb)
    hb = [h / scale for h in hb]
    a = alpha / scale
    p = cp.Variable((n, n), symmetric=True)
    eps = 1e-7
    # P between I and 1e8 I: the bound keeps the problem compact, so Clarabel reports a
    # clean infeasibility; a P found is still a valid proof.
    cons = [p >> np.eye(n), p << 1e8 * np.eye(n)]
    for h in hb:
        q = h.T @ p + p @ h + 2 * a * p
        cons.append((q + q.T) / 2 << -eps * np.eye(n))
    prob = cp.Problem(cp.Minimize(cp.trace(p)), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as e:
        return f"solver error: {e}"
    if verify_inaccurate and prob.status == cp.OPTIMAL_INACCURATE and p.value is not None:
        pv = (p.value + p.value.T) / 2
        sym = lambda q: (q + q.T) / 2  # noqa: E731
        if np.min(np.linalg.eigvalsh(pv)) > 0 and all(
                np.max(np.linalg.eigvalsh(sym(h.T @ pv + pv @ h + 2 * a * pv))) < 0 for h in hb):
            return cp.OPTIMAL
    return prob.status


def tanaka_conditions(a, b, f):
    fr = [np.asarray(fk).reshape(1, 2) for fk in f]
    hs = [a[i] + b @ fr[i] for i in (0, 1)]
    hs.append(0.5 * (a[0] + b @ fr[1] + a[1] + b @ fr[0]))
    return hs


def test_default_gains_are_synthesized_and_independently_certified(controller):
    c = controller()
    exit_time = c.initialize()
    m, l, g, z_min, z_max, alpha_c, alpha_o = c.get(
        ["m", "l", "g", "z_min", "z_max", "controller_decay_rate", "observer_decay_rate"])
    assert (alpha_c, alpha_o) == (30.0, 15.0)
    f, lg = read_gains(c)
    cert_c, cert_o, h_max = c.get(
        ["controller_decay_certified", "observer_decay_certified", "max_certified_step"])
    log = [msg for _, _, msg in c.messages if "synthesized in" in msg]
    print(f"\nF = {f.tolist()}\nL0 = {lg[0].tolist()}\nL1 = {lg[1].tolist()}"
          f"\ncertified {cert_c:.4f} / {cert_o:.4f} 1/s, max step {1e3 * h_max:.3f} ms"
          f"\nfmi2ExitInitializationMode {1e3 * exit_time:.2f} ms; FMU log: {log}")
    assert len(log) == 1
    # Synthesized, not the paper's.
    assert not np.allclose(f, PAPER_F)
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(lg))
    assert cert_c >= 30.0 * 0.999 and cert_o >= 15.0 * 0.999
    assert h_max > 1e-3

    a, b, ao, cmat = vertex_models(m, l, g, z_min, z_max)
    # Every vertex pair A_i + B F_k is Hurwitz; the matched ones decay at the rate.
    for i in (0, 1):
        for k in (0, 1):
            ev = np.linalg.eigvals(a[i] + b @ f[k].reshape(1, 2))
            assert np.max(ev.real) < 0.0, (i, k, ev)
        ev = np.linalg.eigvals(a[i] + b @ f[i].reshape(1, 2))
        assert np.max(ev.real) <= -30.0 * (1 - 1e-3), (i, ev)
        ev_o = np.linalg.eigvals(ao[i] - lg[i] @ cmat)
        assert np.max(ev_o.real) <= -15.0 * (1 - 1e-3), (i, ev_o)
    # A common Lyapunov matrix, found by cvxpy, for the requested rates (0.1 % margin:
    # the certificates' tolerance).
    hs_c = tanaka_conditions(a, b, f)
    hs_o = [ao[i] - lg[i] @ cmat for i in (0, 1)]
    assert common_lyapunov_status(hs_c, 30.0 * 0.999) == cp.OPTIMAL
    assert common_lyapunov_status(hs_o, 15.0 * 0.999) == cp.OPTIMAL
    # The check can fail: no P exists for a rate beyond the slowest vertex pole (the
    # observer's 1e5-sized entries leave Clarabel at "infeasible_inaccurate" there).
    refused = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
    slowest_o = min(-np.max(np.linalg.eigvals(h).real) for h in hs_o)
    assert common_lyapunov_status(hs_o, 1.05 * slowest_o) in refused
    slowest_c = min(-np.max(np.linalg.eigvals(h).real) for h in hs_c)
    assert common_lyapunov_status(hs_c, 1.05 * slowest_c) == cp.INFEASIBLE


def test_angle_only_gains_are_independently_certified(controller):
    """observer_output = 2: the FMU's 5x1 observer gains (first column of L0, L1; the
    second must be 0) certified with C = [1 0 0 0 0] by cvxpy: a common Lyapunov matrix
    for the observer decay rate 15, and none for a rate past the slowest pole."""
    c = controller()
    c.initialize({"observer_output": 2})
    m, l, g, z_min, z_max = c.get(["m", "l", "g", "z_min", "z_max"])
    f, lg = read_gains(c)
    cert_o, h_max = c.get(["observer_decay_certified", "max_certified_step"])
    print(f"\nangle-only L0 = {lg[0][:, 0].tolist()}\nL1 = {lg[1][:, 0].tolist()}"
          f"\ncertified {cert_o:.4f} 1/s, max step {1e3 * h_max:.3f} ms")
    assert np.all(lg[:, :, 1] == 0.0), lg
    assert cert_o >= 15.0 * 0.999 and h_max > 1e-3
    a, b, ao, _ = vertex_models(m, l, g, z_min, z_max)
    c1 = np.zeros((1, 5))
    c1[0, 0] = 1.0
    hs_o = [ao[i] - lg[i][:, :1] @ c1 for i in (0, 1)]
    # Designed at the rate itself: the slowest vertex pole sits at -15.0046, so a
    # common P 0.1 % below the rate is nearly degenerate (Clarabel: "inaccurate", and
    # its P misses by rounding); 0.2 % below, cvxpy proves it (a P that is returned
    # inaccurate is checked directly).
    assert common_lyapunov_status(hs_o, 15.0 * 0.998, verify_inaccurate=True) == cp.OPTIMAL
    # The check can fail: no P for a rate past the slowest vertex pole (at 1.02-1.1
    # times it Clarabel stops with a numerical failure, at 1.5 it reports infeasibility).
    slowest_o = min(-np.max(np.linalg.eigvals(h).real) for h in hs_o)
    assert common_lyapunov_status(hs_o, 1.5 * slowest_o) in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
    # The controller gains are the nominal design's.
    assert common_lyapunov_status(tanaka_conditions(a, b, f), 30.0 * 0.999) == cp.OPTIMAL


def test_paper_gains_set_by_the_user_are_used_and_certified(controller):
    c = controller()
    c.initialize(user_gain_parameters(PAPER_F, PAPER_L))
    f, lg = read_gains(c)
    assert np.array_equal(f, np.array(PAPER_F))
    assert np.array_equal(lg, np.array(PAPER_L))
    cert_c, cert_o, h_max = c.get(
        ["controller_decay_certified", "observer_decay_certified", "max_certified_step"])
    print(f"\npaper gains: certified {cert_c:.4f} / {cert_o:.4f} 1/s, "
          f"max step {1e3 * h_max:.3f} ms")
    assert cert_c > 30.0 and cert_o >= 15.0 * 0.99 and h_max > 1e-3
    assert c.warnings() == []


def test_user_gains_ignored_while_synthesizing_are_warned(controller):
    c = controller()
    c.initialize({"F0_user[1]": -100.0})
    (w,) = c.warnings()
    assert "F0_user[1]" in w and "synthesize_gains" in w
    assert c.get(["F0[1]"])[0] != -100.0


@pytest.mark.parametrize("parameters, asked", [
    ({"observer_decay_rate": 1e5}, "100000"),
    ({"controller_decay_rate": 1e6}, "1000000"),
])
def test_infeasible_request_fails_exit_initialization_with_the_message(controller, parameters,
                                                                       asked):
    c = controller()
    with pytest.raises(FMICallException):
        c.initialize(parameters)
    errors = [m for s, _, m in c.messages if s == FMI2_ERROR]
    print(f"\n{parameters}: {errors}")
    assert len(errors) == 1
    assert asked in errors[0] and "largest feasible decay rate" in errors[0]
    achievable = float(re.search(r"largest feasible decay rate is about ([0-9.]+)",
                                 errors[0]).group(1))
    assert 0.0 < achievable < float(asked)


def test_absurd_premise_bounds_give_verified_gains_and_a_tiny_certified_step(controller):
    """z in [-1e7, 1e7], far beyond the range of sin(x)/x ([-0.2172, 1]): merely
    conservative, and feasible, since both the controller's and the observer's premise
    enter through a matched input (the gains can cancel it). The FMU synthesizes gains
    for it (an earlier lmi returned observer gains with right-half-plane poles here, which
    the FMU's eigenvalue guard refused); they must hold up under an independent check
    (numpy eigenvalues of every vertex loop against the requested decay rates), and the
    sampled-data check must say they are useless at 1 ms."""
    c = controller()
    c.initialize({"z_min": -1e7, "z_max": 1e7})
    m, l, g, z_min, z_max, alpha_c, alpha_o, h_max = c.get(
        ["m", "l", "g", "z_min", "z_max", "controller_decay_rate", "observer_decay_rate",
         "max_certified_step"])
    f, lg = read_gains(c)
    a, b, ao, cm = vertex_models(m, l, g, z_min, z_max)
    abscissa = lambda h: max(np.linalg.eigvals(h).real)
    ctrl = [float(abscissa(h)) for h in tanaka_conditions(a, b, f)]
    obs = [float(abscissa(ao[i] - lg[i] @ cm)) for i in (0, 1)]
    print(f"\nspectral abscissae: controller {ctrl}, observer {obs}; max step {h_max:.3g} s")
    assert max(ctrl) <= -alpha_c * (1 - 1e-6), ctrl
    assert max(obs) <= -alpha_o * (1 - 1e-6), obs
    assert 0.0 < h_max < 1e-4
    assert len(step_warnings(c, [1e-3])) == 1


def test_bad_premise_bounds_are_refused_by_name(controller):
    c = controller()
    with pytest.raises(FMICallException):
        c.initialize({"z_min": 1.0, "z_max": 0.5})
    errors = [m for s, _, m in c.messages if s == FMI2_ERROR]
    assert any("z_min < z_max" in e for e in errors), errors


def step_warnings(c, steps):
    t = 0.0
    for h in steps:
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    return [w for w in c.warnings() if "max_certified_step" in w]


def test_a_step_beyond_the_certified_one_is_warned_once_with_both_numbers(controller):
    ok = controller("one_ms")
    ok.initialize()
    assert step_warnings(ok, [1e-3] * 20) == []
    c = controller("long_step")
    c.initialize()
    (h_max,) = c.get(["max_certified_step"])
    h = round(1.2 * h_max, 4)
    warned = step_warnings(c, [1e-3, h, h, 1e-3])
    print(f"\nmax certified step {h_max} s, step {h} s: {warned}")
    assert len(warned) == 1
    assert f"h = {h} s" in warned[0] and f"max_certified_step = {h_max} s" in warned[0]


def test_wide_premise_bounds_shrink_the_certified_step_below_1_ms(controller):
    c = controller()
    c.initialize({"z_min": -1e5, "z_max": 1e5})
    (h_max,) = c.get(["max_certified_step"])
    assert 0.0 < h_max < 1e-3
    assert len(step_warnings(c, [1e-3, 1e-3])) == 1


def run_point_mass_loop(controller_fmu, arm_fmu, controller_parameters, step=1e-3,
                        stop_time=20.0, m=1.53, l=0.21, g=9.81):
    """The coupled loop of fmpy_master.run_coupled, on the arm FMU's point-mass model
    (model = 2) with the controller's nominal inertia and gravity torque."""
    ctrl, arm = Instance(controller_fmu, "controller"), Instance(arm_fmu, "arm")
    try:
        ctrl.initialize(controller_parameters, stop_time)
        arm.initialize({"model": 2, "inertia": m * l * l, "gravity_torque": m * g * l},
                       stop_time)
        vr = lambda inst, names: [inst.var[n].valueReference for n in names]
        arm_out = vr(arm, ["theta", "theta_dot", "tau_human"])
        ctrl_in, arm_in = vr(ctrl, ["theta", "theta_dot"]), vr(arm, ["tau_robot"])
        ctrl_out = vr(ctrl, ["tau_robot", "tau_human_hat", "theta_d"])
        n = int(round(stop_time / step))
        data = np.empty((n + 1, 5))
        for k in range(n + 1):
            t = k * step
            theta, theta_dot, tau_h = arm.fmu.getReal(arm_out)
            ctrl.fmu.setReal(ctrl_in, [theta, theta_dot])
            tau_r, tau_h_hat, theta_d = ctrl.fmu.getReal(ctrl_out)
            arm.fmu.setReal(arm_in, [tau_r])
            data[k] = (t, theta, theta_d, tau_h, tau_h_hat)
            if k < n:
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                arm.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
    finally:
        ctrl.close()
        arm.close()
    t, theta, theta_d, tau_h, tau_h_hat = data.T
    late = t >= 2.0
    tracking = np.sqrt(np.mean((theta_d[late] - theta[late]) ** 2))
    nrmse = np.sqrt(np.sum((tau_h[late] - tau_h_hat[late]) ** 2) / np.sum(tau_h[late] ** 2))
    return tracking, nrmse, theta


@pytest.mark.parametrize("gains", ["synthesized", "paper"])
def test_closed_loop_meets_the_issue_figures(controller_fmu, arm_fmu, gains):
    params = {} if gains == "synthesized" else user_gain_parameters(PAPER_F, PAPER_L)
    tracking, nrmse, theta = run_point_mass_loop(controller_fmu, arm_fmu, params)
    print(f"\n{gains} gains, point mass, 1 ms, t >= 2 s: tracking RMS {tracking:.3e} rad, "
          f"torque NRMSE {100 * nrmse:.3f} %")
    assert np.all(np.isfinite(theta)) and theta.min() < 0.0 and theta.max() > 3.0
    assert tracking < 1e-3
    assert nrmse < 0.01
