#!/usr/bin/env bash
# A real Slurm run of docs/slurm_array.sh on this machine: brings up a single-node Slurm
# cluster (Debian's slurm-wlm and munge; slurmctld and slurmd on localhost, no systemd),
# submits a small study as 3 array tasks plus the merge job, and checks that the merged
# instances.csv and summary.csv are byte for byte those of an unsharded run. Then the
# failure path: one array task is cancelled mid-run, requeued, the merge re-armed, and the
# result checked again.
#
#   scripts/slurm-local.sh [WORKDIR]        # as root; WORKDIR default /tmp/ridesweep-slurm
#
# Needs root (packages, daemons) and the release binary (cargo build --release --locked).
# RIDESWEEP_BIN overrides the binary. The transcript goes to stdout; results/cluster/
# holds a recorded one. It writes /etc/slurm/slurm.conf only where none exists or where
# this script wrote it, and WORKDIR only if it is new or was made by this script.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BIN=${RIDESWEEP_BIN:-$ROOT/target/release/ridesweep}
WORK=${1:-/tmp/ridesweep-slurm}
N=3
T0=$(date +%s)

say() { printf '\n[%4ds] %s\n' "$(( $(date +%s) - T0 ))" "$*"; }
run() { printf '$ %s\n' "$*"; "$@"; }
die() { echo "slurm-local: $*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || die "run as root (it installs packages and starts daemons)"
[ -x "$BIN" ] || die "$BIN missing: cargo build --release --locked"

# --- 1. packages -------------------------------------------------------------------
say "1. packages: slurm-wlm, munge"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  run apt-get update -qq
  run apt-get install -y -qq slurm-wlm munge >/dev/null
fi
slurmctld -V

# --- 2. munge (authentication between the daemons and the commands) ----------------
say "2. munge"
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
[ -s /etc/munge/munge.key ] || { mungekey --create; chown munge:munge /etc/munge/munge.key; }
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged
  sleep 1
fi
munge -n | unmunge | grep STATUS

# --- 3. slurm.conf: one node, this machine, every core --------------------------------
say "3. slurm.conf (one node: $(hostname -s), $(nproc) CPUs)"
CONF=/etc/slurm/slurm.conf
MARK="# written by ridesweep scripts/slurm-local.sh"
if [ -e "$CONF" ] && ! head -1 "$CONF" | grep -qF "$MARK"; then
  die "$CONF exists and was not written by this script; not touched"
fi
HOST=$(hostname -s)
MEM=$(( $(free -m | awk '/^Mem:/{print $2}') * 8 / 10 ))
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat >"$CONF" <<CONF
$MARK
ClusterName=local
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
# No cgroups in a container: plain process tracking, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
# Finished jobs stay visible to scontrol for an hour (no accounting database here).
MinJobAge=3600
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$MEM State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

# --- 4. the daemons --------------------------------------------------------------------
say "4. slurmctld and slurmd"
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
for _ in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 1
done
run sinfo

# --- what the earlier #SBATCH lines of docs/slurm_array.sh asked of every task --------
say "4b. the earlier fixed requests, --gres=gpu:1 and --cpus-per-task=4, on this node"
run sbatch --gres=gpu:1 --wrap=true || echo "(refused at submission)"
j=$(sbatch --parsable --cpus-per-task=$(( $(nproc) + 2 )) --wrap=true)
sleep 3
echo "--cpus-per-task=$(( $(nproc) + 2 )): job $j $(squeue -h -j "$j" -o '%T, reason %r') (it would wait for ever)"
scancel "$j"

# --- helpers -------------------------------------------------------------------------
state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }
wait_done() { # job id: waits until it has finished; prints its final state
  local s
  while :; do
    s=$(state "$1")
    case "$s" in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;; esac
    sleep 2
  done
  echo "$s"
}
submit() { # OUT: submits the array and the merge; sets ARRAY and MERGE
  local out
  out=$(RIDESWEEP="$BIN" RIDESWEEP_CPUS=1 "$ROOT/docs/slurm_array.sh" "$WORK/study.toml" "$1" "$N" cpu)
  echo "$out"
  ARRAY=$(sed -n 's/.*array job \([0-9]*\).*/\1/p' <<<"$out")
  MERGE=$(sed -n 's/.*merge job \([0-9]*\).*/\1/p' <<<"$out")
  [ -n "$ARRAY" ] && [ -n "$MERGE" ] || die "could not read the job ids"
}
compare() { # DIR: its instances.csv and summary.csv against the unsharded run's
  local f ok=0
  for f in instances.csv summary.csv; do
    if run cmp "$WORK/single/$f" "$1/$f"; then
      echo "identical: $f ($(wc -l <"$1/$f") lines, sha256 $(sha256sum <"$1/$f" | cut -c1-16))"
    else
      ok=1
    fi
  done
  return $ok
}

