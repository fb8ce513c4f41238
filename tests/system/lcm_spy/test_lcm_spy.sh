#!/usr/bin/env bash
# Runs the real lcm-spy through tools/lcm-spy (lcm.jar + jchart2d + build/share/
# polibot_lcmtypes.jar) under Xvfb while the whole stack publishes (simulator, proprio, suspension,
# planner), then reads lcm-spy's own channel table: every channel must be decoded with the
# project's types (no undecodable message). Saves a screenshot. Runs in a private network namespace.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
out="$B/test_lcm_spy"; rm -rf "$out"; mkdir -p "$out"
command -v Xvfb >/dev/null || { echo "SKIP: Xvfb not installed (make deps)"; exit 77; }
display=":$((90 + RANDOM % 9))"
Xvfb "$display" -screen 0 1280x900x24 -nolisten tcp > "$out/xvfb.log" 2>&1 & xvfb=$!
cleanup() { kill "$xvfb" 2>/dev/null || true; [ -n "${launch:-}" ] && kill "$launch" 2>/dev/null || true; }
trap cleanup EXIT
sleep 1
channels="POLIBOT_CLOCK POLIBOT_SIM_TRUTH POLIBOT_POSE POLIBOT_TERRAIN_PATCH POLIBOT_TERRAIN_PATCH_DELTA POLIBOT_SENSORS POLIBOT_TERRAIN POLIBOT_SUSPENSION POLIBOT_PLANNER_STATUS POLIBOT_PATH_GLOBAL POLIBOT_PATH_LOCAL POLIBOT_DRIVE_COMMAND POLIBOT_HEALTH"
# lcm-spy first (so it sees the planner's one-off global path), then the stack.
# tools/lcm-spy itself (run from another directory), in its --check mode.
(cd / && DISPLAY="$display" POLIBOT_BUILD_DIR="$B" "$S/tools/lcm-spy" --check 28 "udpm://239.255.76.67:7667?ttl=0" $channels > "$out/spy_table.txt" 2> "$out/spy.log") & spy=$!
# Start the stack only once lcm-spy's window is up (the planner's global path is published once).
for _ in $(seq 1 40); do
  DISPLAY="$display" xwininfo -root -tree 2>/dev/null | grep -qi "lcm spy" && break
  sleep 0.5
done
DISPLAY="$display" xwininfo -root -tree 2>/dev/null | grep -qi "lcm spy" || echo "(lcm-spy window not seen after 20 s)"
bash "$S/tools/demo/make_stack.sh" "$B" "$out/stack" speed=2 timeout_wall=22 candump=0 >/dev/null
"$B/bin/polibot-launch" "$out/stack/stack.yaml" --bin-dir "$B/bin" --log-dir "$out/stack/logs" > "$out/launch.log" 2>&1 & launch=$!
sleep 20
DISPLAY="$display" import -window root "$out/lcm_spy.png" 2>/dev/null || echo "(screenshot failed)"
set +e; wait "$spy"; rc=$?; set -e
wait "$launch" 2>/dev/null || true; launch=""
echo "lcm-spy channel table (channel, type, messages, undecodable):"
cat "$out/spy_table.txt"
[ -f "$out/lcm_spy.png" ] && echo "screenshot: $out/lcm_spy.png"
if [ "$rc" != 0 ]; then echo "FAIL: lcm-spy did not decode every channel (see above; $out/spy.log)"; tail -5 "$out/spy.log"; echo "0 passed, 1 failed"; exit 1; fi
echo "PASS: every channel decoded by lcm-spy with the project's types"
echo "1 passed, 0 failed"
