#!/usr/bin/env bash
# Shared by the bench/run_*.sh scripts that turn `boxwood bench` reports into a
# section of docs/BENCHMARKS.md. Source it after setting BOXWOOD, PREFIX (the
# plots' name prefix, docs/img/PREFIX_NAME.png) and work (a scratch folder).

# The common start of a run script: the binary (built if missing), gnuplot,
# docs/img, a scratch folder `work` removed on exit, and `load`, the load
# average before the run.
bench_setup() {  # SCRIPT_NAME
  if [ ! -x "$BOXWOOD" ]; then bash tools/build.sh; fi
  command -v gnuplot >/dev/null || { echo "$1: gnuplot is missing (bash tools/setup.sh)" >&2; exit 1; }
  mkdir -p docs/img
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  load=$(cut -d' ' -f1-3 /proc/loadavg)
}

# Runs one report; its command, as run, goes into the doc above its table.
# A report with a plot gets --plot docs/img/PREFIX_NAME.png.
report() {  # NAME [--no-plot] ARGS...
  local name=$1
  shift
  local plot=(--plot "docs/img/${PREFIX}_$name.png")
  if [ "${1:-}" = --no-plot ]; then
    plot=()
    shift
  fi
  local cmd=("$BOXWOOD" bench "$@" "${plot[@]}")
  echo "bench: ${cmd[*]}" >&2
  "${cmd[@]}" >"$work/$name.md"
  printf '%s\n' "${cmd[*]}" >"$work/$name.cmd"
}

# A '### TITLE' subsection: the command, the table and, if drawn, the plot.
figure() {  # NAME TITLE
  echo "### $2"
  echo
  echo '```sh'
  cat "$work/$1.cmd"
  echo '```'
  echo
  cat "$work/$1.md"
  echo
  if [ -f "docs/img/${PREFIX}_$1.png" ] && grep -q -- '--plot' "$work/$1.cmd"; then
    echo "![$2](img/${PREFIX}_$1.png)"
    echo
  fi
}

# "abc1234", with a remark when the sources differ from it.
commit_line() {
  local commit
  commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  if [ -n "$(git status --porcelain -- base core scenes store frontend imageio service cmd bench 2>/dev/null)" ]; then
    commit="$commit (with uncommitted source changes)"
  fi
  echo "$commit"
}
