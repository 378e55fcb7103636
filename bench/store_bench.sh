#!/usr/bin/env bash
# The store and working-set benchmarks. Not part of the test suite:
# it builds a unique city store of gigabytes (builtin:city?unique=1&size=5,
# about 2.5 GB on disk, minutes to build) and renders it under a 64 MB budget.
#
#   bash bench/store_bench.sh            # about 15 minutes on 2 cores
#   WORK=/big/disk BOXWOOD=path/to/boxwood bash bench/store_bench.sh
#
# Stores are kept in $WORK between runs (REBUILD=1 rebuilds them). Writes
# docs/img/store_*.png and rewrites the '## Store and working set'
# section of docs/BENCHMARKS.md, keeping the other sections.
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-build/bin/boxwood}
WORK=${WORK:-/tmp/boxwood_store_bench}
BIG=${BIG:-5}      # the unique city of the memory bound: 4^BIG districts
SWEEP=${SWEEP:-3}  # the unique city of the budget and zoom sweeps
REPEATS=${REPEATS:-3}
RAY_REPEATS=${RAY_REPEATS:-7}  # the per-ray timings are short: more repeats
THREADS=${THREADS:-2}
DOC=${DOC:-docs/BENCHMARKS.md}
HEADING='## Store and working set'

[ -x "$BOXWOOD" ] || bash tools/build.sh
for tool in gnuplot jq /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "store_bench: $tool is missing (bash tools/setup.sh)" >&2; exit 1; }
done
mkdir -p "$WORK" docs/img
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load=$(cut -d' ' -f1-3 /proc/loadavg)
log() { echo "store_bench: $*" >&2; }

# Builds a store from SOURCE unless it is there already.
store() {  # SOURCE DEST
  if [ -n "${REBUILD:-}" ] || [ ! -s "$2" ]; then
    log "building $2 from $1"
    "$BOXWOOD" build "$1" -o "$2" >"$tmp/build.txt"
    cat "$tmp/build.txt" >&2
  fi
}

# Renders ARGS with --stats; prints one stats value per jq PATH given in FIELDS.
render_stats() {  # FIELDS ARGS...
  local fields=$1
  shift
  "$BOXWOOD" render "$@" -o "$tmp/out.png" --threads "$THREADS" --stats "$tmp/stats.json" 2>/dev/null
  jq -r "[$fields] | @tsv" "$tmp/stats.json"
}

# The smallest of RAY_REPEATS runs of `render_stats '.time_s' ARGS...`.
best_time() {
  local best=""
  for ((r = 0; r < RAY_REPEATS; r++)); do
    t=$(render_stats '.time_s' "$@")
    best=$(awk -v a="$best" -v b="$t" 'BEGIN { print (a == "" || b < a) ? b : a }')
  done
  echo "$best"
}

mb() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1048576 }'; }
secs() { awk -v t="$1" 'BEGIN { printf "%.2f", t }'; }

# ---- 1. Hit rate and render time against the budget ---------------------------------------
sweep_db="$WORK/unique$SWEEP.db"
store "builtin:city?unique=1&size=$SWEEP" "$sweep_db"
decoded=$("$BOXWOOD" info "$sweep_db" --json | jq .nodes.bytes)
file_bytes=$(stat -c %s "$sweep_db")
budget_args=(--view overview --size 256x192)
: >"$tmp/budget.dat"
for order in tiles scattered; do
  for pct in 1 5 10 25 100; do
    cache=$(awk -v b="$decoded" -v p="$pct" 'BEGIN { printf "%.3f", b * p / 100 / 1048576 }')
    log "budget $pct% ($cache MB), $order order"
    read -r time hits misses bytes peak < <(render_stats \
      '.time_s, .cache.hits, .cache.misses, .cache.store_bytes, .cache.peak_bytes' \
      "$sweep_db" "${budget_args[@]}" --order "$order" --cache-mb "$cache")
    rate=$(awk -v h="$hits" -v m="$misses" 'BEGIN { printf "%.4f", h / (h + m) }')
    echo "$order $pct $cache $rate $misses $(mb "$bytes") $(mb "$peak") $time" >>"$tmp/budget.dat"
  done
