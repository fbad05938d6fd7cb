#!/usr/bin/env bash
# Runs one npm-based interoperability test: installs DIR's pinned packages
# from its package-lock.json (npm ci, only when needed), then runs
# DIR/interop.js against doac. Skipped (77) without node/npm.
#   npm_interop.sh DIR PACKAGE DOAC_BINARY [WORK_DIR]
set -u
here=$(cd "${1:?usage: npm_interop.sh DIR PACKAGE DOAC_BINARY [WORK_DIR]}" && pwd)
package=${2:?usage: npm_interop.sh DIR PACKAGE DOAC_BINARY [WORK_DIR]}
doac=${3:?usage: npm_interop.sh DIR PACKAGE DOAC_BINARY [WORK_DIR]}
work=${4:-$here/work}
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node/npm not installed (apt-get install nodejs npm)"
  exit 77
fi
cd "$here" || exit 1
if [ ! -f "node_modules/$package/package.json" ] ||
   [ package-lock.json -nt node_modules/.package-lock.json ]; then
  if ! npm ci --prefer-offline --no-audit --no-fund --loglevel=error; then
    echo "SKIP: npm ci failed (offline and no cache?)"
    exit 77
  fi
fi
exec node interop.js "$doac" "$work"
