#!/usr/bin/env bash
# The merge of a split render, once every shard has succeeded:
#   sbatch --dependency=afterok:ARRAY_JOB docker/slurm/merge.sbatch N OUTPUT [merge flags...]
# Joins OUTPUT.shard-0-of-N ... into OUTPUT, a row of tiles at a time (its
# memory is one row of tiles, whatever the image's size). docs/DEPLOY.md
#SBATCH --job-name=boxwood-merge
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --dependency=afterok:JOB merge.sbatch N OUTPUT [merge flags...]" >&2
  exit 2
fi
shards=$1 output=$2
shift 2
exec "${BOXWOOD:-boxwood}" merge "$output" --shards "$shards" "$@"
