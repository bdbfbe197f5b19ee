"""Issue 6, item 4: the paper's co-simulation against the real OpenSim 4.6, compared with
the orchestrator's run of the same scenario on fmu-arm.

For each scenario (paper.toml, anatomical.toml) and each of its runs "assisted" (the
paper's m, l) and "assisted_identified" (the m, l the orchestrator identified, read from
its summary.json so both sides use the same numbers), the controller FMU is coupled
through fmpy to OpenSim's arm26 (shoulder welded, CoordinateActuator of optimal force 1
on r_elbow_flex, the scenario's six excitations) at the scenario's step, as the authors
coupled Simulink to OpenSim (see opensim_cosim.py), and `orchestrator run` runs the
scenario on fmu-arm. Printed side by side (pytest -rsP shows it): trajectories' ranges,
human torque, estimate, the summary figures, and the differences. Targets (issue 6):

* tracking RMS after settling below 0.01 rad, on fmu-arm and on OpenSim;
* orchestrator vs OpenSim: RMS difference in theta below 0.005 rad, and in tau_human
  below 0.05 N.m outside the windows of 0.3 s after each jump (> 1 N.m within one
  step) of the true human torque in either run;
* with the identified parameters, on both: paper scenario, NRMSE outside jumps below
  1 % and median relative error below 0.5 %; anatomical scenario, NRMSE below 1 %.
  With the paper's parameters the estimate's figures are reported as they are.

With the patient FMU in the loop (issue 14, scenarios/patient.toml: patient, arm and
controller, no excitation table), the same harness drives OpenSim's muscles with the
patient FMU's excitations and feeds it OpenSim's angle, velocity, fibre lengths and
velocities; the same agreement targets hold, and the assisted runs track within
0.01 rad RMS on both plants.

Each orchestrator run and each OpenSim run happens once (module fixture); the OpenSim
runs go to min(2, cores) worker processes. Their CSVs stay in pytest's tmp dir (the
path is printed).
"""

import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

import pytest

# A hard import: the pinned venv has opensim 4.6; a missing reference must fail CI.
import opensim  # noqa: F401

import opensim_cosim as oc
from test_orchestrator_fmpy_master import target_dir

SCENARIOS = ["paper", "anatomical"]
RUNS = ["assisted", "assisted_identified"]
CASES = [(s, r) for s in SCENARIOS for r in RUNS]
IDENTIFIED = [c for c in CASES if c[1] == "assisted_identified"]
# The patient FMU in the loop (issue 14): scenarios/patient.toml's healthy and severe
# presets, alone (the patient's own feedback loop through the plant, no robot) and
# assisted. The other presets lie between these two.
PATIENT_CASES = [("patient", f"{p}_{r}") for p in ("healthy", "severe") for r in ("alone", "assisted")]
PATIENT_ASSISTED = [c for c in PATIENT_CASES if c[1].endswith("_assisted")]
ALL_CASES = CASES + PATIENT_CASES

TRACKING_RMS = 0.01  # rad
AGREE_THETA = 0.005  # rad
AGREE_TAU_HUMAN = 0.05  # N.m, outside the jump windows
ESTIMATE_TARGETS = {
    "paper": {"torque_estimate_nrmse_outside_jumps": 0.01, "torque_estimate_rel_err_p50": 0.005},
    "anatomical": {"torque_estimate_nrmse": 0.01},
}


def _id(case):
    return f"{case[0]}-{case[1]}"


