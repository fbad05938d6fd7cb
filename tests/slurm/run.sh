#!/usr/bin/env bash
# `doac batch` on a real Slurm: starts a one-node cluster on this machine
# (munged, slurmctld and slurmd from Debian's munge and slurm-wlm; no cgroups,
# no systemd: proctrack/linuxproc, task/none), submits the array job that
# `doac batch --emit-sbatch` writes over seven short videos made from
# ../shared/data/aerial (one of them corrupt), cancels a task in the middle of
# a video, resubmits, and checks that
#   - finished videos were not redone and every output is complete,
#   - the corrupt video is recorded as failed and the rest went on,
#   - `doac summarize RUN` equals a single-process `doac replay` of the videos.
# The cluster is stopped on exit, however the script ends. A Slurm that can't
# start is a failure, never a skip.
#
#   tests/slurm/run.sh DOAC WORKDIR             the test (ctest: slurm_batch)
#   tests/slurm/run.sh DOAC WORKDIR --measure   wall time of the six videos
#                                               as 1, 2 and 4 array tasks
set -euo pipefail

[ $# -ge 2 ] || { echo "usage: $0 DOAC WORKDIR [--measure]" >&2; exit 2; }
DOAC=$(readlink -f "$1")
WORK=$2
MODE=${3:-test}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
export PATH="$PATH:/usr/sbin:/sbin"

fail() {
  echo "slurm test: FAIL: $*" >&2
  exit 1
}
say() { echo "slurm test: $*"; }
trap 'fail "line $LINENO: a command failed"' ERR

for t in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo ffmpeg jq; do
  command -v "$t" >/dev/null || fail "$t not found (scripts/setup.sh installs slurm-wlm, munge, ffmpeg, jq)"
done
[ -x "$DOAC" ] || fail "$DOAC: not an executable"

# A Slurm job running this test must not leak its own job into ours.
for v in $(env | grep -o '^SLURM_[A-Z_]*' || true); do unset "$v"; done

rm -rf "$WORK"
mkdir -p "$WORK"
WORK=$(readlink -f "$WORK")
# Socket paths must be short: the cluster's own files live under /tmp.
SL=$(mktemp -d /tmp/doac-slurm.XXXXXX)

stop_pid_file() {  # stops the daemon whose pid is in $1 (SIGTERM, then SIGKILL)
  [ -f "$1" ] || return 0
  local pid
  pid=$(cat "$1" 2>/dev/null || true)
  [ -n "$pid" ] || return 0
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}

cleanup() {
  set +e
  if [ -f "$SL/slurmctld.pid" ]; then
    squeue -h -o %A 2>/dev/null | sort -u | xargs -r scancel 2>/dev/null
  fi
  stop_pid_file "$SL/slurmd.pid"
  stop_pid_file "$SL/slurmctld.pid"
  stop_pid_file "$SL/munged.pid"
  mkdir -p "$WORK/cluster-logs"
  cp "$SL"/*.log "$SL/slurm.conf" "$WORK/cluster-logs/" 2>/dev/null
  rm -rf "$SL"
}
trap cleanup EXIT

free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 30000))
    # Free when nothing answers there (bash's /dev/tcp: no extra package).
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null && [ "$p" != "${1:-}" ]; then
      echo "$p"
      return
    fi
  done
  fail "no free TCP port for Slurm"
}

start_cluster() {
  local host user cport dport
  host=$(hostname -s)
  user=$(id -un)
  cport=$(free_port)
  dport=$(free_port "$cport")
  mkdir -p "$SL/state" "$SL/spool"
  chmod 755 "$SL"
  dd if=/dev/urandom of="$SL/munge.key" bs=1024 count=1 status=none
  chmod 600 "$SL/munge.key"
  munged --force --socket="$SL/munge.sock" --key-file="$SL/munge.key" \
    --log-file="$SL/munged.log" --pid-file="$SL/munged.pid" --seed-file="$SL/munged.seed" ||
    fail "munged did not start: $(cat "$SL/munged.log" 2>/dev/null)"
  cat >"$SL/slurm.conf" <<EOF
ClusterName=doactest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$cport
SlurmdPort=$dport
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SL/munge.sock
SlurmUser=$user
SlurmdUser=$user
StateSaveLocation=$SL/state
SlurmdSpoolDir=$SL/spool
SlurmctldPidFile=$SL/slurmctld.pid
SlurmdPidFile=$SL/slurmd.pid
SlurmctldLogFile=$SL/slurmctld.log
SlurmdLogFile=$SL/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
# Four task slots on whatever this machine has.
SlurmdParameters=config_overrides
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=4 RealMemory=4000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$SL/slurm.conf"
  slurmctld -i || fail "slurmctld did not start: $(tail -5 "$SL/slurmctld.log" 2>/dev/null)"
  slurmd || fail "slurmd did not start: $(tail -5 "$SL/slurmd.log" 2>/dev/null)"
  for _ in $(seq 150); do
    if [ "$(sinfo -h -o %t 2>/dev/null)" = "idle" ]; then
      say "cluster up: $(sinfo -h -o '%P %D %c %t')"
      return
    fi
    sleep 0.2
  done
  fail "the Slurm node never became idle: $(sinfo 2>&1); $(tail -3 "$SL/slurmctld.log" "$SL/slurmd.log")"
}

wait_job() {  # waits until every task of job $1 has ended (at most $2 seconds)
  local limit=${2:-150} states
  for _ in $(seq $((limit * 5))); do
    # A job just submitted may not be listed yet: an empty answer is not an
    # end. Done only once the controller knows the job and no task is left
    # pending, running or completing.
    states=$(scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u)
    if [ -n "$states" ] &&
      ! grep -qE 'PENDING|RUNNING|COMPLETING|CONFIGURING|SUSPENDED|REQUEUE|RESIZING' <<<"$states" &&
      [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; then
      return
    fi
    sleep 0.2
  done
  fail "job $1 still queued after ${limit}s: $(squeue -j "$1")"
}

task_states() { scontrol -o show job "$1" | grep -o 'ArrayTaskId=[0-9]* .*JobState=[A-Z]*' |
  sed -E 's/ArrayTaskId=([0-9]+) .*JobState=([A-Z]+)/\1:\2/' | sort; }

# --- test data -------------------------------------------------------------

make_videos() {  # six short pan/zoom clips over the aerial frames, a red "animal" in each
  local dir=$1 aerial=""
  mkdir -p "$dir" "$WORK/base"
  for a in "$SRC/../shared/data/aerial" "$SRC/../../shared/data/aerial"; do
    [ -f "$a/plains_gazelle.jpg" ] && { aerial=$a; break; }
  done
  local i=0
  for img in plains_gazelle mixed_herd6; do
    i=$((i + 1))
    if [ -n "$aerial" ]; then
      ffmpeg -loglevel error -y -i "$aerial/$img.jpg" -vf "scale=1280:720,hue=s=0" "$WORK/base/$i.png"
    else  # a checkout without the shared data: a synthetic grey landscape
      ffmpeg -loglevel error -y -f lavfi -i "mandelbrot=s=1280x720:end_scale=$i" -frames:v 1 \
        -vf "hue=s=0" "$WORK/base/$i.png"
    fi
  done
  # name base frames box(x y w h) zoom-per-frame pan-per-frame
  local specs=("v1 1 20 600 330 40 28 0.040 2" "v2 2 25 500 300 36 30 0.030 -2"
    "v3 1 30 700 400 30 24 0.030 1" "v4 2 35 640 360 44 30 0.020 0"
    "v5 1 40 560 320 32 32 0.025 -1" "v6 2 90 620 340 40 36 0.012 1")
  for s in "${specs[@]}"; do
    read -r name base frames bx by bw bh zr pan <<<"$s"
    local cx=$((bx + bw / 2)) cy=$((by + bh / 2))
    ffmpeg -loglevel error -y -i "$WORK/base/$base.png" -vf \
      "drawbox=x=$bx:y=$by:w=$bw:h=$bh:color=red@1:t=fill,zoompan=z='1+$zr*on':x='$cx-iw/zoom/2+$pan*on':y='$cy-ih/zoom/2':d=$frames:s=640x360:fps=10" \
      -frames:v "$frames" -c:v libx264 -preset veryfast -pix_fmt yuv420p "$dir/$name.mp4"
  done
  # A DJI-style sidecar for v2 (one block per frame at 10 fps): its capture carries GPS.
  awk 'BEGIN { for (f = 1; f <= 25; f++) {
    printf "%d\n00:00:%02d,%03d --> 00:00:%02d,%03d\n", f, (f - 1) / 10, (f - 1) % 10 * 100, f / 10, f % 10 * 100
    printf "<font size=\"28\">FrameCnt: %d, DiffTime: 100ms\n2024-02-01 09:30:%02d.000\n", f, f / 10
    printf "[iso: 100] [latitude: %.6f] [longitude: %.6f] [rel_alt: 30.000 abs_alt: 1750.000] </font>\n\n", 0.6 + 1e-4 * f, 37 + 2e-4 * f
  } }' >"$dir/v2.SRT"
}

models() {
  "$DOAC" make-models --out "$WORK/models" --vit-depth 1 >/dev/null
  DET=$WORK/models/red_blob_detector.torchscript
  POSE=$WORK/models/vit_s14_pose_random.pt
}

emit() {  # emit RUN ARRAY [extra flags]: the job script for RUN with ARRAY tasks
  local run=$1 array=$2
  shift 2
  "$DOAC" batch "$WORK/videos" --out "$run" --detector "$DET" --pose "$POSE" --warmup 0 \
    --emit-sbatch "$run.sbatch" --array "$array" --cpus-per-task 1 --mem 500M --time 10 "$@" \
    >/dev/null
}

# --- measurement -------------------------------------------------------------

measure() {
  start_cluster
  models
  make_videos "$WORK/videos"
  echo "machine: $(nproc) cores, load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "| array tasks | wall s (submit to last task done) | work per shard: videos, s of video, busy s |"
  echo "| --- | --- | --- |"
  for n in 1 2 4; do
    local run="$WORK/run$n" t0 t1 job shares=""
    emit "$run" "$n"
    t0=$(date +%s.%N)
    job=$(sbatch --parsable "$run.sbatch")
    wait_job "$job" 600
    t1=$(date +%s.%N)
    for k in $(seq 0 $((n - 1))); do
      shares+=$(jq -r --argjson k "$k" '[.tasks[] | select(.shard == $k)] |
        "\(length) (\(map(.name) | join(" "))), \(map(.weight) | add * 10 | round / 10) s"' \
        "$run/batch.json")
      shares+=", $(cat "$run"/*/done.json | jq -s --arg k "$k/$n" \
        '[.[] | select(.shard == $k) | .seconds] | add * 10 | round / 10') s busy; "
    done
    echo "| $n | $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') | $shares |"
  done
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
}

