#!/usr/bin/env bash
# Benchmark, side by side in one run: one 1 ms co-simulation step of the Rust arm26
# plant (crate arm26, Arm26Model::advance) against OpenSim 4.6 stepping the same
# arm26 model on the same scenario (excitation profiles of the fidelity tests, PD robot
# torque on the paper's th_d). Prints both medians, the speed ratio, and the heap
# allocations counted during the Rust steps (must be 0).
#
#   scripts/bench-arm26.sh [SECONDS]      (default 3 s of simulated time per side)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-3}
py=${EXO_COSIM_PYTHON:-$("$here/scripts/python-env.sh")/bin/python}
target=${CARGO_TARGET_DIR:-$here/target}
cd "$here"
cargo build --release -q -p arm26 --example bench_step
rust_out=$("$target/release/examples/bench_step" "$secs")
os_out=$(cd "$here/tests/python" && "$py" -m opensim_ref.bench "$secs" 2>/dev/null)
# Run Rust once more after OpenSim so that a load change during the run shows.
rust_out2=$("$target/release/examples/bench_step" "$secs")
echo "$rust_out" | grep -v '=' 
echo "$os_out" | grep -v '='
echo "$rust_out2" | grep -v '=' | sed 's/^arm26 rust:/arm26 rust (again):/'
r1=$(echo "$rust_out" | sed -n 's/^RUST_MEDIAN_US=//p')
r2=$(echo "$rust_out2" | sed -n 's/^RUST_MEDIAN_US=//p')
allocs=$(echo "$rust_out" | sed -n 's/^RUST_ALLOCS=//p')
o=$(echo "$os_out" | sed -n 's/^OPENSIM_MEDIAN_US=//p')
"$py" - "$r1" "$r2" "$o" "$allocs" <<'PY'
import sys
r1, r2, o, allocs = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
r = max(r1, r2)
print(f"median step: rust {r:.2f} us (worse of two runs), opensim {o:.1f} us; "
      f"speed ratio opensim/rust = {o / r:.0f}x (target >= 100x); rust allocations per run: {allocs}")
sys.exit(0 if allocs == 0 else 1)
PY
