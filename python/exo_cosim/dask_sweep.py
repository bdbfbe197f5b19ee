"""Run an `orchestrator sweep` on a Dask cluster: one shard per task, then one merge.

    python -m exo_cosim.dask_sweep SWEEP.toml --scheduler tcp://HOST:8786 --out DIR

Shard I of N is `orchestrator sweep SWEEP.toml --shard I/N --out DIR/shards/I`, run by a
Dask worker as a subprocess of the orchestrator binary (the cases whose index is I-1
modulo N). When every shard has finished, `orchestrator sweep SWEEP.toml --merge
DIR/shards/1 ... DIR/shards/N --out DIR` runs here and writes the table an unsharded
sweep writes (cases.csv, cases.jsonl, the summary and the figures).

What the workers need: the orchestrator binary, the FMUs, the sweep file (and the
scenario it extends) and DIR at the same paths as here, that is on a shared file
system, and dask.distributed of the client's version. They do not need this package:
the task function is shipped to them by value.

A shard that fails is reported with its worker, exit status and stderr; the shards that
finished keep their journals, so running the same command again (same --shards) runs
only what is missing (the orchestrator resumes a sweep from its journal).
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence

#: How much of a failed command's stderr an error message quotes (its end).
STDERR_TAIL = 4000


class DaskSweepError(RuntimeError):
    """A sweep that could not run or finish: the message says what and why.

    `exit_code` is what the command line exits with: 2 for a problem found before any
    shard ran (the binary, the sweep file, the scheduler), 1 for a failed shard or merge.
    """

    def __init__(self, message: str, exit_code: int = 1):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass
class ShardResult:
    """What one shard's task reports back: which shard, where it ran, how it ended."""

    index: int
    count: int
    argv: List[str]
    host: str = ""
    worker: str = ""
    returncode: Optional[int] = None
    stdout: str = ""
    stderr: str = ""
    seconds: float = 0.0
    error: str = ""
    out: str = ""

    @property
    def ok(self) -> bool:
        """Whether the shard's orchestrator ran and exited 0."""
        return not self.error and self.returncode == 0

    def describe_failure(self) -> str:
        """A few lines saying how the shard failed: worker, exit status, stderr's end."""
        where = f"on worker {self.worker or '?'} (host {self.host or '?'})"
        if self.error:
            head = f"shard {self.index}/{self.count} failed {where}: {self.error}"
        else:
            head = (f"shard {self.index}/{self.count} failed {where}: "
                    f"the orchestrator exited with status {self.returncode}")
        lines = [head, "  command: " + " ".join(self.argv)]
        err = self.stderr.strip()
        if err:
            lines.append("  stderr:")
            lines.extend("    " + line for line in _tail(err).splitlines())
        else:
            lines.append("  stderr: (empty)")
        return "\n".join(lines)


def _tail(text: str, limit: int = STDERR_TAIL) -> str:
    """The last `limit` characters of `text`, marked as cut if they are not all of it."""
    if len(text) <= limit:
        return text
    return "[... " + str(len(text) - limit) + " characters before ...]\n" + text[-limit:]


def resolve_orchestrator(path: Optional[str]) -> Path:
    """The orchestrator binary as an absolute path, checked to exist and be executable.

    `path` is a file path or a command name looked up on PATH; None means the
    environment variable EXO_ORCHESTRATOR, else `orchestrator` on PATH. Raises
    DaskSweepError (exit code 2) naming what was looked for when it is not there.
    """
    given = path or os.environ.get("EXO_ORCHESTRATOR") or "orchestrator"
    if os.sep in given or (os.altsep and os.altsep in given):
        exe = Path(given).expanduser().absolute()
        if not exe.is_file():
            raise DaskSweepError(
                f"orchestrator binary {exe} does not exist (build it with "
                "`cargo build --release -p orchestrator`, or pass --orchestrator PATH)", 2)
        if not os.access(exe, os.X_OK):
            raise DaskSweepError(f"orchestrator binary {exe} is not executable", 2)
        return exe
    found = shutil.which(given)
    if found is None:
        raise DaskSweepError(
            f"no orchestrator binary: {given!r} is not on PATH (pass --orchestrator PATH, "
            "or set EXO_ORCHESTRATOR)", 2)
    return Path(found).absolute()


