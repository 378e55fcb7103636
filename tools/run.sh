#!/usr/bin/env bash
# The main job: install what is needed, build, and render the built-in scenes into ./out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
mkdir -p out
for scene in city teapot vdb; do
  ./build/bin/boxwood info "builtin:$scene"
  ./build/bin/boxwood render "builtin:$scene" -o "out/$scene.png" --size 1024x768 \
    --stats "out/$scene.json"
  echo "wrote out/$scene.png and out/$scene.json"
done
