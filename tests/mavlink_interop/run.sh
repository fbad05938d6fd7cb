#!/bin/sh
# MAVLink interop test: doac's codec against node-mavlink (pinned in
# package-lock.json). Usage: run.sh DOAC_BINARY WORK_DIR
# Exit 0 pass, 1 fail, 77 skipped (no node/npm, or the packages can't be installed).
here=$(cd "$(dirname "$0")" && pwd)
exec "$here/../npm_interop.sh" "$here" node-mavlink "$@"
