#!/usr/bin/env python3
"""Linear against unilateral tyre contact, per scenario, road class and speed (issue 28).

Usage: scripts/contact-comparison.py LINEAR_RUN UNILATERAL_RUN > table.md

Both folders are `ridesweep run` outputs of the same sweep (same seed, grid and roads) that
differ only in `[model] tyre_contact` (and `[model.bump_stops]`); each must hold
`instances.csv`. Per (scenario, class, speed) cell it prints the medians of the seat a_w
(m/s²), the hours to the EU action value (h), the largest dynamic load coefficient (-) and the
largest airborne share of a wheel (%), in both runs, and the change of the seat a_w. Diverged
instances are left out and counted.
"""

import csv
import statistics
import sys
from collections import defaultdict
from pathlib import Path

COLUMNS = ["seat.a_w", "seat.hours_to_eav", "regime.dlc_max", "regime.airborne_share_max"]


def cells(run: Path):
    """(scenario, class, speed) → {column: [values]}, and diverged counts per cell."""
    out = defaultdict(lambda: defaultdict(list))
    diverged = defaultdict(int)
    with open(run / "instances.csv", newline="") as f:
        for row in csv.DictReader(f):
            key = (row["scenario"], row["class"], round(float(row["speed"]), 3))
            if row["status"] != "ok":
                diverged[key] += 1
                continue
            for c in COLUMNS:
                out[key][c].append(float(row[c]))
    return out, diverged


def med(values):
    return statistics.median(values) if values else float("nan")


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    linear, unilateral = (Path(a) for a in sys.argv[1:])
    (lin, lin_div), (uni, uni_div) = cells(linear), cells(unilateral)
    print("| scenario | class | speed (m/s) | seat a_w linear (m/s²) | seat a_w unilateral (m/s²) | change (%) "
          "| hours to EAV linear (h) | unilateral (h) | largest DLC linear (-) | unilateral (-) "
          "| largest airborne share linear (%) | unilateral (%) | diverged linear / unilateral |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(set(lin) | set(uni)):
        a, b = lin.get(key, {}), uni.get(key, {})
        aw = (med(a.get("seat.a_w", [])), med(b.get("seat.a_w", [])))
        change = 100.0 * (aw[1] / aw[0] - 1.0) if aw[0] else float("nan")
        cols = [
            f"{aw[0]:.3f}", f"{aw[1]:.3f}", f"{change:+.1f}",
            f"{med(a.get('seat.hours_to_eav', [])):.1f}", f"{med(b.get('seat.hours_to_eav', [])):.1f}",
            f"{max(a.get('regime.dlc_max', [float('nan')])):.2f}",
            f"{max(b.get('regime.dlc_max', [float('nan')])):.2f}",
            f"{100 * max(a.get('regime.airborne_share_max', [float('nan')])):.1f}",
            f"{100 * max(b.get('regime.airborne_share_max', [float('nan')])):.1f}",
            f"{lin_div.get(key, 0)} / {uni_div.get(key, 0)}",
        ]
        print(f"| {key[0]} | {key[1]} | {key[2]:g} | " + " | ".join(cols) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
