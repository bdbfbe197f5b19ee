"""The paper's co-simulation, redone: the controller FMU (through fmpy's FMU2Slave)
against the real OpenSim 4.6 arm26 model, coupled as the authors coupled Simulink to
OpenSim, and compared with the orchestrator's run of the same scenario on `fmu-arm`.

The scenario file is the one source of what is simulated: time grid, the arm's start
state, the muscle excitations (run sources and the scenario's shared `[[source]]`s),
the controller's parameters (`[fmu.controller].parameters`, overridden by the run's
`parameters`, then by the identifications listed in `use_identified`, whose values are
read from the orchestrator's summary.json so that both sides use the same numbers), the
FMU files (`[fmu.*].path`, as the orchestrator expands them), and the metrics. Nothing
of it is retyped here.

The loop, at every communication point t_k = t0 + k h (the orchestrator's Gauss-Seidel
order arm -> controller, since tau_robot feeds through from theta, theta_dot):

1. read OpenSim's theta, theta_dot and the true human torque (sum of moment arm times
   tendon force, after realizeDynamics) at t_k;
2. set theta, theta_dot as the controller's inputs, read tau_robot (direct feedthrough),
   tau_human_hat, theta_d;
3. hold tau_robot and the excitations u(t_k) over [t_k, t_k+1] in OpenSim (a
   PrescribedController of Constants, see opensim_ref/arm26_ref.py) and integrate to
   t_k+1 with Runge-Kutta-Merson at accuracy 1e-5; step the controller FMU from t_k by h.

At t0 OpenSim starts at the arm's theta_start, theta_dot_start, with activations equal
to the first excitations (raised to each muscle's minimum activation, as fmu-arm does)
and the fibres equilibrated; the controller is initialized with that state as its
inputs, as the orchestrator's initialization exchange does.

Figures are computed by one evaluator implementing the orchestrator's metric
definitions (cosim/src/metrics.rs); on the orchestrator's own CSV it must give
the numbers of its summary.json, which the test checks.
"""

import csv
import json
import math
import os
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from fmpy_master import ARM26, Slave
from opensim_ref import arm26_ref
from test_orchestrator_fmpy_master import ROOT, Signal, expand, flatten, load_scenario, orchestrator_binary

MUSCLES = arm26_ref.MUSCLES

# The coupling this harness implements; a run connected otherwise is refused.
CONNECTIONS = {
    ("arm.theta", "controller.theta"),
    ("arm.theta_dot", "controller.theta_dot"),
    ("controller.tau_robot", "arm.tau_robot"),
}
# The patient in the loop (scenarios/patient.toml): the patient drives the six
# excitations from what it senses and is asked; the controller watches and, when
# `controller.tau_robot -> arm.tau_robot` is connected, assists (otherwise a source
# holds arm.tau_robot).
PATIENT_CONNECTIONS = (
    {(f"patient.excitation.{m}", f"arm.excitation.{m}") for m in MUSCLES}
    | {(f"arm.{q}.{m}", f"patient.{q}.{m}") for q in ("fiber_length", "fiber_velocity") for m in MUSCLES}
    | {("arm.theta", "patient.theta"), ("arm.theta_dot", "patient.theta_dot"),
       ("controller.theta_d", "patient.theta_d"), ("controller.theta_d_dot", "patient.theta_d_dot"),
       ("arm.theta", "controller.theta"), ("arm.theta_dot", "controller.theta_dot")}
)
ROBOT_CONNECTION = ("controller.tau_robot", "arm.tau_robot")
# The arm parameters OpenSim can mirror (anything else would be silently ignored):
# the model and start state, and each muscle's strength (its maximal isometric force
# scaled in the .osim model). A load in the hand is not mirrored, so only 0 is taken.
ARM_PARAMETERS = {"model", "theta_start", "theta_dot_start"}
ARM_SUBJECT_PARAMETERS = {f"strength.{m}" for m in MUSCLES} | {"hand_load_mass"}
# Recorded columns, named as in the orchestrator's CSV.
COLUMNS = [
    "arm.theta",
    "arm.theta_dot",
    "arm.tau_human",
    "controller.theta_d",
    "controller.tau_robot",
    "controller.tau_human_hat",
    "controller.theta_hat",
    "controller.theta_dot_hat",
]
CONTROLLER_OUTPUTS = ["tau_robot", "tau_human_hat", "theta_d", "theta_hat", "theta_dot_hat"]
# With the patient in the loop: what the patient is asked and what it sends, recorded
# too (the orchestrator's patient.toml records these columns).
PATIENT_CONTROLLER_OUTPUTS = ["tau_robot", "tau_human_hat", "theta_d", "theta_d_dot"]
PATIENT_OUTPUTS = ["voluntary_torque", "effort"] + [f"excitation.{m}" for m in MUSCLES]
# (COLUMNS without the observer's angle and velocity, which patient.toml does not record.)
PATIENT_COLUMNS = COLUMNS[:6] + [f"patient.{v}" for v in PATIENT_OUTPUTS]