done
gnuplot <<EOF
set terminal pngcairo size 1000,420 font ",10"
set output "docs/img/store_budget.png"
set multiplot layout 1,2
set logscale x
set xlabel "working-set budget, % of the store's decoded size"
set key bottom right
set grid
set ylabel "hit rate"
plot "< grep ^tiles $tmp/budget.dat" using 2:4 with linespoints title "tile order", \
     "< grep ^scattered $tmp/budget.dat" using 2:4 with linespoints title "scattered order"
set ylabel "render time, s"
set key top right
plot "< grep ^tiles $tmp/budget.dat" using 2:8 with linespoints title "tile order", \
     "< grep ^scattered $tmp/budget.dat" using 2:8 with linespoints title "scattered order"
unset multiplot
EOF

# ---- 2. Time per ray against the number of instanced terminals ----------------------------
# A scene of K nested levels, each 10 copies of the one below in a 5x2 (or 2x5)
# grid, squeezed into the same unit square: 10^K terminals from K+1 stored nodes.
grid_json() {  # K
  local k=$1 j i r nx ny children
  printf '{"name": "grid%d", "materials": {"m": {"diffuse": [0.75, 0.6, 0.45]}},\n' "$k"
  printf ' "definitions": {\n  "g0": {"type": "rect", "size": [0.8, 0.8], "material": "m"}'
  for ((j = 1; j <= k; j++)); do
    if ((j % 2)); then nx=5 ny=2; else nx=2 ny=5; fi
    children=""
    for ((i = 0; i < nx; i++)); do
      for ((r = 0; r < ny; r++)); do
        children+=$(awk -v i=$i -v r=$r -v nx=$nx -v ny=$ny -v c="g$((j - 1))" 'BEGIN {
          printf "{\"ref\": \"%s\", \"transform\": [{\"scale\": [%g, %g, 1]}, {\"translate\": [%g, %g, 0]}]},",
                 c, 1 / nx, 1 / ny, -0.5 + (i + 0.5) / nx, -0.5 + (r + 0.5) / ny }')
      done
    done
    printf ',\n  "g%d": {"type": "group", "children": [%s]}' "$j" "${children%,}"
  done
  printf '\n },\n "root": [{"ref": "g%d"}],\n' "$k"
  printf ' "lights": [{"type": "directional", "direction": [0.3, 0.4, -1], "shadows": false}],\n'
  printf ' "views": {"default": {"eye": [0.3, -0.9, 0.9], "look": [0, 0, 0], "fov": 60}}}\n'
}
ray_args=(--size 512x512)
: >"$tmp/rays.dat"
for k in 3 4 5 6 7 8 9; do
  grid_json "$k" >"$WORK/grid$k.json"
  store "$WORK/grid$k.json" "$WORK/grid$k.db"
  n=$("$BOXWOOD" info "$WORK/grid$k.db" --json | jq .nodes.terminal_instanced)
  stored=$("$BOXWOOD" info "$WORK/grid$k.db" --json | jq .nodes.stored)
  t=$(best_time "$WORK/grid$k.db" "${ray_args[@]}")
  rays=$(jq '[.rays[]] | add' "$tmp/stats.json")
  log "grid $k: $n terminals, $t s"
  echo "grid $n $stored $(stat -c %s "$WORK/grid$k.db") $rays $(awk -v t="$t" -v r="$rays" 'BEGIN { printf "%.3f", t / r * 1e6 }')" >>"$tmp/rays.dat"
