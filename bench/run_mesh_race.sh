#!/usr/bin/env bash
# The race against Embree, as recorded in docs/BENCHMARKS.md under
# "Meshes and the Embree race". The meshes are made by the race program itself
# (an asteroid of 20·4^L triangles; builtin:city unfolded into triangles), so
# nothing large is committed or downloaded.
# Usage: bench/run_mesh_race.sh [BUILD_DIR] [more boxwood_mesh_race options]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
cmake --build "$build" --target boxwood_mesh_race >/dev/null
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores," \
     "$(free -g | awk '/^Mem:/ {print $2}') GB; load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "embree $(dpkg-query -W -f='${Version}' libembree-dev 2>/dev/null || echo '?')," \
     "g++ $(g++ -dumpfullversion)"
"$build/bin/boxwood_mesh_race" --levels 8 --city 2 --size 1024x768 --threads 1,2 --repeats 3 "$@"
"$build/bin/boxwood_mesh_race" --sweep --levels 7 --size 512x384 --repeats 3 "$@"