# Issue 6's definitions: a jump of the true human torque is a change larger than
# 1 N.m within one communication step; 0.3 s after each is left out; relative errors
# only where |tau_h| >= 10 % of its maximum.
JUMP_THRESHOLD = 1.0
JUMP_WINDOW = 0.3
MIN_FRACTION = 0.1


# --------------------------------------------------------------------------- scenario


@dataclass
class CosimSpec:
    """What one run of a scenario asks for, as the harness executes it."""

    scenario: Path
    run: str
    start: float
    stop: float
    step: float
    theta_start: float
    theta_dot_start: float
    excitation: list  # one Signal per muscle, in MUSCLES order
    controller_sources: dict  # controller input name -> Signal
    controller_parameters: dict  # name -> value
    controller_fmu: Path  # the scenario's controller FMU
    metrics: list = field(default_factory=list)  # the run's [[run.metric]] tables
    # With the patient in the loop (excitation is then empty):
    patient_fmu: Path = None
    patient_parameters: dict = field(default_factory=dict)
    strength: list = None  # per muscle, MUSCLES order (None: arm26's forces)
    tau_robot: Signal = None  # arm.tau_robot's source when the robot is not connected

    @property
    def columns(self):
        return PATIENT_COLUMNS if self.patient_fmu is not None else COLUMNS

    @property
    def steps(self):
        return round((self.stop - self.start) / self.step)

    def grid(self, k):
        # The orchestrator's integer grid, t_k = t0 + k h (same float expression).
        return self.start + k * self.step


def _run_table(sc, run_name, path):
    for r in sc.get("run", []):
        if r["name"] == run_name:
            return r
    names = [r["name"] for r in sc.get("run", [])]
    raise KeyError(f"{path}: no run named {run_name!r} (runs: {names})")


def _identified_parameters(sc, run, summary, path):
    """The parameters `use_identified` sets, from summary.json's `identified`, as the
    orchestrator's effective_run does: each identification's `assign` maps
    "instance.variable" to a quantity of its result."""
    out = {}
    for name in run.get("use_identified", []):
        spec = next((i for i in sc.get("identification", []) if i["name"] == name), None)
        if spec is None:
            raise KeyError(f"{path}: run {run['name']!r} uses identification {name!r}, which is not defined")
        if summary is None:
            raise ValueError(f"run {run['name']!r} uses identification {name!r}: the orchestrator's summary.json is needed")
        done = summary.get("identified", {})
        if name not in done:
            raise KeyError(f"summary.json has no identified[{name!r}] (has: {sorted(done)})")
        for target, quantity in spec.get("assign", {}).items():
            if quantity not in done[name]:
                raise KeyError(f"summary.json identified[{name!r}] has no {quantity!r} (has: {sorted(done[name])})")
            out[target] = float(done[name][quantity])
    return out


