"""Benchmark of the orchestrator against fmpy's Python master (see bench-orchestrator.sh).

Both masters run the same scenario on the same FMUs: two instances of the C test FMU
(orchestrator/tests/fixtures/testfmu, a few flops per step, so the time measured is
the master's), connected Real, Integer and Boolean, one sine source, three recorded
columns. The Rust time is the run's wall time from summary.json (first fmi2Instantiate
to last fmi2Terminate); the Python time is the same span of the master in
tests/python/test_orchestrator_fmpy_master.py. Both are divided by steps x FMUs.

The orchestrator formats and writes its CSV on a second thread (and when that writer
is behind, the step thread formats queued chunks instead of waiting), so its wall time
per step can be less than the CPU time it spends per step. The CPU time of both threads is
printed too: the orchestrator process's user + system time for a long run minus that
for a short run of the same scenario (which removes unpacking, loading and startup),
divided by the extra steps x FMUs; for fmpy, the Python process's CPU time over the
same span as its wall time.

The same run is also timed with its rows in memory, as the one case of a sweep (what
`orchestrator sweep` does with a case whose CSVs are not kept: no formatting, no writer
thread): the case's wall time and the process's CPU time for the long run minus those for
the short one, per extra step and FMU. That is the master's exchange and its recording
into memory, without the CSV.

With --callgrind, the orchestrator's instruction counts per step per FMU are printed
instead (valgrind's callgrind, the difference of two run lengths, per thread, then for
the same run as a sweep case with its rows in memory): unlike times they repeat exactly
on a loaded machine. How the formatting splits between the two
threads depends on scheduling (valgrind runs one thread at a time, so there the step
thread formats most chunks); the total over both threads does not.
"""

import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from test_orchestrator_fmpy_master import PythonMaster, orchestrator_binary, target_dir  # noqa: E402
import callgrind_costs  # noqa: E402  (scripts/, next to this file)

ARGS = [a for a in sys.argv[1:] if not a.startswith("--")]
CALLGRIND = "--callgrind" in sys.argv[1:]
REPS = int(ARGS[0]) if ARGS else 5
RUST_STEPS = 200_000
# The short run whose CPU time is subtracted (startup, unpacking, loading).
RUST_BASE_STEPS = 20_000
PY_STEPS = 5_000
FMUS = 2


def build_test_fmu(dest: Path) -> Path:
    fix = ROOT / "orchestrator" / "tests" / "fixtures" / "testfmu"
    root = dest / "testfmu"
    (root / "binaries" / "linux64").mkdir(parents=True)
    (root / "modelDescription.xml").write_text((fix / "modelDescription.xml").read_text())
    subprocess.run(
        [os.environ.get("CC", "gcc"), "-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o",
         str(root / "binaries" / "linux64" / "testfmu.so"), str(fix / "testfmu.c"), "-lm"],
        check=True,
    )
    return root


def build_floor(dest: Path) -> Path:
    """The plain C loop over the same two test FMUs (scripts/bench-call-floor.c): the
    calls any master of this scenario makes and nothing else, the anchor issue 20 names."""
    exe = dest / "call-floor"
    subprocess.run([os.environ.get("CC", "gcc"), "-O2", "-o", str(exe),
                    str(ROOT / "scripts" / "bench-call-floor.c"), "-ldl", "-lm"], check=True)
    return exe


def floor_run(exe: Path, fmu: Path, steps: int) -> float:
    """Seconds per step per FMU of the plain C loop over `steps` steps."""
    so = fmu / "binaries" / "linux64" / "testfmu.so"
    out = subprocess.run([str(exe), str(so), str(steps)], check=True, capture_output=True,
                         text=True).stdout.split()
    return float(out[0]) * 1e-9


def scenario(dest: Path, fmu: Path, steps: int) -> Path:
    p = dest / f"bench_{steps}.toml"
    p.write_text(f"""
[experiment]
stop = {steps * 0.001!r}
step = 0.001
[fmu.a]
path = "{fmu}"
[fmu.b]
path = "{fmu}"
[[run]]
name = "r"
connections = ["a.y -> b.u", "a.iy -> b.iu", "a.by -> b.bu"]
record = ["a.y", "b.y", "b.x"]
[[run.source]]
target = "a.u"
kind = "sine"
amplitude = 1.0
frequency = 0.5
""")
    return p


