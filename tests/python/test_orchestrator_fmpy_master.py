"""Cross-check of the Rust orchestrator against an independent master written here in
Python on fmpy.fmi2.FMU2Slave, following the same algorithm (documented in
cosim/src/master.rs): the same scenario file must give the same CSV to 1e-12.

The Python master reads the scenario TOML itself and implements, separately from the
Rust code: instantiation, setup, parameters, the initialization fixed point, the
Gauss-Seidel / Jacobi exchange with the order derived from the direct feedthrough in
modelDescription.xml, signal sources, the integer time grid and the recording.
"""

import bisect
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]


def target_dir() -> Path:
    t = os.environ.get("CARGO_TARGET_DIR")
    if not t:
        return ROOT / "target"
    p = Path(t)
    return p if p.is_absolute() else ROOT / p


def orchestrator_binary() -> Path:
    """The release binary, built if needed."""
    exe = target_dir() / "release" / "orchestrator"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "orchestrator"], cwd=ROOT, check=True
        )
    return exe


def run_orchestrator(scenario: Path, out: Path, env=None):
    subprocess.run(
        [str(orchestrator_binary()), "run", str(scenario), "--out", str(out), "--quiet"],
        check=True,
        env={**os.environ, **(env or {})},
    )


def _merge(base, over):
    """Tables merged key by key (over wins), anything else replaced: as the
    orchestrator's `extends`."""
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            _merge(base[k], v)
        else:
            base[k] = v
    return base


def load_scenario(path: Path, seen=()):
    """A scenario file as a dict, merged onto the file it `extends` (recursively)."""
    table = tomllib.loads(path.read_text())
    base = table.pop("extends", None)
    if base is None:
        return table
    base_path = (path.parent / base).resolve()
    if base_path in seen or base_path == path.resolve():
        raise ValueError(f"{path}: extends {base!r} makes a cycle")
    return _merge(load_scenario(base_path, seen + (base_path,)), table)


def expand(path: str, base: Path) -> Path:
    def sub(m):
        var, _, default = m.group(1).partition(":-")
        v = os.environ.get(var)
        if v:
            return v
        if m.group(1).find(":-") >= 0:
            return default
        raise KeyError(f"environment variable {var} is not set")

    p = Path(re.sub(r"\$\{([^}]*)\}", sub, path))
    return p if p.is_absolute() else base / p


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.update(flatten(v, name))
        else:
            out[name] = v
    return out


class Signal:
    """Constant, sine with derivatives, or CSV table: as cosim/src/signal.rs."""

    def __init__(self, spec, base: Path):
        self.kind = spec["kind"]
        if self.kind == "constant":
            self.value = spec["value"]
        elif self.kind == "sine":
            self.a = float(spec["amplitude"])
            if "angular_frequency" in spec:
                self.w = float(spec["angular_frequency"])
            else:
                self.w = 2.0 * math.pi * float(spec["frequency"])
            self.phase = float(spec.get("phase", 0.0)) + math.pi * float(spec.get("phase_pi", 0.0))
            self.offset = float(spec.get("offset", 0.0))
            self.n = int(spec.get("derivative", 0))
        elif self.kind == "multisine":
            n = len(spec["amplitudes"])
            phases = spec.get("phases", [0.0] * n)
            phases_pi = spec.get("phases_pi", [0.0] * n)
            self.terms = [
                (float(a), float(w), float(p) + math.pi * float(q))
                for a, w, p, q in zip(spec["amplitudes"], spec["angular_frequencies"], phases, phases_pi)
            ]
            self.offset = float(spec.get("offset", 0.0))
            self.n = int(spec.get("derivative", 0))
        elif self.kind == "table":
            with open(base / spec["file"]) as f:
                rows = list(csv.reader(f))
            header = [h.strip() for h in rows[0]]
            col = header.index(spec["column"])
            self.times = [float(r[0]) for r in rows[1:]]
            self.values = [float(r[col]) for r in rows[1:]]
            self.step = spec.get("interpolation", "linear") == "step"
        else:
            raise ValueError(self.kind)

    def at(self, t):
        if self.kind == "constant":
            return self.value
        if self.kind == "sine":
            arg = self.w * t + self.phase + self.n * (math.pi / 2)
            base = self.offset if self.n == 0 else 0.0
            return base + self.a * self.w**self.n * math.sin(arg)
        if self.kind == "multisine":
            shift = self.n * (math.pi / 2)
            base = self.offset if self.n == 0 else 0.0
            return base + sum(a * w**self.n * math.sin(w * t + p + shift) for a, w, p in self.terms)
        ts, vs = self.times, self.values
        if t <= ts[0]:
            return vs[0]
        if t >= ts[-1]:
            return vs[-1]
        i = bisect.bisect_right(ts, t) - 1  # ts[i] <= t < ts[i + 1]
        if self.step:
            return vs[i]
        w = (t - ts[i]) / (ts[i + 1] - ts[i])
        return vs[i] + w * (vs[i + 1] - vs[i])