def cosim_spec(scenario_path, run_name, summary=None):
    """Reads the run `run_name` of a scenario into a CosimSpec (clear errors for what
    the harness cannot mirror). `summary`: the orchestrator's summary.json (a dict),
    needed when the run uses identified parameters."""
    path = Path(scenario_path)
    sc = load_scenario(path)
    base = path.parent
    run = _run_table(sc, run_name, path)
    instances = run.get("instances") or sorted(sc["fmu"])
    with_patient = sorted(instances) == ["arm", "controller", "patient"]
    if sorted(instances) != ["arm", "controller"] and not with_patient:
        raise ValueError(f"{path}: run {run_name!r} has instances {instances}; the harness couples arm and "
                         "controller, or patient, arm and controller")
    conns = set()
    for c in run.get("connections", []):
        a, b = (x.strip() for x in c.split("->"))
        conns.add((a, b))
    if with_patient:
        robot = ROBOT_CONNECTION in conns
        if conns - {ROBOT_CONNECTION} != PATIENT_CONNECTIONS:
            odd = sorted(conns ^ (PATIENT_CONNECTIONS | ({ROBOT_CONNECTION} if robot else set())))
            raise ValueError(f"{path}: run {run_name!r} connects differently from the patient loop the harness "
                             f"implements (differences: {odd})")
    elif conns != CONNECTIONS:
        raise ValueError(f"{path}: run {run_name!r} connects {sorted(conns)}; the harness implements {sorted(CONNECTIONS)}")

    exp = dict(sc.get("experiment", {}))
    exp.update(run.get("experiment", {}))
    if exp.get("algorithm", "gauss-seidel") != "gauss-seidel":
        raise ValueError(f"{path}: run {run_name!r}: algorithm {exp['algorithm']!r}; the harness is Gauss-Seidel")
    order = ["patient", "arm", "controller"] if with_patient else ["arm", "controller"]
    if "order" in exp and list(exp["order"]) != order:
        raise ValueError(f"{path}: run {run_name!r}: order {exp['order']}; the harness exchanges in the order "
                         f"{order} (tau_robot feeds through from theta; the patient's outputs from nothing)")

    # Parameters: the FMU's table, then the run's "instance.variable" overrides, then
    # the identified ones (effective_run's precedence).
    params = {n: flatten(sc["fmu"][n].get("parameters", {})) for n in order}
    overrides = flatten(run.get("parameters", {}))
    overrides.update(_identified_parameters(sc, run, summary, path))
    for key, value in overrides.items():
        inst, _, var = key.partition(".")
        if inst not in params:
            raise ValueError(f"{path}: run {run_name!r}: parameter {key!r} of an instance not in the run")
        params[inst][var] = value
    unknown = set(params["arm"]) - ARM_PARAMETERS - ARM_SUBJECT_PARAMETERS
    if unknown:
        raise ValueError(f"{path}: arm parameters {sorted(unknown)}: OpenSim's arm26 cannot mirror them "
                         f"(the harness knows {sorted(ARM_PARAMETERS | ARM_SUBJECT_PARAMETERS)})")
    load = float(params["arm"].get("hand_load_mass", 0.0))
    if load != 0.0:
        raise ValueError(f"{path}: run {run_name!r}: arm.hand_load_mass = {load}: the OpenSim side has no hand load")
    strength = [float(params["arm"].get(f"strength.{m}", 1.0)) for m in MUSCLES]
    fmus = {n: expand(sc["fmu"][n]["path"], base) for n in order}
    for n, p in fmus.items():
        if not p.is_file():
            raise FileNotFoundError(f"{path}: [fmu.{n}] {p} does not exist: run `cargo fmu` first")
    md = read_model_description(str(fmus["arm"]), validate=False)
    start_of = {v.name: v.start for v in md.modelVariables}
    arm = {n: params["arm"].get(n, start_of[n]) for n in ARM_PARAMETERS}
    if int(arm["model"]) != ARM26:
        raise ValueError(f"{path}: arm model = {arm['model']}: the OpenSim comparison needs the arm26 plant (model = {ARM26})")

    # Sources: the run's own, then the shared ones whose target the run neither drives
    # nor connects.
    sources = list(run.get("source", []))
    own = {s["target"].strip() for s in sources}
    connected = {b for _, b in conns}
    for s in sc.get("source", []):
        t = s["target"].strip()
        if t.split(".")[0] in instances and t not in own and t not in connected:
            sources.append(s)
    excitation = {}
    ctrl_sources = {}
    tau_robot = None
    for s in sources:
        t = s["target"].strip()
        inst, _, var = t.partition(".")
        if inst == "arm" and var.startswith("excitation.") and not with_patient:
            excitation[var[len("excitation."):]] = Signal(s, base)
        elif inst == "arm" and var == "tau_robot" and with_patient:
            tau_robot = Signal(s, base)
        elif inst == "controller":
            ctrl_sources[var] = Signal(s, base)
        else:
            raise ValueError(f"{path}: run {run_name!r}: source on {t!r}, which the OpenSim side cannot mirror")
    if with_patient:
        if (tau_robot is not None) == robot:
            raise ValueError(f"{path}: run {run_name!r}: arm.tau_robot needs exactly one of a source and the "
                             "controller's connection")
    else:
        missing = [m for m in MUSCLES if m not in excitation]
        if missing:
            raise ValueError(f"{path}: run {run_name!r}: no excitation source for {missing}")

    return CosimSpec(
        scenario=path,
        run=run_name,
        start=float(exp.get("start", 0.0)),
        stop=float(exp["stop"]),
        step=float(exp["step"]),
        theta_start=float(arm["theta_start"]),
        theta_dot_start=float(arm["theta_dot_start"]),
        excitation=[] if with_patient else [excitation[m] for m in MUSCLES],
        controller_sources=ctrl_sources,
        controller_parameters=params["controller"],
        controller_fmu=fmus["controller"],
        metrics=list(run.get("metric", [])),
        patient_fmu=fmus.get("patient"),
        patient_parameters=params.get("patient", {}),
        strength=strength,
        tau_robot=tau_robot,
    )


