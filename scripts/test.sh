#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds doac and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
cd "${BUILD_DIR:-build}"
# In parallel: every test has its own scratch folder (slurm_batch runs alone).
ctest -j"$(nproc)" --output-on-failure --timeout 600
