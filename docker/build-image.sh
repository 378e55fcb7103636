#!/usr/bin/env bash
# Builds Boxwood's image on this machine without any registry, and checks it
# (docs/DEPLOY.md, "The image"):
#   sudo docker/build-image.sh [TAG]        # default localhost/boxwood:latest
# 1. A Debian 12 base made here: `mmdebstrap --variant=minbase bookworm`,
#    imported with `podman import` (kept as localhost/boxwood-base:bookworm).
# 2. `podman build --isolation chroot` of docker/Containerfile's runtime stage
#    (--format docker, which keeps the HEALTHCHECK).
# 3. The image mounted (`podman image mount`) and its binary run under chroot
#    as the image's user — `podman run` needs cgroups this VM lacks: --version,
#    a PNG and an EXR render, and `serve` answering the image's HEALTHCHECK.
# The log is build/image-build.log. Needs root, podman and mmdebstrap
# (tools/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
TAG=${1:-localhost/boxwood:latest}
BASE=localhost/boxwood-base:bookworm
mkdir -p build
LOG=build/image-build.log
exec > >(tee "$LOG") 2>&1
start=$(date +%s)
say() { echo "== $(date +%H:%M:%S) $*"; }
[ "$(id -u)" -eq 0 ] || { echo "build-image.sh: run it as root (podman image mount, chroot)" >&2; exit 1; }
for p in podman mmdebstrap; do
  command -v $p >/dev/null || { echo "build-image.sh: $p is missing (tools/setup.sh)" >&2; exit 1; }
done

if ! podman image exists "$BASE"; then
  say "base: mmdebstrap --variant=minbase bookworm"
  tar=$(mktemp --suffix=.tar)
  mmdebstrap --variant=minbase bookworm "$tar"
  podman import "$tar" "$BASE"
  rm -f "$tar"
fi
say "base: $BASE ($(podman image inspect --format '{{.Size}}' "$BASE") bytes)"

say "build: podman build --isolation chroot --target runtime"
podman build --isolation chroot --format docker --build-arg BASE="$BASE" \
  --target runtime -f docker/Containerfile -t "$TAG" .

say "check: the mounted image under chroot"
root=$(podman image mount "$TAG")
work=$(mktemp -d)
chown 10001:10001 "$work"
server=""
cleanup() {
  [ -n "$server" ] && kill "$server" 2>/dev/null
  for m in data dev proc; do umount "$root/$m" 2>/dev/null || true; done
  podman image unmount "$TAG" >/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
mount --bind "$work" "$root/data"
mount --bind /dev "$root/dev"
mount -t proc proc "$root/proc"
in_image() { chroot --userspec=10001:10001 "$root" /usr/bin/env -i HOME=/data PATH=/opt/boxwood/bin:/usr/bin:/bin "$@"; }
in_image boxwood --version
in_image bash -c 'cd /data && boxwood render builtin:city -o city.png --size 320x240 && boxwood render builtin:city -o city.exr --size 320x240'
ls -l "$work"
port=18080
in_image boxwood serve --host 127.0.0.1 --port $port >"$work/serve.log" 2>&1 &
server=$!
for _ in $(seq 100); do grep -q listening "$work/serve.log" 2>/dev/null && break; sleep 0.1; done
# The image's own HEALTHCHECK command (["CMD", "bash", "-c", SCRIPT]), on this port.
health=$(podman image inspect --format '{{json .Config.Healthcheck.Test}}' "$TAG")
echo "HEALTHCHECK $health"
script=$(jq -r '.[3]' <<<"$health" | sed "s/8080/$port/")
in_image bash -c "$script" && echo "healthcheck: healthy"
kill "$server"; wait "$server" || true; server=""

size=$(podman image inspect --format '{{.Size}}' "$TAG")
say "done: $TAG, $((size / 1000000)) MB, $(($(date +%s) - start)) s, user $(podman image inspect --format '{{.Config.User}}' "$TAG"), exposes $(podman image inspect --format '{{json .Config.ExposedPorts}}' "$TAG")"
