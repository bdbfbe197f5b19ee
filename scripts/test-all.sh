#!/usr/bin/env bash
# The whole test suite: formatting, lints, both FMUs packaged, every Rust test, and the
# cross-checks with fmpy and OpenSim in the pinned Python venv.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(scripts/python-env.sh)
export EXO_COSIM_PYTHON="$venv/bin/python"

echo "== cargo fmt"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo doc"
# Every intra-doc link resolves (a broken one is a warning, made an error here).
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
echo "== cargo fmu"
cargo fmu
echo "== cargo test"
cargo test --workspace --release
echo "== python cross-checks"
# -rsP: skip reasons, and the figures each passing cross-check prints (fidelity, errors).
"$venv/bin/python" -m pytest tests/python -q -rsP
