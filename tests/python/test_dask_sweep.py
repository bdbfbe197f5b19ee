"""`python -m exo_cosim.dask_sweep` (python/exo_cosim/) against a real Dask cluster: a
scheduler and two worker processes that this module starts on 127.0.0.1 and stops.

- A small sweep of scenarios/point_mass.toml through Dask (3 shards on the 2 workers,
  then the merge) gives the same cases.csv rows, bit for bit and order aside (the
  wall-time column left out), as the same sweep run by `orchestrator sweep --jobs 1`.
- An unreachable scheduler, a missing binary and a failing shard end the command with
  a message that says so (the shard's stderr quoted), quickly.

The package is not installed in the venv: python/ goes on sys.path here and on
PYTHONPATH for the subprocesses (users `pip install ./python`).
"""

import csv
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PYTHON_DIR = ROOT / "python"
sys.path.insert(0, str(PYTHON_DIR))

from exo_cosim import dask_sweep  # noqa: E402
from test_orchestrator_fmpy_master import orchestrator_binary  # noqa: E402

#: Upper bound on any one command here (seconds): a hang is a failure, not a stall.
COMMAND_TIMEOUT = 300

# 2 grid points (arm.theta_start) x 3 Latin hypercube draws of the controller's model
# mass: 6 cases of the point mass's three runs over 2 s each.
SWEEP = """extends = "{base}"
[experiment]
stop = 2.0
[sweep]
seed = 11
samples = 3
sampling = "latin_hypercube"
[[sweep.axis]]
name = "arm.theta_start"
values = [0.0, 0.3]
[[sweep.axis]]
name = "controller.m"
distribution = "uniform"
low = 1.2
high = 1.9
[[sweep.derived]]
name = "controller.l"
expr = "0.21 * (controller.m / 1.53)^(1/3)"
"""


def _env(arm_fmu):
    """The environment of the commands: the FMUs' target folder, python/ importable."""
    path = os.environ.get("PYTHONPATH")
    return {**os.environ,
            "CARGO_TARGET_DIR": str(arm_fmu.parent.parent),
            "PYTHONPATH": str(PYTHON_DIR) + (os.pathsep + path if path else "")}


@pytest.fixture(scope="module")
def cluster():
    """A scheduler and two single-threaded worker processes on 127.0.0.1, closed at the
    end of the module (the workers also die by themselves 60 s after losing it)."""
    from distributed import Client, LocalCluster

    c = LocalCluster(host="127.0.0.1", scheduler_port=0, n_workers=2,
                     threads_per_worker=1, processes=True, dashboard_address=None,
                     death_timeout=60)
    client = Client(c, timeout=60)
    try:
        client.wait_for_workers(2, timeout=60)
        addresses = list(client.scheduler_info()["workers"])
        assert len(addresses) == 2, addresses
        assert all(a.startswith("tcp://127.0.0.1:") for a in addresses), addresses
        assert c.scheduler_address.startswith("tcp://127.0.0.1:")
        yield c
    finally:
        client.close()
        c.close(timeout=30)


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory, controller_fmu, arm_fmu):
    """The 6-case sweep over scenarios/point_mass.toml, in its own folder."""
    d = tmp_path_factory.mktemp("dask_sweep")
    f = d / "sweep.toml"
    f.write_text(SWEEP.format(base=ROOT / "scenarios" / "point_mass.toml"))
    return f


def _run(argv, env, cwd):
    """Runs a command, bounded in time; returns it with its wall time."""
    started = time.monotonic()
    p = subprocess.run(argv, env=env, cwd=cwd, capture_output=True, text=True,
                       timeout=COMMAND_TIMEOUT, stdin=subprocess.DEVNULL)
    return p, time.monotonic() - started


def _dask_sweep(args, env, cwd):
    return _run([sys.executable, "-m", "exo_cosim.dask_sweep", *map(str, args)], env, cwd)


