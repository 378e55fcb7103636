#!/usr/bin/env bash
# The nginx front's entry point in a container: the configuration for the
# replicas named on the command line (docker/nginx-conf.sh's arguments), then
# nginx in the foreground, its errors on stderr.
set -euo pipefail
prefix=${BOXWOOD_FRONT_DIR:-/var/cache/boxwood-front}
mkdir -p "$prefix"
bash /etc/boxwood/nginx-conf.sh --error-log stderr "$@" >"$prefix/nginx.conf"
exec nginx -p "$prefix" -c "$prefix/nginx.conf" -e stderr -g 'daemon off;'
