#!/bin/bash
# A ridesweep sweep as a Slurm job array: one shard per array task, then one merge.
#
# On the login node:
#   docs/slurm_array.sh CONFIG OUT N [BACKEND]
# e.g.
#   docs/slurm_array.sh configs/study_paper.toml results/study_paper 8 gpu
#
# This submits itself as an array of N tasks (task K runs shard K/N into OUT.shards/K)
# and a merge job that runs once every task has succeeded (afterok) and writes OUT.
# Environment: RIDESWEEP (the binary, default `ridesweep` on PATH), RIDESWEEP_CPUS (CPUs
# per task, default 4), RIDESWEEP_GRES (default gpu:1 with BACKEND gpu, none otherwise).
# Run on a real scheduler by scripts/slurm-local.sh; see docs/slurm.md (also for what to
# do after a task failed or was cancelled: requeue it, then re-arm the merge).
#SBATCH --job-name=ridesweep
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

CONFIG=${1:?config file}
OUT=${2:?output folder}
N=${3:?number of shards}
BACKEND=${4:-auto}
RIDESWEEP=${RIDESWEEP:-ridesweep}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  # Submit mode: the array, then the merge depending on all of it. CPUs and GPUs are
  # asked for here, not in #SBATCH lines: a GPU request on a partition without GPUs is
  # refused at submission, and a CPU backend wants more cores instead.
  default_gres=none
  [ "$BACKEND" = gpu ] && default_gres=gpu:1
  res=(--cpus-per-task="${RIDESWEEP_CPUS:-4}")
  gres=${RIDESWEEP_GRES:-$default_gres}
  [ "$gres" != none ] && res+=(--gres="$gres")
  jid=$(sbatch --parsable "${res[@]}" --array=1-"$N" "$0" "$CONFIG" "$OUT" "$N" "$BACKEND")
  jid=${jid%%;*}
  shards=$(for k in $(seq 1 "$N"); do printf '%q ' "$OUT.shards/$k"; done)
  mid=$(sbatch --parsable --dependency=afterok:"$jid" --job-name=ridesweep-merge \
    --output=ridesweep-merge-%j.out \
    --wrap="$(printf '%q' "$RIDESWEEP") merge $shards --out $(printf '%q' "$OUT")")
  mid=${mid%%;*}
  echo "submitted array job $jid ($N shards) and merge job $mid into $OUT"
  deps=$(for k in $(seq 1 "$N"); do printf ':%s_%s' "$jid" "$k"; done)
  echo "if a task fails or is cancelled: scontrol requeue ${jid}_K; scontrol update JobId=$mid Dependency=afterok$deps"
  exit 0
fi

# Task mode: shard K of N. --resume lets a requeued or restarted task continue its own
# shard (finished batches are kept; the result is the same as an uninterrupted run).
K=$SLURM_ARRAY_TASK_ID
echo "task $K/$N on $(hostname) (restart ${SLURM_RESTART_COUNT:-0}), $(date -u +%FT%TZ)"
mkdir -p "$OUT.shards"
"$RIDESWEEP" run "$CONFIG" --backend "$BACKEND" --shard "$K/$N" \
  --out "$OUT.shards/$K" --resume --quiet