# ------------------------------------------------------------------------ the loop


def _set_parameters(slave, parameters, what="controller"):
    """Sets parameters in variable order, one call per value (before initialization)."""
    f = slave.fmu
    for name, value in parameters.items():
        if name not in slave.vr:
            raise KeyError(f"the {what} FMU has no variable {name!r}")
        ty = slave.types[name]
        if ty == "Boolean":
            f.setBoolean([slave.vr[name]], [bool(value)])
        elif ty in ("Integer", "Enumeration"):
            f.setInteger([slave.vr[name]], [int(value)])
        else:
            f.setReal([slave.vr[name]], [float(value)])


def _record(data, columns, wall0):
    """Rows (time, columns...) as {"time": ..., column: ...}, with the wall time since
    wall0 in "wall_time_s"."""
    out = {"time": data[:, 0]}
    for j, c in enumerate(columns):
        out[c] = data[:, j + 1]
    out["wall_time_s"] = time.perf_counter() - wall0
    return out


def run_opensim_cosim(spec, accuracy=1e-5):
    """Runs the closed loop; returns {"time": ..., column: ...} sampled at t_0..t_n,
    and the wall time in "wall_time_s"."""
    if spec.patient_fmu is not None:
        return run_patient_cosim(spec, accuracy)
    wall0 = time.perf_counter()
    n = spec.steps
    sim = arm26_ref.Arm26(accuracy=accuracy)
    osim = sim.osim
    u0 = [sig.at(spec.grid(0)) for sig in spec.excitation]
    # fmu-arm starts each activation at its excitation raised to the muscle's minimum
    # activation; so does this side.
    a_min = [osim.Thelen2003Muscle.safeDownCast(mu).get_minimum_activation() for mu in sim.muscles]
    a0 = [max(u, lo) for u, lo in zip(u0, a_min)]
    sim.start(spec.theta_start, u0, theta_dot0=spec.theta_dot_start, activation0=a0, t0=spec.start)

    ctrl = Slave(spec.controller_fmu, "controller")
    data = np.empty((n + 1, 1 + len(COLUMNS)))
    try:
        f = ctrl.fmu
        f.setupExperiment(startTime=spec.start, stopTime=spec.grid(n))
        _set_parameters(ctrl, spec.controller_parameters)
        src_names = list(spec.controller_sources)
        src_refs = ctrl.refs(src_names)
        src_sigs = [spec.controller_sources[s] for s in src_names]
        inputs = ctrl.refs(["theta", "theta_dot"])
        outputs = ctrl.refs(CONTROLLER_OUTPUTS)
        f.enterInitializationMode()
        th, thd, tau_h = sim.read_joint()
        if src_refs:
            f.setReal(src_refs, [s.at(spec.start) for s in src_sigs])
        f.setReal(inputs, [th, thd])
        f.exitInitializationMode()
        for k in range(n + 1):
            t = spec.grid(k)
            th, thd, tau_h = sim.read_joint()
            if src_refs:
                f.setReal(src_refs, [s.at(t) for s in src_sigs])
            f.setReal(inputs, [th, thd])
            tau_r, tau_hat, th_d, th_hat, thd_hat = f.getReal(outputs)
            data[k] = (t, th, thd, tau_h, th_d, tau_r, tau_hat, th_hat, thd_hat)
            if k < n:
                u = [sig.at(t) for sig in spec.excitation]
                sim.step(spec.grid(k + 1), u, tau_r)
                f.doStep(currentCommunicationPoint=t, communicationStepSize=spec.grid(k + 1) - t)
    finally:
        ctrl.close()
    return _record(data, COLUMNS, wall0)


