#!/usr/bin/env bash
# Side-by-side benchmark of the elbow LMI syntheses: lmi (Rust, Clarabel, pure-Rust
# BLAS/LAPACK) against cvxpy + Clarabel (Python) on the same problems, in one run.
# Prints the medians and the ratio. Usage: scripts/bench-lmi.sh [REPS]
set -euo pipefail
cd "$(dirname "$0")/.."
REPS="${1:-200}"
PY="${EXO_COSIM_PYTHON:-$(scripts/python-env.sh)/bin/python}"
rust_json="$(cargo run --release -q -p lmi --example bench -- "$REPS")"
py_json="$("$PY" scripts/bench-lmi.py "$(( REPS < 50 ? REPS : 50 ))")"
"$PY" - "$rust_json" "$py_json" <<'PYEOF'
import json, sys
r, p = json.loads(sys.argv[1]), json.loads(sys.argv[2])
ms = lambda s: f"{s * 1e3:8.3f} ms"
print(f"{'problem':<12}{'lmi (Rust)':>14}{'cvxpy total':>14}{'clarabel core':>15}{'ratio cvxpy/lmi':>17}")
for k in ("controller", "observer"):
    print(f"{k:<12}{ms(r[k]):>14}{ms(p[k + '_cvxpy']):>14}{ms(p[k + '_clarabel_core']):>15}{p[k + '_cvxpy'] / r[k]:>16.1f}x")
tot = p["controller_cvxpy"] + p["observer_cvxpy"]
print(f"{'both':<12}{ms(r['both']):>14}{ms(tot):>14}{ms(p['controller_clarabel_core'] + p['observer_clarabel_core']):>15}{tot / r['both']:>16.1f}x")
print(f"target: both designs under 1 ms -> {'met' if r['both'] < 1e-3 else 'NOT met'} ({r['both'] * 1e3:.3f} ms)")
PYEOF
