#!/usr/bin/env bash
# Deterministic replay: a lockstep simulator run (CAN log + LCM log) is replayed through the onboard
# nodes twice, pinned to 2 cores, and the two output LCM logs must be byte-identical; then one
# input CAN frame is changed (still a valid frame) and the output must change.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
nodes="${REPLAY_NODES:-proprio,suspension,planner}"

"$B/bin/polibot-sim" --scenario "$S/sim/scenarios/sand_0.1_fwd.yaml" --mode lockstep --can none \
  --lcm none --duration 12 --candump "$tmp/in.log" --lcm-log "$tmp/in.lcmlog"
replay() {
  taskset -c 0,1 "$B/bin/polibot-replay" --candump "$1" --lcm-log "$tmp/in.lcmlog" --nodes "$nodes" --out "$2"
}
replay "$tmp/in.log" "$tmp/out1.lcmlog"
replay "$tmp/in.log" "$tmp/out2.lcmlog"
[ -s "$tmp/out1.lcmlog" ] || fail "replay wrote nothing"
cmp "$tmp/out1.lcmlog" "$tmp/out2.lcmlog" || fail "two replays of the same logs differ"
echo "PASS: byte-identical replay ($(stat -c %s "$tmp/out1.lcmlog") bytes)"

python3 "$S/tests/system/replay/perturb_frame.py" "$tmp/in.log" "$tmp/in_changed.log" 6.0 2.5
cmp -s "$tmp/in.log" "$tmp/in_changed.log" && fail "perturbation did not change the input"
replay "$tmp/in_changed.log" "$tmp/out3.lcmlog"
if cmp -s "$tmp/out1.lcmlog" "$tmp/out3.lcmlog"; then fail "changing one input frame did not change the output"; fi
echo "PASS: one changed input frame changes the output"
echo "2 passed, 0 failed"