def shard_argv(orchestrator: Path, sweep: Path, out: Path, index: int, count: int,
               jobs: Optional[int] = None, extra: Sequence[str] = ()) -> List[str]:
    """The command line of shard `index` of `count` (1-based), writing `out/shards/index`.

    `jobs` adds `--jobs N`; without it the worker running the task picks its own
    thread count (see run_shard). `extra` is appended (for example `--no-figures`).
    """
    argv = [str(orchestrator), "--quiet", "sweep", str(sweep),
            "--shard", f"{index}/{count}", "--out", str(out / "shards" / str(index))]
    if jobs is not None:
        argv += ["--jobs", str(jobs)]
    return argv + list(extra)


def merge_argv(orchestrator: Path, sweep: Path, out: Path, count: int,
               extra: Sequence[str] = ()) -> List[str]:
    """The command line joining the `count` shard folders under `out/shards/` into `out`."""
    shards = [str(out / "shards" / str(i)) for i in range(1, count + 1)]
    return ([str(orchestrator), "--quiet", "sweep", str(sweep), "--merge", *shards,
             "--out", str(out)] + list(extra))


def run_shard(index: int, count: int, argv: List[str], cwd: str,
              env: Dict[str, str], add_worker_jobs: bool) -> ShardResult:
    """The Dask task: runs one shard's orchestrator as a subprocess on the worker.

    Never raises: a missing binary or folder on the worker, or any other failure to
    start the process, comes back as `ShardResult.error`, and a non-zero exit as
    `returncode` with the process's stderr, so the client can report every shard.
    With `add_worker_jobs`, `--jobs` is the running worker's thread count (a worker
    started with `--nthreads 4` runs its shard on 4 threads).
    """
    argv = list(argv)
    result = ShardResult(index=index, count=count, argv=argv, host=socket.gethostname())
    try:
        from distributed import get_worker

        worker = get_worker()
        result.worker = str(worker.address)
        if add_worker_jobs:
            state = getattr(worker, "state", None)
            nthreads = getattr(state, "nthreads", None) or getattr(worker, "nthreads", 1)
            argv += ["--jobs", str(max(1, int(nthreads)))]
            result.argv = argv
    except Exception:  # run outside a worker (tests, debugging): no worker to ask
        if add_worker_jobs:
            argv += ["--jobs", str(os.cpu_count() or 1)]
            result.argv = argv
    if not os.path.isfile(argv[0]):
        result.error = (f"orchestrator binary {argv[0]} does not exist on this worker "
                        "(workers need it at the same path: a shared file system)")
        return result
    if not os.path.isdir(cwd):
        result.error = (f"folder {cwd} does not exist on this worker (the sweep file "
                        "must be at the same path on every worker)")
        return result
    started = time.monotonic()
    try:
        proc = subprocess.run(argv, cwd=cwd, env={**os.environ, **env},
                              stdin=subprocess.DEVNULL, capture_output=True, text=True)
    except OSError as e:
        result.error = f"could not start {argv[0]}: {e}"
        return result
    result.seconds = time.monotonic() - started
    result.returncode = proc.returncode
    result.stdout = _tail(proc.stdout)
    result.stderr = _tail(proc.stderr)
    return result


@dataclass
class SweepReport:
    """What `run_sweep` did: the shards' results, the merged table and the times."""

    out: Path
    shards: List[ShardResult] = field(default_factory=list)
    shard_seconds: float = 0.0
    merge_seconds: float = 0.0

    @property
    def cases_csv(self) -> Path:
        """The merged table."""
        return self.out / "cases.csv"