@pytest.fixture(scope="module")
def cosim(arm_fmu, controller_fmu, tmp_path_factory):
    """{case: dict of the two records, figures, agreement, or the error}: every
    orchestrator run and OpenSim co-simulation once."""
    out = {}
    summaries = {}
    for s in dict.fromkeys(c[0] for c in ALL_CASES):
        path = oc.ROOT / "scenarios" / f"{s}.toml"
        d = tmp_path_factory.mktemp(f"orchestrator_{s}")
        t0 = time.perf_counter()
        try:
            if not path.is_file():
                raise FileNotFoundError(f"{path} does not exist")
            summaries[s] = (oc.run_orchestrator(path, d, target_dir()), d, time.perf_counter() - t0)
        except Exception as e:  # reported by every test of the scenario
            summaries[s] = e
    csv_dir = tmp_path_factory.mktemp("opensim_cosim")
    print(f"\nOpenSim co-simulation records in {csv_dir}")
    jobs = {}
    workers = max(1, min(2, os.cpu_count() or 1))
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        for case in ALL_CASES:
            s, r = case
            if isinstance(summaries[s], Exception):
                out[case] = summaries[s]
                continue
            summary = summaries[s][0]
            jobs[case] = pool.submit(oc.simulate_case, oc.ROOT / "scenarios" / f"{s}.toml", r,
                                     summary, csv_dir / f"{s}_{r}.opensim.csv")
        for case, job in jobs.items():
            s, r = case
            summary, d, orch_wall = summaries[s]
            try:
                osim = job.result()
                spec = oc.cosim_spec(oc.ROOT / "scenarios" / f"{s}.toml", r, summary)
                orch = oc.read_csv(d / f"{r}.csv")
                out[case] = {
                    "spec": spec,
                    "summary": summary,
                    "orch": orch,
                    "osim": osim,
                    "range_orch": oc.ranges(orch),
                    "range_osim": oc.ranges(osim),
                    "metrics_orch": oc.evaluate_metrics(orch, spec.metrics),
                    "metrics_osim": oc.evaluate_metrics(osim, spec.metrics),
                    "agree": oc.agreement(orch, osim),
                    "wall": {"orchestrator": orch_wall, "opensim": osim["wall_time_s"]},
                }
            except Exception as e:
                out[case] = e
    return out


def _case(cosim, case):
    c = cosim[case]
    if isinstance(c, Exception):
        pytest.fail(f"{_id(case)}: {type(c).__name__}: {c}", pytrace=False)
    return c


@pytest.mark.parametrize("case", ALL_CASES, ids=_id)
def test_side_by_side_table(cosim, case):
    """Prints the table; the harness's metric evaluator must reproduce the
    orchestrator's summary.json on the orchestrator's own CSV, so the OpenSim column
    is computed exactly as the orchestrator computes its figures."""
    c = _case(cosim, case)
    spec = c["spec"]
    summary_metrics = oc.run_metrics(c["summary"], case[1])["metrics"]
    print(oc.table(f"{case[0]}.toml, run {case[1]!r}: OpenSim 4.6 arm26 vs fmu-arm, step {spec.step} s",
                   spec.controller_parameters, c["range_orch"], c["range_osim"], summary_metrics,
                   c["metrics_osim"], c["agree"], c["wall"]))
    mine = c["metrics_orch"]
    assert set(mine) == set(summary_metrics), (sorted(mine), sorted(summary_metrics))
    for k, v in summary_metrics.items():
        if v is None:
            assert mine[k] is None, (k, mine[k])
        else:
            assert mine[k] is not None and math.isclose(mine[k], v, rel_tol=1e-9, abs_tol=1e-12), (k, mine[k], v)


def _settled_metric(spec, kind, **fields):
    """The run's metric of this kind, checked to start after a settling time."""
    m = oc.find_metric(spec, kind, **fields)
    settles = {x["name"] for x in spec.metrics if x["kind"] == "settle_time"
               and x["signal"] == "arm.theta" and x["reference"] == "controller.theta_d"}
    assert oc.after_names(m.get("after")) & settles, f"{m['name']} does not start after the settling of theta"
    return m


def _both(c, name):
    return {"fmu-arm (orchestrator)": c["metrics_orch"][name], "OpenSim": c["metrics_osim"][name]}


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_tracking_rms_after_settling(cosim, case):
    c = _case(cosim, case)
    m = _settled_metric(c["spec"], "rms_error", signal="arm.theta", reference="controller.theta_d")
    for side, v in _both(c, m["name"]).items():
        assert v is not None, f"{side}: theta never settles ({m['name']} undefined)"
        assert v < TRACKING_RMS, f"{side}: {m['name']} = {v:.4g} rad (target < {TRACKING_RMS})"


