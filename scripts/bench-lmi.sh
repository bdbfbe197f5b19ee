#!/usr/bin/env bash
# Side-by-side benchmark of the elbow LMI syntheses: lmi (Rust, Clarabel, pure-Rust
# BLAS/LAPACK) against cvxpy + Clarabel (Python) on the same problems, in one run.
# Prints the medians, Clarabel's iteration counts and the ratio.
#
# Usage: scripts/bench-lmi.sh [REPS]        wall-clock medians (run it several times on a
#                                            quiet machine; the load average is printed)
#        scripts/bench-lmi.sh --callgrind   instructions per design under callgrind
#                                            (repeatable on a noisy machine)
#
# The Rust side is built with the `dist` profile, the one the FMUs ship with (release with
# whole-program LTO; see the workspace Cargo.toml).
#
# The Rust figures include the re-verification of every returned gain by the checker
# (lmi::check::decay_with and the vertex eigenvalues); the cvxpy figures do not verify.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--callgrind" ]]; then
    cargo build --profile dist -q -p elbow-lmi --example bench
    bin="${CARGO_TARGET_DIR:-target}/dist/examples/bench"
    count() { # instructions of `bench run $1 $2`
        valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" run "$1" "$2" 2>&1 \
            | sed -n 's/.*Collected : *\([0-9]*\).*/\1/p'
    }
    printf '%-12s%22s\n' design "instructions per call"
    for what in controller observer both; do
        one="$(count "$what" 1)"
        eleven="$(count "$what" 11)"
        printf '%-12s%22s\n' "$what" "$(( (eleven - one) / 10 ))"
    done
    exit 0
fi
REPS="${1:-200}"
PY="${EXO_COSIM_PYTHON:-$(scripts/python-env.sh)/bin/python}"
rust_json="$(cargo run --profile dist -q -p elbow-lmi --example bench -- "$REPS")"
py_json="$("$PY" scripts/bench-lmi.py "$(( REPS < 50 ? REPS : 50 ))")"
"$PY" - "$rust_json" "$py_json" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'PYEOF'
import json, sys
r, p = json.loads(sys.argv[1]), json.loads(sys.argv[2])
ms = lambda s: f"{s * 1e3:8.3f} ms"
print(f"{'problem':<12}{'lmi (Rust)':>14}{'cvxpy total':>14}{'clarabel core':>15}"
      f"{'ratio cvxpy/lmi':>17}{'iterations lmi/cvxpy':>22}")
for k in ("controller", "observer"):
    it = f"{r[k + '_iterations']} / {p[k + '_iterations']}"
    print(f"{k:<12}{ms(r[k]):>14}{ms(p[k + '_cvxpy']):>14}{ms(p[k + '_clarabel_core']):>15}"
          f"{p[k + '_cvxpy'] / r[k]:>16.1f}x{it:>22}")
tot = p["controller_cvxpy"] + p["observer_cvxpy"]
core = p["controller_clarabel_core"] + p["observer_clarabel_core"]
print(f"{'both':<12}{ms(r['both']):>14}{ms(tot):>14}{ms(core):>15}{tot / r['both']:>16.1f}x")
print("lmi times include the checker's re-verification of every returned gain; "
      "cvxpy's do not verify")
print(f"target: both designs under 1 ms -> {'met' if r['both'] < 1e-3 else 'NOT met'} "
      f"({r['both'] * 1e3:.3f} ms; load average {sys.argv[3]})")
print()
print("robust designs (elbow-lmi/examples/robust-elbow.toml: m, l within +-30 %, 4 parameter "
      "vertices, decay 30)")
print(f"{'problem':<18}{'lmi (Rust)':>14}{'cvxpy total':>14}{'clarabel core':>15}"
      f"{'ratio cvxpy/lmi':>17}{'iterations lmi/cvxpy':>22}")
labels = {"robust_decay": "decay", "robust_bound": "+ |u| <= 50 N m",
          "robust_gamma": "+ gamma < 3e-3"}
for k, label in labels.items():
    it = f"{r[k + '_iterations']} / {p[k + '_iterations']}"
    print(f"{label:<18}{ms(r[k]):>14}{ms(p[k + '_cvxpy']):>14}{ms(p[k + '_clarabel_core']):>15}"
          f"{p[k + '_cvxpy'] / r[k]:>16.1f}x{it:>22}")
k = "robust_min_gamma"
print(f"{'smallest gamma':<18}{ms(r[k]):>14}{ms(p[k + '_cvxpy']):>14}{ms(p[k + '_clarabel_core']):>15}"
      f"{p[k + '_cvxpy'] / r[k]:>16.1f}x{p[k + '_solves']:>14} cvxpy SDPs")
print(f"smallest gamma: lmi {r[k + '_gamma']:.6e} (certified from P), cvxpy "
      f"{p[k + '_gamma']:.6e} (its last feasible bound); the bisection stops at 1e-3 relative")
PYEOF
