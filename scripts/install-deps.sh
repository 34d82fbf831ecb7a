#!/usr/bin/env bash
# Installs the Debian 12 packages Diskify needs to build, test and run (clang-14 with its
# sanitizer and libFuzzer runtimes, libclang-rt-14-dev, and llvm-14's symbolizer for the fuzz
# targets of scripts/fuzz.sh).
# Usage: sudo scripts/install-deps.sh   (as root, no sudo needed)
set -euo pipefail
packages=(
  build-essential cmake ninja-build clang-format
  libopenmesh-dev libeigen3-dev libboost-graph-dev
  doctest-dev libcli11-dev nlohmann-json3-dev
  libtinygltf-dev libstb-dev
  clang-14 libclang-rt-14-dev llvm-14
)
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