def run_patient_cosim(spec, accuracy=1e-5):
    """The patient loop on OpenSim: patient -> arm -> controller, as the orchestrator's
    Gauss-Seidel exchange at each t_k (the patient's outputs depend on no input of the
    same instant, the arm's on none, tau_robot on theta, theta_dot):

    1. read the patient's outputs (its excitations, from what it sensed up to t_k-1);
    2. read OpenSim's theta, theta_dot, the true human torque, and each muscle's fibre
       length and velocity at t_k;
    3. set theta, theta_dot as the controller's inputs, read tau_robot, theta_d,
       theta_d_dot;
    4. set what the patient senses (theta, theta_dot, fibre lengths and velocities) and
       is asked (theta_d, theta_d_dot);
    5. hold the excitations and tau_robot (or its source) over [t_k, t_k+1] in OpenSim
       and step both FMUs from t_k.

    Initialization mirrors the orchestrator's fixed point: the controller's theta_d at
    t0 does not depend on theta, and the patient's start outputs depend on theta and
    theta_d only (its FMU's documentation), so one pass gives the start excitations,
    with which OpenSim's activations start (raised to each muscle's minimum activation,
    as fmu-arm does) and its fibres are equilibrated."""
    wall0 = time.perf_counter()
    n = spec.steps
    sim = arm26_ref.Arm26(accuracy=accuracy, strength=spec.strength)
    osim = sim.osim
    ctrl = Slave(spec.controller_fmu, "controller")
    pat = Slave(spec.patient_fmu, "patient")
    columns = spec.columns
    data = np.empty((n + 1, 1 + len(columns)))
    try:
        fc, fp = ctrl.fmu, pat.fmu
        for f in (fc, fp):
            f.setupExperiment(startTime=spec.start, stopTime=spec.grid(n))
        _set_parameters(ctrl, spec.controller_parameters)
        _set_parameters(pat, spec.patient_parameters, "patient")
        src_names = list(spec.controller_sources)
        src_refs = ctrl.refs(src_names)
        src_sigs = [spec.controller_sources[s] for s in src_names]
        c_in = ctrl.refs(["theta", "theta_dot"])
        c_out = ctrl.refs(PATIENT_CONTROLLER_OUTPUTS)
        p_in = pat.refs(["theta", "theta_dot"] + [f"fiber_length.{m}" for m in MUSCLES]
                        + [f"fiber_velocity.{m}" for m in MUSCLES] + ["theta_d", "theta_d_dot"])
        p_out = pat.refs(PATIENT_OUTPUTS)
        n_exc = len(MUSCLES)

        def exchange(t, th, thd, fibers):
            # Steps 3 and 4 of the exchange at t; returns the controller's outputs.
            if src_refs:
                fc.setReal(src_refs, [s.at(t) for s in src_sigs])
            fc.setReal(c_in, [th, thd])
            c = fc.getReal(c_out)
            fp.setReal(p_in, [th, thd] + list(fibers[0]) + list(fibers[1]) + [c[2], c[3]])
            return c

        fc.enterInitializationMode()
        fp.enterInitializationMode()
        # The fibres OpenSim has before its start: anything (the patient replaces them by
        # its internal model's rest values in initialization mode).
        exchange(spec.start, spec.theta_start, spec.theta_dot_start, ([0.0] * n_exc, [0.0] * n_exc))
        u0 = list(fp.getReal(p_out))[-n_exc:]
        a_min = [osim.Thelen2003Muscle.safeDownCast(mu).get_minimum_activation() for mu in sim.muscles]
        a0 = [max(u, lo) for u, lo in zip(u0, a_min)]
        sim.start(spec.theta_start, u0, theta_dot0=spec.theta_dot_start, activation0=a0, t0=spec.start)
        th, thd, _ = sim.read_joint()
        exchange(spec.start, th, thd, sim.read_fibers())
        fc.exitInitializationMode()
        fp.exitInitializationMode()
        for k in range(n + 1):
            t = spec.grid(k)
            p = fp.getReal(p_out)
            th, thd, tau_h = sim.read_joint()
            tau_r, tau_hat, th_d, _ = exchange(t, th, thd, sim.read_fibers())
            data[k] = (t, th, thd, tau_h, th_d, tau_r, tau_hat, *p)
            if k < n:
                held = tau_r if spec.tau_robot is None else spec.tau_robot.at(t)
                sim.step(spec.grid(k + 1), p[-n_exc:], held)
                h = spec.grid(k + 1) - t
                fp.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                fc.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    finally:
        pat.close()
        ctrl.close()
    return _record(data, columns, wall0)