def _table(path):
    """The header and the rows of a cases.csv by index, every cell but the wall time."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header[0] == "index" and header[-1] == "wall_time_s", header
    table = {}
    for r in body:
        assert len(r) == len(header), r
        assert float(r[-1]) >= 0.0, r
        assert r[0] not in table, f"index {r[0]} twice"
        table[r[0]] = r[:-1]
    return header, table


def test_the_dask_route_gives_the_table_of_jobs_1(cluster, sweep_file, arm_fmu):
    env = _env(arm_fmu)
    exe = orchestrator_binary()
    d = sweep_file.parent
    p, _ = _run([str(exe), "--quiet", "sweep", str(sweep_file), "--out", str(d / "j1"),
                 "--jobs", "1", "--no-figures"], env, d)
    assert p.returncode == 0, p.stderr
    p, _ = _dask_sweep([sweep_file, "--scheduler", cluster.scheduler_address,
                        "--out", d / "dask", "--shards", 3, "--orchestrator", exe,
                        "--env", f"CARGO_TARGET_DIR={arm_fmu.parent.parent}",
                        "--connect-timeout", 30, "--timeout", COMMAND_TIMEOUT], env, d)
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.strip() == str(d / "dask" / "cases.csv"), p.stdout
    for i in (1, 2, 3):
        assert f"shard {i}/3 done on tcp://127.0.0.1:" in p.stderr, p.stderr

    header, j1 = _table(d / "j1" / "cases.csv")
    assert header[:4] == ["index", "arm.theta_start", "controller.m", "controller.l"]
    assert sorted(j1, key=int) == [str(i) for i in range(6)]
    status = header.index("status")
    assert all(r[status] == "ok" for r in j1.values()), j1
    # The cases differ (the sweep moved something), so equal tables are not vacuous.
    rms = header.index("tracking_rms_rad")
    assert len({r[rms] for r in j1.values()}) == 6, j1

    h, via_dask = _table(d / "dask" / "cases.csv")
    assert h == header
    assert via_dask == j1
    # Each shard wrote its own cases: index = shard - 1 modulo 3.
    for i in (1, 2, 3):
        _, shard = _table(d / "dask" / "shards" / str(i) / "cases.csv")
        assert sorted(shard, key=int) == [str(k) for k in range(i - 1, 6, 3)]
        assert all(shard[k] == j1[k] for k in shard)
    # The merge wrote the summary and the figures.
    assert (d / "dask" / "summary.json").is_file()
    assert (d / "dask" / "summary.txt").is_file()
    assert (d / "dask" / "tracking_rms_rad_vs_controller.m.png").is_file()


def test_isolated_cases_on_dask_give_the_same_table(cluster, sweep_file, arm_fmu):
    """--isolate passes through to every shard: each case in a child process of the
    orchestrator on the worker, the table the same as one in-process run."""
    env = _env(arm_fmu)
    exe = orchestrator_binary()
    d = sweep_file.parent
    p, _ = _run([str(exe), "--quiet", "sweep", str(sweep_file), "--out", str(d / "plain"),
                 "--jobs", "1", "--no-figures"], env, d)
    assert p.returncode == 0, p.stderr
    p, _ = _dask_sweep([sweep_file, "--scheduler", cluster.scheduler_address,
                        "--out", d / "iso", "--shards", 2, "--orchestrator", exe,
                        "--env", f"CARGO_TARGET_DIR={arm_fmu.parent.parent}",
                        "--isolate", "--call-timeout", 60,
                        "--connect-timeout", 30, "--timeout", COMMAND_TIMEOUT], env, d)
    assert p.returncode == 0, p.stdout + p.stderr
    header, plain = _table(d / "plain" / "cases.csv")
    h, iso = _table(d / "iso" / "cases.csv")
    assert h == header
    status = header.index("status")
    assert all(r[status] == "ok" for r in iso.values()), iso
    assert iso == plain
    p, _ = _dask_sweep([sweep_file, "--scheduler", cluster.scheduler_address,
                        "--out", d / "bad", "--orchestrator", exe, "--call-timeout", 1],
                       env, d)
    assert p.returncode == 2 and "--call-timeout needs --isolate" in p.stderr, p.stderr


def test_a_failing_shard_is_reported_with_its_stderr(cluster, sweep_file, arm_fmu):
    env = _env(arm_fmu)
    d = sweep_file.parent
    bad = d / "bad.toml"
    bad.write_text(SWEEP.format(base=ROOT / "scenarios" / "point_mass.toml")
                   .replace('name = "controller.m"', 'name = "controller.mass"'))
    p, _ = _dask_sweep([bad, "--scheduler", cluster.scheduler_address, "--out", d / "bad",
                        "--shards", 2, "--orchestrator", orchestrator_binary(),
                        "--connect-timeout", 30, "--timeout", COMMAND_TIMEOUT], env, d)
    assert p.returncode == 1, p.stdout + p.stderr
    e = p.stderr
    assert "2 of 2 shard(s) failed" in e, e
    assert "shard 1/2 failed on worker tcp://127.0.0.1:" in e, e
    assert "the orchestrator exited with status" in e, e
    # The orchestrator's own message, quoted from the shard's stderr.
    assert "stderr:" in e and "controller.mass" in e, e
    assert not (d / "bad" / "cases.csv").exists()


def test_an_unreachable_scheduler_is_a_clear_error_within_the_timeout(tmp_path, arm_fmu):
    # A port nobody listens on: bound to find it free, then closed.
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP.format(base=ROOT / "scenarios" / "point_mass.toml"))
    address = f"tcp://127.0.0.1:{port}"
    p, seconds = _dask_sweep([sweep, "--scheduler", address, "--out", tmp_path / "out",
                              "--orchestrator", orchestrator_binary(),
                              "--connect-timeout", 2], _env(arm_fmu), tmp_path)
    assert p.returncode == 2, p.stdout + p.stderr
    assert f"cannot reach the Dask scheduler at {address}" in p.stderr, p.stderr
    assert "--connect-timeout 2" in p.stderr, p.stderr
    # 2 s of trying plus Python's and dask's start-up, not dask's default wait.
    assert seconds < 30, seconds
    assert not (tmp_path / "out").exists()


def test_a_missing_binary_is_a_clear_error_before_any_connection(tmp_path, arm_fmu):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP.format(base=ROOT / "scenarios" / "point_mass.toml"))
    missing = tmp_path / "no" / "orchestrator"
    # The scheduler address is never tried: the binary is checked first.
    p, _ = _dask_sweep([sweep, "--scheduler", "tcp://127.0.0.1:1", "--out", tmp_path / "o",
                        "--orchestrator", missing], _env(arm_fmu), tmp_path)
    assert p.returncode == 2, p.stdout + p.stderr
    assert f"orchestrator binary {missing} does not exist" in p.stderr, p.stderr
    assert "cannot reach" not in p.stderr
    with pytest.raises(dask_sweep.DaskSweepError, match="is not on PATH"):
        dask_sweep.resolve_orchestrator("no-such-orchestrator-command")


def test_a_binary_missing_on_a_worker_comes_back_as_the_shards_error(tmp_path):
    # The task function, called as a worker would call it, never raises.
    r = dask_sweep.run_shard(2, 3, [str(tmp_path / "orchestrator"), "sweep"], str(tmp_path),
                             {}, False)
    assert not r.ok
    assert "does not exist on this worker" in r.error
    assert "shard 2/3 failed" in r.describe_failure()