def rust_run(s: Path, out: Path) -> tuple[dict, float]:
    """Runs the orchestrator; returns summary.json and the process's CPU time (s)."""
    # getrusage, not os.times: the latter counts in 10 ms clock ticks.
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([str(orchestrator_binary()), "run", str(s), "--out", str(out), "--quiet"], check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return json.loads((out / "summary.json").read_text()), cpu


def sweep_file(s: Path) -> Path:
    """The scenario `s` as a sweep of one case. A case records only the columns its
    metrics read: one metric on each of the three recorded columns keeps the recording
    that the CSV run does (appended to the scenario's one run)."""
    sweep = s.with_name(s.stem + "_sweep.toml")
    metrics = "".join(f'[[run.metric]]\nname = "{m}_final"\nkind = "final"\nsignal = "{c}"\n'
                      for c, m in (("a.y", "a_y"), ("b.y", "b_y"), ("b.x", "b_x")))
    sweep.write_text(s.read_text() + metrics + '[sweep]\n[[sweep.axis]]\nname = "a.gain"\n'
                     'values = [1.0]\n')
    return sweep


def rust_sweep_case(s: Path, out: Path) -> tuple[float, float]:
    """Runs the scenario as the one case of a sweep, whose rows stay in memory (no CSV is
    formatted or written: what every case of `orchestrator sweep` does unless its CSVs
    are kept); returns the case's wall time from cases.csv and the process's CPU time."""
    sweep = sweep_file(s)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([str(orchestrator_binary()), "--quiet", "sweep", str(sweep), "--out", str(out),
                    "--jobs", "1", "--no-figures"], check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(out / "cases.csv") as f:
        header, row = f.readline().strip().split(","), f.readline().strip().split(",")
    case = dict(zip(header, row))
    if case["status"] != "ok":
        sys.exit(f"bench-orchestrator: the sweep case failed: {case['error']}")
    return float(case["wall_time_s"]), cpu


def callgrind(tmp: Path, fmu: Path, floor_exe: Path):
    """Instructions per step per FMU, per thread, from two run lengths under callgrind;
    then those of the plain C loop (the floor) the same way."""
    n1, n2 = 10_000, 20_000
    per_thread = {}
    for n in (n1, n2):
        s = scenario(tmp, fmu, n)
        out = tmp / f"cg{n}"
        subprocess.run(
            ["valgrind", "--tool=callgrind", "--separate-threads=yes",
             f"--callgrind-out-file={tmp}/cg{n}.out", str(orchestrator_binary()), "run", str(s),
             "--out", str(out), "--quiet"],
            check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        for f in sorted(tmp.glob(f"cg{n}.out*")):
            m = re.search(r"^summary:\s+(\d+)", f.read_text(errors="replace"), re.M)
            if m is None or "-" not in f.name:
                continue  # the process's file without a thread's counts
            thread = f.name.split("-")[-1]
            per_thread.setdefault(thread, {})[n] = int(m.group(1))
    print("orchestrator instructions (callgrind Ir) per communication step per FMU")
    print(f"  (2 test FMUs, 3 connections, 1 source, 3 recorded columns; {n2} minus {n1} steps)")
    total = 0.0
    for thread, ir in sorted(per_thread.items()):
        x = (ir[n2] - ir[n1]) / ((n2 - n1) * FMUS)
        total += x
        name = {"01": "step thread", "02": "CSV writer thread"}.get(thread, f"thread {thread}")
        print(f"  {name:20s} {x:8.1f}")
    print(f"  {'all threads':20s} {total:8.1f}   (FMU code and libm included; the split "
          "between threads depends on scheduling, the total does not)")
    per = (n2 - n1) * FMUS
    print("  by function, all threads (the largest; zmij and RowFormatter format the CSV):")
    for line in callgrind_costs.per_function(
            callgrind_costs.costs_of(tmp.glob(f"cg{n2}.out-*")),
            callgrind_costs.costs_of(tmp.glob(f"cg{n1}.out-*")), per, 12, 3.0):
        print(f"  {line}")
    # The same run as the one case of a sweep, its rows in memory (rust_sweep_case): every
    # thread of the process, as its step thread is a worker's.
    ir = {}
    for n in (n1, n2):
        sweep = sweep_file(scenario(tmp, fmu, n))
        out = tmp / f"cgm{n}"
        subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cgm{n}.out",
             str(orchestrator_binary()), "--quiet", "sweep", str(sweep), "--out", str(out),
             "--jobs", "1", "--no-figures"],
            check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        text = (tmp / f"cgm{n}.out").read_text(errors="replace")
        ir[n] = int(re.search(r"^summary:\s+(\d+)", text, re.M).group(1))
    x = (ir[n2] - ir[n1]) / ((n2 - n1) * FMUS)
    print(f"  {'rows in memory':20s} {x:8.1f}   (the same run as a sweep case, all threads: "
          "no CSV; its metrics' pass over the rows included)")
    print("  by function (the largest):")
    for line in callgrind_costs.per_function(callgrind_costs.self_costs(tmp / f"cgm{n2}.out"),
                                             callgrind_costs.self_costs(tmp / f"cgm{n1}.out"),
                                             per, 12, 3.0):
        print(f"  {line}")
    so = fmu / "binaries" / "linux64" / "testfmu.so"
    for n in (n1, n2):
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cgf{n}.out",
                        str(floor_exe), str(so), str(n)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        text = (tmp / f"cgf{n}.out").read_text(errors="replace")
        ir[n] = int(re.search(r"^summary:\s+(\d+)", text, re.M).group(1))
    x = (ir[n2] - ir[n1]) / ((n2 - n1) * FMUS)
    print(f"  {'plain C loop (floor)':20s} {x:8.1f}   (scripts/bench-call-floor.c: the same calls, "
          "no checks, rows stored in memory; test FMU and libm included)")


def scenario_runs(tmp: Path, path: Path, needs: list, fmus: Path, target: str):
    """Runs a project scenario REPS times and prints each run's co-simulation wall time
    (summary.json: first fmi2Instantiate to last fmi2Terminate), the medians."""
    missing = [n for n in needs if not (fmus / f"{n}.fmu").exists()]
    if missing:
        print(f"{path.name}: FMUs {missing} not built in {fmus} (run `cargo fmu`); skipped")
        return
    walls, procs, per_run = [], [], {}
    for i in range(REPS):
        t0 = time.perf_counter()
        summ, _ = rust_run(path, tmp / f"{path.stem}{i}")
        procs.append(time.perf_counter() - t0)
        walls.append(summ["wall_time_s"])
        for r in summ["runs"]:
            per_run.setdefault(r["name"], (r["steps"], r["step_size"], []))[2].append(r["wall_time_s"])
    print(f"{path.name} ({len(summ['runs'])} runs, {summ['steps']} steps in all; target: {target})")
    for name, (n, h, w) in per_run.items():
        print(f"  run {name:22s} {n * h:4g} s at {h * 1e3:g} ms: co-simulation wall time median {statistics.median(w):.4f} s")
    print(f"  all runs: co-simulation wall time  median {statistics.median(walls):.4f} s")
    print(f"  whole process (unpack, identification, CSV, metrics, figures)  median {statistics.median(procs):.4f} s")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmu = build_test_fmu(tmp)
        floor_exe = build_floor(tmp)
        if CALLGRIND:
            callgrind(tmp, fmu, floor_exe)
            return
        s_rust, s_py = scenario(tmp, fmu, RUST_STEPS), scenario(tmp, fmu, PY_STEPS)
        s_base = scenario(tmp, fmu, RUST_BASE_STEPS)
        rust, rust_cpu, py, py_cpu, mem, mem_cpu, floor = [], [], [], [], [], [], []
        extra = (RUST_STEPS - RUST_BASE_STEPS) * FMUS
        for i in range(REPS):
            # Interleaved, so both see the same machine load.
            summ, cpu = rust_run(s_rust, tmp / f"rust{i}")
            rust.append(summ["wall_time_s"] / (summ["steps"] * FMUS))
            base, cpu_base = rust_run(s_base, tmp / f"rustbase{i}")
            rust_cpu.append((cpu - cpu_base) / ((summ["steps"] - base["steps"]) * FMUS))
            # The same run with its rows in memory, as a sweep case: the difference of the
            # two lengths removes the case's unpacking, loading and metrics' fixed part.
            (wall, cpu), (wall_base, cpu_base) = (rust_sweep_case(s_rust, tmp / f"mem{i}"),
                                                  rust_sweep_case(s_base, tmp / f"membase{i}"))
            mem.append((wall - wall_base) / extra)
            mem_cpu.append((cpu - cpu_base) / extra)
            floor.append(floor_run(floor_exe, fmu, RUST_STEPS))
            m = PythonMaster(s_py, "r", tmp / f"py{i}")
            t0, c0 = time.perf_counter(), time.process_time()
            m.simulate(tmp / f"py{i}.csv")
            py.append((time.perf_counter() - t0) / (PY_STEPS * FMUS))
            py_cpu.append((time.process_time() - c0) / (PY_STEPS * FMUS))
        r, p = statistics.median(rust), statistics.median(py)
        rc, pc = statistics.median(rust_cpu), statistics.median(py_cpu)
        ns = lambda xs: ", ".join(f"{x * 1e9:.0f}" for x in xs)  # noqa: E731
        print("master overhead per communication step per FMU")
        print(f"  (2 test FMUs, 3 connections, 1 source, 3 recorded columns, {REPS} repetitions, interleaved)")
        print(f"  orchestrator (Rust)   wall median {r * 1e9:9.1f} ns   ({RUST_STEPS} steps; all: {ns(rust)} ns)")
        print(f"                        CPU  median {rc * 1e9:9.1f} ns   (both threads, {RUST_STEPS} - {RUST_BASE_STEPS} steps; all: {ns(rust_cpu)} ns)")
        mm, mc = statistics.median(mem), statistics.median(mem_cpu)
        print(f"  rows in memory        wall median {mm * 1e9:9.1f} ns   (one sweep case, {RUST_STEPS} - {RUST_BASE_STEPS} steps; all: {ns(mem)} ns)")
        print(f"    (no CSV)            CPU  median {mc * 1e9:9.1f} ns   (all: {ns(mem_cpu)} ns)")
        print(f"  fmpy Python master    wall median {p * 1e9:9.1f} ns   ({PY_STEPS} steps; all: {ns(py)} ns)")
        print(f"                        CPU  median {pc * 1e9:9.1f} ns   (all: {ns(py_cpu)} ns)")
        print(f"  ratio fmpy / orchestrator: wall {p / r:.1f}x, CPU {pc / rc:.1f}x; rows in memory: wall {p / mm:.1f}x, CPU {pc / mc:.1f}x")
        fl = statistics.median(floor)
        print(f"  plain C loop (floor)  wall median {fl * 1e9:9.1f} ns   ({RUST_STEPS} steps, the same calls, "
              f"no checks, rows stored in memory; scripts/bench-call-floor.c; all: {ns(floor)} ns)")
        # The loop has one thread: its wall time is its CPU time.
        print(f"  ratio orchestrator / floor: wall {r / fl:.2f}, CPU {rc / fl:.2f}; rows in memory: "
              f"wall {mm / fl:.2f}, CPU {mc / fl:.2f}  (CPU: the orchestrator's CPU time over the "
              "loop's wall time; it runs on one thread)")
        print(f"  target (issue 20): orchestrator < 50 ns wall and CPU ({50e-9 / fl:.2f} times this "
              "floor); fmpy / orchestrator >= 400x")

        fmus = target_dir() / "fmu"
        scenario_runs(tmp, ROOT / "scenarios" / "paper.toml", ["arm", "controller"], fmus,
                      "a 20 s run at 1 ms under 0.1 s")
        # The patient in the loop (issue 14): patient, arm and controller FMUs, every run
        # of the four presets alone and assisted.
        scenario_runs(tmp, ROOT / "scenarios" / "patient.toml", ["patient", "arm", "controller"], fmus,
                      "a 20 s run of the three FMUs at 1 ms under 0.3 s")
        print(f"machine load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
