#!/bin/sh
# ARSDK interop test: doac's codec, link and simulated Anafi against
# node-bebop (pinned in package-lock.json). Usage: run.sh DOAC_BINARY WORK_DIR
# Exit 0 pass, 1 fail, 77 skipped (no node/npm, or the packages can't be installed).
set -u
here=$(cd "$(dirname "$0")" && pwd)
doac=${1:?usage: run.sh DOAC_BINARY WORK_DIR}
work=${2:-$here/work}
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed (apt-get install nodejs npm)"
  exit 77
fi
cd "$here" || exit 1
if [ ! -f node_modules/node-bebop/package.json ] ||
   [ package-lock.json -nt node_modules/.package-lock.json ]; then
  if ! npm ci --prefer-offline --no-audit --no-fund --loglevel=error; then
    echo "SKIP: npm ci failed (offline and no cache?)"
    exit 77
  fi
fi
exec node interop.js "$doac" "$work"
