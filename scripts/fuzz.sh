#!/usr/bin/env bash
# Coverage-guided fuzzing (cargo fuzz, libFuzzer + AddressSanitizer/LeakSanitizer) of the
# C API: every target runs for SECONDS (default 60) from the seed corpus in fuzz/seeds/
# and fails on any crash, leak or input that takes longer than 60 s (a hang:
# the slowest legal input is two plant steps of at most 1e7 RK4 substeps each).
#   scripts/fuzz.sh [SECONDS] [TARGET ...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root/fuzz"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(state_bytes api_sequence api_sequence3)
if ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz: needs a nightly toolchain (rustup toolchain install nightly)" >&2
  exit 1
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "== installing cargo-fuzz"
  cargo install cargo-fuzz --version 0.13.2 --locked
fi
cargo +nightly fuzz build
# One target per core at a time: each still gets SECONDS of a whole core.
fuzz_one() {
  local t="$1" corpus="$root/target/fuzz-corpus/$1" log="$root/target/fuzz-$1.log"
  mkdir -p "$corpus"
  if ! cargo +nightly fuzz run "$t" "$corpus" "seeds/$t" -- \
      -max_total_time="$seconds" -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz $t: FAILED (crash, leak or timeout; the input is under fuzz/artifacts/$t/)" >&2
    return 1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz $t: $runs executions in $seconds s, no crash, leak or timeout"
}
cores=$(nproc)
pids=()
failed=0
for t in "${targets[@]}"; do
  echo "== fuzz $t for $seconds s"
  fuzz_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$cores" ]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do
  wait "$p" || failed=1
done
exit $failed
