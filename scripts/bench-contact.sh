#!/usr/bin/env bash
# Issue 28's benchmark: throughput of both paths with unilateral tyres and bump stops against
# the linear model, in one series of alternating runs (medians), and the linear model against
# the binary before the contact laws (what the regime columns and the plausibility bounds
# cost a run that uses neither law).
# Usage: scripts/bench-contact.sh OLD_BINARY NEW_BINARY OUT.md [ROUNDS]
#   OLD_BINARY: a release build of the commit before the contact laws (e.g. cd311ef)
#   NEW_BINARY: a release build of this commit (target/release/ridesweep)
set -euo pipefail
cd "$(dirname "$0")/.."
old=$1 new=$2 out=$3 rounds=${4:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/contact.toml" <<EOF
base = "$PWD/configs/paper.toml"
[model]
tyre_contact = "unilateral"
[model.bump_stops]
EOF
bench() { "$1" bench "$2" --instances 256 --scan none --json > "$3"; }
for r in $(seq 1 "$rounds"); do
  bench "$old" configs/paper.toml "$work/old-linear-$r.json"
  bench "$new" configs/paper.toml "$work/new-linear-$r.json"
  bench "$new" "$work/contact.toml" "$work/new-contact-$r.json"
done
python3 - "$work" "$rounds" "$out" "$(git rev-parse --short HEAD)" <<'PY'
import json, statistics, sys
work, rounds, out, commit = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
def series(name, key):
    return [json.load(open(f"{work}/{name}-{r}.json"))[key] for r in range(1, rounds + 1)]
first = json.load(open(f"{work}/new-linear-1.json"))
rows = []
for key, label in [("cpu_instance_steps_per_s", "CPU path (f64 lanes)"), ("gpu_instance_steps_per_s", "shader path (llvmpipe)")]:
    ol, nl, nc = (series(n, key) for n in ("old-linear", "new-linear", "new-contact"))
    m = [statistics.median(v) for v in (ol, nl, nc)]
    fmt = lambda v: ", ".join(f"{x:.3e}" for x in v)
    rows.append(f"| {label} | {m[0]:.3e} ({fmt(ol)}) | {m[1]:.3e} ({fmt(nl)}) | {m[2]:.3e} ({fmt(nc)}) | {m[1] / m[0]:.3f} | {m[2] / m[1]:.3f} |")
with open(out, "w") as f:
    f.write(f"# Contact laws: throughput (issue 28), commit {commit}\n\n")
    f.write(f"`scripts/bench-contact.sh OLD NEW {out} {rounds}`: `bench configs/paper.toml --instances 256 --scan none`, "
            f"and the same config with `tyre_contact = \"unilateral\"` and default `[model.bump_stops]`; the three "
            f"binaries/configs alternated, {rounds} rounds, medians (each run in parentheses). Machine: {first['cpu']} "
            f"({first['cpu_threads']} threads, {first['cpu_lanes']} f64 lanes), adapter {first['adapter']}.\n\n")
    f.write("| path | old binary, linear (instance-steps/s) | new, linear | new, unilateral + stops | new/old linear | contact/linear |\n|---|---|---|---|---|---|\n")
    f.write("\n".join(rows) + "\n")
print(open(out).read())
PY
