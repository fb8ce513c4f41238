#!/bin/sh
# Two lockstep runs of the polibot-sim process on the same scenario and seed (scripted drive
# profile, no external bus) must write byte-identical candump logs.
set -eu
d="${TMPDIR:-/tmp}/polibot_sim_det_$$"
mkdir -p "$d"
trap 'rm -rf "$d"' EXIT
for i in 1 2; do
  "$POLIBOT_BUILD_DIR/bin/polibot-sim" --scenario "$POLIBOT_SOURCE_DIR/sim/scenarios/sand_0.15_rev.yaml" \
    --mode lockstep --duration 6 --can none --lcm none --candump "$d/run$i.log"
done
test -s "$d/run1.log"
cmp "$d/run1.log" "$d/run2.log"
echo "candump logs identical: $(wc -l < "$d/run1.log") frames"
