"""Benchmark of the orchestrator against fmpy's Python master (see bench-orchestrator.sh).

Both masters run the same scenario on the same FMUs: two instances of the C test FMU
(orchestrator/tests/fixtures/testfmu, a few flops per step, so the time measured is
the master's), connected Real, Integer and Boolean, one sine source, three recorded
columns. The Rust time is the run's wall time from summary.json (first fmi2Instantiate
to last fmi2Terminate); the Python time is the same span of the master in
tests/python/test_orchestrator_fmpy_master.py. Both are divided by steps x FMUs.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from test_orchestrator_fmpy_master import PythonMaster, orchestrator_binary, target_dir  # noqa: E402

REPS = int(sys.argv[1]) if len(sys.argv) > 1 else 5
RUST_STEPS = 200_000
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


def rust_run(s: Path, out: Path) -> dict:
    subprocess.run([str(orchestrator_binary()), "run", str(s), "--out", str(out), "--quiet"], check=True)
    return json.loads((out / "summary.json").read_text())


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmu = build_test_fmu(tmp)
        s_rust, s_py = scenario(tmp, fmu, RUST_STEPS), scenario(tmp, fmu, PY_STEPS)
        rust, py = [], []
        for i in range(REPS):
            # Interleaved, so both see the same machine load.
            summ = rust_run(s_rust, tmp / f"rust{i}")
            rust.append(summ["wall_time_s"] / (summ["steps"] * FMUS))
            m = PythonMaster(s_py, "r", tmp / f"py{i}")
            t0 = time.perf_counter()
            m.simulate(tmp / f"py{i}.csv")
            py.append((time.perf_counter() - t0) / (PY_STEPS * FMUS))
        r, p = statistics.median(rust), statistics.median(py)
        print("master overhead per communication step per FMU")
        print(f"  (2 test FMUs, 3 connections, 1 source, 3 recorded columns, {REPS} repetitions, interleaved)")
        print(f"  orchestrator (Rust)   median {r * 1e9:10.1f} ns   ({RUST_STEPS} steps; all: {', '.join(f'{x * 1e9:.0f}' for x in rust)} ns)")
        print(f"  fmpy Python master    median {p * 1e9:10.1f} ns   ({PY_STEPS} steps; all: {', '.join(f'{x * 1e9:.0f}' for x in py)} ns)")
        print(f"  ratio fmpy / orchestrator: {p / r:.1f}x   (target: orchestrator < 100 ns)")

        paper = ROOT / "scenarios" / "paper.toml"
        fmus = target_dir() / "fmu"
        if (fmus / "arm.fmu").exists() and (fmus / "controller.fmu").exists():
            walls, procs = [], []
            for i in range(REPS):
                t0 = time.perf_counter()
                summ = rust_run(paper, tmp / f"paper{i}")
                procs.append(time.perf_counter() - t0)
                walls.append(summ["wall_time_s"])
            steps = summ["steps"]
            print(f"paper scenario ({len(summ['runs'])} runs, {steps} steps of 1 ms in all)")
            print(f"  co-simulation wall time  median {statistics.median(walls):.4f} s   (target < 0.2 s)")
            print(f"  whole process (unpack, CSV, metrics, 8 figures)  median {statistics.median(procs):.4f} s")
        else:
            print(f"paper scenario: FMUs not built in {fmus} (run `cargo fmu`); skipped")
        print(f"machine load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
