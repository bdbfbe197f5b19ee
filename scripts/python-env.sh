#!/usr/bin/env bash
# Creates (once) and prints the path of the Python venv used by the cross-checks.
# The venv lives outside the clone, keyed by the hash of the pinned requirements, so a
# fresh clone reuses it and a change of pins builds a new one.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
req="$here/tests/python/requirements.txt"
key=$(sha256sum "$req" | cut -c1-12)
venv="${EXO_COSIM_VENV:-$HOME/.cache/exo-cosim/venv-$key}"
if [ ! -x "$venv/bin/python" ] || [ ! -f "$venv/.complete" ]; then
    echo "python-env: creating $venv" >&2
    rm -rf "$venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$req" >&2
    touch "$venv/.complete"
fi
echo "$venv"
