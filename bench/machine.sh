#!/usr/bin/env bash
# Prints the markdown table of the machine a benchmark ran on, for
# docs/BENCHMARKS.md. LOAD is the load average taken before the run.
#   LOAD="$(cut -d' ' -f1-3 /proc/loadavg)" bash bench/machine.sh
set -euo pipefail
echo "| machine | |"
echo "| --- | --- |"
echo "| \`nproc\` | $(nproc) |"
echo "| CPU (\`lscpu\`) | $(lscpu | sed -n 's/^Model name: *//p' | head -1) |"
echo "| RAM | $(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo) |"
echo "| OS | $(. /etc/os-release && echo "$PRETTY_NAME"), $(uname -r) |"
echo "| load average before the run | ${LOAD:-unknown} |"
