#!/usr/bin/env bash
# Writes the nginx configuration for Boxwood replicas (docker/nginx.conf.in)
# to stdout.
#   docker/nginx-conf.sh --listen [ADDR:]PORT [--primary HOST:PORT] [--workers N]
#                        [--cache-mb MB] [--access-log FILE] [--error-log FILE] HOST:PORT...
# The replicas are listed in order (replica K is the K-th, from 0); the
# primary, which applies edits, is the first unless --primary says otherwise.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
listen="" primary="" workers=auto cache_mb=1024 access_log=off error_log=error.log
replicas=()
while [ $# -gt 0 ]; do
  case $1 in
    --listen) listen=$2; shift 2 ;;
    --primary) primary=$2; shift 2 ;;
    --workers) workers=$2; shift 2 ;;
    --cache-mb) cache_mb=$2; shift 2 ;;
    --access-log) access_log="$2 boxwood"; shift 2 ;;
    --error-log) error_log=$2; shift 2 ;;
    -*) echo "nginx-conf.sh: unknown option $1" >&2; exit 2 ;;
    *) replicas+=("$1"); shift ;;
  esac
done
if [ -z "$listen" ] || [ ${#replicas[@]} -eq 0 ]; then
  echo "usage: nginx-conf.sh --listen [ADDR:]PORT [--primary HOST:PORT] [--workers N] [--cache-mb MB] [--access-log FILE] [--error-log FILE] HOST:PORT..." >&2
  exit 2
fi
for r in "${replicas[@]}" ${primary:+"$primary"}; do
  [[ $r =~ ^[A-Za-z0-9._-]+:[0-9]+$ ]] || { echo "nginx-conf.sh: '$r' is not HOST:PORT" >&2; exit 2; }
done
[[ $listen =~ ^([0-9.]+:)?[0-9]+$ ]] || { echo "nginx-conf.sh: --listen '$listen' is not [ADDR:]PORT" >&2; exit 2; }
primary=${primary:-${replicas[0]}}

servers="" upstreams="" locations=""
for k in "${!replicas[@]}"; do
  r=${replicas[$k]}
  servers+="    server $r max_fails=1 fail_timeout=5s;"$'\n'
  upstreams+="  upstream boxwood_replica_$k {"$'\n'"    server $r max_fails=0;"$'\n'"  }"$'\n'
  for what in healthz metrics; do
    locations+="    location = /replicas/$k/$what {"$'\n'
    locations+="      proxy_pass http://boxwood_replica_$k/$what;"$'\n'
    locations+="      proxy_next_upstream off;"$'\n'
    locations+="    }"$'\n'
  done
done

# Placeholders alone on a line are replaced by blocks, the others in place.
SERVERS=${servers%$'\n'} REPLICA_UPSTREAMS=${upstreams%$'\n'} REPLICA_LOCATIONS=${locations%$'\n'} \
awk -v listen="$listen" -v primary="$primary" -v workers="$workers" -v cache_mb="$cache_mb" \
    -v access_log="$access_log" -v error_log="$error_log" '
  /^@SERVERS@$/ { print ENVIRON["SERVERS"]; next }
  /^@REPLICA_UPSTREAMS@$/ { print ENVIRON["REPLICA_UPSTREAMS"]; next }
  /^@REPLICA_LOCATIONS@$/ { print ENVIRON["REPLICA_LOCATIONS"]; next }
  {
    gsub(/@LISTEN@/, listen); gsub(/@PRIMARY@/, primary); gsub(/@WORKERS@/, workers)
    gsub(/@CACHE_MB@/, cache_mb); gsub(/@ACCESS_LOG@/, access_log); gsub(/@ERROR_LOG@/, error_log)
    print
  }' "$here/nginx.conf.in"
