#!/usr/bin/env bash
# The foundation benchmarks on builtin:city at 1024x768: primary-ray
# throughput at 1 and 2 threads, and the spp and lod accuracy ladders. Writes
# docs/img/foundation_*.png and rewrites the '## Foundation' section
# of docs/BENCHMARKS.md (other sections are kept as they are).
#
#   bash bench/run_foundation.sh          # takes about two minutes on 2 cores
#   BOXWOOD=path/to/boxwood REPEATS=5 bash bench/run_foundation.sh
# (SIZE and DOC may be overridden too, for a quick check of the script.)
set -euo pipefail
cd "$(dirname "$0")/.."

BOXWOOD=${BOXWOOD:-build/bin/boxwood}
MICRO=${MICRO:-$(dirname "$(dirname "$BOXWOOD")")/bench/boxwood_micro}
REPEATS=${REPEATS:-3}
SCENE=builtin:city
SIZE=${SIZE:-1024x768}
DOC=${DOC:-docs/BENCHMARKS.md}
HEADING='## Foundation'

PREFIX=foundation
# shellcheck source=bench/report_lib.sh
source bench/report_lib.sh
bench_setup run_foundation

report throughput throughput "$SCENE" --size "$SIZE" --threads-list 1,2 --repeats "$REPEATS"
report spp spp "$SCENE" --size "$SIZE" --spp-list 1,4,16 --reference-spp 64 --repeats "$REPEATS"
report lod lod "$SCENE" --size "$SIZE" --lod-list 0,0.5,1,2,4 --reference-lod 0 --repeats "$REPEATS"
micro_cmd="$MICRO --benchmark_min_time=0.5"
if [ -x "$MICRO" ]; then $micro_cmd 2>/dev/null | grep -E '^(Benchmark|BM_|-)' >"$work/micro.txt"; fi

commit=$(commit_line)

{
  echo "$HEADING"
  echo
  echo "Produced by \`bash bench/run_foundation.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit."
  echo
  LOAD=$load bash bench/machine.sh
  echo
  echo "The machine is shared with other jobs and noisy: absolute times move from run to run."
  echo "Every time is the best of $REPEATS render(s); compare ratios within one table (one run),"
  echo "not numbers across runs or machines. Errors are exact: the renderer is deterministic,"
  echo "and each report checks that repeated renders give bit-identical images."
  echo
  figure throughput "Primary-ray throughput"
  echo "Primary-only is the rate of the search alone (one ray per pixel, no secondary rays);"
  echo "full shading adds the scene's shadow and reflection rays. The 2-thread row's speedup is"
  echo "the 2/1 ratio, measured in the same run with the thread counts interleaved. \"Cores busy\""
  echo "is CPU time over wall time: when it is well under the thread count, other jobs held the"
  echo "cores and the speedup says more about the machine's load than about the renderer."
  echo
  figure spp "Samples per pixel"
  echo "RMSE is against the 64-spp image (linear RGB, all channels): the cost of antialiasing."
  echo
  figure lod "Resolution clipping"
  echo "RMSE is against the unclipped image (\`--lod 0\`): what stopping the search at nodes under"
  echo "the given number of pixels costs in accuracy, and saves in time."
  echo
  if [ -s "$work/micro.txt" ]; then
    echo "### Micro-benchmarks (Google Benchmark, one thread)"
    echo
    echo '```sh'
    echo "$micro_cmd"
    echo '```'
    echo
    echo '```'
    cat "$work/micro.txt"
    echo '```'
    echo
  fi
} >"$work/section.md"

# Replace our section (from its heading to the next '## ' heading) or append it.
bash bench/replace_section.sh "$DOC" "$HEADING" "$work/section.md"
echo "run_foundation: wrote $DOC and docs/img/foundation_{throughput,spp,lod}.png" >&2
