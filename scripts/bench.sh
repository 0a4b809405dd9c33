#!/usr/bin/env bash
# Runs the C-ABI benchmark (cargo bench) on freshly packaged FMUs and rewrites the bench
# block of docs/performance.md with its tables (kept, stamped with the FMUs' digest, in
# results/blocks/bench.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
source scripts/venv.sh
source scripts/toolchains.sh test # test: with Wine, for the win64 build's table
cargo run --release --bin package
cargo build --release --lib # the native build, compared with the portable one in the FMUs
cargo build --release --example paths # the hot paths, run under callgrind for instruction counts
cargo build --release --example plant_state # the plant's state after 8 s, for the comparison
# The library as it was when the performance issue (14) was filed, for the before/now
# tables: that commit's source, built here the same way (host build, release profile).
baseline_rev=a76c471
baseline="$root/target/baseline"
if [ ! -f "$baseline/target/release/libsmc_fmu.so" ]; then
  rm -rf "$baseline" && mkdir -p "$baseline/src"
  git -C "$root" archive "$baseline_rev" | tar -x -C "$baseline/src"
  # RUSTFLAGS set (empty) overrides this project's .cargo/config.toml, which the build
  # would otherwise find above the baseline's directory: that commit had no such flags.
  RUSTFLAGS="" CARGO_TARGET_DIR="$baseline/target" \
    cargo build --release --lib --manifest-path "$baseline/src/Cargo.toml"
fi
# This source with LLVM's default flags (no .cargo/config.toml rustflags), to show what
# the flags there do.
RUSTFLAGS="" CARGO_TARGET_DIR="$root/target/default-flags" cargo build --release --lib
SMC_FMU_BASELINE="$baseline/target/release/libsmc_fmu.so" SMC_FMU_BASELINE_REV="$baseline_rev" \
  SMC_FMU_BASELINE_XML="$baseline/src/modelDescription" \
  SMC_FMU_SLP_LIBRARY="$root/target/default-flags/release/libsmc_fmu.so" \
  cargo bench --bench fmu_abi
cp target/bench-results.md target/bench.md
# The portable builds against each other: linux64 and win64 (under Wine) through the C importer.
{ echo; "$SMCSTUDY" bench-platforms; } >> target/bench.md
"$SMCSTUDY" block bench target/bench.md
echo "wrote the bench block of docs/performance.md (and results/blocks/bench.md)"
