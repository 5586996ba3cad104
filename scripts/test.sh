#!/usr/bin/env bash
# Installs the dependencies, builds lpcal optimized (autodiff tests need -O2) and runs every
# test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "${JOBS:-2}"