if [ "$MODE" = "--measure" ]; then
  measure
  exit 0
fi

# --- the test ----------------------------------------------------------------

T0=$(date +%s)
start_cluster
models
make_videos "$WORK/videos"
# The seventh video is corrupt: it is recorded as failed, the rest go on.
head -c 20000 "$WORK/videos/v3.mp4" >"$WORK/videos/broken.mp4"

RUN=$WORK/run
emit "$RUN" 3 --job-name doac-test
JOBFILE=$RUN.sbatch
for want in "#SBATCH --array=0-2" "#SBATCH --cpus-per-task=1" "#SBATCH --mem=500M" \
  "#SBATCH --time=10" "#SBATCH --job-name=doac-test" "exec $DOAC batch $WORK/videos --out $RUN"; do
  grep -qF -- "$want" "$JOBFILE" || fail "$JOBFILE lacks '$want':$(cat "$JOBFILE")"
done
grep -q -- "--threads 1" "$JOBFILE" || fail "$JOBFILE: no --threads from --cpus-per-task"

# First submission; the task holding v6 (the longest video, done first by
# its shard) is cancelled while v6 is half traced.
JOB=$(sbatch --parsable "$JOBFILE")
say "submitted array job $JOB"
for _ in $(seq 600); do
  [ -f "$RUN/v6/trace.jsonl" ] && [ "$(wc -l <"$RUN/v6/trace.jsonl")" -ge 4 ] && break
  sleep 0.1
