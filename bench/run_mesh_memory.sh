#!/usr/bin/env bash
# Bytes per triangle and import time against Embree (issue 12), as recorded in
# docs/BENCHMARKS.md under "Bytes per triangle and import time": for the
# built-in asteroid (1,310,720 triangles) and each mesh of ../shared/meshes,
# `boxwood_mesh_race --build-only` (Boxwood's import and Embree's two-thread
# rtcCommitScene, alternating, best of REPEATS; Boxwood's bytes by part). With
# a second binary (another build's boxwood_mesh_race, run with its own
# libraries), the two alternate mesh by mesh.
# Usage: bench/run_mesh_memory.sh [BIN [OLD_BIN [REPEATS]]]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/boxwood_mesh_race}
old=${2:-}
repeats=${3:-5}
meshes=${BOXWOOD_SHARED_MESHES:-../shared/meshes}
bash bench/machine.sh
run() {  # BINARY ARGS...
  local b=$1
  shift
  echo "== $b"
  LD_LIBRARY_PATH="$(dirname "$(dirname "$b")")/lib" "$b" --build-only --repeats "$repeats" "$@"
}
for args in "--levels 8" "--obj $meshes/igea.obj" "--obj $meshes/stanford-bunny.obj" \
  "--obj $meshes/2CylinderEngine.obj" "--obj $meshes/FlightHelmet.obj"; do
  echo "load average $(cut -d' ' -f1-3 /proc/loadavg)"
  [ -n "$old" ] && run "$old" $args
  run "$bin" $args
done
echo "load average $(cut -d' ' -f1-3 /proc/loadavg)"
