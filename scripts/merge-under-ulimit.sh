#!/usr/bin/env bash
# Issue 31's acceptance: a 10⁷-instance study run as four Parquet shards (synthetic
# backend, release build) and merged under a 2 GB address-space limit (`ulimit -v
# 2000000`, KiB) with the default flags — no --memory: the default budget must follow the
# limit (a quarter of it) and the merge must finish, not abort. Prints the merge's wall
# time and peak RSS (/usr/bin/time -v) and checks its manifest counts 10⁷ instances.
#
# Usage: scripts/merge-under-ulimit.sh [SCRATCH_DIR] [INSTANCES]
#   SCRATCH_DIR (default: a new temporary folder) holds the shards (≈ 540 MB for 10⁷) and
#   the merged folder; both are kept for inspection. INSTANCES defaults to 10000000.
#   BIN overrides the binary (default target/release/ridesweep, built with --locked).
# The shards are computed without the limit (they are not what is tested); a shard folder
# left by an earlier call with the same SCRATCH_DIR is reused (`--resume`).
set -euo pipefail
cd "$(dirname "$0")/.."
scratch="${1:-$(mktemp -d)}"
n="${2:-10000000}"
limit_kib=2000000
mkdir -p "$scratch"
if [ -z "${BIN:-}" ]; then
  cargo build --release --locked
  BIN=target/release/ridesweep
fi
# sel7 of scripts/measure-growth.sh: one passive scenario at the paper's road and speed,
# the kept columns, batches of 2²⁰ (10 parts per shard).
cat > "$scratch/merge10e7.toml" <<TOML
base = "$PWD/configs/paper.toml"
[sweep]
instances = $n
seed = 31
sampling = "random"
batch = 1048576

[[sweep.scenario]]
name = "passive"
controller = "passive"

[sweep.exceedance]
comfort_a_w = 0.315
health_zone = true
fdp_hours = []
travel = 0.1

[sweep.sensitivity]
outputs = []

[sweep.report]
metrics = ["seat.a_w", "seat.vdv", "seat.health_zone"]

[sweep.output]
format = "parquet"
columns = ["seat.a_w", "seat.vdv", "seat.a8", "seat.health_zone", "travel_*.peak"]
TOML
t0=$(date +%s)
for k in 1 2 3 4; do
  "$BIN" run "$scratch/merge10e7.toml" --shard "$k/4" --out "$scratch/shard-$k" \
    --backend synthetic --quiet --resume > "$scratch/shard-$k.log" 2>&1
done
echo "4 shards of $n instances computed in $(( $(date +%s) - t0 )) s (without a limit)"
rm -rf "$scratch/merged"
set +e
( ulimit -v "$limit_kib" && exec /usr/bin/time -v -o "$scratch/merge.time" \
    "$BIN" merge "$scratch"/shard-1 "$scratch"/shard-2 "$scratch"/shard-3 "$scratch"/shard-4 \
    --out "$scratch/merged" ) > "$scratch/merge.log" 2>&1
rc=$?
set -e
cat "$scratch/merge.log"
wall=$(grep "Elapsed (wall clock)" "$scratch/merge.time" | awk '{print $NF}')
rss_kb=$(grep "Maximum resident set size" "$scratch/merge.time" | awk '{print $NF}')
echo "merge under ulimit -v $limit_kib: exit $rc, wall $wall, peak RSS $((rss_kb / 1024)) MB" \
  "(load $(cut -d' ' -f1-3 /proc/loadavg))"
[ "$rc" -eq 0 ] || { echo "FAILED: the merge exited $rc" >&2; exit 1; }
here=$(grep -A3 '"counts"' "$scratch/merged/manifest.json" | grep '"here"' | tr -dc 0-9)
[ "$here" = "$n" ] || { echo "FAILED: the merged manifest counts $here instances, not $n" >&2; exit 1; }
[ -s "$scratch/merged/report.md" ] || { echo "FAILED: no report.md" >&2; exit 1; }
echo "OK: $here instances merged, report.md written; folders under $scratch"
