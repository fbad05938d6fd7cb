#!/usr/bin/env bash
# The chaos flight (issue 26): `doac sim --link LINK --chaos SEED` for an
# hour of flight time, LINK one of
#   mavlink  doac's production MavlinkVehicle flies the simulated PX4
#            autopilot over loopback UDP;
#   arsdk    doac's production AnafiVehicle flies the simulated Parrot Anafi,
#            reached through a SkyController, over loopback ARSDK (UDP);
# in lockstep (faster than real time) with the `orbit` policy over the
# `herd` scenario, while faults are injected at random from SEED
# (src/simlink/chaos.h): lost link, lost position, video stall, corrupt
# frames, a full capture disk, a pilot takeover and its re-engage, battery
# drops to 15 % and 5 %. A battery fault (return / land) or a full disk
# (sink_error, latched) ends a sortie; the flight goes on with a fresh one
# until the hour is flown.
#
# Prints the table (faults, answered within bound, max time to action
# against docs/flight.md's bound, VmRSS at 5 min and at the end, records
# checked) and exits non-zero when any check fails; OUT/chaos.json has it all,
# OUT/sortie_NN/ each sortie's files and failsafe.log.
#
#   bench/chaos_flight.sh [SEED] [FLIGHT_S] [LINK]
#   env: LINK=mavlink (or the third argument) DOAC=build/doac
#        OUT=/tmp/doac_chaos (mavlink), /tmp/doac_chaos_arsdk (arsdk) NICE=10
set -euo pipefail
cd "$(dirname "$0")/.."
DOAC=${DOAC:-$PWD/build/doac}
SEED=${1:-1}
FLIGHT_S=${2:-3600}
LINK=${3:-${LINK:-mavlink}}
case "$LINK" in
  mavlink) OUT=${OUT:-/tmp/doac_chaos} ;;
  arsdk) OUT=${OUT:-/tmp/doac_chaos_arsdk} ;;
  *)
    echo "chaos_flight.sh: LINK $LINK: expected mavlink or arsdk" >&2
    exit 2
    ;;
esac
NICE=${NICE:-10}
rm -rf "$OUT"
start=$(date +%s)
nice -n "$NICE" "$DOAC" sim --link "$LINK" --scenario herd --policy orbit \
  --set sim.restart_when_done=true --chaos "$SEED" --duration "$FLIGHT_S" --out "$OUT"
echo "wall: $(( $(date +%s) - start )) s; summary: $OUT/chaos.json"
