#!/usr/bin/env bash
# The whole test suite: installs missing packages (with the Python training stack), builds (Release) and
# runs every test with CTest, the pytest suite of training/ included.
# Usage: scripts/test.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --with-python  # the training tests (pytest) are part of the suite
BUILD_DIR=${SP_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
cd "$BUILD_DIR"
ctest --output-on-failure -j"$(nproc)" "$@"
