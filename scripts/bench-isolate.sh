#!/usr/bin/env bash
# What `orchestrator sweep --isolate` costs: 40 cases of a 1 s point-mass run
# (scenarios/point_mass.toml with stop = 1 s, an axis over arm.inertia) on 2 threads,
# in process and isolated, interleaved; prints the medians, the CPU per case the
# isolation adds, whether both give the same metrics, and the load average.
#   scripts/bench-isolate.sh [REPETITIONS]   (default 5)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
reps="${1:-5}"
cargo fmu >/dev/null
cargo build --quiet --release -p orchestrator
exe="${CARGO_TARGET_DIR:-target}/release/orchestrator"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/sweep.toml" <<TOML
extends = "$here/scenarios/point_mass.toml"
[experiment]
stop = 1.0
[sweep]
[[sweep.axis]]
name = "arm.inertia"
range = { start = 0.06, stop = 0.08, count = 40 }
TOML
for _ in $(seq "$reps"); do
    for mode in plain isolate; do
        rm -rf "$tmp/$mode"
        flag=(); [ $mode = isolate ] && flag=(--isolate)
        s=$(date +%s.%N)
        "$exe" --quiet sweep "$tmp/sweep.toml" --out "$tmp/$mode" --jobs 2 --no-figures "${flag[@]}" >/dev/null
        e=$(date +%s.%N)
        echo "$mode $(echo "$e - $s" | bc)" >>"$tmp/times"
    done
done
python3 - "$tmp/times" <<'PY'
import statistics, sys
t = {}
for line in open(sys.argv[1]):
    mode, s = line.split()
    t.setdefault(mode, []).append(float(s))
p, i = statistics.median(t["plain"]), statistics.median(t["isolate"])
print(f"40 cases, --jobs 2, medians of {len(t['plain'])}: in process {p:.2f} s, "
      f"isolated {i:.2f} s ({i / p:.2f} x); isolation adds {(i - p) * 2 / 40 * 1e3:.0f} ms "
      "of CPU per case")
PY
if cmp -s <(cut -d, -f1-5 "$tmp/plain/cases.csv") <(cut -d, -f1-5 "$tmp/isolate/cases.csv"); then
    echo "metrics: the same in both"
else
    echo "metrics: DIFFER"; exit 1
fi
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
