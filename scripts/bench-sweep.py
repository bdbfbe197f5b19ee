"""Cases per second of one small sweep three ways, and a sweep's peak memory against its
case count (scripts/bench-sweep.sh). Cases per second, side by side:

1. `orchestrator sweep --jobs 1`;
2. `orchestrator sweep --jobs N` (N = every core);
3. the way fmpy users run a parameter study: a dask.bag of parameter sets mapped, in N
   processes, over a plain Python master on fmpy.fmi2.FMU2Slave (as in fmpy's
   parameter_variation example): per case, instantiate the two FMUs, set the
   parameters, initialize, then per step set inputs / doStep / get outputs. The master
   here is written for this benchmark (Gauss-Seidel, the orchestrator's order for this
   loop: the arm steps first, the controller's torque feeds through).

The sweep: scenarios/point_mass.toml's closed loop (`assisted`, controller and point
mass) over STOP seconds at a 1 ms step, CASES draws of the controller's model mass m
(each case designs its gains) or, with --draw patient-inertia, of the patient's inertia
(the controller's design is reused within a process). Every way runs the same cases;
medians of REPEATS timed repetitions are printed, with the ratios and the load average
(the machine is shared: a loaded machine lowers the parallel ratio). Not run in CI.

Then the memory of a sweep against its case count (issue 17: "peak memory of a
10,000-case sweep stays flat in the case count"): the same loop over MEMORY_STOP
seconds (10 steps by default, so a case costs little more than instantiating its FMUs
and synthesizing the gains), a sweep of each of MEMORY_CASES cases (1,000 and 10,000) in
a fresh folder with every core and its figures, and the peak resident set size of
each `orchestrator sweep` process (its ru_maxrss from wait4, through GNU time: see
sweep_peak_rss). Printed: both peaks, their ratio and the target (<= 1.2).

    python scripts/bench-sweep.py [--cases 16] [--stop 10] [--repeats 3] [--fmpy-cases 4]
                                  [--memory-cases 1000,10000] [--memory-stop 0.01]
                                  [--only speed|memory] [--callgrind]
                                  [--draw model-mass|patient-inertia]
"""

import argparse
import csv
import math
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import callgrind_costs  # scripts/, next to this file

ROOT = Path(__file__).resolve().parents[1]

# A scenario of the one run fmpy also runs (scenarios/point_mass.toml has three, and a
# sweep runs every run of its scenario for each case).
SWEEP = """name = "bench_sweep"
[experiment]
start = 0.0
stop = {stop!r}
step = 0.001
algorithm = "gauss-seidel"
[fmu.arm]
path = "{fmus}/arm.fmu"
parameters = {arm}
[fmu.controller]
path = "{fmus}/controller.fmu"
parameters = {controller}
[[run]]
name = "assisted"
connections = [
  "arm.theta -> controller.theta",
  "arm.theta_dot -> controller.theta_dot",
  "controller.tau_robot -> arm.tau_robot",
]
[[run.metric]]
name = "tracking_rms_rad"
kind = "rms_error"
signal = "arm.theta"
reference = "controller.theta_d"
after = 1.0
[sweep]
seed = 5
samples = {cases}
[[sweep.axis]]
name = "{axis}"
distribution = "uniform"
low = {low!r}
high = {high!r}
"""

#: What a case draws (--draw): the FMU, its parameter and the uniform range. The
#: controller's model mass makes every case design its gains (1.2 to 1.9 kg around the
#: paper's 1.53); the patient's inertia (0.055 to 0.08 kg m2, about -18 % to +19 %
#: around point_mass.toml's 0.067473) leaves the design to be reused within the process
#: (the controller FMU keeps it).
DRAWS = {"model-mass": ("controller", "m", 1.2, 1.9),
         "patient-inertia": ("arm", "inertia", 0.055, 0.08)}


