#!/usr/bin/env bash
# The graphical working set, measured from access traces: one render of each
# scene records its working-set accesses (render --trace-accesses), and
# `boxwood bench working-set` computes from the traces LRU's misses at every
# budget, Belady's MIN and Denning's W(t, tau) — against the sweep of renders
# at five budgets and two orders that measured the same thing before.
#
#   bash bench/run_working_set.sh          # ~15 minutes on 2 cores (builds a 160 MB store)
#
# Rewrites the '## The graphical working set' section of docs/BENCHMARKS.md
# and docs/img/ws_*.png. Stores are kept in $WORK between runs.
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-build/bin/boxwood}
WORK=${WORK:-/tmp/boxwood_store_bench}
SIZE=${SIZE:-1024x768}
THREADS=${THREADS:-2}
DOC=${DOC:-docs/BENCHMARKS.md}
HEADING='## The graphical working set'
PREFIX=ws
source bench/report_lib.sh
bench_setup run_working_set
command -v jq >/dev/null || { echo "run_working_set: jq is missing (bash tools/setup.sh)" >&2; exit 1; }
mkdir -p "$WORK"
log() { echo "run_working_set: $*" >&2; }

store() {  # SOURCE DEST
  if [ ! -s "$2" ]; then
    log "building $2 from $1"
    "$BOXWOOD" build "$1" -o "$2" >&2
  fi
}
CITY=${CITY:-3}  # the unique city of 4^CITY districts
store "builtin:city?unique=1&size=$CITY" "$WORK/unique$CITY.db"
store 'builtin:vdb?refined=1' "$WORK/vdb.db"

# Renders with --stats (and ARGS); prints time_s and the cache counters.
render() {  # ARGS...
  "$BOXWOOD" render "$@" -o "$work/out.png" --size "$SIZE" --threads "$THREADS" \
    --stats "$work/s.json" 2>/dev/null
  jq -r '[.time_s, .cache.hits, .cache.misses, .cache.peak_bytes] | @tsv' "$work/s.json"
}
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
now() { date +%s.%N; }

# One traced render per scene and order: the trace's size and what tracing cost.
rows=()
trace() {  # LABEL SOURCE [ARGS...]
  local label=$1 source=$2
  shift 2
  read -r plain _ _ _ < <(render "$source" "$@")
  read -r traced hits misses peak < <(render "$source" "$@" --trace-accesses "$WORK/$label.trace")
  plain=$(printf '%.2f' "$plain")
  traced=$(printf '%.2f' "$traced")
  local bytes store_bytes=-
  bytes=$(stat -c %s "$WORK/$label.trace")
  [ -f "$source" ] && store_bytes=$(stat -c %s "$source")
  rows+=("| $label | \`$source $*\` | $((hits + misses)) | $(awk -v b="$bytes" 'BEGIN { printf "%.2f", b / 1048576 }') | $([ "$store_bytes" = - ] && echo – || awk -v b="$bytes" -v s="$store_bytes" 'BEGIN { printf "%.1f %%", 100 * b / s }') | $plain | $traced |")
  log "$label: $((hits + misses)) accesses, trace $bytes bytes, render $plain s plain, $traced s traced"
}
trace city_tiles "$WORK/unique$CITY.db" --view overview
trace city_scattered "$WORK/unique$CITY.db" --view overview --order scattered
trace vdb "$WORK/vdb.db"
trace teapot builtin:teapot

# The analysis, timed.
t0=$(now)
report city --no-plot working-set "city_tiles=$WORK/city_tiles.trace" \
  "city_scattered=$WORK/city_scattered.trace" --tau 1024,16384,131072 \
  --plot docs/img/ws_city_misses.png --window-plot docs/img/ws_city_window.png
t1=$(now)
report vdb --no-plot working-set "vdb=$WORK/vdb.trace" --plot docs/img/ws_vdb_misses.png \
  --window-plot docs/img/ws_vdb_window.png
report teapot --no-plot working-set "teapot=$WORK/teapot.trace" \
  --plot docs/img/ws_teapot_misses.png --window-plot docs/img/ws_teapot_window.png
analyse_city=$(seconds "$t0" "$t1")

# The sweep the city's traces replace: five budgets in each order.
decoded=$("$BOXWOOD" info "$WORK/unique$CITY.db" --json | jq '.nodes.bytes')
t0=$(now)
sweep=()
for order in tiles scattered; do
  for pct in 1 5 10 25 100; do
    mb=$(awk -v b="$decoded" -v p="$pct" 'BEGIN { printf "%.3f", b * p / 100 / 1048576 }')
    read -r _ hits misses _ < <(render "$WORK/unique$CITY.db" --view overview --order "$order" --cache-mb "$mb")
    sweep+=("| $order | $pct % | $mb | $misses | $(awk -v h="$hits" -v m="$misses" 'BEGIN { printf "%.5f", m / (h + m) }') |")
  done
done
t1=$(now)
sweep_s=$(seconds "$t0" "$t1")

section=$work/section.md
{
  echo "$HEADING"
  echo
  echo "The paper's graphical working set is Denning's working set of a scene: what the rays of a"
  echo "stretch of pixels need in memory. One traced render per scene and pixel order gives every"
  echo "budget's answer at once (docs/TRACE.md): LRU's miss ratio by Mattson's one-pass stack"
  echo "algorithm weighted by bytes (exactly the working set's own count above the bytes one ray"
  echo "pins: tests/unit/test_access_trace.cpp), Belady's MIN beside it, and W(t, τ) over the render."
  echo "Commit $(commit_line)."
  echo
  LOAD=$load bash bench/machine.sh
  echo
  echo "### The traces"
  echo
  echo "| trace | source | accesses | trace (MB) | of the store | render (s) | render, traced (s) |"
  echo "| --- | --- | ---: | ---: | ---: | ---: | ---: |"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Renders at $SIZE, $THREADS threads, unlimited budget."
  echo
  figure city "builtin:city?unique=1&size=$CITY: tile and scattered order"
  echo "![Miss ratio against budget](img/ws_city_misses.png)"
  echo
  echo "![W(t, τ) over the render](img/ws_city_window.png)"
  echo
  figure vdb "A store-backed VDB grid (builtin:vdb?refined=1)"
  echo "![Miss ratio against budget](img/ws_vdb_misses.png)"
  echo
  figure teapot "The teapot's expansions"
  echo "![Miss ratio against budget](img/ws_teapot_misses.png)"
  echo
  echo "### Against the sweep of renders it replaces"
  echo
  echo "The city's two traces took two traced renders and $analyse_city s of analysis for every"
  echo "budget; the sweep of the same view at five budgets in each order took $sweep_s s and gives"
  echo "five points a curve:"
  echo
  echo '```sh'
  echo "$BOXWOOD render $WORK/unique$CITY.db --view overview --size $SIZE --order {tiles,scattered} --cache-mb MB --threads $THREADS -o out.png --stats s.json"
  echo '```'
  echo
  echo "| order | budget (of the decoded store) | --cache-mb | misses | miss ratio |"
  echo "| --- | ---: | ---: | ---: | ---: |"
  printf '%s\n' "${sweep[@]}"
  echo
} >"$section"
bash bench/replace_section.sh "$DOC" "$HEADING" "$section"
log "wrote the '$HEADING' section of $DOC"
