#!/usr/bin/env bash
# One shard of a split render, as one task of a Slurm job array:
#   sbatch --array=0-$((N-1)) docker/slurm/render-shard.sbatch N SOURCE OUTPUT [render flags...]
# Task I renders shard I of N (the 32x32 tiles t with t % N == I) into
# OUTPUT.shard-I-of-N, beside OUTPUT, on storage the merge's node sees too. A
# shard already complete for the same render is not rendered again, so the
# same array submitted again renders only the shards that are missing or were
# cut short. BOXWOOD names the binary (default: boxwood on PATH). docs/DEPLOY.md
#SBATCH --job-name=boxwood-shard
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: sbatch --array=0-\$((N-1)) render-shard.sbatch N SOURCE OUTPUT [render flags...]" >&2
  exit 2
fi
shards=$1 source=$2 output=$3
shift 3
: "${SLURM_ARRAY_TASK_ID:?submit this as a job array: sbatch --array=0-$((shards - 1)) ...}"
# As many threads as the task was given cores (one unless --cpus-per-task).
exec "${BOXWOOD:-boxwood}" render "$source" -o "$output" --tiles "$SLURM_ARRAY_TASK_ID/$shards" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
