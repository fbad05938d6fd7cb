#!/usr/bin/env bash
# The perception rows of the README's performance table, measured in one run.
#
#   bench/perf_table.sh [DOAC] [BEFORE_DOAC]
#
# DOAC defaults to build/doac. With BEFORE_DOAC (the doac binary of an older
# build) every row runs with both binaries, interleaved round by round, and
# the table shows them side by side; a row whose flags the older binary lacks
# shows "-". ROUNDS (default 3) rounds; each figure is the median over them.
# Models have random weights (doac make-models); the 4K clip (120 frames,
# 30 fps, H.264) pans and zooms across the real drone frame
# ../shared/data/aerial/mixed_herd6.jpg (see its ATTRIBUTION.md), or across a
# test pattern when that file is missing. Needs ffmpeg and jq.
set -euo pipefail
cd "$(dirname "$0")/.."
DOAC=$(realpath "${1:-build/doac}")
BEFORE=${2:+$(realpath "$2")}
ROUNDS=${ROUNDS:-3}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

"$DOAC" make-models --out "$WORK/m" >/dev/null
M=$WORK/m
AERIAL=../shared/data/aerial/mixed_herd6.jpg
if [ -f "$AERIAL" ]; then
  SRC=(-loop 1 -i "$AERIAL")
else
  SRC=(-f lavfi -i "testsrc2=s=4608x2592:r=30")
fi
ffmpeg -loglevel error -y "${SRC[@]}" -vf \
  "scale=4608:2592,zoompan=z='1+0.002*on':x='iw/2-(iw/zoom/2)+on*2':y='ih/2-(ih/zoom/2)':d=1:s=3840x2160:fps=30" \
  -frames:v 120 -c:v libx264 -preset veryfast -pix_fmt yuv420p "$WORK/clip.mp4"

# median of numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) print "-"; else print a[int((NR+1)/2)]}'; }

# bench BIN JQ_FIELD ARGS...: one doac bench run, the field's median in ms
bench() {
  local bin=$1 field=$2
  shift 2
  "$bin" bench --runs 20 "$@" 2>/dev/null |
    jq -r "if .ms.$field then .ms.$field.median else .$field end" 2>/dev/null || echo "-"
}

# trace BIN ARGS...: frames/s of a trace of the clip, wall clock, loading included
trace() {
  local bin=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  if ! "$bin" trace "$WORK/clip.mp4" -q -o "$WORK/t.jsonl" "$@" >/dev/null 2>&1; then
    echo "-"
    return
  fi
  t1=$(date +%s.%N)
  local n
  n=$(($(wc -l <"$WORK/t.jsonl") - 1))
  awk -v n="$n" -v a="$t0" -v b="$t1" 'BEGIN {printf "%.2f\n", n / (b - a)}'
}

ROWS=(
  "YOLO11n at 640, 4K frame, default (auto), ms|bench detector --detector $M/yolo11n_random.torchscript"
  "YOLO11n, --precision fp32, ms|bench detector --detector $M/yolo11n_random.torchscript --precision fp32"
  "YOLO11n, --optimize, ms|bench detector --detector $M/yolo11n_random.torchscript --optimize"
  "ViT-S/14 pose, native .pth, 1 crop, default (auto), ms|bench crop_pose --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pth"
  "ViT-S/14 pose, native .pth, --precision fp32, ms|bench crop_pose --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pth --precision fp32"
  "ViT-S/14 pose, TorchScript .pt (fp32), 1 crop, ms|bench crop_pose --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pt"
  "ViT-S/14 pose, native int8, 1 crop, ms|bench crop_pose --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pth --precision int8"
  "ViT-S/14 pose, native bf16, 1 crop, ms|bench crop_pose --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pth --precision bf16"
  "models loaded, detector + pose, default, ms|bench load_ms --detector $M/yolo11n_random.torchscript --pose $M/vit_s14_pose_random.pth"
  "trace 4K clip, YOLO11n + ViT-S/14 (1 crop/frame), default, frames/s|trace --detector $M/yolo11n_boxes.torchscript --pose $M/vit_s14_pose_random.pth"
  "the same, --precision fp32, frames/s|trace --detector $M/yolo11n_boxes.torchscript --pose $M/vit_s14_pose_random.pth --precision fp32"
  "the same, --pipeline serial, frames/s|trace --detector $M/yolo11n_boxes.torchscript --pose $M/vit_s14_pose_random.pth --pipeline serial"
  "the same, --precision int8, frames/s|trace --detector $M/yolo11n_boxes.torchscript --pose $M/vit_s14_pose_random.pth --precision int8"
)

declare -A NOW OLD
for ((r = 0; r < ROUNDS; r++)); do
  for i in "${!ROWS[@]}"; do
    IFS='|' read -r _ cmd <<<"${ROWS[$i]}"
    # shellcheck disable=SC2086
    NOW[$i]+="$($(echo $cmd | cut -d' ' -f1) "$DOAC" $(echo $cmd | cut -d' ' -f2-)) "
    if [ -n "$BEFORE" ]; then
      # shellcheck disable=SC2086
      OLD[$i]+="$($(echo $cmd | cut -d' ' -f1) "$BEFORE" $(echo $cmd | cut -d' ' -f2-)) "
    fi
  done
done

echo "machine: $(nproc) cores, load average now $(cut -d' ' -f1-3 /proc/loadavg); $ROUNDS rounds"
echo "blas: $("$DOAC" bench --detector "$M/yolo11n_random.torchscript" --runs 1 2>/dev/null | jq -r .blas)"
echo
if [ -n "$BEFORE" ]; then
  echo "| what | before | after |"
  echo "|---|---|---|"
else
  echo "| what | median |"
  echo "|---|---|"
fi
for i in "${!ROWS[@]}"; do
  IFS='|' read -r what _ <<<"${ROWS[$i]}"
  now=$(echo "${NOW[$i]}" | tr ' ' '\n' | { grep -v "^-$" || true; } | { grep . || true; } | median)
  if [ -n "$BEFORE" ]; then
    old=$(echo "${OLD[$i]}" | tr ' ' '\n' | { grep -v "^-$" || true; } | { grep . || true; } | median)
    echo "| $what | $old | $now |"
  else
    echo "| $what | $now |"
  fi
done
