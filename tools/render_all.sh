#!/usr/bin/env bash
# Renders every built-in and sample scene into a folder (linear float EXR, so
# every bit of every pixel counts), to compare a change that must not change
# images against the code before it:
#   bash tools/render_all.sh DIR [BIN]       # renders into DIR (BIN: build/bin/boxwood)
#   bash tools/render_all.sh --store DIR     # the same from a store of each scene
#   bash tools/render_all.sh --compare A B   # every image of A equals B's, bit for bit
# The comparison is OpenImageIO's idiff with a zero threshold.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = --compare ]; then
  a=$2 b=$3 bad=0
  for f in "$a"/*.exr; do
    name=$(basename "$f")
    if [ ! -f "$b/$name" ]; then echo "missing in $b: $name"; bad=1; continue; fi
    if idiff -q -fail 0 -failpercent 0 -warn 0 "$f" "$b/$name" >/dev/null 2>&1; then
      echo "same      $name"
    else
      echo "DIFFERENT $name"; bad=1
    fi
  done
  exit $bad
fi

store=0
if [ "${1:-}" = --store ]; then store=1; shift; fi
out=${1:?usage: tools/render_all.sh [--store] DIR [BIN]}
bin=${2:-build/bin/boxwood}
mkdir -p "$out"
sources=(builtin:city 'builtin:city?size=1&unique=1' builtin:teapot builtin:vdb
  'builtin:vdb?coarse=1&refined=1' 'builtin:vdb?fog=1' scenes/*.json)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in "${sources[@]}"; do
  name=$(echo "$s" | tr -c 'A-Za-z0-9=\n' _)
  src=$s
  if [ $store = 1 ]; then
    "$bin" build "$s" -o "$tmp/s.db" >/dev/null
    src=$tmp/s.db
  fi
  "$bin" render "$src" -o "$out/$name.exr" --size 240x180 --threads 2 >/dev/null
  rm -f "$tmp/s.db"
  echo "rendered $s"
done
