#!/usr/bin/env bash
# polibot-replay runs the odometry Node byte-identically: a simulator run (no POLIBOT_POSE, a
# surveyed start fix on POLIBOT_POSE_FIX) replayed twice gives the same LCM log bytes, with poses.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
T="$(mktemp -d)"; trap 'rm -rf "$T"' EXIT
"$B/bin/polibot-sim" --scenario "$S/sim/scenarios/odometry_loop.yaml" --mode lockstep --duration 20 \
  --can none --lcm none --no-pose --pose-fix-rate 10 --pose-fix-noise 0.01 --pose-fix-yaw-noise 0.001 \
  --candump "$T/can.log" --lcm-log "$T/in.lcmlog" 2>/dev/null
for i in 1 2; do
  "$B/bin/polibot-replay" --candump "$T/can.log" --lcm-log "$T/in.lcmlog" --nodes odometry \
    --params "odometry=$S/onboard/odometry/params/odometry.yaml" --out "$T/out$i.lcmlog" > "$T/r$i.txt" 2>&1
done
cmp "$T/out1.lcmlog" "$T/out2.lcmlog"
size=$(stat -c %s "$T/out1.lcmlog")
poses=$(grep -c . "$T/r1.txt" || true)
echo "replayed twice: identical, $size bytes"
[ "$size" -gt 100000 ] || { echo "FAIL: replay output too small ($size bytes)"; cat "$T/r1.txt"; exit 1; }
grep -a -q POLIBOT_POSE "$T/out1.lcmlog" || { echo "FAIL: no POLIBOT_POSE in the replay"; exit 1; }
echo PASS
