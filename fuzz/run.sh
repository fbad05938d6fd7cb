#!/bin/sh
# Runs a decoder fuzzer for SECONDS (default 300) on one core from its seed
# corpus; new inputs go to build-fuzz/corpus[-arsdk], crashes to build-fuzz/.
#   fuzz/run.sh [SECONDS] [mavlink_decode_fuzz | arsdk_decode_fuzz]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-300}
target=${2:-mavlink_decode_fuzz}
case "$target" in
  mavlink_decode_fuzz) seeds=$root/fuzz/corpus; work=corpus ;;
  arsdk_decode_fuzz) seeds=$root/fuzz/corpus_arsdk; work=corpus_arsdk ;;
  *) echo "fuzz/run.sh: unknown target $target" >&2; exit 2 ;;
esac
bin=$root/build-fuzz/$target
[ -x "$bin" ] || "$root/fuzz/build.sh" >/dev/null
mkdir -p "$root/build-fuzz/$work"
cd "$root/build-fuzz"
exec "$bin" -max_total_time="$secs" -max_len=1024 -print_final_stats=1 \
  "$work" "$seeds"
