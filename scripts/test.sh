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
# DISKIFY_CTEST_EXCLUDE: a regular expression of test names to skip (CI's sanitizer run).
if [ -n "${DISKIFY_CTEST_EXCLUDE:-}" ]; then
  ctest --test-dir "$build" --output-on-failure -j2 -E "$DISKIFY_CTEST_EXCLUDE"
else
  ctest --test-dir "$build" --output-on-failure -j2
fi