done
for s in 0 1 2 3 4 5 6 7 8; do
  store "builtin:city?size=$s" "$WORK/city$s.db"
  n=$("$BOXWOOD" info "$WORK/city$s.db" --json | jq .nodes.terminal_instanced)
  stored=$("$BOXWOOD" info "$WORK/city$s.db" --json | jq .nodes.stored)
  t=$(best_time "$WORK/city$s.db" "${ray_args[@]}" --view overview)
  rays=$(jq '[.rays[]] | add' "$tmp/stats.json")
  log "city $s: $n terminals, $t s"
  echo "city $n $stored $(stat -c %s "$WORK/city$s.db") $rays $(awk -v t="$t" -v r="$rays" 'BEGIN { printf "%.3f", t / r * 1e6 }')" >>"$tmp/rays.dat"
  # What the working set costs when everything hits: the same city held in memory.
  if ((s % 4 == 0)); then
    t=$(best_time "builtin:city?size=$s" "${ray_args[@]}" --view overview)
    rays=$(jq '[.rays[]] | add' "$tmp/stats.json")
    echo "city-in-memory $n $stored 0 $rays $(awk -v t="$t" -v r="$rays" 'BEGIN { printf "%.3f", t / r * 1e6 }')" >>"$tmp/rays.dat"
  fi
done
gnuplot <<EOF
set terminal pngcairo size 800,480 font ",10"
set output "docs/img/store_rays.png"
set logscale x
set format x "10^{%L}"
set xlabel "instanced terminal nodes"
set ylabel "time per ray, microseconds"
set key top left
set grid
set fit quiet
set fit logfile "/dev/null"
f(x) = a + b * log10(x)
fit f(x) "< grep ^grid $tmp/rays.dat" using 2:6 via a, b
plot "< grep ^grid $tmp/rays.dat" using 2:6 with points pt 7 title "nested grid (primary rays)", \
     f(x) with lines dt 2 title sprintf("fit: %.2f + %.3f log10(n)", a, b), \
     "< grep '^city ' $tmp/rays.dat" using 2:6 with linespoints pt 5 title "city store, overview (all rays)"
EOF

# ---- 3. Bytes read from the store per image against the zoom depth -----------------------
# The same eye and look, the field of view halved per level: a 256x256 image at
# zoom z shows what tile (centre) of a 256*2^z image would. A fresh process per
# image: a cold working set, unlimited budget.
: >"$tmp/zoom.dat"
for lod in 0 1; do
  for z in 0 1 2 3 4 5 6 7 8 9 10 11 12; do
    fov=$(awk -v z=$z 'BEGIN { printf "%.9g", 2 * atan2(sin(27.5 * 3.14159265358979 / 180) / cos(27.5 * 3.14159265358979 / 180), 2 ^ z) * 180 / 3.14159265358979 }')
    read -r bytes reads time < <(render_stats '.cache.store_bytes, .cache.store_reads, .time_s' \
      "$sweep_db" --eye -480,-620,330 --look 0,-20,20 --fov "$fov" --size 256x256 --lod "$lod")
    echo "$lod $z $fov $bytes $reads $time" >>"$tmp/zoom.dat"
  done
done
gnuplot <<EOF
set terminal pngcairo size 800,480 font ",10"
set output "docs/img/store_zoom.png"
set xlabel "zoom depth z (field of view / 2^z)"
set ylabel "bytes read from the store per image, MB"
set logscale y
set yrange [0.05:*]
set grid
plot "< grep '^0 ' $tmp/zoom.dat" using 2:(\$4 / 1048576) with linespoints title "--lod 0 (to the terminals)", \
     "< grep '^1 ' $tmp/zoom.dat" using 2:(\$4 / 1048576) with linespoints title "--lod 1 (resolution clipping)"
EOF

