#!/usr/bin/env bash
# Measured growth of a sweep with its size (issue 18): wall time, peak RSS (/usr/bin/time -v)
# and bytes on disk per instance of `ridesweep run --backend synthetic` (release build) for
# 10⁵ … 10⁸ instances, CSV against Parquet, every metric column and the kept ones only; the
# 10⁸ run as 16 shards plus `merge`; the sketch's quantiles against the exact ones at 10⁶.
# Each figure carries the load average (1 min) at its start and end: the machine is shared.
#
# Usage: scripts/measure-growth.sh OUT.md [SCRATCH_DIR] [CASES…]
#   CASES (default all, in this order): sel5 sel6 sketch6 sel7 sel8 full5 full6 f32full5 pair6
#   f32full5: full5's Parquet run with `metric_precision = "f32"`; pair6: 10⁶ instances of
#   two scenarios (kept columns, `--memory 1M`: paired differences from the one-pass
#   sketches), whole and as 4 shards plus `merge` (which reads the report metrics' columns
#   of the shards at once, merged by index).
#   Raw outputs (/usr/bin/time -v, manifests, summaries) go to OUT.md's folder, growth-raw/.
# Needs ≥ 15 GB free beyond what it writes (checked: refuses below 30 GB free); every table
# is deleted after it is measured.
set -euo pipefail
cd "$(dirname "$0")/.."
out_md="${1:?usage: scripts/measure-growth.sh OUT.md [SCRATCH_DIR] [CASES…]}"
scratch="${2:-$(mktemp -d)}"
shift 2 || shift $#
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(sel5 sel6 sketch6 sel7 sel8 full5 full6 f32full5 pair6)
raw="$(dirname "$out_md")/growth-raw"
mkdir -p "$scratch" "$raw"
free_gb=$(df -BG --output=avail "$scratch" | tail -1 | tr -dc 0-9)
if [ "$free_gb" -lt 30 ]; then
  echo "only ${free_gb} GB free under $scratch: the largest case writes ≈ 9 GB and 15 GB must stay free" >&2
  exit 1
fi
cargo build --release --locked
bin=target/release/ridesweep
# --memory of every measured command (bytes; MEMORY overrides): within it exact quantiles,
# beyond it sketches.
memory="${MEMORY:-512M}"

# The sweep: one passive scenario at the paper's road and speed (two, passive and
# sliding-mode, with $5 = 2), the default exceedances but the FDP hours (whose 14 columns
# the kept selection drops), no sensitivity. The generator's counters index at most
# 2²⁶ − 1 sample points, so 10⁸ instances are 5·10⁷ points × 2 scenarios.
config() { # $1 sample points, $2 format, $3 columns (TOML), $4 file, [$5 scenarios], [$6 metric precision]
  local smc=""
  [ "${5:-1}" = 2 ] && smc=$'[[sweep.scenario]]\nname = "smc"\ncontroller = "sliding_mode"\n'
  cat > "$4" <<EOF
base = "$PWD/configs/paper.toml"
[sweep]
instances = $1
seed = 18
sampling = "random"
batch = 1048576

[[sweep.scenario]]
name = "passive"
controller = "passive"

$smc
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
format = "$2"
columns = $3
EOF
  [ -n "${6:-}" ] && echo "metric_precision = \"$6\"" >> "$4"
  return 0
}
SEL='["seat.a_w", "seat.vdv", "seat.a8", "seat.health_zone", "travel_*.peak"]'
ALL='"all"'

# Rows accumulate across calls with the same SCRATCH_DIR (a case can be run again alone).
if [ ! -f "$scratch/rows.md" ]; then
  echo "| case | instances | format | columns | --memory | wall (s) | peak RSS (MB) | table bytes | bytes/instance | load avg start → end | quantiles |" > "$scratch/rows.md"
  echo "|---|---|---|---|---|---|---|---|---|---|---|" >> "$scratch/rows.md"
fi

