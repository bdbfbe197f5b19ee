#!/usr/bin/env bash
# Master overhead per communication step per FMU: the Rust orchestrator against an
# fmpy (FMU2Slave) Python master with the same algorithm, over the same FMUs and
# scenario, measured side by side in one run; then the wall times of the paper
# scenario (arm and controller) and of the patient scenario (patient, arm, controller).
# Prints medians (wall time, and CPU time of all threads) and the ratios.
# Usage: scripts/bench-orchestrator.sh [repetitions]
#        scripts/bench-orchestrator.sh --callgrind   (instructions per step, per thread, and in memory)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
cargo build --quiet --release -p orchestrator
py="${EXO_COSIM_PYTHON:-$(scripts/python-env.sh)/bin/python}"
exec "$py" scripts/bench-orchestrator.py "$@"
