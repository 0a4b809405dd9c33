#!/usr/bin/env bash
# The whole test suite: packaging, Rust unit / C-ABI / importer tests (the FMU library, the
# law crate and its firmware C API), the hostile importer, valgrind, coverage-guided
# fuzzing, then the packaged FMUs under fmpy and the firmware on the emulated board (pytest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
t_start=$SECONDS
t_stage=$SECONDS
# Each stage's time as it ends (the README quotes the whole).
stage() {
  echo "-- $((SECONDS - t_stage)) s"
  t_stage=$SECONDS
  echo "== $1"
}
source scripts/venv.sh
source scripts/toolchains.sh test
# The importer test uses the `fmi` crate, whose bindings are made by bindgen: libclang.
if ! ldconfig -p | grep -q 'libclang[-.0-9]*\.so'; then
  echo "== installing libclang-dev (for bindgen)"
  sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq libclang-dev
fi
stage "packaging the FMUs"
cargo run --release --bin package
stage "cargo test"
rm -f target/hostile-summary.txt
# Backstop time limits: the suites limit their own cases (the hostile runner per case and
# per group, libFuzzer per input); a hang anywhere else still ends the run.
timeout 1800 cargo test --release
stage "cargo test: the law crate and its firmware C API"
# The dev profile: the release profile's fat LTO would link each of their test binaries
# (cbindgen, the FMU library, proptest) whole, for a minute, to test code the FMUs'
# release build and the firmware replays (pytest) already run optimized.
timeout 600 cargo test -p smc-laws -p smc-laws-c
stage "hostile-importer summary"
cat target/hostile-summary.txt
stage "valgrind memcheck"
./scripts/leakcheck.sh
stage "ThreadSanitizer (the multi-threaded tests, nightly -Zsanitizer=thread)"
./scripts/tsan.sh
stage "fuzzing the C API (cargo fuzz, 60 s per target)"
./scripts/fuzz.sh 60
stage "pytest fmu-tests"
timeout 1800 "$PY" -m pytest fmu-tests -q -n auto --dist loadfile
echo "-- $((SECONDS - t_stage)) s"
echo "== the test command took $((SECONDS - t_start)) s"