load() { cut -d' ' -f1 /proc/loadavg; }
# measure NAME INSTANCES FORMAT COLUMNS-LABEL MEMORY CMD…: runs CMD under /usr/bin/time -v.
measure() {
  local name=$1 n=$2 fmt=$3 cols=$4 mem=$5; shift 5
  local l0; l0=$(load)
  /usr/bin/time -v -o "$raw/$name.time" "$@" > "$raw/$name.log" 2>&1
  local l1; l1=$(load)
  local wall rss
  wall=$(grep "Elapsed (wall clock)" "$raw/$name.time" | awk '{print $NF}' | awk -F: '{ if (NF==3) print $1*3600+$2*60+$3; else print $1*60+$2 }')
  rss=$(grep "Maximum resident set size" "$raw/$name.time" | awk '{printf "%.0f", $NF/1024}')
  echo "$name|$n|$fmt|$cols|$mem|$wall|$rss|$l0|$l1" >> "$scratch/measured.txt"
}
# table_bytes DIR: bytes of the instance table (instances.csv or instances/).
table_bytes() {
  if [ -f "$1/instances.csv" ]; then stat -c %s "$1/instances.csv"; else du -sb "$1/instances" | cut -f1; fi
}
row() { # name n fmt cols mem dir
  local line; line=$(grep "^$1|" "$scratch/measured.txt" | tail -1)
  IFS='|' read -r name n fmt cols mem wall rss l0 l1 <<<"$line"
  local b; b=$(table_bytes "$6")
  local q="exact"; grep -q ddsketch "$6/summary.csv" && q="sketch"
  printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s → %s | %s |\n" "$name" "$n" "$fmt" "$cols" "$mem" "$wall" "$rss" "$b" \
    "$(awk -v b="$b" -v n="$n" 'BEGIN{printf "%.1f", b/n}')" "$l0" "$l1" "$q" >> "$scratch/rows.md"
  cp "$6/summary.csv" "$raw/$1.summary.csv"; cp "$6/manifest.json" "$raw/$1.manifest.json"
}
run_case() { # name n fmt cols-toml cols-label [metric-precision]
  local name=$1 n=$2 fmt=$3
  local dir="$scratch/$name"; rm -rf "$dir"
  config "$n" "$fmt" "$4" "$scratch/$name.toml" 1 "${6:-}"
  measure "$name" "$n" "$fmt" "$5" "$memory" $bin run "$scratch/$name.toml" --out "$dir" --backend synthetic --quiet --memory "$memory"
  row "$name" "$n" "$fmt" "$5" "$memory" "$dir"
  rm -rf "$dir/instances.csv" "$dir/instances"
}

for c in "${cases[@]}"; do
  case $c in
    sel5) run_case sel5-csv 100000 csv "$SEL" kept; run_case sel5-parquet 100000 parquet "$SEL" kept ;;
    sel6) run_case sel6-csv 1000000 csv "$SEL" kept; run_case sel6-parquet 1000000 parquet "$SEL" kept ;;
    sketch6)
      # The same 10⁶ instances with a budget below one column: the sketch's quantiles,
      # compared with sel6-parquet's exact ones.
      dir="$scratch/sketch6"; rm -rf "$dir"; config 1000000 parquet "$SEL" "$scratch/sketch6.toml"
      measure sketch6 1000000 parquet kept 1M $bin run "$scratch/sketch6.toml" --out "$dir" --backend synthetic --quiet --memory 1M
      row sketch6 1000000 parquet kept 1M "$dir"; rm -rf "$dir/instances" ;;
    sel7) run_case sel7-csv 10000000 csv "$SEL" kept; run_case sel7-parquet 10000000 parquet "$SEL" kept ;;
    sel8)
      # 10⁸ as 16 shards of 6.25·10⁶, one after the other, then merge (Parquet, kept columns).
      config 50000000 parquet "$SEL" "$scratch/sel8.toml" 2
      l0=$(load); t0=$(date +%s.%N); maxrss=0
      for k in $(seq 1 16); do
        rm -rf "$scratch/sel8-s$k"
        /usr/bin/time -v -o "$raw/sel8-s$k.time" $bin run "$scratch/sel8.toml" --out "$scratch/sel8-s$k" --shard "$k/16" \
          --backend synthetic --quiet --memory "$memory" > "$raw/sel8-s$k.log" 2>&1
        r=$(grep "Maximum resident set size" "$raw/sel8-s$k.time" | awk '{print $NF}'); [ "$r" -gt "$maxrss" ] && maxrss=$r
      done
      t1=$(date +%s.%N); l1=$(load)
      echo "sel8-shards|100000000|parquet|kept|$memory|$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.0f", b-a}')|$((maxrss/1024))|$l0|$l1" >> "$scratch/measured.txt"
      rm -rf "$scratch/sel8"
      measure sel8-merge 100000000 parquet kept "$memory" $bin merge $(for k in $(seq 1 16); do echo "$scratch/sel8-s$k"; done) \
        --out "$scratch/sel8" --memory "$memory"
      row sel8-shards 100000000 parquet kept "$memory" "$scratch/sel8"
      row sel8-merge 100000000 parquet kept "$memory" "$scratch/sel8"
      rm -rf "$scratch"/sel8-s* "$scratch/sel8/instances" ;;
    full5) run_case full5-csv 100000 csv "$ALL" all; run_case full5-parquet 100000 parquet "$ALL" all ;;
    full6) run_case full6-csv 1000000 csv "$ALL" all; run_case full6-parquet 1000000 parquet "$ALL" all ;;
    f32full5) run_case full5-parquet-f32 100000 parquet "$ALL" all f32 ;;
    pair6)
      # 5·10⁵ points × 2 scenarios, kept columns, a budget below one column: the paired
      # differences from the one-pass sketches; then as 4 shards (each holding one scenario
      # only: no pair within a shard) and their merge.
      config 500000 parquet "$SEL" "$scratch/pair6.toml" 2
      rm -rf "$scratch/pair6"
      measure pair6 1000000 parquet kept 1M $bin run "$scratch/pair6.toml" --out "$scratch/pair6" --backend synthetic --quiet --memory 1M
      row pair6 1000000 parquet kept 1M "$scratch/pair6"
      for k in 1 2 3 4; do
        rm -rf "$scratch/pair6-s$k"
        $bin run "$scratch/pair6.toml" --out "$scratch/pair6-s$k" --shard "$k/4" --backend synthetic --quiet --memory 1M > "$raw/pair6-s$k.log" 2>&1
      done
      rm -rf "$scratch/pair6-merged"
      measure pair6-merge 1000000 parquet kept 1M $bin merge "$scratch"/pair6-s1 "$scratch"/pair6-s2 "$scratch"/pair6-s3 "$scratch"/pair6-s4 \
        --out "$scratch/pair6-merged" --memory 1M
      row pair6-merge 1000000 parquet kept 1M "$scratch/pair6-merged"
      # The paired rows of the merge equal the single pass's (same values, same order).
      if diff <(grep paired_difference "$scratch/pair6/summary.csv") <(grep paired_difference "$scratch/pair6-merged/summary.csv") > /dev/null; then
        echo "pair6: the merge's paired rows equal the single pass's." >> "$scratch/notes.txt"
      else
        echo "pair6: the merge's paired rows DIFFER from the single pass's." >> "$scratch/notes.txt"
      fi
      rm -rf "$scratch"/pair6-s* "$scratch/pair6/instances" "$scratch/pair6-merged/instances" ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done