def simulate_case(scenario_path, run_name, summary, csv_out=None):
    """One OpenSim co-simulation of a scenario's run (a top-level function, so it can
    run in a worker process). Writes the record to csv_out if given."""
    spec = cosim_spec(scenario_path, run_name, summary)
    rec = run_opensim_cosim(spec)
    if csv_out is not None:
        write_csv(csv_out, rec)
    return rec


def write_csv(path, rec):
    columns = [c for c in rec if c not in ("time", "wall_time_s")]
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time"] + columns)
        for i in range(len(rec["time"])):
            w.writerow([repr(float(rec["time"][i]))] + [repr(float(rec[c][i])) for c in columns])


def read_csv(path):
    """A recorder CSV as {column: float array}."""
    with open(path) as f:
        header = next(csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, j] for j, name in enumerate(header)}


# ------------------------------------------------------------------ orchestrator side


def run_orchestrator(scenario_path, out_dir, target):
    """`orchestrator run <scenario> --out <out_dir> --quiet`; returns summary.json."""
    cmd = [str(orchestrator_binary()), "run", str(scenario_path), "--out", str(out_dir), "--quiet"]
    r = subprocess.run(cmd, cwd=ROOT, env={**os.environ, "CARGO_TARGET_DIR": str(target)},
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"`{' '.join(cmd)}` failed ({r.returncode}): {r.stderr.strip()[-1500:]}")
    return json.loads((Path(out_dir) / "summary.json").read_text())


def run_metrics(summary, run_name):
    run = next((r for r in summary["runs"] if r["name"] == run_name), None)
    if run is None:
        raise KeyError(f"summary.json has no run {run_name!r} (runs: {[r['name'] for r in summary['runs']]})")
    return run


# ----------------------------------------------------------------------- metrics


def settle_time(t, err, band):
    """Earliest sample time after which |err| <= band to the end (None if the last
    sample is outside): cosim/src/metrics.rs's settle_time."""
    outside = np.nonzero(np.abs(err) > band)[0]
    if len(outside) == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return None
    return float(t[outside[-1] + 1])


def jump_times(t, r, threshold=JUMP_THRESHOLD):
    """Times t_i (i >= 1) where |r_i - r_i-1| > threshold."""
    idx = np.nonzero(np.abs(np.diff(r)) > threshold)[0] + 1
    return t[idx]


def outside_windows(t, jumps, window=JUMP_WINDOW):
    """Mask of samples outside [t_j, t_j + window] of every jump (closed, as
    metrics.rs's nrmse_outside_jumps)."""
    keep = np.ones(len(t), dtype=bool)
    for tj in jumps:
        keep &= ~((t >= tj) & (t <= tj + window))
    return keep


def _rms(x):
    return float(np.sqrt(np.mean(x**2))) if len(x) else None


def _nrmse(r, s):
    if len(r) == 0:
        return None
    den = float(np.sum(r**2))
    return float(np.sqrt(np.sum((r - s) ** 2) / den)) if den > 0 else None


def _percentile_rel(r, s, p, frac):
    if len(r) == 0:
        return None
    big = (np.abs(r) >= frac * np.max(np.abs(r))) & (r != 0)
    if not big.any():
        return None
    return float(np.percentile(np.abs((r[big] - s[big]) / r[big]), p))


def _start_of(after, done):
    """metrics.rs's start_of: a time, a settle_time metric computed already (None if
    it never settled), or the latest of a list of those."""
    if isinstance(after, str):
        if after not in done:
            raise KeyError(f"after = {after!r} is not a settle_time metric of this run")
        return done[after]
    if isinstance(after, list):
        t = -math.inf
        for a in after:
            x = _start_of(a, done)
            if x is None:
                return None
            t = max(t, x)
        return t
    return float(after)