TYPES = ("Real", "Integer", "Boolean", "String")


def exchange_type(t):
    return "Integer" if t == "Enumeration" else t


class Instance:
    def __init__(self, name, path: Path, tmp: Path):
        self.name = name
        # Schema validation is fmpy validate's job (tested elsewhere); this master only
        # needs the variables and the model structure.
        self.md = read_model_description(str(path), validate=False)
        unzipdir = path if path.is_dir() else Path(extract(str(path), unzipdir=str(tmp / name)))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.index = {v.name: i for i, v in enumerate(self.md.modelVariables)}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        # Batches: type -> list of (vr), values.
        self.get_vr = {t: [] for t in TYPES}
        self.get_val = {t: [] for t in TYPES}

    def add_get(self, var):
        t = exchange_type(var.type)
        key = (t, var.valueReference)
        if var.valueReference in self.get_vr[t]:
            return self.get_vr[t].index(var.valueReference)
        self.get_vr[t].append(var.valueReference)
        self.get_val[t].append(None)
        return len(self.get_vr[t]) - 1

    def get_all(self, t):
        f = self.fmu
        for ty, getter in (("Real", f.getReal), ("Integer", f.getInteger), ("Boolean", f.getBoolean), ("String", f.getString)):
            if self.get_vr[ty]:
                self.get_val[ty] = list(getter(self.get_vr[ty]))

    def set_batch(self, batch):
        f = self.fmu
        for ty, setter in (("Real", f.setReal), ("Integer", f.setInteger), ("Boolean", f.setBoolean), ("String", f.setString)):
            vrs, vals = batch[ty]
            if vrs:
                setter(vrs, vals)

    def output_depends_on(self, out_var, in_var):
        for u in self.md.outputs:
            if u.variable is out_var:
                return u.dependencies is None or in_var in u.dependencies
        return True