# Sketch against exact at 10⁶: the largest relative difference of p05, p50, p95 over the
# metric rows (the sketch's bound is 0.5 % of the order statistic of rank ⌊q(n−1)⌋; the
# exact type-7 quantile lies within a neighbouring gap of it).
sketch_note=""
if [ -f "$raw/sketch6.summary.csv" ] && [ -f "$raw/sel6-parquet.summary.csv" ]; then
  sketch_note=$(paste -d'\n' "$raw/sel6-parquet.summary.csv" "$raw/sketch6.summary.csv" | awk -F, '
    NR%2==1 { split($0, e, ","); next }
    $2=="metric" && e[9]!="" { for (j=9; j<=11; j++) { if (e[j]+0 != 0) { d=($j-e[j])/e[j]; if (d<0) d=-d; if (d>m) { m=d; w=$3" col "j } } } }
    END { printf "largest relative difference sketch vs exact over p05/p50/p95 of the kept metric columns: %.4f %% (%s)", m*100, w }')
fi

{
  echo "# Growth of a synthetic sweep with its size"
  echo
  echo "Written by \`scripts/measure-growth.sh\` on $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD), $(nproc) cores,"
  echo "$(awk '/MemTotal/{printf "%.0f GB", $2/1048576}' /proc/meminfo) of memory, release build, \`--backend synthetic\`. Raw files: \`growth-raw/\`."
  echo "\"kept\" = columns $SEL (the identity and parameter columns always); \"all\" = every metric column."
  echo "One scenario (passive) up to 10⁷; 10⁸ = 5·10⁷ sample points × 2 scenarios (passive, sliding-mode: the generator's counters index at most 2²⁶ − 1 points)."
  echo "Peak RSS from \`/usr/bin/time -v\`; bytes are the instance table's on disk. sel8-shards: the 16 shards run one after the other (wall = their sum, RSS = the largest)."
  echo
  # A case measured again replaces its earlier row (every measurement stays in rows-all.md).
  head -2 "$scratch/rows.md"
  tail -n +3 "$scratch/rows.md" | tac | awk -F'|' '!seen[$2]++' | tac
  echo
  [ -n "$sketch_note" ] && echo "Sketch vs exact at 10⁶ (sketch6 vs sel6-parquet): $sketch_note."
  [ -f "$scratch/notes.txt" ] && sort -u "$scratch/notes.txt" || true
} > "$out_md"
cp "$scratch/rows.md" "$raw/rows-all.md"
echo "written $out_md"
