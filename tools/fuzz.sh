#!/usr/bin/env bash
# The libFuzzer targets (fuzz/): built with clang-14, ASan and UBSan in
# build-fuzz, each run from its seed corpus (fuzz/corpus/NAME, in the
# repository) plus what earlier runs found (build-fuzz/corpus/NAME). A crash,
# a sanitizer report, a leak or a timeout (30 s for one input: on a shared
# machine a starved run must not look like a hang) fails the run and leaves
# its input in build-fuzz/artifacts/ — make it a regression test
# (fuzz/regressions/NAME/, replayed by the suite's Fuzz.Replay.NAME).
#   bash tools/fuzz.sh                         # every target for 30 s (.ci/run)
#   SECONDS_EACH=3600 bash tools/fuzz.sh gltf  # a long run of one target
#   RUNS=1000000 SECONDS_EACH=3600 bash tools/fuzz.sh  # 10^6 executions each (or 1 h)
set -euo pipefail
cd "$(dirname "$0")/.."
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene bpt obj gltf record http)
seconds=${SECONDS_EACH:-30}
runs=${RUNS:--1}
jobs=${JOBS:-2}

cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DBOXWOOD_FUZZ=ON ${CMAKE_ARGS:-} >/dev/null
ninja -C build-fuzz -j"$jobs" "${targets[@]/#/fuzz_}"

mkdir -p build-fuzz/artifacts
status=0
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t"
  log="build-fuzz/fuzz_$t.log"
  limit=(-max_total_time="$seconds")
  [ "$runs" -gt 0 ] && limit+=(-runs="$runs")
  if ! UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
    "build-fuzz/bin/fuzz_$t" "${limit[@]}" -timeout="${TIMEOUT:-30}" -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/${t}-" \
    "build-fuzz/corpus/$t" "fuzz/corpus/$t" >"$log" 2>&1; then
    echo "fuzz: $t FAILED (see $log and build-fuzz/artifacts/)"
    tail -30 "$log"
    status=1
    continue
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1)
  echo "fuzz: $t ok: $execs executions, $cov, $ft, corpus $(ls "build-fuzz/corpus/$t" | wc -l) files"
done
exit $status
