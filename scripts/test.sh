#!/usr/bin/env bash
# Builds Diskify and runs the test suite.
# Usage: scripts/test.sh [BUILD_DIR] [extra cmake arguments...]   (default BUILD_DIR: build)
# Set DISKIFY_SHARED_MESHES=/path/to/meshes to also sweep a folder of meshes.
# When Debian's Python 3 has numpy and pytest and pybind11 is installed (scripts/install-deps.sh),
# the Python module is built too and its pytest suites run as CTest tests, with Debian's
# /usr/bin/python3 (the one Blender runs); with Blender installed, so does the add-on's test.
# -DDISKIFY_BUILD_PYTHON=OFF among the extra arguments turns that off.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
shift || true
python=()
if [ -f /usr/lib/cmake/pybind11/pybind11Config.cmake ] &&
  /usr/bin/python3 -c "import numpy, pytest" 2> /dev/null; then
  python=(-DDISKIFY_BUILD_PYTHON=ON -DPython3_EXECUTABLE=/usr/bin/python3)
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${python[@]}" "$@"
cmake --build "$build" -j2
# DISKIFY_CTEST_EXCLUDE: a regular expression of test names to skip (CI's sanitizer run).
if [ -n "${DISKIFY_CTEST_EXCLUDE:-}" ]; then
  ctest --test-dir "$build" --output-on-failure -j2 -E "$DISKIFY_CTEST_EXCLUDE"
else
  ctest --test-dir "$build" --output-on-failure -j2
fi
