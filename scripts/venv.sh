#!/usr/bin/env bash
# Creates .venv with the Python packages of scripts/requirements.txt, every one at the version
# of scripts/constraints.txt (once; again when either changes). Sourced by the other scripts.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
req="$root/scripts/requirements.txt"
constraints="$root/scripts/constraints.txt"
project="$root/scripts/pyproject.toml"
stamp="$venv/.requirements"
if [ ! -x "$venv/bin/smcstudy" ] || ! cat "$req" "$constraints" "$project" | cmp -s - "$stamp"; then
  echo "== setting up the Python environment in .venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet -r "$req"
  # The study side, editable: `smcstudy --help` (or `python -m smcstudy`) from this checkout.
  "$venv/bin/python" -m pip install --quiet --no-deps -e "$root/scripts"
  cat "$req" "$constraints" "$project" >"$stamp"
fi
PY="$venv/bin/python"
SMCSTUDY="$venv/bin/smcstudy"
export PY SMCSTUDY
