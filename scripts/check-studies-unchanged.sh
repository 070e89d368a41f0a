#!/usr/bin/env bash
# Runs the seven committed sweep studies again into a scratch folder and compares each one's
# summary.csv and report.md with the committed copy under results/ byte for byte
# (manifests, journals, and the report's three lines that name the commit, this machine's
# CPU and this run's backend time, aside: the f64 CPU path gives the same bits on every
# CPU, so every other byte must match on any machine). Exit 0 when all match, 1 otherwise.
# A refactor that claims "behaviour unchanged" (issue 19) is checked with this.
# Usage: scripts/check-studies-unchanged.sh [SCRATCH_DIR] [study …]   (default: all seven)
set -euo pipefail
cd "$(dirname "$0")/.."
scratch="${1:-$(mktemp -d)}"; shift || true
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=(paper gains road_classes paper_calibrated gains_calibrated road_classes_calibrated_linear_tyres road_classes_calibrated)
cargo build --release --locked
mkdir -p "$scratch"
status=0
for s in "${studies[@]}"; do
  out="$scratch/study_$s"
  rm -rf "$out"
  start=$(date +%s)
  target/release/ridesweep run "configs/study_$s.toml" --out "$out" --backend cpu >"$scratch/study_$s.log" 2>&1 \
    || { echo "study_$s: run failed (log: $scratch/study_$s.log)"; status=1; continue; }
  for f in summary.csv report.md; do
    # The report's program line names the commit, its backend line this machine's CPU, its
    # backend-time line this run's timing.
    strip() { grep -v -E '^\| (program|backend|backend time) \|' "$1" || true; }
    if cmp -s <(strip "results/study_$s/$f") <(strip "$out/$f"); then
      echo "study_$s/$f: identical ($(( $(date +%s) - start )) s)"
    else
      echo "study_$s/$f: DIFFERS"; diff <(strip "results/study_$s/$f") <(strip "$out/$f") | head -20 || true; status=1
    fi
  done
done
exit $status
