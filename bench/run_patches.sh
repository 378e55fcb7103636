#!/usr/bin/env bash
# The lazy-expansion benchmarks: what keeping expansions is worth
# (object-space coherence) on the teapot and the forest, with the share of the
# time spent subdividing, and the teapot's tolerance ladder. Writes
# docs/img/patches_tol.png and rewrites the '## Lazy expansion: patches and
# trees' section of docs/BENCHMARKS.md.
#
#   bash bench/run_patches.sh          # takes about five minutes on 2 cores
#   BOXWOOD=path/to/boxwood REPEATS=5 SIZE=320x240 bash bench/run_patches.sh
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-build/bin/boxwood}
REPEATS=${REPEATS:-3}
SIZE=${SIZE:-640x480}
DOC=${DOC:-docs/BENCHMARKS.md}
HEADING='## Lazy expansion: patches and trees'

PREFIX=patches
# shellcheck source=bench/report_lib.sh
source bench/report_lib.sh
bench_setup run_patches

report coherence --no-plot coherence builtin:teapot --size "$SIZE" --threads 1 --repeats "$REPEATS"
report coherence_forest --no-plot coherence scenes/forest.json --size "$SIZE" --threads 1 \
  --repeats "$REPEATS"
report tol tol builtin:teapot --size "$SIZE" --tol-list 8,4,2,1,0.5,0.25 --reference-tol 0.1 \
  --threads 2 --repeats "$REPEATS"

{
  echo "$HEADING"
  echo
  echo "Produced by \`bash bench/run_patches.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(commit_line)."
  echo
  LOAD=$load bash bench/machine.sh
  echo
  echo "Every time is the best of $REPEATS render(s) of one process, compare ratios within one"
  echo "table. The images of every pair of rows that must agree are checked bit for bit."
  echo
  figure coherence "Object-space coherence: the teapot"
  echo "Row 1 keeps every expansion in the working set (unlimited budget), so neighbouring rays"
  echo "reuse the sub-patches their neighbours made; row 0 (\`render --discard-expansions\`)"
  echo "throws each away once its ray is done, so every ray subdivides from the patch down."
  echo "The paper reports about 100:1 for bicubic surfaces and a split of about 40 % search and"
  echo "40 % subdivision; the subdivision share here is the expanders' time over the render's."
  echo "The split matches the paper's; the ratio does not, because \`--tol 0.5\` subdivides until"
  echo "a sub-patch is under half a pixel, so each leaf serves about one ray and keeping"
  echo "expansions saves only the levels above the leaves, which neighbouring rays share. The"
  echo "first kept render of a process is several times slower than the next ones (fresh heap"
  echo "pages are first touched one by one, which is expensive in this VM; with"
  echo "\`GLIBC_TUNABLES=glibc.malloc.hugetlb=1\` much less so): the best of 3 is the warm heap a"
  echo "long-running server has."
  echo
  figure coherence_forest "Object-space coherence: the forest (procedural trees)"
  echo "The trees share their branch variants, so kept, the whole forest is a few dozen"
  echo "expansions; discarded, every ray rebuilds the branches it passes through."
  echo
  figure tol "Subdivision tolerance: error against time"
  echo "RMSE and pixels off are against the \`--tol 0.1\` image; silhouette off counts pixels"
  echo "covered (coverage >= 1/2) in one image and not the other, over those covered in the"
  echo "reference. A sub-patch stops subdividing once its box is under \`--tol\` pixel"
  echo "footprints; between, the point-box carries the normal at the sub-patch's centre, which is"
  echo "what the RMSE mostly measures."
  echo
} >"$work/section.md"

bash bench/replace_section.sh "$DOC" "$HEADING" "$work/section.md"
echo "run_patches: wrote $DOC and docs/img/patches_tol.png" >&2
