#!/usr/bin/env bash
# HIL over real SocketCAN: boots a stock Debian kernel in a qemu micro-VM (TCG), creates vcan0 and
# runs the simulator and the onboard stack (proprio, odometry, suspension, planner) with
# --can socketcan:vcan0; the planner drives on polibot-odometry's pose (the rover stack's localization)
# while can-utils' candump records the bus. Checks: the rover classifies terrain, makes progress
# towards the goal, and the bus carried valid sensor and MOTOR_CMD frames. Exit 77 (ctest SKIP)
# with the reason when qemu, busybox or the kernel package is not available.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
vm="$B/hil/vm"; res="$B/hil/results"
rm -rf "$res"; mkdir -p "$res"
set +e; "$S/tools/hil/make_vm.sh" "$vm"; rc=$?; set -e
if [ $rc = 3 ]; then echo "SKIP: HIL micro-VM unavailable (see the reason above)"; exit 77; fi
[ $rc = 0 ] || { echo "FAIL: make_vm.sh exited $rc"; exit 1; }
sim_s="${HIL_SIM_SECONDS:-40}"

# The guest script runs inside the VM, chrooted into this host's filesystem (read-only) with
# $res writable at /mnt (the guest's one writable folder).
cat > "$res/guest.sh" <<GUEST
#!/bin/sh
set -e
ip link add dev vcan0 type vcan
ip link set up vcan0
echo "HIL guest: \$(ip -o link show vcan0 | cut -d' ' -f2-3)"
candump -L vcan0 > /mnt/candump.log &
dump=\$!
bash "$S/tools/demo/make_stack.sh" "$B" /mnt/stack can=socketcan:vcan0 speed=1 timeout_wall=200 timeout_sim=$sim_s candump=0 localization=odometry >/dev/null
"$B/bin/polibot-launch" /mnt/stack/stack.yaml --bin-dir "$B/bin" --log-dir /mnt/stack/logs > /mnt/launch.log 2>&1 || true
kill \$dump || true
sleep 0.2
tail -5 /mnt/launch.log
exit 0
GUEST
chmod +x "$res/guest.sh"
"$S/tools/hil/run_in_vm.sh" "$vm" "$res" "$res/guest.sh" 290 | grep -E "HIL|demo\]|launch\]" || true
summary="$res/stack/summary.json"
[ -f "$summary" ] || { echo "FAIL: no summary from the guest"; cat "$res/launch.log" 2>/dev/null | tail -20; exit 1; }
python3 - "$summary" "$res/candump.log" "$B/bin/polibot-candecode" <<'PY'
import json, subprocess, sys
s = json.load(open(sys.argv[1]))
lines = open(sys.argv[2]).read().splitlines()
ids = {l.split()[2].split('#')[0] for l in lines if len(l.split()) == 3}
fails = []
classified = s["terrain"]["windows"] - s["terrain"]["unknown"]
print(f"HIL: {len(lines)} frames on vcan0 (ids {sorted(ids)}), {s['terrain']['windows']} terrain windows, "
      f"{classified} classified, accuracy {s['terrain']['accuracy']:.3f} on {s['terrain']['labelled']} labelled, "
      f"distance to goal {s['initial_distance_to_goal_m']:.1f} -> {s['final_distance_to_goal_m']:.1f} m, "
      f"driven {s['distance_travelled_m']:.1f} m in {s['sim_time_s']:.1f} s sim / {s['wall_time_s']:.1f} s wall")
loc = s.get("localization", {})
print(f"HIL: localization {loc.get('source')}, {loc.get('poses_scored')} poses scored, final error {loc.get('final_error_m')} m")
if loc.get("source") != "odometry" or not loc.get("poses_scored"): fails.append("no pose from polibot-odometry")
if classified < 1: fails.append("no window classified")
if not (s["initial_distance_to_goal_m"] - s["final_distance_to_goal_m"] > 2.0): fails.append("no progress to the goal")
for need in ("100", "110", "111", "120", "140", "141", "150"):
    if need not in ids: fails.append(f"no frame {need} on vcan0")
dec = subprocess.run([sys.argv[3], sys.argv[2]], capture_output=True, text=True)
if dec.returncode != 0: fails.append("polibot-candecode failed on the captured log: " + dec.stderr[-300:])
print("\n".join("FAIL: " + f for f in fails) or "PASS: HIL over real vcan0")
print(f"{1 if not fails else 0} passed, {len(fails) and 1 or 0} failed")
sys.exit(1 if fails else 0)
PY