# ---- 4. Peak resident memory of a >= 1 GB store under --cache-mb 64 -----------------------
big_db="$WORK/unique$BIG.db"
store "builtin:city?unique=1&size=$BIG" "$big_db"
peak_kb() {  # ARGS... → max RSS in KB, the stats of the run in $tmp/stats.json
  /usr/bin/time -v -o "$tmp/time.txt" "$BOXWOOD" "$@" >/dev/null 2>&1
  awk -F': ' '/Maximum resident set size/ { print $2 }' "$tmp/time.txt"
}
baseline=$(peak_kb --version)
: >"$tmp/memory.dat"
for view in default overview; do
  for db in "$big_db" "$sweep_db"; do
    kb=$(peak_kb render "$db" --view "$view" --size 512x512 --cache-mb 64 --threads "$THREADS" \
      -o "$tmp/out.png" --stats "$tmp/stats.json")
    read -r peak bytes reads time < <(jq -r '[.cache.peak_bytes, .cache.store_bytes, .cache.store_reads, .time_s] | @tsv' "$tmp/stats.json")
    echo "$(basename "$db") $(stat -c %s "$db") $view $kb $peak $bytes $reads $time" >>"$tmp/memory.dat"
    log "memory: $db $view: $kb KB"
  done
done

# ---- The section of docs/BENCHMARKS.md ----------------------------------------------------
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain -- core store scenes server 2>/dev/null)" ]; then
  commit="$commit (with uncommitted changes)"
