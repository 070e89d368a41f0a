#!/usr/bin/env bash
# Measures a GPU in one command: builds ridesweep (release), records the machine and the
# adapters, checks the GPU path against the f64 CPU reference (`validate`), and runs `bench`
# with GPU-only batch sizes that fill a discrete GPU (10^4 … 10^6 instances), writing every
# result as JSON into OUTDIR.
#
#   scripts/bench-device.sh OUTDIR
#
# Environment (all optional):
#   CONFIG        config to bench (default configs/paper.toml)
#   SCAN          GPU-only batch sizes, comma-separated (default 16384,65536,262144,1048576)
#   STEPS         RK4 steps per instance for the scan (default: the config's, 20 000 on the
#                 paper config; 2000 keeps a 10^6-instance run to a tenth of the time)
#   BENCH_N       instances run through both paths by bench (default 4096: the CPU path is
#                 the slow one)
#   VALIDATE_N    instances of validate (default 1000)
#   PER_ROAD      instances per road (default 10, as in the road-class study)
#
# Every step's stdout goes to OUTDIR/*.json, stderr to OUTDIR/*.log; the script stops at the
# first failure (a failed validate is a failure: the bench numbers would not be trusted).
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: $0 OUTDIR" >&2
    exit 2
fi
out=$1
mkdir -p "$out"
if [ -n "$(ls -A "$out")" ]; then
    echo "$out is not empty; choose a fresh folder (nothing was overwritten)" >&2
    exit 2
fi
cd "$(dirname "$0")/.."
config=${CONFIG:-configs/paper.toml}
scan=${SCAN:-16384,65536,262144,1048576}
bench_n=${BENCH_N:-4096}
validate_n=${VALIDATE_N:-1000}
per_road=${PER_ROAD:-10}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg-$(id -un)}
mkdir -p "$XDG_RUNTIME_DIR"

echo "== build (release)" >&2
cargo build --release --locked 2> "$out/build.log"
bin=target/release/ridesweep

{
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "commit: $(git rev-parse HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (dirty)')"
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | xargs) ($(nproc) threads)"
    command -v nvidia-smi > /dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv
} > "$out/machine.txt" 2>&1 || true
"$bin" devices > "$out/devices.txt" 2>&1 || true
cat "$out/machine.txt" "$out/devices.txt" >&2

echo "== validate $config --instances $validate_n" >&2
"$bin" validate "$config" --instances "$validate_n" --json > "$out/validate.json" 2> "$out/validate.log"

echo "== bench $config --instances $bench_n (both paths)" >&2
"$bin" bench "$config" --instances "$bench_n" --instances-per-road "$per_road" --scan none --json \
    > "$out/bench.json" 2> "$out/bench.log"

steps_arg=()
if [ -n "${STEPS:-}" ]; then steps_arg=(--steps "$STEPS"); fi
echo "== bench scan $scan ${STEPS:+(steps $STEPS)}" >&2
"$bin" bench "$config" --instances 1 --instances-per-road "$per_road" --scan "$scan" \
    "${steps_arg[@]}" --json > "$out/bench-scan.json" 2> "$out/bench-scan.log"
echo "written: $(ls "$out" | xargs)" >&2