def evaluate_metrics(rec, metric_specs):
    """The run's [[run.metric]] tables evaluated on a record, with metrics.rs's
    definitions (settling times first; `after` a time, a settle_time metric or the
    latest of a list)."""
    t = rec["time"]
    out = {}
    specs = [m for m in metric_specs if m["kind"] == "settle_time"] + \
            [m for m in metric_specs if m["kind"] != "settle_time"]
    for m in specs:
        s = rec[m["signal"]]
        r = rec[m["reference"]] if "reference" in m else None
        t_from = -math.inf if "after" not in m else _start_of(m["after"], out)
        if t_from is None:
            out[m["name"]] = None
            continue
        w = t >= t_from
        kind = m["kind"]
        thr = float(m.get("jump_threshold", 1.0))
        window = float(m.get("jump_window", 0.3))
        if kind == "rms_error":
            v = _rms((s - r)[w])
        elif kind == "max_abs_error":
            v = float(np.max(np.abs(s - r)[w])) if w.any() else None
        elif kind == "settle_time":
            if ("band" in m) == ("band_fraction" in m):
                raise ValueError(f"metric {m['name']!r}: needs exactly one of band, band_fraction")
            band = float(m["band"]) if "band" in m else float(m["band_fraction"]) * float(np.max(np.abs(r[w]), initial=0.0))
            e = s - r
            if m.get("outside_jumps", False):
                e = np.where(outside_windows(t, jump_times(t, r, thr), window), e, 0.0)
            v = settle_time(t[w], e[w], band) if w.any() else None
        elif kind == "nrmse":
            v = _nrmse(r[w], s[w])
        elif kind == "rel_err_percentile":
            v = _percentile_rel(r[w], s[w], float(m["percentile"]), float(m.get("min_fraction", 0.1)))
        elif kind == "jump_count":
            v = float(np.sum(jump_times(t, r, thr) >= t_from))
        elif kind == "nrmse_outside_jumps":
            keep = w & outside_windows(t, jump_times(t, r, thr), window)
            v = _nrmse(r[keep], s[keep])
        elif kind == "rms":
            v = _rms(s[w])
        elif kind == "max_abs":
            v = float(np.max(np.abs(s[w]))) if w.any() else None
        elif kind == "final":
            v = float(s[w][-1]) if w.any() else None
        elif kind == "abs_share":
            a, b = float(np.sum(np.abs(s[w]))), float(np.sum(np.abs(r[w])))
            v = a / (a + b) if a + b > 0 else None
        else:
            raise ValueError(f"metric {m['name']!r}: kind {kind!r} unknown to the harness")
        out[m["name"]] = v if v is None or math.isfinite(v) else None
    return out


def find_metric(spec, kind, **fields):
    """The one metric of the run of this kind whose fields have these values (e.g.
    signal, reference, percentile); an error naming what is missing otherwise."""
    found = [m for m in spec.metrics if m["kind"] == kind and all(m.get(k) == v for k, v in fields.items())]
    if len(found) != 1:
        raise LookupError(f"{spec.scenario.name}, run {spec.run!r}: {len(found)} metrics of kind {kind!r} with {fields} "
                          f"(need one; the run has {[m['name'] for m in spec.metrics]})")
    return found[0]


def after_names(after):
    """The settle_time metrics an `after` waits for."""
    if isinstance(after, str):
        return {after}
    if isinstance(after, list):
        return set().union(*(after_names(a) for a in after))
    return set()


def ranges(rec):
    """What the trajectories and the human torque span, and the jumps of the true
    human torque (> 1 N.m within one communication step) over the whole run."""
    th, tau = rec["arm.theta"], rec["arm.tau_human"]
    return {
        "theta_min": float(th.min()),
        "theta_max": float(th.max()),
        "tau_human_min": float(tau.min()),
        "tau_human_max": float(tau.max()),
        "tau_human_rms": _rms(tau),
        "torque_jumps_whole_run": len(jump_times(rec["time"], tau)),
    }


def agreement(orch, osim):
    """Orchestrator-vs-OpenSim differences: theta over the whole run; tau_human
    outside the windows after the jumps of the true human torque found in either
    run; tau_human_hat and tau_robot the same way, for information."""
    t = orch["time"]
    if len(t) != len(osim["time"]) or np.max(np.abs(t - osim["time"])) > 1e-9:
        raise ValueError("the two records are not on the same time grid")
    j_orch = jump_times(t, orch["arm.tau_human"])
    j_osim = jump_times(t, osim["arm.tau_human"])
    jumps = np.union1d(j_orch, j_osim)
    keep = outside_windows(t, jumps)
    d = {c: orch[c] - osim[c] for c in osim if c in orch and c not in ("time", "wall_time_s")}
    exc = [f"patient.excitation.{m}" for m in MUSCLES if f"patient.excitation.{m}" in d]
    more = {}
    if exc:
        # With the patient in the loop: how differently it drives the muscles on the two
        # plants (the largest RMS difference over the six muscles, outside the windows).
        more = {
            "rms_excitation_outside": max(_rms(d[c][keep]) for c in exc),
            "rms_voluntary_torque": _rms(d["patient.voluntary_torque"]),
        }
    return more | {
        "jumps_orchestrator": len(j_orch),
        "jumps_opensim": len(j_osim),
        "jump_times": jumps,
        "left_out_samples": int(np.sum(~keep)),
        "samples": len(t),
        "rms_theta": _rms(d["arm.theta"]),
        "max_theta": float(np.max(np.abs(d["arm.theta"]))),
        "rms_theta_dot": _rms(d["arm.theta_dot"]),
        "rms_tau_human_outside": _rms(d["arm.tau_human"][keep]),
        "max_tau_human_outside": float(np.max(np.abs(d["arm.tau_human"][keep]))),
        "rms_tau_human_all": _rms(d["arm.tau_human"]),
        "rms_tau_hat_outside": _rms(d["controller.tau_human_hat"][keep]),
        "rms_tau_robot_outside": _rms(d["controller.tau_robot"][keep]),
    }


