#!/usr/bin/env bash
# The main job: builds every FMU into target/fmu/ and runs the study and the sweep, writing
# results/; at the end, where its time went and what it wrote.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
log="$root/target/run.log"
mkdir -p target
: >"$log"
t0=$SECONDS
source scripts/venv.sh
source scripts/toolchains.sh build
t_setup=$((SECONDS - t0))
echo "== packaging the FMUs"
t1=$SECONDS
cargo run --release --bin package 2>&1 | tee -a "$log"
"$SMCSTUDY" capabilities
t_package=$((SECONDS - t1))
echo "== the laws as firmware (host and emulated Cortex-M4F)"
t3=$SECONDS
"$SMCSTUDY" firmware 2>&1 | tee -a "$log"
t_firmware=$((SECONDS - t3))
echo "== running the study"
# stderr straight to the terminal: the sweeps' progress line shows there (and nowhere else).
"$SMCSTUDY" study "$@" | tee -a "$log"
t2=$SECONDS
"$SMCSTUDY" cross-check 2>&1 | tee -a "$log"
t_cross=$((SECONDS - t2))
"$SMCSTUDY" dist 2>&1 | tee -a "$log"
echo
echo "== where the main job's time went (s)"
echo "  setup (Python venv, Debian packages, cross toolchains): $t_setup"
echo "  packaging, all platforms: $t_package"
sed -n 's/^== \([A-Za-z0-9_-]*\) library built in \([0-9.]*\) s$/    building the \1 library: \2/p' "$log"
echo "  the firmware: the library, replays, loops through the board and its cost: $t_firmware"
sed -n 's/^time: \(study\|sweep\) \([0-9.]*\) s$/  the \1: \2/p' "$log"
sed -n 's/^-- \([0-9.]*\) s: \(.*\)$/    \2: \1/p' "$log"
echo "  the FMI Cross-Check tree: $t_cross"
echo "  total: $((SECONDS - t0))"
echo "== what it wrote"
echo "  target/fmu/: $(find target/fmu -maxdepth 2 -name '*.fmu' | wc -l) FMUs (FMI 2.0 and 3.0, and the container FMUs), SSP files and OSP folders"
echo "  target/dist/: the downloadable FMU set ($(ls target/dist))"
echo "  target/cross-check/: the FMI Cross-Check submission, $(find target/cross-check/fmus -name '*.fmu' | wc -l) FMU folders (docs/conformance.md)"
echo "  results/: $(git status --porcelain -- results | wc -l) files changed or new against the commit ($(find results -type f | wc -l) in all, traces included)"
