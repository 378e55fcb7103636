#!/usr/bin/env bash
# Boxwood against Embree flat on the real meshes of ../shared/meshes (not in
# the repository), as recorded in docs/BENCHMARKS.md under "The shared
# meshes": 1024×1024 primary rays through each mesh's camera (from
# ../shared/meshes/README.md), 1 and 2 threads, best of 3, plus the build,
# the whole process (read + build + one render on one thread) and bytes per
# triangle.
# Usage: bench/run_shared_meshes.sh [BUILD_DIR] [more boxwood_mesh_race options]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
meshes=${BOXWOOD_SHARED_MESHES:-../shared/meshes}
cmake --build "$build" --target boxwood_mesh_race >/dev/null
bash bench/machine.sh
echo "load average $(cut -d' ' -f1-3 /proc/loadavg)"
while read -r file eye look; do
  "$build/bin/boxwood_mesh_race" --obj "$meshes/$file" --eye "$eye" --look "$look" \
    --size 1024x1024 --threads 1,2 --repeats 3 "$@"
  echo "load average $(cut -d' ' -f1-3 /proc/loadavg)"
done <<'LIST'
stanford-bunny.obj 0.149641,0.216097,0.301157 -0.0168405,0.110154,-0.001537
2CylinderEngine.obj 579.164,324.094,1047.03 0,-44.465,-6
igea.obj 0.10874,0.0691984,0.19771 0,0,0
FlightHelmet.obj 0.573826,0.655078,1.2026 -0.020351,0.35799,0.0142417
LIST