# ------------------------------------------------------------------------- table


def _fmt(v):
    if v is None:
        return "never"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if v == 0 or 1e-3 <= abs(v) < 1e4:
        return f"{v:.5g}"
    return f"{v:.4e}"


RANGE_ROWS = [
    ("theta_min", "theta min (rad)"),
    ("theta_max", "theta max (rad)"),
    ("tau_human_min", "tau_human min (N.m)"),
    ("tau_human_max", "tau_human max (N.m)"),
    ("tau_human_rms", "tau_human RMS (N.m)"),
    ("torque_jumps_whole_run", "tau_h jumps > 1 N.m/step, whole run"),
]


def table(title, controller_parameters, range_orch, range_osim, summary_metrics, osim_metrics, agree, wall):
    w = 48
    lines = [f"\n=== {title}",
             "controller: " + ", ".join(f"{k} = {controller_parameters[k]:.6g}" for k in ("m", "l", "g")
                                         if k in controller_parameters)]
    lines.append(f"{'':<{w}} {'fmu-arm (orchestrator)':>24} {'OpenSim 4.6 (harness)':>24}")
    for key, label in RANGE_ROWS:
        lines.append(f"{label:<{w}} {_fmt(range_orch[key]):>24} {_fmt(range_osim[key]):>24}")
    lines.append("-- the run's metrics (orchestrator: its summary.json; OpenSim: the same definitions)")
    for k in summary_metrics:
        lines.append(f"{k:<{w}} {_fmt(summary_metrics[k]):>24} {_fmt(osim_metrics.get(k)):>24}")
    lines.append("-- orchestrator minus OpenSim")
    lines.append(f"{'RMS d(theta) (rad)':<{w}} {_fmt(agree['rms_theta']):>24}   (max {_fmt(agree['max_theta'])})")
    lines.append(f"{'RMS d(theta_dot) (rad/s)':<{w}} {_fmt(agree['rms_theta_dot']):>24}")
    lines.append(f"{'RMS d(tau_human) outside jump windows (N.m)':<{w}} {_fmt(agree['rms_tau_human_outside']):>24}   "
                 f"(max {_fmt(agree['max_tau_human_outside'])}; all samples {_fmt(agree['rms_tau_human_all'])})")
    lines.append(f"{'RMS d(tau_human_hat) outside windows (N.m)':<{w}} {_fmt(agree['rms_tau_hat_outside']):>24}")
    lines.append(f"{'RMS d(tau_robot) outside windows (N.m)':<{w}} {_fmt(agree['rms_tau_robot_outside']):>24}")
    if "rms_excitation_outside" in agree:
        lines.append(f"{'RMS d(patient excitation), worst muscle, outside':<{w}} "
                     f"{_fmt(agree['rms_excitation_outside']):>24}")
        lines.append(f"{'RMS d(patient voluntary_torque) (N.m)':<{w}} {_fmt(agree['rms_voluntary_torque']):>24}")
    jt = ", ".join(f"{x:.3f}" for x in agree["jump_times"])
    lines.append(f"jumps of tau_h > 1 N.m/step: {agree['jumps_orchestrator']} (orchestrator), "
                 f"{agree['jumps_opensim']} (OpenSim); 0.3 s windows after t = [{jt}] s leave out "
                 f"{agree['left_out_samples']} of {agree['samples']} samples")
    lines.append(f"wall time: orchestrator, whole scenario {wall['orchestrator']:.2f} s; "
                 f"OpenSim co-simulation of this run {wall['opensim']:.1f} s")
    return "\n".join(lines)
