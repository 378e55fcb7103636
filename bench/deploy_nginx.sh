#!/usr/bin/env bash
# Replicas behind nginx on loopback (docs/DEPLOY.md, "Measured on this
# machine"): requests/s of cached tiles through nginx, uncached tiles with 1,
# 2 and 3 replicas on the same cores, and the share of tiles that stay on
# their replica when one goes away. The configuration is the repository's
# (docker/nginx-conf.sh). Not part of ctest.
#   bench/deploy_nginx.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
SECS=${2:-15}
BIN=$BUILD/bin/boxwood
NGINX=/usr/sbin/nginx
for p in wrk curl jq; do command -v $p >/dev/null || { echo "$p is missing: run tools/setup.sh" >&2; exit 1; }; done
[ -x "$NGINX" ] || { echo "nginx is missing: run tools/setup.sh" >&2; exit 1; }
[ -x "$BIN" ] || { echo "$BIN is missing: build first" >&2; exit 1; }
work=$(mktemp -d)
chmod 755 "$work"
servers=() nginx_pid=""
stop_all() {
  [ -n "$nginx_pid" ] && { kill "$nginx_pid" 2>/dev/null; wait "$nginx_pid" 2>/dev/null || true; }
  for p in "${servers[@]}"; do kill "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
  servers=() ports=() nginx_pid=""
}
trap 'stop_all; rm -rf "$work"' EXIT

"$BIN" build builtin:city -o "$work/city.db" >/dev/null
TOKEN=bench-token-0123456789abcdef
echo "$TOKEN" >"$work/token"

# start_replicas N [serve flags...]: N replicas of the store; sets ports.
start_replicas() {
  local n=$1 k
  shift
  ports=()
  for ((k = 0; k < n; k++)); do
    local extra=()
    [ "$k" -eq 0 ] && extra=(--token-file "$work/token")
    "$BIN" serve "city=$work/city.db" --port 0 --replica "r$k" "${extra[@]}" "$@" >"$work/r$k.out" 2>&1 &
    servers+=($!)
    for _ in $(seq 300); do grep -q listening "$work/r$k.out" 2>/dev/null && break; sleep 0.1; done
    ports+=("$(grep -o '127.0.0.1:[0-9]*' "$work/r$k.out" | head -1)")
  done
}
# start_nginx: in front of the replicas of `ports`; sets FRONT.
start_nginx() {
  rm -rf "$work/nginx"
  mkdir -p "$work/nginx"
  chmod 755 "$work/nginx"
  local port=$((30000 + RANDOM % 20000))
  bash docker/nginx-conf.sh --listen "127.0.0.1:$port" --workers 1 "${ports[@]}" >"$work/nginx/nginx.conf"
  "$NGINX" -p "$work/nginx" -c "$work/nginx/nginx.conf" -e "$work/nginx/error.log" -g 'daemon off;' &
  nginx_pid=$!
  FRONT=http://127.0.0.1:$port
  for _ in $(seq 100); do curl -s -o /dev/null "$FRONT/healthz" && return; sleep 0.1; done
  echo "nginx did not start" >&2
  cat "$work/nginx/error.log" >&2
  exit 1
}
row() {  # row NAME FILE [NOTE]: requests/s, p50, p99 and errors of a wrk run
  local rps p50 p99 non2xx
  rps=$(awk '/Requests\/sec/ {print $2}' "$2")
  p50=$(awk '$1 == "50%" {print $2}' "$2")
  p99=$(awk '$1 == "99%" {print $2}' "$2")
  non2xx=$(awk '/Non-2xx/ {print $5}' "$2")
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$1" "$rps" "$p50" "$p99" "${non2xx:-0}" \
    "$(cut -d' ' -f1-3 /proc/loadavg)" "${3:-}"
}
renders() {  # the renders all replicas have made
  local sum=0 p n
  for p in "${ports[@]}"; do
    n=$(curl -s "http://$p/metrics" | awk '$1 == "boxwood_render_seconds_count" {printf "%d", $2}')
    sum=$((sum + ${n:-0}))
  done
  echo $sum
}

