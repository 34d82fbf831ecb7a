#!/usr/bin/env bash
# Builds Diskify's libFuzzer targets (clang, ASan + UBSan, assertions on) and runs each one for
# SECONDS (default 60), one after the other, on one core.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (TARGET: obj off ply stl pipeline; default all)
# Environment: DISKIFY_FUZZ_BUILD (build folder, default build-fuzz), DISKIFY_FUZZ_CORPUS (where
# the inputs found are kept between runs, default $DISKIFY_FUZZ_BUILD/corpus), CXX (default
# clang++-14, or clang++).
# The seeds are the fixtures in every format (make_seeds), fuzz/seeds/ and the regression
# inputs tests/data/fuzz/. Any crash, leak, sanitizer report, timeout (> 10 s) or allocation over
# 512 MiB fails the script; the input is left in $DISKIFY_FUZZ_BUILD/crashes/TARGET/. Check it in
# under tests/data/fuzz/TARGET/ (test_fuzz_regressions.cpp replays it) with the fix.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ "${#targets[@]}" -gt 0 ] || targets=(obj off ply stl pipeline)
build="${DISKIFY_FUZZ_BUILD:-build-fuzz}"
corpus="${DISKIFY_FUZZ_CORPUS:-$build/corpus}"
cxx="${CXX:-}"
if [ -z "$cxx" ]; then
  if command -v clang++-14 > /dev/null; then cxx=clang++-14; else cxx=clang++; fi
fi
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# -O1 with line tables and assertions (Debug keeps them): fast enough to fuzz, readable traces.
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DDISKIFY_BUILD_FUZZERS=ON -DDISKIFY_BUILD_TOOLS=OFF \
  -DDISKIFY_BUILD_TESTS=OFF "${launcher[@]}" > /dev/null
cmake --build "$build" -j2
rm -rf "$build/seeds"
"$build/fuzz/make_seeds" "$build/seeds"

if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer  # readable stack traces
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=1"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-}:print_stacktrace=1:halt_on_error=1"
status=0
for t in "${targets[@]}"; do
  mkdir -p "$corpus/$t" "$build/crashes/$t"
  seeds=("$build/seeds/$t")
  for d in "fuzz/seeds/$t" "tests/data/fuzz/$t"; do
    [ -d "$d" ] && seeds+=("$d")
  done
  echo "fuzz.sh: fuzz_$t for $seconds s"
  log="$build/fuzz_$t.log"
  start=$(date +%s)
  if "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=512 -dict=fuzz/diskify.dict -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$t/" "$corpus/$t" "${seeds[@]}" > "$log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^stat::new_units_added|^#[0-9]+.*DONE" "$log" |
      sed "s/^/fuzz.sh:   /" || true
    # One line per run in $build/fuzz-stats.tsv: target, seconds, executions, inputs kept.
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    kept=$(find "$corpus/$t" -type f | wc -l)
    printf '%s\t%s\t%s\t%s\n' "$t" "$(($(date +%s) - start))" "${runs:-0}" "$kept" \
      >> "$build/fuzz-stats.tsv"
  else
    status=1
    echo "fuzz.sh: fuzz_$t FAILED; the input is in $build/crashes/$t/, the log in $log:"
    grep -E "ERROR|SUMMARY|fuzz_$t:|Test unit written|#0 |#1 |#2 |#3 " "$log" | head -40 || true
  fi
done
exit "$status"
