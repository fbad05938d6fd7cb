#!/usr/bin/env bash
# The live loop on a CPU (issue 15): `doac sim-vehicle` (the simulated PX4
# autopilot, MAVLink over loopback UDP) flown by `doac fly` on a 30 fps
# H.264 video at each stream size (the Anafi streams 1280x720, a DJI through
# WildBridge 1920x1080, both record 3840x2160), for each detector and each
# loop mode:
#
#   serial      --pipeline serial --no-predict   the live loop before issue 15
#   pipelined   --pipeline split --no-predict
#   predicted   --pipeline split             (the default)
#   serial_predicted  --pipeline serial     (each model on every core, with prediction)
#
# Detectors: yolo11n_random (real YOLO11n cost, random weights: detects
# nothing, so the pose stage idles), yolo11n_boxes (the same network with one
# fixed box in its output, when MODELS has it: YOLO cost and a pose crop every
# frame) and red_blob (cheap, finds the red "animal" walking across the video,
# so tracks move and predictions matter). Pose: the native ViT-S/14 .pth.
#
# The video is made here (not committed) from /work/shared/data/aerial
# (CC-BY-4.0, Imageomics Institute / KABR; see ATTRIBUTION.md there): a
# pan across mixed_herd6.jpg, darkened (every channel under 0.45) so that
# only the drawn red animal passes the red-blob threshold. The autopilot
# stands in for separate hardware, so fly runs at nice 5: the simulator's
# heartbeat and telemetry are not starved by perception on a small machine. Runs are interleaved ROUNDS times; the table gives medians.
#
#   bench/fly_live.sh [OUT]       env: DOAC=build/doac MODELS=DIR DUR=30 ROUNDS=2
#                                      DETECTORS="yolo11n_random yolo11n_boxes red_blob"
#                                      MODES="serial pipelined predicted"
#                                      SIZES="3840x2160" (e.g. "1280x720 1920x1080")
set -euo pipefail
cd "$(dirname "$0")/.."
DOAC=${DOAC:-$PWD/build/doac}
OUT=${1:-/tmp/doac_fly_live}
MODELS=${MODELS:-$OUT/models}
DUR=${DUR:-30}
ROUNDS=${ROUNDS:-2}
AERIAL=${AERIAL:-../shared/data/aerial}
DETECTORS=${DETECTORS:-"yolo11n_random yolo11n_boxes red_blob"}
MODES=${MODES:-"serial pipelined predicted"}
SIZES=${SIZES:-3840x2160}
mkdir -p "$OUT"

[ -f "$MODELS/yolo11n_random.torchscript" ] || "$DOAC" make-models --out "$MODELS" >/dev/null

# The pan at WxH: the 4K crop of the photo, scaled to the stream size.
make_video() {
  local size=$1 video=$OUT/pan_${1}_30fps_${DUR}s.mp4
  if [ ! -f "$video" ]; then
    echo "making $video (${DUR} s, $size, 30 fps, H.264)" >&2
    ffmpeg -hide_banner -loglevel error -y -loop 1 -framerate 30 -i "$AERIAL/mixed_herd6.jpg" \
      -f lavfi -i "color=c=red:s=220x140:r=30" -filter_complex \
      "[0:v]crop=3840:2160:x='(in_w-3840)*t/$DUR':y='(in_h-2160)/2',colorlevels=romax=0.45:gomax=0.45:bomax=0.45[bg];[bg][1:v]overlay=x='300+3300*t/$DUR':y='1200+10*t':shortest=1,scale=${size/x/:},format=yuv420p" \
      -t "$DUR" -r 30 -c:v libx264 -preset veryfast "$video.tmp.mp4"
    mv "$video.tmp.mp4" "$video"
  fi
  echo "$video"
}

detector_file() {
  case $1 in
    red_blob) echo "$MODELS/red_blob_detector.torchscript" ;;
    *) echo "$MODELS/$1.torchscript" ;;
  esac
}

mode_flags() {
  case $1 in
    serial) echo "--pipeline serial --no-predict" ;;
    pipelined) echo "--pipeline split --no-predict" ;;
    predicted) echo "--pipeline split" ;;
    serial_predicted) echo "--pipeline serial" ;;
  esac
}

RESULTS=$OUT/runs.jsonl
: >"$RESULTS"
port=$((15000 + RANDOM % 2000))
for round in $(seq 1 "$ROUNDS"); do
 for size in $SIZES; do
  VIDEO=$(make_video "$size")
  for det in $DETECTORS; do
    dfile=$(detector_file "$det")
    if [ ! -f "$dfile" ]; then
      echo "skipping $det: no $dfile" >&2
      continue
    fi
    for mode in $MODES; do
      port=$((port + 1))
      run=$OUT/run_${size}_${det}_${mode}_$round
      rm -rf "$run"
      mkdir -p "$run"
      "$DOAC" sim-vehicle --mavlink "udp://:$port" >"$run/sim.log" 2>&1 &
      sim=$!
      # shellcheck disable=SC2046
      if ! nice -n 5 "$DOAC" fly --vehicle "mavlink:udp://127.0.0.1:$port" --video "$VIDEO" \
        --detector "$dfile" --pose "$MODELS/vit_s14_pose_random.pth" --takeoff 20 \
        --max-seconds $((DUR + 10)) --out "$run" --quiet $(mode_flags "$mode") \
        >"$run/fly.log" 2>&1; then
        echo "fly failed ($det $mode): $(tail -1 "$run/fly.log")" >&2
      fi
      kill "$sim" 2>/dev/null || true
      wait "$sim" 2>/dev/null || true
      if [ -f "$run/fly_summary.json" ]; then
        python3 - "$run/fly_summary.json" "$det" "$mode" "$round" "$size" >>"$RESULTS" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
s.update(detector=sys.argv[2], mode=sys.argv[3], round=int(sys.argv[4]), size=sys.argv[5])
print(json.dumps(s))
EOF
        echo "$size $det $mode round $round: $(grep 'decisions/s' "$run/fly.log")" >&2
      fi
    done
  done
 done
done

python3 - "$RESULTS" <<'EOF'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
keys = []
for r in runs:
    k = (r.get("size", "3840x2160"), r["detector"], r["mode"])
    if k not in keys:
        keys.append(k)
def med(rs, f):
    return statistics.median(r[f] for r in rs)
print("| stream | detector | mode | runs | decisions/s | age p50 ms | age p99 ms | frames in | processed | dropped | late | perception p50 ms | frame->command p50 ms |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for size, det, mode in keys:
    rs = [r for r in runs
          if (r.get("size", "3840x2160"), r["detector"], r["mode"]) == (size, det, mode)]
    print(f"| {size} | {det} | {mode} | {len(rs)} | {med(rs,'decisions_per_s'):.1f} | "
          f"{med(rs,'perception_age_p50_ms'):.0f} | {med(rs,'perception_age_p99_ms'):.0f} | "
          f"{med(rs,'frames_in'):.0f} | {med(rs,'frames_processed'):.0f} | "
          f"{med(rs,'frames_dropped'):.0f} | {med(rs,'frames_late'):.0f} | "
          f"{med(rs,'perception_p50_ms'):.0f} | {med(rs,'latency_p50_ms'):.0f} |")
EOF
