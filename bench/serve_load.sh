#!/usr/bin/env bash
# Load benchmark of `boxwood serve` on loopback with wrk (docs/BENCHMARKS.md,
# "Tile service"): cached tiles, uncached tiles of the city, and 4x
# the render concurrency limit (renders + queue). Not part of ctest.
# Usage: bench/serve_load.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SECS=${2:-15}
BIN=$BUILD/bin/boxwood
command -v wrk >/dev/null || { echo "wrk is missing: run tools/setup.sh" >&2; exit 1; }
[ -x "$BIN" ] || { echo "$BIN is missing: build first" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'kill $SERVER 2>/dev/null || true; rm -rf "$OUT"' EXIT

start() {  # start ARGS...: a server on a free port; sets SERVER and URL
  "$BIN" serve builtin:city --port 0 "$@" >"$OUT/serve.out" 2>&1 &
  SERVER=$!
  for _ in $(seq 100); do
    grep -q listening "$OUT/serve.out" 2>/dev/null && break
    sleep 0.1
  done
  URL=$(grep -o 'http://[0-9.:]*' "$OUT/serve.out")
}
stop() { kill "$SERVER"; wait "$SERVER" || true; }
rss() { awk '/VmRSS/ {print $2}' "/proc/$SERVER/status"; }
report() {  # report NAME FILE: requests/s, p50, p99, non-2xx and socket errors
  local name=$1 f=$2
  local rps p50 p99 non2xx errors
  rps=$(awk '/Requests\/sec/ {print $2}' "$f")
  p50=$(awk '$1 == "50%" {print $2}' "$f")
  p99=$(awk '$1 == "99%" {print $2}' "$f")
  non2xx=$(awk '/Non-2xx/ {print $5}' "$f")
  errors=$(awk '/Socket errors/ {print $3 $4 $5 $6 $7 $8 $9 $10}' "$f")
  printf '| %s | %s | %s | %s | %s | %s |\n' "$name" "$rps" "$p50" "$p99" "${non2xx:-0}" "${errors:-none}"
}
metric() { curl -s "$URL/metrics" | awk -v m="$1" 'index($0, m) == 1 {print $NF}' | head -1; }

echo "machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "wrk: $(wrk -v 2>&1 | head -1)"
echo "load average at start: $(cut -d" " -f1-3 /proc/loadavg) (the machine is shared)"
echo
echo "| case | requests/s | p50 | p99 | non-2xx | socket errors |"
echo "|---|---|---|---|---|---|"

# 1. Cached: one tile, served from the tile cache after the first request.
start
TILE=/api/scenes/city/views/default/tiles/3/3/4.png
curl -s -o /dev/null "$URL$TILE"
wrk -t2 -c16 -d"${SECS}s" --latency "$URL$TILE" >"$OUT/cached.txt"
report "cached tile, 16 connections" "$OUT/cached.txt"
stop

# 2. Uncached: every request renders (tile cache off, distinct tiles of zoom 5).
start --tile-cache-mb 0
BW_ZOOM=5 wrk -t2 -c4 -d"${SECS}s" --latency -s bench/serve_tiles.lua "$URL" >"$OUT/uncached.txt"
report "uncached tiles (z=5), 4 connections" "$OUT/uncached.txt"
stop

# 3. Overload: 4x the limit of renders + queue (2 + 24 = 26), cache off. The
# client timeout is the render deadline (30 s): a queued render may wait that long.
# Both wrk runs connect from 127.0.0.1: the per-client bound is raised above
# their 208 connections, so that the render queue is what refuses work.
start --tile-cache-mb 0 --max-client-connections 256
RSS0=$(rss)
BW_ZOOM=5 wrk -t2 -c104 -d"${SECS}s" --timeout 30s --latency -s bench/serve_tiles.lua "$URL" >"$OUT/over1.txt" &
WRK=$!
PEAK=0
while kill -0 $WRK 2>/dev/null; do r=$(rss); [ "$r" -gt "$PEAK" ] && PEAK=$r; sleep 0.5; done
RSS1=$(rss)
BW_ZOOM=5 wrk -t2 -c104 -d"${SECS}s" --timeout 30s --latency -s bench/serve_tiles.lua "$URL" >"$OUT/over2.txt"
RSS2=$(rss)
report "4x limit (104 connections), run 1" "$OUT/over1.txt"
report "4x limit (104 connections), run 2" "$OUT/over2.txt"
echo
echo "server RSS: ${RSS0} kB at start, peak ${PEAK} kB during run 1, ${RSS1} kB after run 1, ${RSS2} kB after run 2"
echo "503 answered: $(metric 'boxwood_http_requests_total{route="tile",status="503"}'); 200 answered: $(metric 'boxwood_http_requests_total{route="tile",status="200"}'); refused (queue full): $(metric 'boxwood_renders_refused_total{reason="queue_full"}'); 5xx other than 503: $(curl -s "$URL/metrics" | grep -c 'status="50[0-24-9]"' || true)"
stop
