#!/usr/bin/env bash
# Two computers, as on a rover with a simulator/hardware box and an onboard computer: polibot-sim
# runs in network namespace "sim", proprio + suspension + planner (+ the monitor) in namespace
# "onb", joined only by a veth pair. LCM crosses it with ttl=1 and the user-space CAN bus with
# ttl=1 on the veth addresses. Checks that the rover classifies terrain and progresses to its goal,
# and that the simulator's health reached the onboard computer.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
. "$S/tests/system/two_hosts/two_hosts_lib.sh"
out="$B/test_two_hosts"; rm -rf "$out"; mkdir -p "$out"
tag="th$$"
trap 'two_hosts_down "$tag"' EXIT
two_hosts_up "$tag"
lcm="udpm://239.255.76.67:7667?ttl=1"
bash "$S/tools/demo/make_stack.sh" "$B" "$out" without_sim=1 speed=4 timeout_wall=60 timeout_sim=40 \
  lcm="$lcm" can="udpbus:239.255.76.68:7668?ttl=1&iface=192.168.77.2" \
  sim_can="udpbus:239.255.76.68:7668?ttl=1&iface=192.168.77.1" candump=0 >/dev/null
mkdir -p "$out/maps"
# The onboard stack first (it waits for POLIBOT_CLOCK), then the simulator on the other host.
run_on onb "$B/bin/polibot-launch" "$out/stack.yaml" --bin-dir "$B/bin" --log-dir "$out/logs" > "$out/launch.log" 2>&1 &
launch=$!
sleep 1
POLIBOT_MAP_DIR="$out/maps" run_on sim "$B/bin/polibot-sim" --scenario "$S/sim/scenarios/mars_default.yaml" \
  --mode realtime --speed-factor 4 --duration 45 --lcm "$lcm" \
  --can "udpbus:239.255.76.68:7668?ttl=1&iface=192.168.77.1" > "$out/sim.log" 2>&1 &
sim=$!
wait "$launch" || true
kill "$sim" 2>/dev/null || true; wait "$sim" 2>/dev/null || true
grep "\[demo\]" "$out/launch.log" | tail -3
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
classified = s["terrain"]["windows"] - s["terrain"]["unknown"]
progress = s["initial_distance_to_goal_m"] - s["final_distance_to_goal_m"]
print(f"two hosts: {classified} windows classified (accuracy {s['terrain']['accuracy']:.3f}), "
      f"progress {progress:.1f} m in {s['sim_time_s']:.1f} s sim; processes seen on the onboard host: "
      f"{sorted(s['processes'])}")
fails = []
if classified < 1: fails.append("no terrain window classified")
if progress < 3.0: fails.append("no progress towards the goal")
if "sim" not in s["processes"]: fails.append("the simulator's health did not cross the veth")
for p in ("proprio", "suspension", "planner"):
    if p not in s["processes"]: fails.append(f"no health from {p}")
print("\n".join("FAIL: " + f for f in fails) or "PASS: simulator and onboard stack on two hosts")
print(f"{0 if fails else 1} passed, {1 if fails else 0} failed")
sys.exit(1 if fails else 0)
PY
