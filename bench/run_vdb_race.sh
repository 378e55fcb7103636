#!/usr/bin/env bash
# Boxwood against vdb_render (libopenvdb-tools) on the grids of
# ../shared/peers/README.md, made here with vdb_tool: three level sets
# (sphere, CSG, a torus from a mesh; voxel 0.005) and a fog sphere (voxel
# 0.01). Same camera for both: eye (3, -4, 2.5), look-at the origin, up z,
# horizontal fov 40°. The two programs alternate, REPEATS times each, and the
# best of each figure is kept; ratios are vdb_render / Boxwood (above 1:
# Boxwood is faster). Also the fog's step ladder: the error of each step
# against a fine-step Boxwood reference, and its time.
# Prints a Markdown section on stdout (bench/replace_section.sh puts it in
# docs/BENCHMARKS.md); not part of the test suite.
#
#   bash bench/run_vdb_race.sh > section.md          # ~15 minutes on 2 cores
#   GRIDS="sphere" THREADS="1" FOG= bash bench/run_vdb_race.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-$PWD/build/bin/boxwood}
REPEATS=${REPEATS:-3}
GRIDS=${GRIDS:-sphere csg torus}
THREADS=${THREADS:-1 2}
SIZE=${SIZE:-1024}
FOG=${FOG-1}
FOG_STEPS=${FOG_STEPS:-0.5 1 2 4}
FOG_REFERENCE_STEP=${FOG_REFERENCE_STEP:-0.25}
FOG_STEP=${FOG_STEP:-2}  # the step raced against vdb_render
WORK=${WORK:-$(mktemp -d)}
mkdir -p "$WORK"
for tool in vdb_tool vdb_render oiiotool python3 /usr/bin/time; do
  command -v $tool >/dev/null || { echo "run_vdb_race: $tool is missing (bash tools/setup.sh)" >&2; exit 1; }
