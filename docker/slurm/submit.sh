#!/usr/bin/env bash
# Submits a split render to Slurm: N shards as a job array, then the merge,
# which runs once all of them have succeeded (afterok; if one fails the merge
# is cancelled, and running this again renders only what is not done).
#   docker/slurm/submit.sh [--cpus C] [--logs DIR] [--sbatch OPTION]... \
#                          N SOURCE OUTPUT [render flags...]
# C cores a shard (default 1); Slurm's logs in DIR (default: the current
# folder); each --sbatch OPTION is passed to both submissions (a partition,
# an account, a time limit). SOURCE and OUTPUT must be paths every node sees.
# Prints the array's job id and the merge's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cpus=1 logs=. opts=()
while [ $# -gt 0 ]; do
  case $1 in
    --cpus) cpus=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    --sbatch) opts+=("$2"); shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 3 ] || ! [[ $1 =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: submit.sh [--cpus C] [--logs DIR] [--sbatch OPTION]... N SOURCE OUTPUT [render flags...]" >&2
  exit 2
fi
shards=$1 source=$2 output=$3
shift 3
array=$(sbatch --parsable --array=0-$((shards - 1)) --cpus-per-task="$cpus" \
  --output="$logs/%x-%A_%a.log" "${opts[@]}" \
  "$here/render-shard.sbatch" "$shards" "$source" "$output" "$@")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --output="$logs/%x-%j.log" "${opts[@]}" "$here/merge.sbatch" "$shards" "$output")
echo "${array} ${merge%%;*}"