def sweep_text(a, fmus, stop, cases):
    """The bench's sweep file: STOP seconds, CASES draws of --draw's parameter."""
    fmu, name, low, high = DRAWS[a.draw]
    table = lambda d: "{ " + ", ".join(f"{k} = {v!r}" for k, v in d.items()) + " }"  # noqa: E731
    return SWEEP.format(fmus=fmus, stop=stop, cases=cases, arm=table(ARM),
                        controller=table(CONTROLLER), axis=f"{fmu}.{name}", low=low, high=high)

#: scenarios/point_mass.toml's parameters (the fmpy master sets the same).
ARM = {"model": 2, "inertia": 0.067473, "gravity_torque": 3.151773,
       "theta_start": 0.0, "theta_dot_start": 0.0}
CONTROLLER = {"m": 1.53, "l": 0.21, "g": 9.81, "z_min": -0.217, "z_max": 1.0,
              "reference_amplitude": 1.57, "reference_omega": 1.0,
              "reference_phase": 4.712388980384690, "reference_offset": 1.5}


def loadavg():
    """The 1, 5 and 15 minute load averages as text."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def orchestrator_cases_per_s(exe, sweep, out, jobs, env):
    """Runs the sweep into a fresh `out` with `jobs` threads: (cases/s, the table)."""
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    subprocess.run([str(exe), "--quiet", "sweep", str(sweep), "--out", str(out),
                    "--jobs", str(jobs), "--no-figures"], check=True, env=env,
                   stdin=subprocess.DEVNULL)
    seconds = time.perf_counter() - t
    with open(out / "cases.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        sys.exit(f"bench-sweep: {len(bad)} case(s) failed: {bad[0]['error']}")
    return len(rows) / seconds, rows


#: GNU time, which reports the peak RSS of the one process it runs.
GNU_TIME = Path("/usr/bin/time")


def sweep_peak_rss(exe, sweep, out, jobs, env):
    """Runs the sweep into a fresh `out` with `jobs` threads and its figures:
    (peak RSS of that process in MiB, seconds, cases, failed cases).

    The peak is the orchestrator's own ru_maxrss, as wait4 gives it for that child, read
    through GNU time: a process started straight from this one would count this
    process's resident set at the fork in its peak (Linux keeps the larger of the two
    across exec), and this one is the bigger once dask is imported. Without GNU time,
    wait4 here, and the peak is only an upper bound (said so)."""
    shutil.rmtree(out, ignore_errors=True)
    cmd = [str(exe), "--quiet", "sweep", str(sweep), "--out", str(out), "--jobs", str(jobs)]
    rss_file = out.with_suffix(".rss")
    if GNU_TIME.is_file():
        cmd = [str(GNU_TIME), "-f", "%M", "-o", str(rss_file)] + cmd
    t = time.perf_counter()
    p = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    seconds = time.perf_counter() - t
    if p.returncode != 0:
        sys.exit(f"bench-sweep: the {sweep.name} sweep exited with {p.returncode}")
    if GNU_TIME.is_file():
        kib = int(rss_file.read_text().split()[-1])
    else:
        kib = usage.ru_maxrss  # Linux: KiB
        own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(f"  (no {GNU_TIME}: the peak is at least this process's {own / 1024:.1f} MiB, "
              "an upper bound)", flush=True)
    with open(out / "cases.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    failed = sum(r["status"] != "ok" for r in rows)
    return kib / 1024, seconds, len(rows), failed


def case_instructions(a, exe, env, tmp):
    """Instructions (callgrind Ir, all threads) of one case of the speed sweep: sweeps of
    3 and of 1 case with --jobs 1, their difference halved, so that startup, unpacking
    and loading cancel. Unlike times, they repeat on a loaded machine."""
    costs = {}
    for n in (1, 3):
        sweep = tmp / f"callgrind-{n}.toml"
        sweep.write_text(sweep_text(a, Path(env["CARGO_TARGET_DIR"]) / "fmu", a.stop, n))
        cg = tmp / f"callgrind-{n}.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", str(exe),
                        "--quiet", "sweep", str(sweep), "--out", str(tmp / f"callgrind-{n}"),
                        "--jobs", "1", "--no-figures"],
                       check=True, env=env, stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # Per object and function; they sum to the file's total (checked there).
        costs[n] = callgrind_costs.self_costs(cg)
    ir = {n: sum(c.values()) for n, c in costs.items()}
    fmu, name, _, _ = DRAWS[a.draw]
    print(f"bench-sweep: instructions of one case of point_mass `assisted` ({a.stop:g} s at "
          f"1 ms, {fmu}.{name} drawn per case; callgrind, 3 cases minus 1, "
          f"halved): {(ir[3] - ir[1]) / 2 / 1e6:.1f} million")
    # Whose code they are: the orchestrator's, each FMU's library, the C libraries.
    split = callgrind_costs.per_object(costs[3], costs[1], 2e6)
    print("  by object file (millions; libm's sines are the FMUs', libc's copies and "
          "allocations both sides'):")
    for obj, v in sorted(split.items(), key=lambda kv: -kv[1]):
        if abs(v) >= 0.05:
            print(f"  {v:8.1f}  {obj}")


def memory_table(a, exe, env, tmp, counts, stop, cores):
    """Peak RSS of a sweep of each of `counts` cheap cases; prints the table and the
    ratio of the largest count's peak to the smallest's."""
    print(f"bench-sweep memory: point_mass `assisted` over {stop:g} s at 1 ms "
          f"({int(round(stop / 1e-3))} steps) per case, --jobs {cores}, figures drawn; "
          f"load average before: {loadavg()}", flush=True)
    peaks = {}
    for n in counts:
        sweep = tmp / f"memory-{n}.toml"
        sweep.write_text(sweep_text(a, Path(env["CARGO_TARGET_DIR"]) / "fmu", stop, n))
        peak, seconds, rows, failed = sweep_peak_rss(exe, sweep, tmp / f"memory-{n}", cores,
                                                     env)
        if rows != n:
            sys.exit(f"bench-sweep: the {n}-case sweep wrote {rows} rows")
        peaks[n] = peak
        print(f"  {n:>6} cases: peak RSS {peak:8.1f} MiB, {seconds:7.1f} s "
              f"({n / seconds:.1f} cases/s), {failed} failed; load {loadavg()}", flush=True)
    lo, hi = min(counts), max(counts)
    ratio = peaks[hi] / peaks[lo]
    print(f"peak RSS {hi} cases / {lo} cases: {ratio:8.3f}  (target <= 1.2: flat in the "
          "case count)")
    return ratio


def fmpy_case(args):
    """One case on fmpy's FMU2Slave: (index, tracking RMS after 1 s). `args` is
    (index, (fmu, parameter, value) drawn, stop, step, arm unzip dir, arm model
    description, controller ...)."""
    from fmpy.fmi2 import FMU2Slave

    index, (fmu, name, value), stop, step, arm_dir, arm_md, ctl_dir, ctl_md = args

    def slave(md, unzip, name):
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=f"{name}{index}")
        s.instantiate()
        return s

    vr_arm = {v.name: (v.valueReference, v.type) for v in arm_md.modelVariables}
    vr_ctl = {v.name: (v.valueReference, v.type) for v in ctl_md.modelVariables}
    arm = slave(arm_md, arm_dir, "arm")
    ctl = slave(ctl_md, ctl_dir, "controller")

    def set_params(s, vrs, values):
        for name, value in values.items():
            vr, kind = vrs[name]
            if kind == "Integer":
                s.setInteger([vr], [int(value)])
            else:
                s.setReal([vr], [float(value)])

    drawn = {name: value}
    set_params(arm, vr_arm, {**ARM, **(drawn if fmu == "arm" else {})})
    set_params(ctl, vr_ctl, {**CONTROLLER, **(drawn if fmu == "controller" else {})})
    th, thd = vr_arm["theta"][0], vr_arm["theta_dot"][0]
    tau_in = vr_arm["tau_robot"][0]
    c_in = [vr_ctl["theta"][0], vr_ctl["theta_dot"][0]]
    c_tau, c_thd = vr_ctl["tau_robot"][0], vr_ctl["theta_d"][0]
    for s in (arm, ctl):
        s.setupExperiment(startTime=0.0, stopTime=stop)
        s.enterInitializationMode()
    # Initialization: the arm's outputs to the controller, its torque back to the arm.
    ctl.setReal(c_in, arm.getReal([th, thd]))
    arm.setReal([tau_in], ctl.getReal([c_tau]))
    for s in (arm, ctl):
        s.exitInitializationMode()
    n = int(round(stop / step))
    sq, count = 0.0, 0
    for k in range(n):
        t = k * step
        arm.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        y = arm.getReal([th, thd])
        ctl.setReal(c_in, y)
        ctl.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        tau, theta_d = ctl.getReal([c_tau, c_thd])
        arm.setReal([tau_in], [tau])
        if (k + 1) * step >= 1.0:
            sq += (y[0] - theta_d) ** 2
            count += 1
    for s in (arm, ctl):
        s.terminate()
        s.freeInstance()
    return index, math.sqrt(sq / max(count, 1))


def fmpy_cases_per_s(cases, stop, step, workers):
    """Runs `cases` [(index, (fmu, parameter, value))] as a dask.bag over `workers`
    processes: cases/s."""
    import dask.bag as db
    from fmpy import extract, read_model_description

    fmus = ROOT / "target" / "fmu"
    if os.environ.get("CARGO_TARGET_DIR"):
        fmus = Path(os.environ["CARGO_TARGET_DIR"]) / "fmu"
    arm_md = read_model_description(str(fmus / "arm.fmu"), validate=False)
    ctl_md = read_model_description(str(fmus / "controller.fmu"), validate=False)
    arm_dir, ctl_dir = extract(str(fmus / "arm.fmu")), extract(str(fmus / "controller.fmu"))
    try:
        work = [(i, d, stop, step, arm_dir, arm_md, ctl_dir, ctl_md) for i, d in cases]
        bag = db.from_sequence(work, npartitions=min(len(work), workers))
        t = time.perf_counter()
        out = bag.map(fmpy_case).compute(scheduler="processes", num_workers=workers)
        seconds = time.perf_counter() - t
    finally:
        shutil.rmtree(arm_dir, ignore_errors=True)
        shutil.rmtree(ctl_dir, ignore_errors=True)
    return len(out) / seconds, dict(out)


def main():
    """Parses the options; runs the cases/s comparison, then the memory measurement."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", type=int, default=16, help="cases of the sweep (16)")
    p.add_argument("--stop", type=float, default=10.0, help="simulated seconds (10)")
    p.add_argument("--repeats", type=int, default=3, help="timed repetitions (3)")
    p.add_argument("--fmpy-cases", type=int, default=4,
                   help="how many of the cases fmpy runs (4: it is slow; cases/s "
                        "compares like with like)")
    p.add_argument("--orchestrator", default=str(ROOT / "target" / "release" / "orchestrator"))
    p.add_argument("--memory-cases", default="1000,10000",
                   help="case counts of the memory measurement (1000,10000)")
    p.add_argument("--memory-stop", type=float, default=0.01,
                   help="simulated seconds of a case of the memory measurement (0.01)")
    p.add_argument("--only", choices=["speed", "memory"],
                   help="run only the cases/s comparison or only the memory measurement")
    p.add_argument("--draw", choices=sorted(DRAWS), default="model-mass",
                   help="what each case draws: the controller's model mass m (every case "
                        "designs its gains; the default) or the patient's inertia (the "
                        "design is reused)")
    p.add_argument("--callgrind", action="store_true",
                   help="instead: the instructions of one case under valgrind's callgrind "
                        "(a sweep of 3 cases minus one of 1, halved)")
    a = p.parse_args()
    try:
        counts = sorted({int(c) for c in a.memory_cases.split(",")})
    except ValueError:
        sys.exit(f"bench-sweep: --memory-cases {a.memory_cases!r}: give case counts "
                 "separated by commas, e.g. 1000,10000")
    if len(counts) < 2 or counts[0] < 1:
        sys.exit(f"bench-sweep: --memory-cases {a.memory_cases!r}: give at least two "
                 "different positive case counts")
    cores = os.cpu_count() or 1
    exe = Path(a.orchestrator)
    if not exe.is_file():
        sys.exit(f"bench-sweep: {exe} does not exist (cargo build --release -p orchestrator)")
    env = {**os.environ, "CARGO_TARGET_DIR": os.environ.get("CARGO_TARGET_DIR",
                                                            str(ROOT / "target"))}
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        if a.callgrind:
            case_instructions(a, exe, env, tmp)
            return
        if a.only != "memory":
            speed_table(a, exe, env, tmp, cores)
        if a.only != "speed":
            memory_table(a, exe, env, tmp, counts, a.memory_stop, cores)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def speed_table(a, exe, env, tmp, cores):
    """Cases per second three ways, REPEATS times; prints the medians and ratios."""
    sweep = tmp / "sweep.toml"
    sweep.write_text(sweep_text(a, Path(env["CARGO_TARGET_DIR"]) / "fmu", a.stop, a.cases))
    fmu, name, _, _ = DRAWS[a.draw]
    column = f"{fmu}.{name}"
    print(f"bench-sweep: {a.cases} cases of point_mass `assisted`, {a.stop:g} s at "
          f"1 ms ({int(round(a.stop / 1e-3))} steps), {column} drawn; {cores} cores; "
          f"{a.repeats} repetitions; load average before: {loadavg()}", flush=True)
    j1, jn, fm = [], [], []
    rows = None
    for r in range(a.repeats):
        c1, rows = orchestrator_cases_per_s(exe, sweep, tmp / "j1", 1, env)
        cn, _ = orchestrator_cases_per_s(exe, sweep, tmp / "jn", cores, env)
        cases = [(int(x["index"]), (fmu, name, float(x[column])))
                 for x in rows[:a.fmpy_cases]]
        cf, rms = fmpy_cases_per_s(cases, a.stop, 1e-3, cores)
        j1.append(c1), jn.append(cn), fm.append(cf)
        print(f"  repetition {r + 1}: jobs 1 {c1:.3f}, jobs {cores} {cn:.3f}, "
              f"fmpy dask.bag {cf:.4f} cases/s; load {loadavg()}", flush=True)
    # The same loop? fmpy's tracking RMS next to the orchestrator's, first case.
    first = rows[0]
    fmpy_rms = rms[int(first["index"])]
    m1, mn, mf = (statistics.median(v) for v in (j1, jn, fm))
    print(f"{'way':<34}{'cases/s (median)':>18}")
    print(f"{'orchestrator sweep --jobs 1':<34}{m1:>18.3f}")
    print(f"{f'orchestrator sweep --jobs {cores}':<34}{mn:>18.3f}")
    print(f"{f'fmpy FMU2Slave, dask.bag x{cores}':<34}{mf:>18.4f}")
    print(f"ratio jobs {cores} / jobs 1:            {mn / m1:8.2f}  (target >= 1.8)")
    print(f"ratio jobs {cores} / fmpy dask.bag:      {mn / mf:8.1f}  (target >= 100)")
    print(f"tracking RMS of case {first['index']} ({column} = {float(first[column]):.4f}): "
          f"orchestrator {float(first['tracking_rms_rad']):.6e}, fmpy master "
          f"{fmpy_rms:.6e} rad (the fmpy master is a plain Gauss-Seidel loop "
          "without the orchestrator's initialization fixed point)")
    print(f"load average after: {loadavg()}")


if __name__ == "__main__":
    main()
