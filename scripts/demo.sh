#!/usr/bin/env bash
# Sets up, builds and flies a simulated mission on built-in defaults:
# captures, events.csv, a trajectory picture and a report land in ./out/demo.
# Builds only the `doac` binary; scripts/test.sh builds the tests too.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
t0=$(date +%s)
scripts/setup.sh
t1=$(date +%s)
BUILD_DIR="$BUILD_DIR" TARGETS=doac scripts/build.sh
t2=$(date +%s)
OUT=${OUT:-out/demo}
# A five-minute survey of the built-in 12-zebra herd (the default flight is 120 s).
"$BUILD_DIR/doac" sim --duration 300 --out "$OUT" "$@"
t3=$(date +%s)
echo "demo: report at $OUT/report.md"
echo "demo: set-up $((t1 - t0)) s, build $((t2 - t1)) s, mission $((t3 - t2)) s"