# --- 5. the study and its unsharded run ------------------------------------------------
say "5. a small study (the paper's model; 2 classes × 2 speeds × passive/SMC) and its unsharded run"
if [ -e "$WORK" ] && [ ! -e "$WORK/.slurm-local" ]; then
  die "$WORK exists and was not made by this script; not touched"
fi
rm -rf "$WORK"
mkdir -p "$WORK"
touch "$WORK/.slurm-local"
cat >"$WORK/study.toml" <<TOML
base = "$ROOT/configs/paper.toml"

[sweep]
instances = 48                 # 4 grid cells × 12 roads, × 2 scenarios = 96 instances
seed = 2026
sampling = "grid"
batch = 4                      # small batches: a cancelled task leaves finished parts

[sweep.params]
c = { classes = ["B", "C"] }
speed = { dist = "uniform", lo = 15.0, hi = 25.0, levels = 2 }

[[sweep.scenario]]
name = "passive"
controller = "passive"

[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"
tau = 0.05
TOML
cd "$WORK"
t=$(date +%s)
run "$BIN" run study.toml --backend cpu --out single --quiet
echo "unsharded run: $(( $(date +%s) - t )) s"

# --- 6. the array and its merge ---------------------------------------------------------
say "6. docs/slurm_array.sh: $N array tasks and the merge"
t=$(date +%s)
submit "$WORK/array"
run squeue
for k in $(seq 1 "$N"); do echo "task ${ARRAY}_$k: $(wait_done "${ARRAY}_$k")"; done
echo "merge $MERGE: $(wait_done "$MERGE")"
echo "array + merge: $(( $(date +%s) - t )) s"
for f in "$WORK"/ridesweep-"$ARRAY"_*.out "$WORK"/ridesweep-merge-"$MERGE".out; do
  echo "log $(basename "$f"):"
  sed 's/^/  /' "$f"
done
run ls "$WORK/array" "$WORK/array.shards"
compare "$WORK/array"

# --- 7. the failure path: cancel a task mid-run, requeue it -----------------------------
say "7. failure path: cancel task 2 mid-run, requeue it, re-arm the merge"
t=$(date +%s)
submit "$WORK/requeue"
parts="$WORK/requeue.shards/2/parts"
while [ "$(ls "$parts" 2>/dev/null | grep -c '^part-.*\.csv$')" -lt 2 ]; do
  [ "$(state "${ARRAY}_2")" = COMPLETED ] && die "task 2 finished before it could be cancelled"
  sleep 0.5
done
run scancel "${ARRAY}_2"
echo "task ${ARRAY}_2: $(wait_done "${ARRAY}_2")"
echo "parts kept by the cancelled task: $(ls "$parts" | grep -c '^part-.*\.csv$')"
# The scheduler marks the merge's afterok as failed once it sees the cancelled task.
for _ in $(seq 1 60); do
  scontrol show job "$MERGE" | grep -q 'Reason=DependencyNeverSatisfied' && break
  sleep 1
done
scontrol show job "$MERGE" | grep -o 'Reason=[^ ]*\|Dependency=.*'
run scontrol requeue "${ARRAY}_2"
# A requeued job waits 2 min (its begin time) before it may start again; no need here.
run scontrol update JobId="${ARRAY}_2" StartTime=now
echo "after the requeue, the merge still waits for ever:"
scontrol show job "$MERGE" | grep -o 'Reason=[^ ]*\|Dependency=.*'
# The merge was marked "never satisfied" when the task was cancelled, and requeueing does
# not undo that: re-arm it with the tasks one by one.
deps=$(for k in $(seq 1 "$N"); do printf ':%s_%s' "$ARRAY" "$k"; done)
run scontrol update JobId="$MERGE" Dependency="afterok$deps"
scontrol show job "$MERGE" | grep -o 'Reason=[^ ]*\|Dependency=.*'
for k in $(seq 1 "$N"); do echo "task ${ARRAY}_$k: $(wait_done "${ARRAY}_$k")"; done
echo "merge $MERGE: $(wait_done "$MERGE")"
scontrol show job "${ARRAY}_2" | grep -o 'Restarts=[0-9]*'
echo "requeued task's log:"
sed 's/^/  /' "$WORK"/ridesweep-"${ARRAY}"_2.out
echo "cancel + requeue + merge: $(( $(date +%s) - t )) s"
compare "$WORK/requeue"

say "all checks passed; total $(( $(date +%s) - T0 )) s"