class PythonMaster:
    """One run of a scenario, with the orchestrator's algorithm."""

    def __init__(self, scenario_path: Path, run_name: str, tmp: Path, identified=None):
        """`identified`: the `identified` object of the orchestrator's summary.json,
        for runs with `use_identified` (the fit itself is not redone here)."""
        self.path = scenario_path
        self.sc = load_scenario(scenario_path)
        self.base = scenario_path.parent
        run = dict(next(r for r in self.sc["run"] if r["name"] == run_name))
        # As the orchestrator's effective_run: the scenario's shared sources where the
        # run neither drives nor connects their target; identified parameters over the
        # run's own.
        names = run.get("instances") or sorted(self.sc["fmu"].keys())
        own = {s["target"].strip() for s in run.get("source", [])}
        connected = {c.split("->")[1].strip() for c in run.get("connections", [])}
        run["source"] = list(run.get("source", [])) + [
            s for s in self.sc.get("source", [])
            if s["target"].split(".")[0].strip() in names and s["target"].strip() not in own | connected
        ]
        params = dict(run.get("parameters", {}))
        for name in run.get("use_identified", []):
            spec = next(i for i in self.sc["identification"] if i["name"] == name)
            for target, quantity in spec.get("assign", {}).items():
                params[target] = identified[name][quantity]
        run["parameters"] = params
        self.run = run
        exp = dict(self.sc.get("experiment", {}))
        exp.update(run.get("experiment", {}))
        self.exp = exp
        names = run.get("instances") or sorted(self.sc["fmu"].keys())
        self.names = names
        self.insts = [Instance(n, expand(self.sc["fmu"][n]["path"], self.base), tmp) for n in names]
        self.idx = {n: i for i, n in enumerate(names)}

    def ref(self, text):
        inst, var = text.strip().split(".", 1)
        i = self.idx[inst]
        return i, self.insts[i].vars[var]

    def derive_order(self, conns):
        n = len(self.insts)
        before = [[] for _ in range(n)]
        for (a, av), (b, bv) in conns:
            inst = self.insts[b]
            outs = [v for v in inst.md.modelVariables if v.causality == "output"]
            if any(inst.output_depends_on(o, bv) for o in outs) and a not in before[b]:
                before[b].append(a)
        order, placed = [], [False] * n
        while len(order) < n:
            nxt = next(b for b in range(n) if not placed[b] and all(placed[a] and a != b for a in before[b]))
            placed[nxt] = True
            order.append(nxt)
        return order

    def simulate(self, csv_path: Path):
        exp, run = self.exp, self.run
        start = float(exp.get("start", 0.0))
        stop = float(exp["stop"])
        step = float(exp["step"])
        nsteps = round((stop - start) / step)
        grid = lambda k: start + k * step
        algorithm = exp.get("algorithm", "gauss-seidel")
        conns = []
        for c in run.get("connections", []):
            a, b = c.split("->")
            conns.append((self.ref(a), self.ref(b)))
        order = [self.idx[n] for n in exp["order"]] if "order" in exp else self.derive_order(conns)
        pos = {s: order.index(s) for s in order}

        # Get batches: connection sources first, then recorded variables.
        conn_src = []
        for (a, av), _ in conns:
            j = self.insts[a].add_get(av)
            if (a, exchange_type(av.type), j) not in conn_src:
                conn_src.append((a, exchange_type(av.type), j))
        # Set batches: per instance, forward and late, per type: list of (vr, fill).
        fwd = [{t: [] for t in TYPES} for _ in self.insts]
        back = [{t: [] for t in TYPES} for _ in self.insts]
        for (a, av), (b, bv) in conns:
            late = algorithm == "gauss-seidel" and pos[a] >= pos[b]
            j = self.insts[a].add_get(av)
            (back if late else fwd)[b][exchange_type(bv.type)].append((bv.valueReference, ("copy", a, j)))
        sources = []
        for s in run.get("source", []):
            i, v = self.ref(s["target"])
            sig = Signal(s, self.base)
            sources.append(((i, v), sig))
            fwd[i][exchange_type(v.type)].append((v.valueReference, ("source", sig)))
        signals = {s["name"]: Signal(s, self.base) for s in run.get("signal", [])}

        # Recorded columns.
        columns = []
        record = run.get("record") or [
            f"{self.names[i]}.{v.name}" for i, inst in enumerate(self.insts) for v in inst.md.modelVariables if v.causality == "output"
        ] + list(signals)
        for r in record:
            if r in signals:
                columns.append((r, ("signal", signals[r])))
                continue
            i, v = self.ref(r)
            src = next((sig for (ri, rv), sig in sources if ri == i and rv is v), None)
            con = next(((a, av) for (a, av), (b, bv) in conns if b == i and bv is v), None)
            if src is not None:
                columns.append((r, ("signal", src)))
            elif con is not None:
                a, av = con
                columns.append((r, ("get", a, exchange_type(av.type), self.insts[a].add_get(av))))
            else:
                columns.append((r, ("get", i, exchange_type(v.type), self.insts[i].add_get(v))))

        def fill(batch, t):
            out = {}
            for ty in TYPES:
                vrs, vals = [], []
                for vr, f in batch[ty]:
                    vrs.append(vr)
                    if f[0] == "copy":
                        vals.append(self.insts[f[1]].get_val[ty][f[2]])
                    else:
                        vals.append(f[1].at(t))
                out[ty] = (vrs, vals)
            return out

        def exchange(t):
            if algorithm == "gauss-seidel":
                for s in order:
                    self.insts[s].set_batch(fill(fwd[s], t))
                    self.insts[s].get_all(t)
                for s in order:
                    if any(back[s][ty] for ty in TYPES):
                        self.insts[s].set_batch(fill(back[s], t))
            else:
                for s in order:
                    self.insts[s].get_all(t)
                for s in order:
                    self.insts[s].set_batch(fill(fwd[s], t))

        def fmt(ty, x):
            if ty == "Real":
                return repr(float(x))
            if ty == "Boolean":
                return "1" if x else "0"
            return str(x)

        rows = []

        def record_row(t):
            row = [repr(t)]
            for _, c in columns:
                if c[0] == "signal":
                    row.append(repr(float(c[1].at(t))))
                else:
                    _, i, ty, j = c
                    row.append(fmt(ty, self.insts[i].get_val[ty][j]))
            rows.append(row)

        # 1. Instantiate, setup, parameters (one call per type).
        for i, inst in enumerate(self.insts):
            spec = self.sc["fmu"][self.names[i]]
            inst.fmu.instantiate(loggingOn=bool(spec.get("logging", False)))
            tol = exp.get("tolerance")
            if tol is None and inst.md.defaultExperiment is not None and inst.md.defaultExperiment.tolerance is not None:
                tol = float(inst.md.defaultExperiment.tolerance)
            inst.fmu.setupExperiment(tolerance=tol, startTime=start, stopTime=grid(nsteps))
            settings = flatten(spec.get("parameters", {}))
            for k, v in flatten(run.get("parameters", {})).items():
                if k.startswith(self.names[i] + "."):
                    settings[k[len(self.names[i]) + 1:]] = v
            batch = {t: ([], []) for t in TYPES}
            # The Rust master sets them in variable-index order, one call per type.
            for name in sorted(settings, key=lambda n: inst.index[n]):
                v = inst.vars[name]
                ty = exchange_type(v.type)
                val = float(settings[name]) if ty == "Real" else settings[name]
                batch[ty][0].append(v.valueReference)
                batch[ty][1].append(val)
            inst.set_batch(batch)

        # 2. Initialization with the fixed-point exchange.
        for s in order:
            self.insts[s].fmu.enterInitializationMode()
        tol = float(exp.get("init_tolerance", 1e-12))
        prev = None
        for it in range(int(exp.get("init_max_iterations", 50))):
            exchange(start)
            now = [self.insts[a].get_val[ty][j] for a, ty, j in conn_src]
            if prev is not None:
                moving = [
                    k for k in range(len(now))
                    if not (now[k] == prev[k] or (isinstance(now[k], float) and abs(now[k] - prev[k]) <= tol * max(abs(now[k]), abs(prev[k]))))
                ]
                if not moving:
                    break
            elif not conn_src:
                break
            prev = now
        else:
            raise RuntimeError("initialization did not converge")
        for s in order:
            self.insts[s].fmu.exitInitializationMode()

        # 3. First exchange and the row of t0.
        exchange(start)
        record_row(start)

        # 4. The steps on the integer grid.
        for k in range(nsteps):
            t, t1 = grid(k), grid(k + 1)
            for s in order:
                self.insts[s].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t1 - t)
            exchange(t1)
            record_row(t1)

        for inst in self.insts:
            inst.fmu.terminate()
            inst.fmu.freeInstance()

        with open(csv_path, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["time"] + [n for n, _ in columns])
            w.writerows(rows)


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_same_csv(rust_csv: Path, py_csv: Path, tol=1e-12):
    h1, r1 = read(rust_csv)
    h2, r2 = read(py_csv)
    assert h1 == h2
    assert len(r1) == len(r2) > 1
    worst = 0.0
    for i, (a, b) in enumerate(zip(r1, r2)):
        for name, x, y in zip(h1, a, b):
            try:
                fx, fy = float(x), float(y)
            except ValueError:
                assert x == y, f"row {i}, {name}: {x!r} != {y!r}"
                continue
            d = abs(fx - fy) / max(1.0, abs(fy))
            worst = max(worst, d)
            assert d <= tol, f"row {i}, {name}: rust {x} python {y}"
    return worst


