#!/usr/bin/env bash
# Cases per second of one small sweep, side by side in one run: `orchestrator sweep
# --jobs 1` against `--jobs $(nproc)` (target ratio >= 1.8 on 2 cores) and against the
# same cases run the way fmpy users do, a dask.bag of parameter sets over a Python
# master on fmpy's FMU2Slave (target >= 100x). Medians, ratios and the load average
# are printed (the ratios mean little on a loaded machine: check the load first).
# Then the peak RSS of a sweep of 1,000 and of 10,000 cheap cases (10 steps each) and
# their ratio (target <= 1.2: flat in the case count); about a minute on 2 cores.
# Not run in CI. Options go to scripts/bench-sweep.py (--cases, --stop, --repeats,
# --fmpy-cases, --memory-cases, --memory-stop, --only speed|memory).
#
#   bash scripts/bench-sweep.sh [--cases 16] [--stop 10] [--repeats 3] [--only memory]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p orchestrator --quiet
if [ ! -f target/fmu/arm.fmu ] || [ ! -f target/fmu/controller.fmu ]; then
  cargo fmu
fi
venv="$(bash scripts/python-env.sh)"
echo "bench-sweep: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
exec "$venv/bin/python" scripts/bench-sweep.py "$@"
