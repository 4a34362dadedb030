#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CMake option SP_SANITIZE) in its
# own build directory: scripts/sanitize.sh [ctest args...]
#   SP_ASAN_BUILD_DIR (default build-asan), SP_JOBS compile / test jobs (default: all cores).
# Any sanitizer report fails its test: UBSan halts on the first error, LeakSanitizer is on. The Python
# module is left out (Debian's python3 would need the ASan runtime preloaded) and so are the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${SP_ASAN_BUILD_DIR:-build-asan}
JOBS=${SP_JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DSP_SANITIZE=ON -DSP_BUILD_BENCHMARKS=OFF \
  -DSP_BUILD_PYTHON=OFF >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"
cd "$BUILD_DIR"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
ctest --output-on-failure -j"$JOBS" "$@"