@pytest.mark.parametrize("case", ALL_CASES, ids=_id)
def test_orchestrator_and_opensim_agree(cosim, case):
    a = _case(cosim, case)["agree"]
    assert a["rms_theta"] < AGREE_THETA, f"RMS d(theta) {a['rms_theta']:.4g} rad"
    assert a["rms_tau_human_outside"] < AGREE_TAU_HUMAN, (
        f"RMS d(tau_human) outside the windows of {a['jumps_orchestrator']}+{a['jumps_opensim']} jumps "
        f"{a['rms_tau_human_outside']:.4g} N.m")


@pytest.mark.parametrize("case", PATIENT_ASSISTED, ids=_id)
def test_patient_assisted_tracking(cosim, case):
    """Issue 14: with the patient FMU in the loop, the assisted runs track within
    0.01 rad RMS over the whole run (they start at rest on the trajectory), on fmu-arm
    and on OpenSim."""
    c = _case(cosim, case)
    m = oc.find_metric(c["spec"], "rms_error", signal="arm.theta", reference="controller.theta_d")
    assert "after" not in m, f"{m['name']} should cover the whole run"
    for side, v in _both(c, m["name"]).items():
        assert v is not None and v < TRACKING_RMS, f"{side}: {m['name']} = {v} rad (target < {TRACKING_RMS})"


# The torque-estimate metrics the targets name, with issue 6's definitions (a metric
# of the scenario defined otherwise is not the one the target speaks of).
ESTIMATE = {"signal": "controller.tau_human_hat", "reference": "arm.tau_human"}
ESTIMATE_METRICS = {
    "torque_estimate_nrmse": ("nrmse", {}),
    "torque_estimate_nrmse_outside_jumps": ("nrmse_outside_jumps", {"jump_threshold": oc.JUMP_THRESHOLD,
                                                                    "jump_window": oc.JUMP_WINDOW}),
    "torque_estimate_rel_err_p50": ("rel_err_percentile", {"percentile": 50, "min_fraction": oc.MIN_FRACTION}),
}


@pytest.mark.parametrize("case", IDENTIFIED, ids=_id)
def test_torque_estimate_with_identified_parameters(cosim, case):
    c = _case(cosim, case)
    failures = []
    for key, limit in ESTIMATE_TARGETS[case[0]].items():
        kind, fields = ESTIMATE_METRICS[key]
        m = _settled_metric(c["spec"], kind, **ESTIMATE, **fields)
        for side, v in _both(c, m["name"]).items():
            if v is None or not v < limit:
                failures.append(f"{side}: {m['name']} = {v} (target < {limit})")
    assert not failures, "; ".join(failures)


def test_harness_refuses_what_it_cannot_mirror(arm_fmu, tmp_path, monkeypatch):
    """A run coupled otherwise, or on the point-mass plant, is an error naming the
    problem, never a silently different comparison."""
    # The copies live in tmp_path: their FMU paths must not fall back to ../target.
    monkeypatch.setenv("CARGO_TARGET_DIR", str(target_dir()))
    text = (oc.ROOT / "scenarios" / "paper.toml").read_text()
    crossed = tmp_path / "crossed.toml"
    at = text.index('name = "assisted"')
    crossed.write_text(text[:at] + text[at:].replace('"arm.theta -> controller.theta"',
                                                     '"arm.theta_dot -> controller.theta"', 1))
    with pytest.raises(ValueError, match="connects"):
        oc.cosim_spec(crossed, "assisted")
    point_mass = tmp_path / "point_mass.toml"
    point_mass.write_text(text.replace("{ model = 1,", "{ model = 2,", 1))
    with pytest.raises(ValueError, match="needs the arm26 plant"):
        oc.cosim_spec(point_mass, "assisted")
    with pytest.raises(KeyError, match="no run named"):
        oc.cosim_spec(oc.ROOT / "scenarios" / "paper.toml", "no_such_run")
