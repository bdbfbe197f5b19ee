#!/usr/bin/env bash
# Benchmark, side by side in one run: one 1 ms co-simulation step of fmu-arm (the
# release binary loaded through its C API: fmi2SetReal of tau_robot and the six
# excitations, fmi2DoStep, fmi2GetReal of theta, theta_dot, tau_human; tests crate,
# bin bench_fmu_arm) and of the raw Rust arm26 plant (crate arm26,
# Arm26Model::advance) against OpenSim 4.6 stepping the same arm26 model on the same
# scenario (excitation profiles of the fidelity tests, PD robot torque on the paper's
# th_d). Prints the medians, the speed ratios OpenSim/FMU (issue 5's figure, target
# >= 100x; issue 20's, >= 300x) and OpenSim/raw, and the heap allocations counted
# during the raw Rust steps (must be 0). Beside it, the controller FMU's per-step
# physics: one 1 ms step of its TS observer with the premise interpolant (the
# default) and with the exact exponential (controller-model example bench_observer).
#
#   scripts/bench-arm26.sh [SECONDS]      (default 3 s of simulated time per side)
#   scripts/bench-arm26.sh --callgrind    instructions per 1 ms step instead (valgrind's
#       callgrind, exact on a loaded machine): fmu-arm's fmi2DoStep (300 steps, its
#       default path_geometry: the path table), the raw Arm26Model::advance with the
#       exact paths and with the path table (300 steps each), the observer step both
#       ways (10,000 steps)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
target=${CARGO_TARGET_DIR:-$here/target}
cd "$here"
cargo build --release -q -p arm26 --example bench_step
cargo build --release -q -p fmu-arm
cargo build --release -q -p tests --bin bench_fmu_arm
cargo build --release -q -p controller-model --example bench_observer
fmu_lib="$target/release/libfmu_arm.so"
if [[ ${1:-} == --callgrind ]]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  # Instructions collected inside FUNCTION (and what it calls), divided by STEPS.
  per_step() {
    local steps=$1 fn=$2
    shift 2
    valgrind --tool=callgrind --toggle-collect="$fn" --callgrind-out-file="$tmp/cg.out" \
      "$@" >/dev/null 2>"$tmp/cg.err"
    local ir
    ir=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$tmp/cg.err")
    echo $((ir / steps))
  }
  obs="$target/release/examples/bench_observer"
  echo "instructions (callgrind Ir) per 1 ms step, load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "  fmu-arm fmi2DoStep                  $(per_step 300 fmi2DoStep "$target/release/bench_fmu_arm" 0.3 "$fmu_lib")"
  echo "  arm26 Arm26Model::advance, exact    $(per_step 300 'arm26::model::Arm26Model::advance' "$target/release/examples/bench_step" 0.3)"
  echo "  arm26 Arm26Model::advance, table    $(per_step 300 'arm26::model::Arm26Model::advance' "$target/release/examples/bench_step" 0.3 table)"
  echo "  observer step, premise interpolant  $(per_step 10000 'bench_observer::observer_step' "$obs" 10 interpolated)   (its one table build included)"
  echo "  observer step, exact exponential    $(per_step 10000 'bench_observer::observer_step' "$obs" 10 exact)"
  exit 0
fi
secs=${1:-3}
py=${EXO_COSIM_PYTHON:-$("$here/scripts/python-env.sh")/bin/python}
# The machine may be shared: the load average says how much the figures can be trusted.
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
rust_out=$("$target/release/examples/bench_step" "$secs")
table_out=$("$target/release/examples/bench_step" "$secs" table)
fmu_out=$("$target/release/bench_fmu_arm" "$secs" "$fmu_lib")
os_out=$(cd "$here/tests/python" && "$py" -m opensim_ref.bench "$secs" 2>/dev/null)
# Run Rust once more after OpenSim so that a load change during the run shows.
rust_out2=$("$target/release/examples/bench_step" "$secs")
table_out2=$("$target/release/examples/bench_step" "$secs" table)
fmu_out2=$("$target/release/bench_fmu_arm" "$secs" "$fmu_lib")
obs_out=$("$target/release/examples/bench_observer" "$secs")
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
echo "load average (1, 5, 15 min): $load_before before, $load_after after ($(nproc) CPUs)"
echo "$rust_out" | grep -v '='
echo "$table_out" | grep -v '='
echo "$fmu_out" | grep -v '='
echo "$os_out" | grep -v '='
echo "$rust_out2" | grep -v '=' | sed 's/^arm26 rust/arm26 rust (again)/'
echo "$table_out2" | grep -v '=' | sed 's/^arm26 rust/arm26 rust (again)/'
echo "$fmu_out2" | grep -v '=' | sed 's/^arm26 fmu:/arm26 fmu (again):/'
echo "$obs_out" | grep -v '='
r1=$(echo "$rust_out" | sed -n 's/^RUST_MEDIAN_US=//p')
r2=$(echo "$rust_out2" | sed -n 's/^RUST_MEDIAN_US=//p')
t1=$(echo "$table_out" | sed -n 's/^RUST_MEDIAN_US=//p')
t2=$(echo "$table_out2" | sed -n 's/^RUST_MEDIAN_US=//p')
f1=$(echo "$fmu_out" | sed -n 's/^FMU_MEDIAN_US=//p')
f2=$(echo "$fmu_out2" | sed -n 's/^FMU_MEDIAN_US=//p')
allocs=$(echo "$rust_out" | sed -n 's/^RUST_ALLOCS=//p')
o=$(echo "$os_out" | sed -n 's/^OPENSIM_MEDIAN_US=//p')
"$py" - "$r1" "$r2" "$f1" "$f2" "$o" "$t1" "$t2" "$allocs" <<'PY'
import sys
r1, r2, f1, f2, o, t1, t2 = (float(a) for a in sys.argv[1:8])
allocs = int(sys.argv[8])
r, f, t = max(r1, r2), max(f1, f2), max(t1, t2)
print(f"median step: fmu-arm {f:.2f} us (its default path_geometry: the table; issue 20 "
      f"target < 2.5 us), raw rust {r:.2f} us exact paths, {t:.2f} us path table (each the "
      f"worse of two runs), opensim {o:.1f} us")
print(f"speed ratio opensim/fmu-arm = {o / f:.0f}x (target >= 100x, issue 20: >= 300x); "
      f"opensim/raw rust = {o / r:.0f}x exact, {o / t:.0f}x table; exact/table = {r / t:.2f}; "
      f"raw rust allocations per run: {allocs}")
sys.exit(0 if allocs == 0 else 1)
PY