def connect(scheduler: Optional[str], scheduler_file: Optional[str], timeout: float):
    """A dask.distributed Client of the scheduler at `scheduler` (an address such as
    tcp://10.0.0.5:8786) or described by `scheduler_file` (as `dask scheduler
    --scheduler-file` writes it).

    Gives up after `timeout` seconds with a DaskSweepError (exit code 2) that names the
    address, instead of waiting on an unreachable scheduler.
    """
    try:
        from distributed import Client
    except ImportError as e:  # pragma: no cover - the venv has it
        raise DaskSweepError(f"dask.distributed is not installed ({e}): "
                             "pip install 'dask[distributed]'", 2) from e
    if (scheduler is None) == (scheduler_file is None):
        raise DaskSweepError("give exactly one of --scheduler ADDRESS and "
                             "--scheduler-file PATH", 2)
    where = scheduler if scheduler is not None else f"the address in {scheduler_file}"
    if scheduler_file is not None and not Path(scheduler_file).is_file():
        raise DaskSweepError(f"scheduler file {scheduler_file} does not exist", 2)
    started = time.monotonic()
    try:
        if scheduler is not None:
            return Client(scheduler, timeout=timeout, set_as_default=False)
        return Client(scheduler_file=scheduler_file, timeout=timeout,
                      set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        waited = time.monotonic() - started
        raise DaskSweepError(
            f"cannot reach the Dask scheduler at {where} (gave up after {waited:.1f} s, "
            f"--connect-timeout {timeout:g}): {e}. Is a scheduler running there "
            "(`dask scheduler`), and is its port open from this machine?", 2) from e


def _ship_by_value() -> None:
    """Pickles this module's functions by value, so workers need not install it."""
    try:
        import cloudpickle

        cloudpickle.register_pickle_by_value(sys.modules[__name__])
    except (ImportError, AttributeError, ValueError):  # old cloudpickle, or __main__
        pass


def run_sweep(sweep: Path, out: Path, *, client, orchestrator: Path,
              shards: Optional[int] = None, jobs_per_shard: Optional[int] = None,
              env: Optional[Dict[str, str]] = None, no_figures: bool = False,
              timeout: Optional[float] = None, isolate: bool = False,
              call_timeout: Optional[float] = None, log=None) -> SweepReport:
    """Runs `sweep` as `shards` Dask tasks on `client`'s cluster, then merges into `out`.

    `shards` defaults to the number of workers; `jobs_per_shard` to the thread count of
    the worker running each shard. `env` is added to each shard's environment (for
    example CARGO_TARGET_DIR, which scenarios use to find the FMUs). `timeout` bounds
    the wait for all shards (seconds; None: no bound). `isolate` runs each case of a
    shard in a child process (`orchestrator sweep --isolate`), so a crashing FMU fails
    only its case; `call_timeout` (seconds, with `isolate`) ends a case whose FMI call
    hangs. Progress goes to `log` (a
    callable taking a line; None: stderr). Raises DaskSweepError listing every failed
    shard with its stderr, or the merge's error; the shard folders stay in
    `out/shards/` either way.
    """
    from distributed import as_completed

    say = log or (lambda line: print(line, file=sys.stderr, flush=True))
    sweep = Path(sweep).absolute()
    out = Path(out).absolute()
    if not sweep.is_file():
        raise DaskSweepError(f"sweep file {sweep} does not exist", 2)
    if shards is None:
        workers = client.scheduler_info().get("workers", {})
        shards = max(1, len(workers))
    if shards < 1:
        raise DaskSweepError(f"--shards {shards}: need at least 1", 2)
    if call_timeout is not None and not isolate:
        raise DaskSweepError("--call-timeout needs --isolate (a hung call ends the "
                             "process that makes it)", 2)
    extra = ["--no-figures"] if no_figures else []
    shard_extra = ["--no-figures"]
    if isolate:
        shard_extra.append("--isolate")
    if call_timeout is not None:
        shard_extra += ["--call-timeout", repr(float(call_timeout))]
    (out / "shards").mkdir(parents=True, exist_ok=True)
    _ship_by_value()
    report = SweepReport(out=out)
    started = time.monotonic()
    futures = {}
    for i in range(1, shards + 1):
        argv = shard_argv(orchestrator, sweep, out, i, shards, jobs_per_shard,
                          shard_extra)
        fut = client.submit(run_shard, i, shards, argv, str(sweep.parent), dict(env or {}),
                            jobs_per_shard is None, pure=False,
                            key=f"exo-sweep-shard-{i}-of-{shards}-{os.getpid()}-{time.time_ns()}")
        futures[fut] = i
    say(f"dask_sweep: {shards} shard(s) of {sweep.name} submitted to {client.scheduler.address}")
    results: Dict[int, ShardResult] = {}
    try:
        for fut in as_completed(list(futures), loop=client.loop, timeout=timeout):
            i = futures[fut]
            try:
                r = fut.result()
            except Exception as e:  # the task itself died (a worker killed, ...)
                r = ShardResult(index=i, count=shards, argv=[],
                                error=f"the Dask task failed: {type(e).__name__}: {e}")
            results[i] = r
            state = "done" if r.ok else "FAILED"
            say(f"dask_sweep: shard {i}/{shards} {state} on {r.worker or '?'} "
                f"in {r.seconds:.1f} s ({len(results)}/{shards})")
    except TimeoutError as e:
        for fut in futures:
            fut.cancel()
        missing = sorted(set(futures.values()) - set(results))
        raise DaskSweepError(
            f"shards {', '.join(map(str, missing))} of {shards} not finished within "
            f"--timeout {timeout:g} s; the finished ones are kept in {out / 'shards'}") from e
    report.shards = [results[i] for i in sorted(results)]
    report.shard_seconds = time.monotonic() - started
    failed = [r for r in report.shards if not r.ok]
    if failed:
        raise DaskSweepError(
            f"{len(failed)} of {shards} shard(s) failed; the others are kept in "
            f"{out / 'shards'} and a rerun with --shards {shards} resumes them:\n"
            + "\n".join(r.describe_failure() for r in failed))
    argv = merge_argv(orchestrator, sweep, out, shards, extra)
    started = time.monotonic()
    merged = subprocess.run(argv, cwd=sweep.parent, env={**os.environ, **(env or {})},
                            stdin=subprocess.DEVNULL, capture_output=True, text=True)
    report.merge_seconds = time.monotonic() - started
    if merged.returncode != 0:
        raise DaskSweepError(
            f"merging the {shards} shard(s) failed (exit status {merged.returncode}):\n"
            f"  command: {' '.join(argv)}\n  stderr:\n"
            + "\n".join("    " + l for l in _tail(merged.stderr.strip()).splitlines()))
    say(f"dask_sweep: merged into {report.cases_csv} "
        f"(shards {report.shard_seconds:.1f} s, merge {report.merge_seconds:.1f} s)")
    return report


def _env_pair(text: str):
    """argparse type of --env NAME=VALUE."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=VALUE")
    return name, value


def _positive_int(text: str) -> int:
    """argparse type of a count of at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n} is not at least 1")
    return n


