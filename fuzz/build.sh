#!/bin/sh
# Builds the decoder fuzz targets with clang + libFuzzer + ASan/UBSan.
# Not part of the CMake build. Output: build-fuzz/mavlink_decode_fuzz and
# build-fuzz/arsdk_decode_fuzz
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build-fuzz}
mkdir -p "$out"
flags="-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined"
clang++ $flags -I"$root/src" "$root/fuzz/mavlink_decode_fuzz.cc" "$root/src/mavlink/wire.cc" \
  "$root/src/mavlink/messages.cc" -o "$out/mavlink_decode_fuzz"
clang++ $flags -I"$root/src" "$root/fuzz/arsdk_decode_fuzz.cc" "$root/src/arsdk/wire.cc" \
  "$root/src/arsdk/messages.cc" "$root/src/arsdk/endpoint.cc" -o "$out/arsdk_decode_fuzz"
echo "$out/mavlink_decode_fuzz"
echo "$out/arsdk_decode_fuzz"
