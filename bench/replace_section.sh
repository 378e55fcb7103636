#!/usr/bin/env bash
# Puts SECTION_FILE in place of the section of DOC that starts with the line
# HEADING (up to the next '## ' heading), or appends it; other sections stay.
#   bash bench/replace_section.sh docs/BENCHMARKS.md '## Title' section.md
set -euo pipefail
doc=$1 heading=$2 section=$3
if [ ! -f "$doc" ]; then
  printf '# Benchmarks\n\nMeasured figures of Boxwood, each with the command that produced it.\n\n' >"$doc"
fi
out=$(mktemp)
awk -v heading="$heading" -v section="$section" '
  function emit() { while ((getline line < section) > 0) print line; done = 1 }
  $0 == heading { emit(); skipping = 1; next }
  skipping && /^## / { skipping = 0 }
  !skipping { print; last = $0 }
  END { if (!done) { if (last != "") print ""; emit() } }
' "$doc" >"$out"
cat "$out" >"$doc"  # keeps the file's permissions
rm -f "$out"