def parser() -> argparse.ArgumentParser:
    """The command line of `python -m exo_cosim.dask_sweep`."""
    p = argparse.ArgumentParser(
        prog="python -m exo_cosim.dask_sweep",
        description="Run an orchestrator sweep on a Dask cluster (one shard per task) "
                    "and merge the shards into DIR/cases.csv. The workers need the "
                    "binary, the FMUs, the sweep file and DIR at the same paths "
                    "(a shared file system).")
    p.add_argument("sweep", type=Path, help="the sweep file (SWEEP.toml)")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="the Dask scheduler's address, e.g. tcp://10.0.0.5:8786")
    where.add_argument("--scheduler-file", metavar="PATH",
                       help="a scheduler file (dask scheduler --scheduler-file PATH)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="output folder: DIR/shards/I per shard, the merged table in DIR")
    p.add_argument("--shards", type=_positive_int, metavar="N",
                   help="number of shards (default: the number of workers)")
    p.add_argument("--orchestrator", metavar="PATH",
                   help="the orchestrator binary, at the same path on every worker "
                        "(default: $EXO_ORCHESTRATOR, else `orchestrator` on PATH)")
    p.add_argument("--jobs-per-shard", type=_positive_int, metavar="N",
                   help="threads of each shard's orchestrator (default: the worker's "
                        "thread count)")
    p.add_argument("--env", type=_env_pair, action="append", default=[],
                   metavar="NAME=VALUE",
                   help="set in each shard's environment (repeatable), e.g. "
                        "CARGO_TARGET_DIR=/shared/target for the FMU paths")
    p.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                   help="give up reaching the scheduler after S seconds (default 10)")
    p.add_argument("--timeout", type=float, metavar="S",
                   help="give up waiting for the shards after S seconds (default: none)")
    p.add_argument("--no-figures", action="store_true",
                   help="draw no figures when merging")
    p.add_argument("--isolate", action="store_true",
                   help="run each case in a child process: a crashing FMU fails only "
                        "its case (orchestrator sweep --isolate)")
    p.add_argument("--call-timeout", type=float, metavar="S",
                   help="with --isolate: end a case whose FMI call takes longer than S")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs the command line; returns its exit status (0, 1 failed, 2 bad setup)."""
    args = parser().parse_args(argv)
    try:
        orchestrator = resolve_orchestrator(args.orchestrator)
        sweep = args.sweep.absolute()
        if not sweep.is_file():
            raise DaskSweepError(f"sweep file {sweep} does not exist", 2)
        client = connect(args.scheduler, args.scheduler_file, args.connect_timeout)
        try:
            report = run_sweep(sweep, args.out, client=client, orchestrator=orchestrator,
                               shards=args.shards, jobs_per_shard=args.jobs_per_shard,
                               env=dict(args.env), no_figures=args.no_figures,
                               timeout=args.timeout, isolate=args.isolate,
                               call_timeout=args.call_timeout)
        finally:
            client.close()
    except DaskSweepError as e:
        print(f"dask_sweep: error: {e}", file=sys.stderr)
        return e.exit_code
    print(report.cases_csv)
    return 0


if __name__ == "__main__":
    # Run as `python -m exo_cosim.dask_sweep`: use the module under its own name, so
    # its functions are shipped to the workers as exo_cosim.dask_sweep's, not __main__'s.
    from exo_cosim.dask_sweep import main as _main

    sys.exit(_main())
