#!/usr/bin/env bash
# The whole test suite: Rust unit and C-ABI tests, then the packaged FMUs under fmpy.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
source scripts/venv.sh
echo "== cargo test"
cargo test --release
echo "== packaging the FMUs"
cargo run --release --bin package
echo "== pytest fmu-tests"
"$PY" -m pytest fmu-tests -q
