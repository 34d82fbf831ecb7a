#!/usr/bin/env bash
# Builds Diskify and runs the test suite.
# Usage: scripts/test.sh [BUILD_DIR] [extra cmake arguments...]   (default BUILD_DIR: build)
# Set DISKIFY_SHARED_MESHES=/path/to/meshes to also sweep a folder of meshes.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
shift || true
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j2
ctest --test-dir "$build" --output-on-failure -j2
