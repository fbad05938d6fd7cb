#!/bin/sh
# Builds every fuzz target with clang + libFuzzer + ASan/UBSan (leaks
# included). Not part of the CMake build; fuzz/run.sh builds on first use.
#   fuzz/build.sh [OUT_DIR]      (default build-fuzz/)
# Prints the path of each binary it built.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build-fuzz}
mkdir -p "$out"
flags="-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined"
inc="-I$root/src -I/usr/include/eigen3"
s=$root/src

# target: its sources (besides fuzz/TARGET.cc) and libraries
build() {
  name=$1
  shift
  # shellcheck disable=SC2086
  clang++ $flags $inc "$root/fuzz/$name.cc" "$@" -o "$out/$name"
  echo "$out/$name"
}

build mavlink_decode_fuzz "$s/mavlink/wire.cc" "$s/mavlink/messages.cc" &
build arsdk_decode_fuzz "$s/arsdk/wire.cc" "$s/arsdk/messages.cc" "$s/arsdk/endpoint.cc" &
build http_head_fuzz "$s/ui/http_head.cc" &
wait
build srt_parse_fuzz "$s/media/srt.cc" "$s/core/atomic_file.cc" "$s/core/sanitize.cc" \
  "$s/core/types.cc" &
build trace_read_fuzz "$s/media/trace.cc" "$s/core/config.cc" "$s/core/config_schema.cc" \
  "$s/core/closest_name.cc" "$s/core/atomic_file.cc" "$s/core/sanitize.cc" "$s/core/types.cc" \
  "$s/core/text.cc" \
  -lyaml-cpp &
build config_fuzz "$s/core/config.cc" "$s/core/config_schema.cc" "$s/core/closest_name.cc" \
  "$s/core/atomic_file.cc" "$s/core/types.cc" "$s/core/text.cc" -lyaml-cpp &
wait
build wildbridge_fuzz "$s/wildbridge/telemetry.cc" "$s/wildbridge/http.cc" "$s/wildbridge/net.cc" \
  "$s/wildbridge/discovery.cc"
