#!/usr/bin/env bash
# Configures and builds Boxwood in ./build (Release, Ninja).
#   bash tools/build.sh                 # everything: the binary, the tests, the benches
#   bash tools/build.sh boxwood         # only these targets
# Set CMAKE_ARGS for extra cmake arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC2086
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
if [ $# -gt 0 ]; then
  cmake --build build --target "$@"
else
  cmake --build build
fi
