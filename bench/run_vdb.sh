#!/usr/bin/env bash
# The OpenVDB benchmarks, not part of the test suite:
#  1. level-set error against time: voxel box and refined hits at three voxel
#     sizes (bench/vdb_accuracy.cpp), with docs/img/vdb_accuracy.png;
#  2. Boxwood against vdb_render (libopenvdb-tools) on the same .vdb and camera
#     at 1024×1024: coverage masks and the time ratio;
#  3. a large grid (tens of millions of active voxels, made with OpenVDB's
#     tools) built into a store and rendered with a cache budget well under it.
# Rewrites the '## OpenVDB grids' section of docs/BENCHMARKS.md.
#
#   bash bench/run_vdb.sh                 # about ten minutes on 2 cores
#   SKIP_LARGE=1 SIZE=160x120 bash bench/run_vdb.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-build/bin/boxwood}
ACCURACY=${ACCURACY:-build/bin/boxwood_vdb_accuracy}
REPEATS=${REPEATS:-3}
SIZE=${SIZE:-320x240}
LARGE_VOXEL=${LARGE_VOXEL:-0.0025}
LARGE_CACHE_MB=${LARGE_CACHE_MB:-64}
DOC=${DOC:-docs/BENCHMARKS.md}
HEADING='## OpenVDB grids'

for tool in gnuplot vdb_render oiiotool python3; do
  command -v $tool >/dev/null || { echo "run_vdb: $tool is missing (bash tools/setup.sh)" >&2; exit 1; }
done
mkdir -p docs/img
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
load=$(cut -d' ' -f1-3 /proc/loadavg)

# Seconds of wall time of a command (its output goes to $work/last.log).
seconds() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >"$work/last.log" 2>&1
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1 - $t0:.2f}')"
}

# --- 1. error against time ------------------------------------------------
acc_cmd=("$ACCURACY" --size "$SIZE" --repeats "$REPEATS" --csv "$work/acc.csv")
echo "bench: ${acc_cmd[*]}" >&2
"${acc_cmd[@]}" >"$work/acc.md"
gnuplot <<EOF
set terminal pngcairo size 720,480
set output 'docs/img/vdb_accuracy.png'
set logscale xy
set xlabel 'primary-ray time, one thread (s)'
set ylabel 'mean hit error (finest voxels)'
set key top right
set datafile separator ','
plot '< grep ",box," $work/acc.csv' using 4:5:(sprintf("%dx", 2**\$1)) with linespoints pt 7 title 'voxel box', \
     '' using 4:5:(sprintf("%dx", 2**\$1)) with labels offset 1.5,0.6 notitle, \
     '< grep ",refined," $work/acc.csv' using 4:5 with linespoints pt 5 title 'refined (trilinear zero)', \
     '' using 4:5:(sprintf("%dx", 2**\$1)) with labels offset 1.5,-0.6 notitle
EOF

# --- 2. against vdb_render ------------------------------------------------
vdb="$work/shape.vdb"
"$ACCURACY" --write-vdb "$vdb" --voxel 0.01
cat >"$work/mask.json" <<EOF
{"materials": {"white": {"diffuse": [1, 1, 1]}},
 "definitions": {"s": {"type": "vdb", "file": "$vdb", "grid": "surface", "material": "white"}},
 "root": [{"ref": "s"}], "ambient": [1, 1, 1], "background": [0, 0, 0]}
EOF
eye=3.2,-5.2,2.6 look=0,0,0 fov=40
bw_cmd=("$BOXWOOD" render "$work/mask.json" -o "$work/bw.png" --size 1024x1024 --eye "$eye"
  --look "$look" --fov $fov --threads 1 --stats "$work/bw_stats.json")
vr_cmd=(vdb_render "$vdb" "$work/vr.png" -name surface -res 1024x1024 -translate "$eye"
  -lookat "$look" -up 0,0,1 -fov $fov -shader matte -cpus 1 -v)
