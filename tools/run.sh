#!/usr/bin/env bash
# The main job: install what is needed, build the boxwood binary (only it), and
# render the built-in scenes and the sample scenes into ./out.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== installing Debian packages (tools/setup.sh)"
bash tools/setup.sh
echo "== building build/bin/boxwood"
bash tools/build.sh boxwood
mkdir -p out
render() {  # SOURCE NAME [render flags]
  local source=$1 name=$2
  shift 2
  echo "== $source"
  ./build/bin/boxwood info "$source"
  ./build/bin/boxwood render "$source" -o "out/$name.png" --stats "out/$name.json" "$@"
  echo "wrote out/$name.png and out/$name.json"
}
for scene in city teapot vdb; do render "builtin:$scene" "$scene" --size 1024x768; done
for f in scenes/*.json; do render "$f" "$(basename "$f" .json)" --size 800x600; done
