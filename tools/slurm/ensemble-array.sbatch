#!/bin/bash
# One shard of a sailstab ensemble per array task (docs/slurm.md).
#
#   sbatch --array=1-N tools/slurm/ensemble-array.sbatch
#
# Environment (set with `sbatch --export=ALL,NAME=VALUE,...` or before
# `sbatch`, which passes the environment on by default):
#   SAILSTAB        the sailstab binary [default: sailstab on PATH]
#   ENSEMBLE_ARGS   the ensemble's options, the same for every task
#                   [default: none: the paper's Sec. VI ensemble]
#   OUT             the directory for the shard files [default: ./shards]
#
# Task I of N writes $OUT/shard-I.jsonl, for `sailstab merge $OUT/shard-*.jsonl`,
# and keeps its finished trajectories in $OUT/journal-I.jsonl, so a task that
# is requeued or resubmitted continues where it stopped.
#SBATCH --job-name=sailstab-ensemble
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=shard-%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-N}"
SAILSTAB=${SAILSTAB:-sailstab}
OUT=${OUT:-shards}
I=$SLURM_ARRAY_TASK_ID
N=$SLURM_ARRAY_TASK_COUNT
mkdir -p "$OUT"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086 # ENSEMBLE_ARGS is a list of options
exec "$SAILSTAB" ensemble ${ENSEMBLE_ARGS:-} \
    --shard "$I/$N" \
    --trajectories "$OUT/journal-$I.jsonl" --resume \
    --output "$OUT/shard-$I.jsonl"