echo "bench: ${bw_cmd[*]}" >&2
echo "bench: ${vr_cmd[*]}" >&2
# Alternating, $REPEATS times each; the best of each figure is kept (the
# machine is shared, and a single run of either can be slowed by a neighbour).
min() { python3 -c "import sys; print(min(float(a) for a in sys.argv[1:] if a))" "$@"; }
bw_s= vr_s= vr_render_s= bw_render_s=
for _ in $(seq "$REPEATS"); do
  bw_s="$bw_s $(seconds "${bw_cmd[@]}")"
  bw_render_s="$bw_render_s $(python3 -c "import json; print(json.load(open('$work/bw_stats.json'))['time_s'])")"
  vr_s="$vr_s $(seconds "${vr_cmd[@]}")"
  # vdb_render -v times two steps, "reading ..." then "ray-tracing ...": the second.
  vr_render_s="$vr_render_s $(sed -n '/ray-tracing/,$s/.*completed in \([0-9.]*\) sec.*/\1/p' "$work/last.log" | head -1)"
done
bw_s=$(min $bw_s) vr_s=$(min $vr_s) vr_render_s=$(min $vr_render_s)
bw_render_s=$(python3 -c "print(f'{$(min $bw_render_s):.3f}')")
oiiotool "$work/bw.png" -ch R,G,B -o "$work/bw.ppm"
oiiotool "$work/vr.png" -ch R,G,B -o "$work/vr.ppm"
agree=$(python3 bench/mask_agreement.py "$work/bw.ppm" "$work/vr.ppm")
read -r agree_pct bw_cov vr_cov <<<"$agree"

# --- 3. a large grid through a store --------------------------------------
large_md="$work/large.md"
if [ -z "${SKIP_LARGE:-}" ]; then
  big="$work/big.vdb"
  "$ACCURACY" --write-vdb "$big" --voxel "$LARGE_VOXEL"
  active=$(vdb_print -l "$big" 2>/dev/null | sed -n 's/.*Number of active voxels: *\([0-9,]*\).*/\1/p' | head -1)
  cat >"$work/big.json" <<EOF
{"materials": {"clay": {"diffuse": [0.78, 0.52, 0.36]}},
 "definitions": {"s": {"type": "vdb", "file": "$big", "grid": "surface", "material": "clay"}},
 "root": [{"ref": "s"}], "lights": [{"position": [-4, -6, 7]}],
 "views": {"default": {"eye": [3.2, -5.2, 2.6], "look": [0, 0, 0], "fov": 40}}}
EOF
  build_cmd=("$BOXWOOD" build "$work/big.json" -o "$work/big.db")
  echo "bench: ${build_cmd[*]}" >&2
  build_s=$(seconds "${build_cmd[@]}")
  store_mb=$(du -m "$work/big.db" | cut -f1)
  render_cmd=("$BOXWOOD" render "$work/big.db" -o "$work/big.png" --size 640x480 --threads 2
    --cache-mb "$LARGE_CACHE_MB" --stats "$work/big_stats.json")
  echo "bench: ${render_cmd[*]}" >&2
  render_s=$(seconds "${render_cmd[@]}")
  cp "$work/big.png" docs/img/vdb_large.png
  python3 - "$work/big_stats.json" "$active" "$store_mb" "$build_s" "$render_s" "$LARGE_CACHE_MB" \
    >"$large_md" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["cache"]
active, store_mb, build_s, render_s, budget = sys.argv[2:7]
print("| active voxels (vdb_print) | store | build | render 640×480, 2 threads | budget | peak resident | expansions | evictions |")
print("|---|---|---|---|---|---|---|---|")
print(f"| {active or 'see vdb_print'} | {store_mb} MB | {build_s} s | {render_s} s | {budget} MB | "
      f"{c['peak_bytes'] / 1048576:.1f} MB | {c['expansions']} | {c['evictions']} |")
EOF
fi