done
[ -f "$RUN/v6/trace.jsonl" ] || fail "v6 was never started"
SHARD=$(jq -r '.tasks[] | select(.name == "v6") | .shard' "$RUN/batch.json")
scancel "${JOB}_${SHARD}"
say "cancelled task ${JOB}_${SHARD} at line $(wc -l <"$RUN/v6/trace.jsonl") of v6's trace"
wait_job "$JOB"
[ ! -e "$RUN/v6/done.json" ] || fail "v6 finished before the cancel came; the test needs a longer v6"
task_states "$JOB" | grep -qx "$SHARD:CANCELLED" || fail "task $SHARD not CANCELLED: $(task_states "$JOB")"

"$DOAC" summarize "$RUN" >"$WORK/summary1.txt"
grep -q "7 videos: [0-9]* done, [01] failed, [1-9][0-9]* missing" "$WORK/summary1.txt" ||
  fail "summarize after the cancel: $(cat "$WORK/summary1.txt")"
grep -q "missing v6" "$WORK/summary1.txt" || fail "v6 not missing: $(cat "$WORK/summary1.txt")"
declare -A BEFORE
for d in "$RUN"/*/done.json; do BEFORE[$d]=$(md5sum <"$d"); done
[ ${#BEFORE[@]} -ge 1 ] || fail "no video was done by the first submission"
say "after the cancel: ${#BEFORE[@]} done; resubmitting"

# Second submission: the same script.
JOB2=$(sbatch --parsable "$JOBFILE")
wait_job "$JOB2"
for d in "${!BEFORE[@]}"; do
  [ "$(md5sum <"$d")" = "${BEFORE[$d]}" ] || fail "$d was redone"
  name=$(basename "$(dirname "$d")")
  # The controller may call a task ended a moment before its output file has
  # every line: give the log a few seconds to catch up.
  skipped=""
  for _ in $(seq 50); do
    if cat "$RUN"/slurm-logs/"${JOB2}"_*.out 2>/dev/null |
      grep -q "batch: $name: done before; skipped"; then
      skipped=yes
      break
    fi
    sleep 0.2
  done
  [ -n "$skipped" ] || fail "$name: the resubmission did not skip it"
done

"$DOAC" summarize "$RUN" --csv "$WORK/batch.csv" >"$WORK/summary2.txt"
grep -q "7 videos: 6 done, 1 failed, 0 missing" "$WORK/summary2.txt" ||
  fail "summarize after the resubmission: $(cat "$WORK/summary2.txt")"
grep -q "failed  broken: .*broken.mp4" "$WORK/summary2.txt" || fail "broken.mp4's error not reported"

# Every output complete, nothing half-made left anywhere.
leftovers=$(find "$RUN" -name '*.tmp.*' -o -name 'failed.json' ! -path '*/broken/*')
[ -z "$leftovers" ] || fail "left behind: $leftovers"
[ "$(ls "$RUN/broken")" = "failed.json" ] || fail "broken/ holds more than failed.json"

# The same videos in one process.
VIDS=()
for i in 1 2 3 4 5 6; do VIDS+=("$WORK/videos/v$i.mp4"); done
"$DOAC" replay "${VIDS[@]}" --out "$WORK/ref" --detector "$DET" --pose "$POSE" --threads 1 \
  2>"$WORK/replay.log" || fail "doac replay: $(tail -3 "$WORK/replay.log")"
"$DOAC" summarize "$WORK/ref" --csv "$WORK/ref.csv" >/dev/null
# Table 1's columns (video .. det_conf) must be identical. The decode counts
# may differ: a batch task decodes the whole video for its trace, while a
# replay of the video stops reading at the paper profile's capture.
cut -d, -f1-6 "$WORK/ref.csv" >"$WORK/ref.t1"
cut -d, -f1-6 "$WORK/batch.csv" >"$WORK/batch.t1"
cmp -s "$WORK/ref.t1" "$WORK/batch.t1" ||
  fail "merged summary differs from one replay:$(diff "$WORK/ref.t1" "$WORK/batch.t1")"
# Where both know the decode counts, they agree.
paste -d, "$WORK/ref.csv" "$WORK/batch.csv" | awk -F, 'NR > 1 && $7 != "" && $15 != "" &&
  ($7 != $15 || $8 != $16) { bad = 1 } END { exit bad }' ||
  fail "decode counts differ between batch and replay"

no_latency() {  # events.csv without its latency_ms column
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "latency_ms") drop = i }
           { s = ""; for (i = 1; i <= NF; i++) if (i != drop) s = s (s == "" && i == 1 ? "" : ",") $i; print s }' "$1"
}
for i in 1 2 3 4 5 6; do
  v=$RUN/v$i
  frames=$(jq -r .frames_read "$v/done.json")
  [ "$(($(wc -l <"$v/trace.jsonl") - 1))" = "$frames" ] || fail "v$i: trace.jsonl incomplete"
  jq -e . "$v/done.json" >/dev/null || fail "v$i: done.json unreadable"
  [ "$(no_latency "$v/events.csv")" = "$(no_latency "$WORK/ref/v$i/events.csv")" ] ||
    fail "v$i: events.csv differs from the single-process replay"
  [ "$(ls "$v/captures" 2>/dev/null)" = "$(ls "$WORK/ref/v$i/captures" 2>/dev/null)" ] ||
    fail "v$i: captures differ from the single-process replay"
done
for rec in "$RUN"/v2/captures/*.json; do
  [ -e "$rec" ] || continue
  jq -e '.telemetry.lat_deg > 0.6' "$rec" >/dev/null || fail "$rec: no GPS from v2.SRT"
done

say "PASS in $(($(date +%s) - T0)) s: $(grep " videos: " "$WORK/summary2.txt")"