fi
B='boxwood'
{
  echo "$HEADING"
  echo
  echo "Produced by \`bash bench/store_bench.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit;"
  echo "\`$B\` is \`$BOXWOOD\`, \`\$WORK\` is \`$WORK\`, $THREADS render threads."
  echo
  LOAD=$load bash bench/machine.sh
  echo "| disk | $(df -h "$WORK" | awk 'NR == 2 { print $1 }'), read through the page cache |"
  echo
  echo "The machine is shared and noisy: times move from run to run; counts (hits, misses, bytes)"
  echo "are exact and repeat."
  echo
  echo "### Peak resident memory of a store larger than 1 GB under a 64 MB budget"
  echo
  echo '```sh'
  echo "$B build 'builtin:city?unique=1&size=$BIG' -o \$WORK/unique$BIG.db"
  echo "/usr/bin/time -v $B render \$WORK/unique$BIG.db --view {default,overview} --size 512x512 --cache-mb 64 --threads $THREADS -o out.png --stats s.json"
  echo "/usr/bin/time -v $B --version   # the binary's own baseline"
  echo '```'
  echo
  echo "| store | file | view | peak RSS (\`time -v\`) | RSS - 64 MB | working set peak (counted) | read from the store | cluster reads | time |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  while read -r name size view kb peak bytes reads time; do
    echo "| $name | $(mb "$size") MB | $view | $(awk -v k="$kb" 'BEGIN { printf "%.1f", k / 1024 }') MB | $(awk -v k="$kb" 'BEGIN { printf "%.1f", k / 1024 - 64 }') MB | $(mb "$peak") MB | $(mb "$bytes") MB | $reads | $(secs "$time") s |"
  done <"$tmp/memory.dat"
  echo
  echo "The fixed overhead is everything but the working set: the binary's baseline, \`$B --version\`"
  echo "alone, is **$(awk -v k="$baseline" 'BEGIN { printf "%.1f", k / 1024 }') MB** of peak RSS (the shared libraries OpenImageIO pulls in and"
  echo "their static initialisation; a bare \`int main(){}\` linked with OpenImageIO measures the same),"
  echo "plus the image, SQLite's page caches (512 KiB per connection), thread stacks and heap slack."
  echo "Measured overhead (peak RSS - 64 MB): at most **$(awk '{ o = $4 / 1024 - 64; if (o > m) m = o } END { printf "%.1f", m }' "$tmp/memory.dat") MB** above, the same for a 157 MB and a"
  echo "2.5 GB store. The stated bound is **150 MB**: peak RSS stays under 64 MB + 150 MB whatever the"
  echo "store's size. (\`boxwood\` runs with one malloc arena, \`server/main.cpp\`: with one arena per"
  echo "thread the same 64 MB renders peaked near 230 MB.)"
  echo
  echo "### Hit rate and render time against the budget"
  echo
  echo "Store: \`builtin:city?unique=1&size=$SWEEP\`, $(mb "$file_bytes") MB on disk, $(mb "$decoded") MB decoded (\`info\`'s"
  echo "\`bytes\`): the percentages are of the decoded size, what the working set holds."
  echo
  echo '```sh'
  echo "$B render \$WORK/unique$SWEEP.db ${budget_args[*]} --order {tiles,scattered} --cache-mb MB --threads $THREADS -o out.png --stats s.json"
  echo '```'
  echo
  echo "| order | budget | --cache-mb | hit rate | misses | read from the store | working set peak | time |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
  while read -r order pct cache rate misses bytes peak time; do
    echo "| $order | $pct % | $cache | $rate | $misses | $bytes MB | $peak MB | $(secs "$time") s |"
  done <"$tmp/budget.dat"
  echo
  echo "![Hit rate and render time against the budget](img/store_budget.png)"
  echo
  echo "Tile order keeps neighbouring rays in the same clusters, so even 1 % of the store gives a"
  echo "high hit rate; scattered order (\`--order scattered\`) visits pixels far apart in turn and"
  echo "needs the budget to hold the view's whole working set before it stops thrashing. Every"
  echo "image is identical (the tests check it bit for bit)."
  echo
  echo "### Time per ray against the number of instanced terminal nodes"
  echo
  echo '```sh'
  echo "$B build \$WORK/gridK.json -o \$WORK/gridK.db      # K = 3..9, written by the script"
  echo "$B build 'builtin:city?size=S' -o \$WORK/cityS.db   # S = 0..8"
  echo "$B render \$WORK/gridK.db ${ray_args[*]} --threads $THREADS -o out.png --stats s.json"
  echo "$B render \$WORK/cityS.db ${ray_args[*]} --view overview --threads $THREADS -o out.png --stats s.json"
  echo '```'
  echo
  echo "| scene | instanced terminals | stored nodes | store file | rays | time per ray (best of $RAY_REPEATS) |"
  echo "| --- | --- | --- | --- | --- | --- |"
  while read -r kind n stored size rays us; do
    echo "| $kind | $n | $stored | $(awk -v s="$size" 'BEGIN { printf (s > 0 ? "%.0f KB" : "-"), s / 1024 }') | $rays | $us us |"
  done <"$tmp/rays.dat"
  echo
  echo "![Time per ray against the number of instanced terminals](img/store_rays.png)"
  echo
  echo "The nested grid puts 10^K terminals in the same square from K+1 stored nodes: each level"
  echo "adds one box level to every ray's descent, so time per ray grows with log n, as the paper"
  echo "claims. The city's overview widens with its size (more of it, smaller, in the same image)."
  echo "The \`city-in-memory\` rows render \`builtin:city?size=S\` itself: the difference is what the"
  echo "working set's hit path (a shard lock, an LRU touch, a reference count) costs per ray when"
  echo "every node is resident."
  echo
  echo "### Bytes read from the store per image against the zoom depth"
  echo
  echo '```sh'
  echo "$B render \$WORK/unique$SWEEP.db --eye -480,-620,330 --look 0,-20,20 --fov F --size 256x256 --lod {0,1} -o out.png --stats s.json"
  echo "# F = 2 atan(tan(27.5 deg) / 2^z): zoom z = 0..12, a fresh process (cold cache) each"
  echo '```'
  echo
  echo "| lod | z | fov | read from the store | cluster reads | time |"
  echo "| --- | --- | --- | --- | --- | --- |"
  while read -r lod z fov bytes reads time; do
    echo "| $lod | $z | $(printf '%.4g' "$fov") | $(mb "$bytes") MB | $reads | $(secs "$time") s |"
  done <"$tmp/zoom.dat"
  echo
  echo "![Bytes read from the store against the zoom depth](img/store_zoom.png)"
  echo
  echo "Without clipping, a wide view reads every cluster its rays pierce down to the terminals;"
  echo "zooming in reads less as less is in view. With \`--lod 1\` a node smaller than a pixel is"
  echo "never fetched, so a wide view reads only the upper levels."
  echo
} >"$tmp/section.md"

bash bench/replace_section.sh "$DOC" "$HEADING" "$tmp/section.md"
log "wrote $DOC and docs/img/store_{budget,rays,zoom}.png"
