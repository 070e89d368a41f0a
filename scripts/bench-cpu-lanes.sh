#!/usr/bin/env bash
# Old vs new f64 CPU path (issue 20), binaries alternating so that a change of machine load
# hits both alike: `bench configs/paper.toml --instances 1024 --scan none --json` and the
# wall time of `validate configs/paper.toml --instances 32`, ROUNDS rounds each, then a
# Markdown record with the medians under results/bench/.
#
#   scripts/bench-cpu-lanes.sh OLD_BINARY NEW_BINARY [OUT.md] [ROUNDS]
#
# OLD_BINARY: a release build of the main this branch started from; NEW_BINARY: this
# branch's `target/release/ridesweep`. Run on a quiet machine (check `uptime` first); the
# record keeps the load averages seen before and after. Needs python3 for the medians.
set -euo pipefail
old=${1:?old binary}; new=${2:?new binary}
out=${3:-results/bench/cpu-lanes-$(date -u +%Y%m%d-%H%M).md}
rounds=${4:-3}
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
work=$(mktemp -d)
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
for r in $(seq 1 "$rounds"); do
  for which in old new; do
    bin=$old; [ "$which" = new ] && bin=$new
    echo "round $r: $which bench" >&2
    "$bin" bench configs/paper.toml --instances 1024 --scan none --json > "$work/bench-$which-$r.json"
    echo "round $r: $which validate" >&2
    s=$(date +%s.%N)
    "$bin" validate configs/paper.toml --instances 32 > "$work/validate-$which-$r.txt" 2>&1 || true
    e=$(date +%s.%N)
    python3 -c "print($e - $s)" > "$work/validate-$which-$r.s"
  done
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
python3 - "$work" "$rounds" "$old" "$new" "$load_before" "$load_after" "$out" <<'PY'
import json, statistics as st, sys, os, subprocess
work, rounds, old, new, lb, la, out = sys.argv[1], int(sys.argv[2]), *sys.argv[3:]
def runs(which):
    b = [json.load(open(f"{work}/bench-{which}-{r}.json")) for r in range(1, rounds + 1)]
    v = [float(open(f"{work}/validate-{which}-{r}.s").read()) for r in range(1, rounds + 1)]
    return b, v
bo, vo = runs("old"); bn, vn = runs("new")
med = lambda xs: st.median(xs)
def g(b, k):
    xs = [x.get(k) for x in b if x.get(k) is not None]
    return med(xs) if xs else None
def f(v, fmt="{:.3e}"):
    return "n/a" if v is None else fmt.format(v)
cpu_o, cpu_n = g(bo, "cpu_instance_steps_per_s"), g(bn, "cpu_instance_steps_per_s")
gpu_n = g(bn, "gpu_instance_steps_per_s")
rows = [
    ("CPU path, instance-steps/s (median)", f(cpu_o), f(cpu_n), f(cpu_n / cpu_o, "{:.2}×") + " (target ≥ 4×)"),
    ("CPU path, all runs", ", ".join(f(x.get("cpu_instance_steps_per_s")) for x in bo), ", ".join(f(x.get("cpu_instance_steps_per_s")) for x in bn), ""),
    ("GPU path (llvmpipe), instance-steps/s", f(g(bo, "gpu_instance_steps_per_s")), f(gpu_n), ""),
    ("CPU/GPU, new, same run", "", f(cpu_n / gpu_n, "{:.2}") if gpu_n else "n/a", "`--backend auto` criterion"),
    ("CPU integrate / ISO / road, s", "", " / ".join(f(g(bn, k), "{:.3f}") for k in ("cpu_integrate_s", "cpu_iso_s", "cpu_road_s")), "clocked second run"),
    ("GPU integrate / ISO / road, s", "", " / ".join(f(g(bn, k), "{:.3f}") for k in ("gpu_integrate_s", "gpu_iso_s", "gpu_road_s")), "timestamps"),
    ("CPU f64 FMA peak (microkernel), flop/s", "", f(g(bn, "cpu_measured_peak_flops")), ""),
    ("CPU integration, fraction of the f64 peak", "", f(g(bn, "cpu_integrate_fraction_of_peak"), "{:.1%}"), "target ≥ 20 %"),
    ("CPU whole path, fraction of the f64 peak", "", f(g(bn, "cpu_fraction_of_peak"), "{:.1%}"), ""),
    ("GPU per-step kernels, fraction of the f32 peak", f(g(bo, "fraction_of_measured_peak"), "{:.1%}"), f(g(bn, "fraction_of_measured_peak"), "{:.1%}"), ""),
    ("validate --instances 32, wall s (median)", f(med(vo), "{:.2f}"), f(med(vn), "{:.2f}"), f(med(vo) / med(vn), "{:.2f}×") + " (target ≥ 2×)"),
    ("validate, all runs, s", ", ".join(f"{x:.2f}" for x in vo), ", ".join(f"{x:.2f}" for x in vn), ""),
]
ver = lambda b: subprocess.run([b, "--version"], capture_output=True, text=True).stdout.strip()
lines = [
    "# f64 CPU path in SIMD lanes (issue 20): old vs new, binaries alternating", "",
    f"- old: `{old}` ({ver(old)}); new: `{new}` ({ver(new)})",
    f"- CPU: {bn[0].get('cpu')}, {bn[0].get('cpu_threads')} threads, {bn[0].get('cpu_lanes')} f64 lanes; adapter: {bn[0].get('adapter')}",
    f"- load average before {lb}, after {la}; {rounds} rounds",
    "- commands: `bench configs/paper.toml --instances 1024 --scan none --json`, `validate configs/paper.toml --instances 32` (wall)", "",
    "| quantity | old | new | note |", "|---|---|---|---|",
] + [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
open(out, "w").write("\n".join(lines) + "\n")
json.dump({"old": bo, "new": bn, "validate_old_s": vo, "validate_new_s": vn}, open(out[:-3] + ".json", "w"), indent=1)
print("\n".join(lines))
PY
rm -rf "$work"