done
shown=${BOXWOOD#"$PWD"/}  # as the commands are printed
eye=3,-4,2.5
view=(--eye "$eye" --look 0,0,0 --fov 40)
vr_view=(-translate "$eye" -lookat 0,0,0 -up 0,0,1 -fov 40 -camera perspective)

# --- the grids (../shared/peers/README.md) ----------------------------------
make_grids() {
  cd "$WORK"
  [ -s sphere_ls.vdb ] || vdb_tool -quiet -sphere voxel=0.005 radius=1 center=0,0,0 width=3 \
    name=sphere -write sphere_ls.vdb
  [ -s csg_ls.vdb ] || vdb_tool -quiet -platonic faces=6 scale=2 voxel=0.005 width=3 name=cube \
    -sphere radius=1.35 center=0,0,0 voxel=0.005 width=3 name=ball -intersection \
    -sphere radius=0.75 center=1,-1,1 voxel=0.005 width=3 name=bite -difference vdb=1,0 \
    -write csg_ls.vdb
  [ -s sphere_fog.vdb ] || vdb_tool -quiet -sphere voxel=0.01 radius=1 center=0,0,0 width=3 \
    name=sphere -ls2fog name=sphere_fog -write sphere_fog.vdb
  if [ ! -s torus_ls.vdb ]; then
    python3 - <<'EOF'
import math
R, r, nu, nv = 1.0, 0.35, 256, 128
with open('torus.obj', 'w') as f:
    for i in range(nu):
        u = 2 * math.pi * i / nu
        for j in range(nv):
            v = 2 * math.pi * j / nv
            f.write(f"v {(R + r * math.cos(v)) * math.cos(u):.7f} "
                    f"{(R + r * math.cos(v)) * math.sin(u):.7f} {r * math.sin(v):.7f}\n")
    for i in range(nu):
        for j in range(nv):
            a, b = i * nv + j, ((i + 1) % nu) * nv + j
            c, d = ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
            f.write(f"f {a + 1} {b + 1} {c + 1} {d + 1}\n")
EOF
    vdb_tool -quiet -read torus.obj -mesh2ls voxel=0.005 width=3 -write torus_ls.vdb
  fi
  cd - >/dev/null
}
make_grids

# Runs a command under /usr/bin/time; prints "wall_s peak_kb". Its output is
# in $WORK/last.log.
timed() {
  /usr/bin/time -f "%e %M" -o "$WORK/time.txt" "$@" >"$WORK/last.log" 2>&1
  cat "$WORK/time.txt"
}
# vdb_render -v's ray-tracing time ("ray-tracing ... completed in S sec").
vr_trace_s() { sed -n '/ray-tracing/,$s/.*completed in \([0-9.]*\) sec.*/\1/p' "$WORK/last.log" | head -1; }
bw_trace_s() { python3 -c "import json; print(json.load(open('$1'))['time_s'])"; }
best() { python3 -c "import sys; print(min(float(a) for a in sys.argv[1:]))" "$@"; }
# Percentage of pixels whose coverage (any channel above 8/255) agrees.
masks() {
  oiiotool "$1" -ch R,G,B -o "$WORK/a.ppm" && oiiotool "$2" -ch R,G,B -o "$WORK/b.ppm"
  python3 bench/mask_agreement.py "$WORK/a.ppm" "$WORK/b.ppm" | cut -d" " -f1
}

echo "### Level sets against vdb_render (${SIZE}×${SIZE}, best of $REPEATS alternating)"
echo
echo "Grids made by this script with vdb_tool as in \`../shared/peers/README.md\` (in \`$WORK\`)."
echo "Boxwood: \`\"accuracy\": \"refined\"\`, a white material lit by ambient 1 only; vdb_render:"
echo "\`-shader matte\`. Ratio = vdb_render / Boxwood (above 1: Boxwood is faster). Peak resident"
echo "memory by \`/usr/bin/time -f %M\`."
echo
echo '```sh'
echo "$shown render GRID.json -o bw.png --size ${SIZE}x${SIZE} ${view[*]} --threads T --stats bw.json"
echo "vdb_render GRID_ls.vdb vr.png -res ${SIZE}x${SIZE} ${vr_view[*]} -shader matte -samples 1 -cpus T -v"
echo '```'
echo
echo "| grid | threads | whole process: Boxwood / vdb_render (s) | ratio | ray tracing: Boxwood \`time_s\` / vdb_render \`-v\` (s) | ratio | peak resident: Boxwood / vdb_render (MB) | masks agree | load |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---|"
for g in $GRIDS; do
  cat >"$WORK/$g.json" <<EOF
{"materials": {"white": {"diffuse": [1, 1, 1]}},
 "definitions": {"g": {"type": "vdb", "file": "$WORK/${g}_ls.vdb", "accuracy": "refined", "material": "white"}},
 "root": [{"ref": "g"}], "ambient": [1, 1, 1], "background": [0, 0, 0]}
EOF
  for t in $THREADS; do
    bw_wall=() bw_trace=() bw_mem=() vr_wall=() vr_trace=() vr_mem=()
    load=$(cut -d' ' -f1 /proc/loadavg)
    for _ in $(seq "$REPEATS"); do
      read -r w m < <(timed "$BOXWOOD" render "$WORK/$g.json" -o "$WORK/bw.png" --size "${SIZE}x${SIZE}" \
        "${view[@]}" --threads "$t" --stats "$WORK/bw.json")
      bw_wall+=("$w") bw_mem+=("$m") bw_trace+=("$(bw_trace_s "$WORK/bw.json")")
      read -r w m < <(timed vdb_render "$WORK/${g}_ls.vdb" "$WORK/vr.png" -res "${SIZE}x${SIZE}" \
        "${vr_view[@]}" -shader matte -samples 1 -cpus "$t" -v)
      vr_wall+=("$w") vr_mem+=("$m") vr_trace+=("$(vr_trace_s)")
    done
    load="$load–$(cut -d' ' -f1 /proc/loadavg)"
    bw=$(best "${bw_wall[@]}") vr=$(best "${vr_wall[@]}")
    bwt=$(best "${bw_trace[@]}") vrt=$(best "${vr_trace[@]}")
    bwm=$(best "${bw_mem[@]}") vrm=$(best "${vr_mem[@]}")
    agree=$(masks "$WORK/bw.png" "$WORK/vr.png")
    python3 -c "print(f'| $g | $t | $bw / $vr | **{$vr / $bw:.2f}** | {$bwt:.3f} / $vrt | **{$vrt / $bwt:.2f}** | {$bwm / 1024:.0f} / {$vrm / 1024:.0f} | $agree % | $load |')"
  done
done
echo

[ -n "$FOG" ] || exit 0
# --- fog -------------------------------------------------------------------
# vdb_render's coefficients are per voxel (it marches index space): 0.06 and
# 0.012 per voxel of 0.01 are 6 and 1.2 per world unit, Boxwood's unit. Its
# light direction points to the light; Boxwood's says where the light goes.
fog_scene() {  # step
  cat <<EOF
{"materials": {"smoke": {"scatter": 6, "absorb": 1.2}},
 "definitions": {"f": {"type": "vdb", "file": "$WORK/sphere_fog.vdb", "fog": true, "material": "smoke"}},
 "root": [{"ref": "f"}], "ambient": [0, 0, 0], "background": [0, 0, 0],
 "lights": [{"type": "directional", "direction": [-0.6, 0.3, -0.75]}],
 "effects": {"shadows": true, "volume_step": $1, "volume_cutoff": 0.005}}
EOF
}
for s in $FOG_REFERENCE_STEP $FOG_STEPS; do fog_scene "$s" >"$WORK/fog_$s.json"; done
echo "### Fog sphere against vdb_render (${SIZE}×${SIZE}, one directional light, best of $REPEATS alternating)"
echo
echo '```sh'
echo "$shown render fog_STEP.json -o bw.png --size ${SIZE}x${SIZE} ${view[*]} --threads T --stats bw.json"
echo "vdb_render sphere_fog.vdb vr.png -res ${SIZE}x${SIZE} ${vr_view[*]} -light 0.6,-0.3,0.75,1,1,1 -scatter 0.06,0.06,0.06 -absorb 0.012,0.012,0.012 -gain 0.2 -step 1 -shadowstep 3 -cutoff 0.005 -cpus T -v"
echo '```'
echo
echo "fog_STEP.json:"
echo
echo '```json'
fog_scene STEP
echo '```'
echo
echo "| threads | Boxwood step (voxels) | whole process: Boxwood / vdb_render (s) | ratio | ray tracing (s) | ratio | peak resident (MB) | load |"
echo "|---:|---:|---:|---:|---:|---:|---:|---|"
for t in $THREADS; do
  bw_wall=() bw_trace=() bw_mem=() vr_wall=() vr_trace=() vr_mem=()
  load=$(cut -d' ' -f1 /proc/loadavg)
  for _ in $(seq "$REPEATS"); do
    read -r w m < <(timed "$BOXWOOD" render "$WORK/fog_$FOG_STEP.json" -o "$WORK/bw_fog.png" \
      --size "${SIZE}x${SIZE}" "${view[@]}" --threads "$t" --stats "$WORK/bw.json")
    bw_wall+=("$w") bw_mem+=("$m") bw_trace+=("$(bw_trace_s "$WORK/bw.json")")
    read -r w m < <(timed vdb_render "$WORK/sphere_fog.vdb" "$WORK/vr_fog.png" -res "${SIZE}x${SIZE}" \
      "${vr_view[@]}" -light 0.6,-0.3,0.75,1,1,1 -scatter 0.06,0.06,0.06 -absorb 0.012,0.012,0.012 \
      -gain 0.2 -step 1 -shadowstep 3 -cutoff 0.005 -cpus "$t" -v)
    vr_wall+=("$w") vr_mem+=("$m") vr_trace+=("$(vr_trace_s)")
  done
  load="$load–$(cut -d' ' -f1 /proc/loadavg)"
  bw=$(best "${bw_wall[@]}") vr=$(best "${vr_wall[@]}")
  bwt=$(best "${bw_trace[@]}") vrt=$(best "${vr_trace[@]}")
  bwm=$(best "${bw_mem[@]}") vrm=$(best "${vr_mem[@]}")
  python3 -c "print(f'| $t | $FOG_STEP | $bw / $vr | **{$vr / $bw:.2f}** | {$bwt:.3f} / $vrt | **{$vrt / $bwt:.2f}** | {$bwm / 1024:.0f} / {$vrm / 1024:.0f} | $load |')"
done
echo
echo "#### Step ladder (one thread; error against step $FOG_REFERENCE_STEP, in % of the reference image's range)"
echo
echo "| step (voxels) | ray tracing \`time_s\` | mean error | max error |"
echo "|---:|---:|---:|---:|"
"$BOXWOOD" render "$WORK/fog_$FOG_REFERENCE_STEP.json" -o "$WORK/fog_ref.exr" --size "${SIZE}x${SIZE}" \
  "${view[@]}" --threads 2 --stats "$WORK/ref.json" >/dev/null
for s in $FOG_STEPS; do
  "$BOXWOOD" render "$WORK/fog_$s.json" -o "$WORK/fog_s.exr" --size "${SIZE}x${SIZE}" "${view[@]}" \
    --threads 1 --stats "$WORK/s.json" >/dev/null
  # oiiotool's mean and max absolute error over R, G, B, over the reference's range.
  diff=$(oiiotool "$WORK/fog_ref.exr" -ch R,G,B "$WORK/fog_s.exr" -ch R,G,B --diff 2>&1 || true)
  hi=$(oiiotool --stats "$WORK/fog_ref.exr" -ch R,G,B 2>&1 | sed -n 's/.*Stats Max: *\([0-9.e+-]*\).*/\1/p' | head -1)
  lo=$(oiiotool --stats "$WORK/fog_ref.exr" -ch R,G,B 2>&1 | sed -n 's/.*Stats Min: *\([0-9.e+-]*\).*/\1/p' | head -1)
  mean=$(sed -n 's/.*Mean error = *\([0-9.e+-]*\).*/\1/p' <<<"$diff")
  max=$(sed -n 's/.*Max error *= *\([0-9.e+-]*\).*/\1/p' <<<"$diff")
  err=$(python3 -c "r = ($hi - $lo) or 1; print(f'{100 * ${mean:-0} / r:.3f} % | {100 * ${max:-0} / r:.2f} %')")
  echo "| $s | $(python3 -c "print(f'{$(bw_trace_s "$WORK/s.json"):.3f}')") | $err |"
done
echo
