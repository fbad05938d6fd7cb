#!/usr/bin/env bash
# Configures and builds doac into ./build (Release). Extra args go to cmake.
#   BUILD_DIR=dir   build somewhere else
#   JOBS=N          parallel jobs (default: all cores)
#   TARGETS="doac"  build only these targets (default: everything, tests included)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
targets=()
for t in ${TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$BUILD_DIR" -j "$JOBS" "${targets[@]}"