{
  echo "$HEADING"
  echo
  echo "Produced by \`bash bench/run_vdb.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD)."
  echo
  LOAD=$load bash bench/machine.sh
  echo
  echo "### Level sets: error against time"
  echo
  echo '```sh'
  echo "${acc_cmd[*]}"
  echo '```'
  echo
  cat "$work/acc.md"
  echo
  echo "![error against time](img/vdb_accuracy.png)"
  echo
  echo "The same shape (builtin:vdb: a dodecahedron joined with a sphere, a spherical bite out) at"
  echo "1×, 2× and 4× the finest voxel. A box hit (the middle of the ray's chord through the box of"
  echo "a surface cell, taken when the field changes sign along the chord) costs three field values"
  echo "and no root finding; a refined hit solves for the trilinear zero in the cell (8 steps, then"
  echo "bisection). Coarser grids are cheaper to trace (fewer leaves to expand) and their error grows"
  echo "with the voxel. Max errors are silhouette pixels that hit a surface behind in one render and"
  echo "the near one in the other. The machine is shared (its load is above): single timings are noisy."
  echo
  echo "### Against vdb_render (same .vdb, same camera, 1024×1024, one thread, best of $REPEATS alternating)"
  echo
  echo '```sh'
  echo "${bw_cmd[*]}"
  echo "${vr_cmd[*]}"
  echo '```'
  echo
  echo "| | Boxwood | vdb_render |"
  echo "|---|---|---|"
  echo "| wall time, whole process (s) | $bw_s | $vr_s |"
  echo "| ray tracing only (s): render \`time_s\`, vdb_render \`-v\` | $bw_render_s | $vr_render_s |"
  echo "| pixels covered (%) | $bw_cov | $vr_cov |"
  echo
  echo "Coverage masks agree on **$agree_pct %** of the pixels. Time ratio vdb_render / Boxwood"
  echo "(above 1: Boxwood is faster): whole process **$(python3 -c "print(f'{$vr_s / $bw_s:.2f}')")**"
  echo "(both read the file; Boxwood also builds its hierarchy from the grid), ray tracing only"
  echo "**$(python3 -c "print(f'{$vr_render_s / $bw_render_s:.2f}')")** (Boxwood's includes expanding"
  echo "the leaves its rays pierce)."
  echo
  # Within 2 %: the same (these are best-of figures on a shared machine).
  verdict() { python3 -c "r = $1; print('faster than' if r > 1.02 else 'slower than' if r < 0.98 else 'as fast as')"; }
  echo "Boxwood is **$(verdict "$vr_s / $bw_s")** vdb_render over the whole process and"
  echo "**$(verdict "$vr_render_s / $bw_render_s")** it at ray tracing. Boxwood's process also mirrors the"
  echo "whole grid into its hierarchy before the first ray (every leaf's samples into a deferred node;"
  echo "most of that is page faults on this VM), and expands a leaf into its cell array on a ray's"
  echo "first touch (\`cache.expand_s\` $(python3 -c "import json; print(f\"{json.load(open('$work/bw_stats.json'))['cache']['expand_s']:.3f}\")") s"
  echo "of its ray tracing); vdb_render reads the leaves its rays need and steps through the tree's"
  echo "dense tables by HDDA."
  echo
  if [ -s "$large_md" ]; then
    echo "### A large grid through a store"
    echo
    echo '```sh'
    echo "$ACCURACY --write-vdb big.vdb --voxel $LARGE_VOXEL"
    echo "${build_cmd[*]}"
    echo "${render_cmd[*]}"
    echo '```'
    echo
    cat "$large_md"
    echo
    echo "The store holds every surface leaf's 9³ samples (two floats to a parameter); the"
    echo "render keeps under the budget by evicting expansions and clusters, and"
    echo "its image does not depend on the budget (tests: Vdb.SameImageWhateverTheBudgetOrThreads,"
    echo "VdbCli.StoreRendersTheSameUnderATinyBudget)."
    echo
    echo "![the large grid](img/vdb_large.png)"
    echo
  fi
} >"$work/section.md"
bash bench/replace_section.sh "$DOC" "$HEADING" "$work/section.md"
echo "run_vdb: wrote the section '$HEADING' of $DOC" >&2
