#!/usr/bin/env bash
# The sanitizer passes our standards ask for before an issue touching memory or
# threads is resolved: ASan+UBSan over the whole suite, TSan over the tests of
# the concurrent parts (rendering threads, the working set, the store, the tile
# service). Not part of tools/test.sh: each pass is a full build (~10 min on
# 2 cores) and runs several times slower than the plain suite.
#   bash tools/sanitize.sh            # both
#   bash tools/sanitize.sh address    # or: thread
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
jobs=${JOBS:-2}

if [ "$which" = all ] || [ "$which" = address ]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBOXWOOD_SANITIZE=address,undefined >/dev/null
  ninja -C build-asan -j"$jobs"
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
    ctest --test-dir build-asan -j"$jobs" --timeout 900 --output-on-failure
fi
if [ "$which" = all ] || [ "$which" = thread ]; then
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBOXWOOD_SANITIZE=thread >/dev/null
  ninja -C build-tsan -j"$jobs"
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tools/tsan.supp" \
    ctest --test-dir build-tsan -j"$jobs" --timeout 900 --output-on-failure \
    -R 'Serve|WorkingSet|Determinism|Store|Patches|Etag|TileMath|Lru|Vdb'
fi
