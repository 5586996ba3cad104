#!/usr/bin/env bash
# Installs the dependencies (Debian 12 packages) and builds lpcal, optimized, into build/.
# Usage: scripts/build.sh [extra cmake args...]     BUILD_DIR=... to build elsewhere.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$BUILD_DIR" -j "${JOBS:-2}"
