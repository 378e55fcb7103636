#!/usr/bin/env bash
# A large render split over Slurm (docs/DEPLOY.md, "Measured on this
# machine"): builtin:city?size=4 at 16384x16384 as 1, 4 and 16 shards plus
# the merge, on a single-node cluster of this machine's cores
# (docker/slurm/local-cluster.sh), submitted by docker/slurm/submit.sh. For
# each split: the wall time from submission to the merged image, the shards'
# and the merge's own times and peak memory (GNU time around each process),
# and whether the merged image is the same file as the first split's. Not
# part of ctest.
#   bench/deploy_slurm.sh [BUILD_DIR] [WxH] [SHARD COUNT...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SIZE=${2:-16384x16384}
shift $(($# < 2 ? $# : 2))
COUNTS=("${@:-1}")
[ $# -gt 0 ] || COUNTS=(1 4 16)
SOURCE='builtin:city?size=4'
BIN=$(cd "$BUILD/bin" && pwd)/boxwood
[ -x "$BIN" ] || { echo "$BIN is missing: build first" >&2; exit 1; }
work=$(mktemp -d)
trap 'bash docker/slurm/local-cluster.sh stop "$work/cluster" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
cores=$(nproc)
eval "$(bash docker/slurm/local-cluster.sh start "$work/cluster" "$cores")"

# Each boxwood process of the jobs, timed: "command|seconds|peak KB".
cat >"$work/timed-boxwood" <<WRAP
#!/usr/bin/env bash
exec /usr/bin/time -a -o "$work/times" -f '%C|%e|%M' "$BIN" "\$@"
WRAP
chmod +x "$work/timed-boxwood"
export BOXWOOD=$work/timed-boxwood

echo "machine: $cores cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(sinfo --version)"
echo "render: $SOURCE --size $SIZE -o city.exr; a single shard gets all $cores cores (--threads $cores), more shards one core each ($cores at a time)"
echo
echo "| shards | submit to merged image | shards' time: sum, longest | merge | peak memory: shard, merge | image | same file | load at start (uptime) |"
echo "|---|---|---|---|---|---|---|---|"
first=""
for n in "${COUNTS[@]}"; do
  out=$work/out-$n
  mkdir -p "$out"
  : >"$work/times"
  cpus=1
  [ "$n" -eq 1 ] && cpus=$cores
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  t0=$(date +%s.%N)
  bash docker/slurm/submit.sh --cpus "$cpus" --logs "$out" "$n" "$SOURCE" "$out/city.exr" --size "$SIZE" >/dev/null
  while squeue -h | grep -q .; do sleep 1; done
  t1=$(date +%s.%N)
  [ -f "$out/city.exr" ] || { echo "no image for $n shards:"; cat "$out"/*.log; exit 1; }
  same=first
  if [ -z "$first" ]; then first=$out/city.exr; else cmp -s "$first" "$out/city.exr" && same=yes || same=NO; fi
  awk -F'|' -v n="$n" -v wall="$(echo "$t1 - $t0" | bc)" -v size="$(du -m "$out/city.exr" | cut -f1)" \
      -v same="$same" -v load="$load" '
    $1 ~ / render / { sum += $2; if ($2 > longest) longest = $2; if ($3 > rss) rss = $3 }
    $1 ~ / merge / { merge = $2; mrss = $3 }
    END { printf "| %d | %.0f s | %.0f s, %.0f s | %.0f s | %.0f MB, %.0f MB | %d MB | %s | %s |\n",
                 n, wall, sum, longest, merge, rss / 1024, mrss / 1024, size, same, load }' "$work/times"
  [ "$out/city.exr" = "$first" ] || rm -rf "$out"
  rm -f "$first".shard-*
done
