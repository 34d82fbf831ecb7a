#!/usr/bin/env bash
# Installs the Debian 12 packages Diskify needs to build, test and run: the Python module's
# (pybind11, numpy, pytest, Dask for diskify.batch) and the fuzz targets' (clang-14 with its
# sanitizer and libFuzzer runtimes, libclang-rt-14-dev, llvm-14's symbolizer, and libomp-14-dev,
# the OpenMP runtime clang links the library's threads with, for
# scripts/fuzz.sh) included.
# Usage: sudo scripts/install-deps.sh [--blender]   (as root, no sudo needed)
#   --blender  also Debian's Blender 3.4 (about 130 packages, 0.9 GB), for the add-on's test
set -euo pipefail
packages=(
  build-essential cmake ninja-build clang-format
  libopenmesh-dev libeigen3-dev libboost-graph-dev
  doctest-dev libcli11-dev nlohmann-json3-dev
  libtinygltf-dev libstb-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-distributed
  python3-setuptools python3-wheel python3-pip python3-venv
  clang-14 libclang-rt-14-dev llvm-14 libomp-14-dev
)
for arg in "$@"; do
  case "$arg" in
    --blender) packages+=(blender) ;;
    *) echo "install-deps: unknown argument '$arg' (expected --blender)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
