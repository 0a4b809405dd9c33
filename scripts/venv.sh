#!/usr/bin/env bash
# Creates .venv with the Python packages of scripts/requirements.txt, every one at the version
# of scripts/constraints.txt (once; again when either changes). Sourced by the other scripts.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
req="$root/scripts/requirements.txt"
constraints="$root/scripts/constraints.txt"
stamp="$venv/.requirements"
if [ ! -x "$venv/bin/python" ] || ! cat "$req" "$constraints" | cmp -s - "$stamp"; then
  echo "== setting up the Python environment in .venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet -r "$req"
  cat "$req" "$constraints" >"$stamp"
fi
PY="$venv/bin/python"
export PY
# The study side is the package scripts/smcstudy: `"$PY" -m smcstudy --help`.
PYTHONPATH="$root/scripts${PYTHONPATH:+:$PYTHONPATH}"
export PYTHONPATH
