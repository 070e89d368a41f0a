#!/usr/bin/env bash
# Issue 20's A/B timing of the f64 lane path: `examples/lanes_timing` binaries of two or more
# builds, run alternately (PROCS processes each, 3 batch rounds per process), then per binary
# the minimum and the median over all rounds of the wall, integration and ISO-stage seconds
# and of their sum, and the metrics hashes seen (one hash per binary: the bits did not change).
# The integration/ISO split moves with where the clock reads fall, so compare the sum and
# the wall as well as the integration.
#
#   scripts/compare-lanes-timing.sh THREADS INSTANCES PROCS BINARY...
#   e.g. scripts/compare-lanes-timing.sh 1 256 3 /tmp/lt-main target/release/examples/lanes_timing
#
# Build each binary with `cargo build --release --example lanes_timing` and copy it away
# (target/release/examples/lanes_timing is overwritten by the next build). Run from the
# repository root (the example reads configs/paper.toml).
set -euo pipefail
threads=${1:?threads}; n=${2:?instances}; procs=${3:?processes per binary}; shift 3
[ $# -ge 1 ] || { echo "name at least one lanes_timing binary" >&2; exit 2; }
out=$(mktemp)
for _ in $(seq "$procs"); do
  for b in "$@"; do
    RAYON_NUM_THREADS=$threads "$b" "$n" 3 2>&1 | grep '^wall' | sed "s|^|$b |" >> "$out"
  done
done
python3 - "$out" "$@" <<'PY'
import re, statistics as st, sys
rows = {}
for line in open(sys.argv[1]):
    b = line.split()[0]
    w, i, s, _ = (float(x) for x in re.findall(r'(?:wall|integrate|ISO|roads) ([0-9.]+) s', line))
    rows.setdefault(b, []).append((w, i, s, i + s, re.search(r'hash (\w+)', line).group(1)))
for b in sys.argv[2:]:
    r = rows.get(b, [])
    if not r:
        print(f"{b}: no rounds (did it run?)"); continue
    f = lambda k: f"min {min(x[k] for x in r):.3f} s, median {st.median(x[k] for x in r):.3f} s"
    print(f"{b} ({len(r)} rounds): wall {f(0)} | integration {f(1)} | ISO {f(2)} | "
          f"integration + ISO {f(3)} | hash {', '.join(sorted({x[4] for x in r}))}")
PY
rm -f "$out"
