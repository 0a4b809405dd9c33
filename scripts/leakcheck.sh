#!/usr/bin/env bash
# Runs examples/leakcheck.rs (10,000 instantiate/free cycles per FMU and every FMU-state
# function, through dlopen) under valgrind memcheck: fails on any leak or invalid access.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
if ! command -v valgrind >/dev/null; then
  sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -qq && $sudo apt-get install -y -qq valgrind
fi
cargo build --release --example leakcheck
valgrind --quiet --leak-check=full --show-leak-kinds=definite,indirect,possible \
  --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=1 \
  target/release/examples/leakcheck "${1:-10000}"
echo "valgrind memcheck: no leaks, no invalid reads or writes"
