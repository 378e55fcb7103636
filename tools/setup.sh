#!/usr/bin/env bash
# Installs every Debian 12 package Boxwood needs to build, test and benchmark.
# Idempotent: when everything is present it touches nothing (no apt-get update).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format
  libopenvdb-dev libopenvdb-tools libboost-iostreams-dev
  libblosc-dev zlib1g-dev  # scenes/vdb_file.cpp reads .vdb files without OpenVDB
  libopenimageio-dev openimageio-tools libpng-dev
  libglm-dev libcpp-httplib-dev libsqlite3-dev sqlite3 libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev
  gnuplot-nox time
  libjs-leaflet libjs-chart.js chromium chromium-driver wrk  # serve: the viewer, its browser test, its load test
  jq  # bench/store_bench.sh reads the stats JSON
  libtinyobjloader-dev libtinygltf-dev libstb-dev  # mesh import (stb_image for tinygltf's header)
  libembree-dev  # bench/boxwood_mesh_race only
  povray  # bench/boxwood_pov_race only: the bicubic-patch race
  nginx slurm-wlm munge iproute2 curl  # deployment tests and benches: replicas behind nginx, a Slurm cluster of one node
  podman mmdebstrap  # docker/build-image.sh only (the container image, built without a registry)
  clang-14 libclang-rt-14-dev  # tools/fuzz.sh: libFuzzer, ASan and UBSan runtimes
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