def project_fmus_present():
    return (target_dir() / "fmu" / "arm.fmu").exists() and (target_dir() / "fmu" / "controller.fmu").exists()


@pytest.mark.parametrize("run_name", ["human_alone", "assisted", "assisted_identified"])
def test_paper_scenario_matches_the_python_master(tmp_path, monkeypatch, run_name):
    if not project_fmus_present():
        subprocess.run(["cargo", "fmu"], cwd=ROOT, check=True)
    scenario = ROOT / "scenarios" / "paper.toml"
    out = tmp_path / "rust"
    run_orchestrator(scenario, out, env={"CARGO_TARGET_DIR": str(target_dir())})
    monkeypatch.setenv("CARGO_TARGET_DIR", str(target_dir()))
    py = tmp_path / f"{run_name}.py.csv"
    identified = json.loads((out / "summary.json").read_text()).get("identified")
    PythonMaster(scenario, run_name, tmp_path, identified).simulate(py)
    worst = assert_same_csv(out / f"{run_name}.csv", py)
    print(f"{run_name}: largest relative difference {worst:.3e}")


def om_fmus(tmp_cache: Path) -> Path:
    """The OpenModelica-exported FMUs shipped in the gemseo-fmu wheel (PyPI)."""
    cache = Path(os.environ.get("EXO_OM_FMU_CACHE", Path.home() / ".cache" / "exo-cosim" / "gemseo-fmu-3.1.1"))
    linux = cache / "gemseo_fmu" / "problems" / "fmu_files" / "linux"
    if not (linux / "MassSpringSubSystem1.fmu").exists():
        cache.mkdir(parents=True, exist_ok=True)
        r = subprocess.run(
            [sys.executable, "-m", "pip", "download", "--no-deps", "--quiet", "gemseo-fmu==3.1.1", "-d", str(cache)],
            capture_output=True, text=True,
        )
        if r.returncode != 0:
            pytest.skip(f"cannot download gemseo-fmu from PyPI: {r.stderr.strip()[-300:]}")
        import zipfile

        wheel = next(cache.glob("gemseo_fmu-3.1.1-*.whl"))
        with zipfile.ZipFile(wheel) as z:
            for n in z.namelist():
                if n.startswith("gemseo_fmu/problems/fmu_files/linux/") and n.endswith(".fmu"):
                    z.extract(n, cache)
    return linux


@pytest.mark.parametrize("run_name", ["coupled", "coupled_jacobi"])
def test_openmodelica_coupled_fmus_match_the_python_master(tmp_path, monkeypatch, run_name):
    linux = om_fmus(tmp_path)
    scenario = ROOT / "orchestrator" / "tests" / "scenarios" / "om_mass_spring.toml"
    out = tmp_path / "rust"
    run_orchestrator(scenario, out, env={"EXO_OM_FMUS": str(linux)})
    monkeypatch.setenv("EXO_OM_FMUS", str(linux))
    py = tmp_path / f"{run_name}.py.csv"
    PythonMaster(scenario, run_name, tmp_path).simulate(py)
    assert_same_csv(out / f"{run_name}.csv", py)
