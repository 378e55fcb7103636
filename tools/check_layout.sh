#!/usr/bin/env bash
# The dependency rule of docs/ARCHITECTURE.md ("Who may include whom"): each
# room includes only rooms before it. Prints every include that breaks it and
# exits 1 if there is one. Run by the test suite (Layout.IncludesFollowTheRule).
set -euo pipefail
cd "$(dirname "$0")/.."
# room: the rooms it may include (besides itself)
declare -A allowed=(
  [base]=""
  [core]="base"
  [scenes]="base core"
  [store]="base core"
  [frontend]="base core scenes store"
  [imageio]="base core"
  [service]="base core scenes store frontend imageio"
  [bench/report]="base core"
  [cmd]="base core scenes store frontend imageio service bench"
)
bad=0
for room in "${!allowed[@]}"; do
  while IFS=: read -r file _ include; do
    target=$(echo "$include" | sed -E 's/.*#include "([a-z_]+)\/.*/\1/')
    [ "$target" = "${room%%/*}" ] && continue
    case " ${allowed[$room]} " in *" $target "*) continue ;; esac
    echo "$file: includes $target/, which $room/ may not (docs/ARCHITECTURE.md)"
    bad=1
  done < <(grep -rnE '^#include "[a-z_]+/' "$room" --include='*.h' --include='*.cpp' --include='*.in' || true)
done
exit $bad