echo "machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $($NGINX -v 2>&1); $(wrk -v 2>&1 | head -1 | cut -d' ' -f1-2)"
echo
echo "| case | requests/s | p50 | p99 | non-2xx | load (uptime) | note |"
echo "|---|---|---|---|---|---|---|"

# 1. Cached: one tile, stored by nginx after the first request; every later
# use is revalidated by its ETag (a 304 from its replica, no render).
start_replicas 3
start_nginx
TILE=/api/scenes/city/views/default/tiles/3/3/4.png
curl -s -o /dev/null "$FRONT$TILE"
before=$(renders)
wrk -t2 -c16 -d"${SECS}s" --latency "$FRONT$TILE" >"$work/cached.txt"
status=$(curl -s -o /dev/null -D - "$FRONT$TILE" | tr -d '\r' | awk -F': ' 'tolower($1) == "x-cache-status" {print $2}')
row "cached tile through nginx, 16 connections" "$work/cached.txt" "$status; renders during the run: $(($(renders) - before))"
home=$(curl -s -o /dev/null -D - "$FRONT$TILE" | tr -d '\r' | awk -F': ' 'tolower($1) == "x-boxwood-upstream" {print $2}')
wrk -t2 -c16 -d"${SECS}s" --latency "http://$home$TILE" >"$work/direct.txt"
row "the same tile from its replica's own tile cache" "$work/direct.txt" "no nginx"
stop_all

# 2. Uncached: every request a render (distinct tiles of zoom 6, 1024 of them;
# replicas' tile caches off), through nginx to 1, 2 and 3 replicas, all on the
# same two cores.
for n in 1 2 3; do
  start_replicas "$n" --tile-cache-mb 0
  start_nginx
  before=$(renders)
  BW_ZOOM=6 BW_LO=16 BW_HI=48 BW_THREADS=2 wrk -t2 -c4 -d"${SECS}s" --latency \
    -s bench/serve_tiles.lua "$FRONT" >"$work/uncached$n.txt"
  made=$(($(renders) - before))
  done_requests=$(awk '/requests in/ {print $1}' "$work/uncached$n.txt")
  row "uncached tiles (z=6), $n replica(s), 4 connections" "$work/uncached$n.txt" \
    "$done_requests requests, $made renders"
  stop_all
done

# 3. Where tiles go: 3000 tiles (sky at zoom 12: empty, so cheap) through
# nginx to 3 replicas, then again with replica 2 killed.
start_replicas 3
start_nginx
for x in $(seq 0 2999); do echo "url = \"$FRONT/api/scenes/city/views/default/tiles/12/$x/0.png\""; echo "output = /dev/null"; done >"$work/urls"
where() { curl -s -K "$work/urls" -w '%header{x-boxwood-upstream}\n' | sed 's/.*, //'; }
where >"$work/before"
kill "${servers[2]}"
wait "${servers[2]}" 2>/dev/null || true
where >"$work/after"
echo
echo "Tiles per replica with three (of 3000): $(sort "$work/before" | uniq -c | awk '{printf "%s %s; ", $2, $1}')"
paste "$work/before" "$work/after" | awk -v gone="${ports[2]}" '
  { total++; if ($1 == $2) stay++; if ($1 != gone) { live++; if ($1 == $2) live_stay++ } else moved[$2]++ }
  END {
    printf "Replica %s removed: %d of %d tiles (%.1f %%) stay on their replica; of the survivors'"'"' tiles %d of %d (%.1f %%); the removed one'"'"'s %d went to", gone, stay, total, 100 * stay / total, live_stay, live, 100 * live_stay / live, total - live
    for (m in moved) printf " %s: %d", m, moved[m]
    printf ".\n"
  }'
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
