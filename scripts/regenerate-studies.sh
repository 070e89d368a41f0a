#!/usr/bin/env bash
# Regenerates the seven committed sweep studies under results/ (three on the printed occupant,
# four on the calibrated one) with the release binary, in the order their reports need:
# study_paper before study_paper_calibrated (whose report compares the allowed hours with it),
# study_road_classes_calibrated_linear_tyres before study_road_classes_calibrated (whose report
# tabulates it beside its own). The design study (`ridesweep optimize`) is `gain_design`:
# named, not in the default list (≈ 10 min on the 2-core development VM).
# Run it from a clean commit, so that every manifest names a commit without `-dirty`.
# On the f64 CPU path (`--backend cpu`): the reference, the same bits on AVX-512, AVX2 and
# scalar CPUs, so the committed files do not depend on the machine (`auto` would choose by
# its bench record).
# Usage: scripts/regenerate-studies.sh [study …]   (default: all seven)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=(paper gains road_classes paper_calibrated gains_calibrated road_classes_calibrated_linear_tyres road_classes_calibrated)
for s in "${studies[@]}"; do
  out="results/study_$s"
  rm -rf "$out"
  echo "== study_$s"
  start=$(date +%s)
  if [ "$s" = gain_design ]; then
    target/release/ridesweep optimize configs/study_gain_design.toml --out "$out" --backend cpu --front airborne=0.02..0.35:4
  else
    target/release/ridesweep run "configs/study_$s.toml" --out "$out" --backend cpu
  fi
  echo "== study_$s: $(( $(date +%s) - start )) s"
done
