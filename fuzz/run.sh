#!/bin/sh
# Runs fuzz targets from their seed corpora (fuzz/corpus_<name>/, the MAVLink
# one in fuzz/corpus/) on one core each, in turn, and prints one line per
# target: executions, seconds, and whether anything was found. New inputs go
# to build-fuzz/corpus_<name>/, crashes, leaks and timeouts to build-fuzz/.
#   fuzz/run.sh [SECONDS] [TARGET...]        (default 300 s, every target)
#   fuzz/run.sh --runs N [TARGET...]         stop each after N executions
# FUZZ_MAX_LEN sets the longest input (default 4096 bytes).
# Exits 1 when a target found something.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
limit="-max_total_time=${1:-300}"
if [ "${1:-}" = "--runs" ]; then
  limit="-runs=$2"
  shift 2
elif [ $# -gt 0 ]; then
  shift
fi
all="mavlink_decode_fuzz arsdk_decode_fuzz http_head_fuzz srt_parse_fuzz trace_read_fuzz config_fuzz wildbridge_fuzz"
targets=${*:-$all}
out=${FUZZ_OUT:-$root/build-fuzz}
for t in $targets; do
  case " $all " in *" $t "*) ;; *) echo "fuzz/run.sh: unknown target $t (one of: $all)" >&2; exit 2 ;; esac
  [ -x "$out/$t" ] || "$root/fuzz/build.sh" "$out" >/dev/null
done
status=0
for t in $targets; do
  name=${t%_fuzz}
  name=${name%_decode}
  name=${name%_parse}
  name=${name%_read}
  seeds=$root/fuzz/corpus_$name
  [ "$t" = mavlink_decode_fuzz ] && seeds=$root/fuzz/corpus
  work=$out/corpus_$name
  mkdir -p "$work" "$out/findings"
  log=$out/$t.log
  start=$(date +%s)
  # libFuzzer's own default: a MAVLink or ARSDK frame, an HTTP head or a
  # trace line is far shorter, and long inputs cut executions per second
  # (mavlink: 8 k/s at 65536, 14 k/s at 512 on a loaded core).
  max_len=${FUZZ_MAX_LEN:-4096}
  if (cd "$out/findings" && "$out/$t" "$limit" -max_len=$max_len -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 "$work" "$seeds") >"$log" 2>&1; then
    found=none
  else
    found="FOUND (see $log)"
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  echo "$t: ${runs:-0} executions in $(( $(date +%s) - start )) s, findings: $found"
done
exit $status
