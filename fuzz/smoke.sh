#!/bin/sh
# CI's short run of every fuzz target (ctest fuzz_smoke): builds them into
# OUT_DIR and runs each for a few thousand inputs from its seeds.
#   fuzz/smoke.sh OUT_DIR [RUNS]
# Exits 77 (skipped) when clang's libFuzzer is not installed.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=$1
runs=${2:-3000}
command -v clang++ >/dev/null 2>&1 || { echo "fuzz_smoke: no clang++"; exit 77; }
"$root/fuzz/build.sh" "$out" >/dev/null
FUZZ_OUT=$out exec "$root/fuzz/run.sh" --runs "$runs"
