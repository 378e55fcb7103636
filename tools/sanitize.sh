#!/usr/bin/env bash
# The sanitizer passes: ASan+UBSan over the whole suite, TSan over the tests of
# the concurrent parts (ctest label `concurrent`: rendering threads, the working
# set, the store, the tile service). Each is a build of its own (build-asan,
# build-tsan) with assertions on, so the debug checks of the code's invariants
# run too. .ci/run runs the address pass; both before resolving anything that
# touches memory or threads.
#   bash tools/sanitize.sh            # both
#   bash tools/sanitize.sh address    # or: thread
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
jobs=${JOBS:-2}

# -O1 -g1: what the sanitizers' own documentation advises, with line tables for
# their reports; it halves the compile time of -O2 -g, which was most of the
# address pass (20 of 27 minutes on 2 cores). The bench programs are not built:
# no test runs them. _GLIBCXX_ASSERTIONS bounds-checks the standard containers'
# operator[], front() and back(), which ASan misses inside a vector's capacity.
configure() {  # DIR SANITIZERS
  cmake -S . -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -D_GLIBCXX_ASSERTIONS" -DBOXWOOD_SANITIZE="$2" \
    -DBOXWOOD_BENCH_PROGRAMS=OFF >/dev/null
  ninja -C "$1" -j"$jobs"
}

if [ "$which" = all ] || [ "$which" = address ]; then
  configure build-asan address,undefined
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
    ctest --test-dir build-asan -j"$jobs" --timeout 900 --output-on-failure
fi
if [ "$which" = all ] || [ "$which" = thread ]; then
  configure build-tsan thread
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tools/tsan.supp" \
    ctest --test-dir build-tsan -j"$jobs" --timeout 900 --output-on-failure -L concurrent
fi
