#!/usr/bin/env bash
# Immobilization hazard in the simulator: turning on the spot in sand the tracks dig in and the
# rover barely turns (slip -> 1): polibot-odometry must raise the hazard. The same manoeuvre on
# paved ground turns the rover (steering slip ~0.6, Eq. 3.70 with the geometric gauge): no hazard.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
T="$(mktemp -d)"; trap 'rm -rf "$T"' EXIT
for ground in sand paved; do
  "$B/bin/polibot-sim" --scenario "$S/sim/scenarios/turn_in_place_$ground.yaml" --mode lockstep \
    --can none --lcm none --no-pose --candump "$T/$ground.log" --lcm-log "$T/$ground.lcmlog" 2>/dev/null
  "$B/bin/polibot-odometry-eval" --candump "$T/$ground.log" --lcm-log "$T/$ground.lcmlog" \
    --params "$S/onboard/odometry/params/odometry.yaml" > "$T/$ground.txt"
  cat "$T/$ground.txt"
done
sand=$(sed -n 's/.*hazard raised \([0-9]*\).*/\1/p' "$T/sand.txt")
paved=$(sed -n 's/.*hazard raised \([0-9]*\).*/\1/p' "$T/paved.txt")
echo "hazard raised: sand $sand, paved $paved"
[ -n "$sand" ] && [ "$sand" -ge 1 ] || { echo "FAIL: no hazard in sand"; exit 1; }
[ -n "$paved" ] && [ "$paved" -eq 0 ] || { echo "FAIL: hazard on paved ground"; exit 1; }
echo PASS
