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
# See docs/slurm.md.
#SBATCH --job-name=ridesweep
#SBATCH --time=02:00:00
#SBATCH --cpus-per-task=4
#SBATCH --gres=gpu:1
#SBATCH --requeue
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

CONFIG=${1:?config file}
OUT=${2:?output folder}
N=${3:?number of shards}
BACKEND=${4:-auto}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  # Submit mode: the array, then the merge depending on all of it.
  jid=$(sbatch --parsable --array=1-"$N" "$0" "$CONFIG" "$OUT" "$N" "$BACKEND")
  shards=$(for k in $(seq 1 "$N"); do printf '%q ' "$OUT.shards/$k"; done)
  sbatch --dependency=afterok:"$jid" --job-name=ridesweep-merge --gres=none \
    --output=ridesweep-merge-%j.out \
    --wrap="ridesweep merge $shards --out $(printf '%q' "$OUT")"
  echo "submitted array $jid ($N shards) and its merge into $OUT"
  exit 0
fi

# Task mode: shard K of N. --resume lets a requeued or restarted task continue its own
# shard (finished batches are kept; the result is the same as an uninterrupted run).
K=$SLURM_ARRAY_TASK_ID
mkdir -p "$OUT.shards"
ridesweep run "$CONFIG" --backend "$BACKEND" --shard "$K/$N" \
  --out "$OUT.shards/$K" --resume
