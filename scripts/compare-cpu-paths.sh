#!/usr/bin/env bash
# The f64 CPU path of two binaries on the committed studies (issue 20): `run CONFIG
# --backend cpu --instances N` with each (N = 40 points, 50 for the road-class grids; every
# scenario), then instances.csv compared cell by cell over the metric columns. Prints a
# Markdown table: largest |new − old| / |old| over all metrics, over the non-band metrics,
# over seat.*, and how many cells differ at all and beyond 1e-12.
#
#   scripts/compare-cpu-paths.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# WORK_DIR (default: a new temporary folder) receives the runs, old-STUDY/ and new-STUDY/.
set -euo pipefail
old=${1:?old binary}; new=${2:?new binary}
work=${3:-$(mktemp -d)}
mkdir -p "$work"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
studies=${STUDIES:-"study_paper:40 study_paper_calibrated:40 study_gains:40 study_gains_calibrated:40 study_road_classes:50 study_road_classes_calibrated:50"}
[ -n "${COMPARE_ONLY:-}" ] || for sn in $studies; do
  s=${sn%%:*}; n=${sn##*:}
  for which in old new; do
    bin=$old; [ "$which" = new ] && bin=$new
    rm -rf "$work/$which-$s"
    "$bin" run "configs/$s.toml" --backend cpu --instances "$n" --out "$work/$which-$s" > "$work/$which-$s.log" 2>&1
  done
done
python3 - "$work" $studies <<'PY'
import csv, sys
work, studies = sys.argv[1], [s.split(":")[0] for s in sys.argv[2:]]
print("| study | instances | all metrics | non-band metrics | seat.* | cells differing | beyond 1e-12 |")
print("|---|---|---|---|---|---|---|")
for s in studies:
    rows = [list(csv.reader(open(f"{work}/{w}-{s}/instances.csv"))) for w in ("old", "new")]
    # By column name: binaries of different versions may carry different lead columns.
    head, old, new = rows[0][0], rows[0][1:], rows[1][1:]
    nhead = rows[1][0]
    assert len(old) == len(new), s
    first = head.index("diverged_message") + 1
    assert nhead[nhead.index("diverged_message") + 1:] == head[first:], s
    shift = nhead.index("diverged_message") + 1 - first
    worst = {"all": (0.0, ""), "nonband": (0.0, ""), "seat": (0.0, "")}
    cells = differ = beyond = 0
    for a, b in zip(old, new):
        for j in range(first, len(head)):
            if a[j] == b[j + shift]:
                cells += 1
                continue
            x, y = float(a[j]), float(b[j + shift])
            cells += 1
            if x == y:
                continue
            differ += 1
            rel = abs(y - x) / abs(x) if x != 0 else float("inf")
            beyond += rel > 1e-12
            name = head[j]
            keys = ["all"] + (["nonband"] if ".band_" not in name else []) + (["seat"] if name.startswith("seat.") else [])
            for k in keys:
                if rel > worst[k][0]:
                    worst[k] = (rel, name)
    f = lambda k: f"{worst[k][0]:.1e} ({worst[k][1]})" if worst[k][1] else "0"
    print(f"| {s} | {len(old)} | {f('all')} | {f('nonband')} | {f('seat')} | {differ} of {cells} | {beyond} |")
PY
