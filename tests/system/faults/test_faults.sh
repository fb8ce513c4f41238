#!/usr/bin/env bash
# Issue 16: the demo stack with faults injected at seeded random simulation times (a POLIBOT_CLOCK
# far in the future, NaN poses, a 1e20-yaw pose, a terrain patch with absurd values, terrain patch
# deltas that do not apply (a lost base, a NaN height), a burst of
# corrupt CAN frames and malformed bus datagrams, the IMU node silent for 8 s (the simulator's
# --silence-can), SIGKILL of proprio). The stack must reach the goal or stop safely with the
# reason, never hang, every fault must be counted by its victim (the silent node: proprio's health
# DEGRADED with STALE_SENSOR naming it, and its per-node counter), and the simulator's candump and
# LCM logs must end on a whole record.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
out="$B/test_faults"; rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
seed=${FAULT_SEED:-$(( $(date +%s) % 1000 ))}
echo "fault seed: $seed (FAULT_SEED=$seed reproduces it)"
# The silence window of this seed (the same schedule the running injector follows).
silence=$("$B/tests/polibot-fault-injector" --seed "$seed" --from 5 --to 60 --print-silence)
echo "silent CAN node: $silence (node:from_s:duration_s)"
bash "$S/tools/demo/make_stack.sh" "$B" "$out" speed=8 timeout_wall=150 timeout_sim=900 \
  sim_lcm_log="$out/sim.lcmlog" sim_silence="$silence" > /dev/null
cat >> "$out/stack.yaml" <<YAML
  - name: injector
    command: ["$B/tests/polibot-fault-injector", --seed, "$seed", --from, "5", --to, "60"]
    restart: false
    log: injector.log
YAML
set +e
timeout 240 "$B/bin/polibot-launch" "$out/stack.yaml" --bin-dir "$B/bin" --log-dir "$out/logs" \
  > "$out/launch.log" 2>&1
rc=$?
set -e
grep "\[launch\]" "$out/launch.log" | grep -v "^\[launch\] started" || true
cat "$out/logs/injector.log"
grep -E "^Udp:" /proc/net/snmp | sed 's/^/[udp] /' || true  # datagrams lost in this namespace
[ "$rc" != 124 ] || fail "the stack hung (killed after 240 s)"
inj="$out/logs/injector.log"
grep -q "8 of 8 faults injected" "$inj" || fail "not every fault was injected"
grep -q "proprio killed by signal Killed: restart 1" "$out/launch.log" || fail "proprio was not restarted"
num() { sed -n "s/.*health $1:.* $2=\([0-9]*\).*/\1/p" "$inj" | head -1; }
[ "$(num planner pose_rejected_nonfinite)" -ge 5 ] || fail "NaN poses not counted by the planner"
[ "$(num planner pose_rejected_range)" -ge 1 ] || fail "1e20 yaw not counted by the planner"
jumps=0
for p in planner suspension proprio; do jumps=$((jumps + $(num $p clock_jumps_rejected || echo 0))); done
[ "$jumps" -ge 2 ] || fail "the clock jump was not rejected by the nodes ($jumps)"
[ "$(num proprio can_transport_rx_malformed)" -ge 1 ] || fail "malformed datagrams not counted"
# the bad deltas: rejected (never applied) by both patch readers, counted per reason; the
# simulator's own deltas were applied
for p in planner suspension; do
  [ "$(num $p patch_delta_rejected_no_base)" -ge 1 ] || fail "the delta on a lost base not counted by $p"
  h=$(num $p patch_delta_rejected_height); o=$(num $p patch_delta_rejected_out_of_order)
  bad=$(( ${h:-0} + ${o:-0} ))
  [ "$bad" -ge 1 ] || fail "the NaN-height delta not counted by $p"
  [ "$(num $p patch_deltas_applied)" -ge 10 ] || fail "$p applied no deltas of the simulator"
done
# the silent IMU node: not on the bus in its window, seen by proprio (health reason + counter)
grep -q "imu frames on the bus: [1-9][0-9]* before .*, 0 in the silence, [1-9][0-9]* after" "$inj" \
  || fail "the IMU node was not silent in its window only"
grep -q "CAN node silenced .*: [1-9][0-9]* frames not sent" "$out/logs/sim.log" \
  || fail "the simulator did not silence the node"
grep -q "problem proprio: 'STALE_SENSOR: no CAN frame from imu" "$inj" \
  || fail "proprio's health did not name the silent IMU node"
[ "$(num proprio can_silent_steps_imu)" -ge 100 ] || fail "the silent IMU not counted by proprio"
# goal reached, or a safe stop with the reason
python3 - "$out/summary.json" <<'PY' || fail "neither the goal nor a safe stop with a reason"
import json, sys
s = json.load(open(sys.argv[1]))  # the monitor writes valid JSON whatever the inputs (issue 16)
print("monitor input rejects: %s" % s["input_rejects"])
print("summary: goal_reached=%s end=%s detail=%r" % (s["goal_reached"], s["end_reason"], s["planner_reason_detail"]))
sys.exit(0 if s["goal_reached"] or (s["end_reason"] == "planner finished" and s["planner_reason_detail"]) else 1)
PY
# logs end on a whole record
[ "$(tail -c 1 "$out/can.log" | od -An -c | tr -d ' ')" = '\n' ] || fail "can.log ends in a half line"
"$B/bin/polibot-candecode" "$out/can.log" 2>&1 >/dev/null | grep -q " 0 malformed lines" \
  || fail "can.log has malformed lines"
python3 "$S/tests/system/replay/lcmlog_edit.py" "$out/sim.lcmlog" count > /dev/null \
  || fail "the simulator's LCM log does not end on a whole event"
echo "1 passed, 0 failed"
