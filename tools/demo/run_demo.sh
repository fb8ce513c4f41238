#!/usr/bin/env bash
# make demo: the main job on the embedded default scenario. The simulator drives Polibot across a
# synthetic Mars-like terrain while proprio, suspension and planner run as separate processes over
# LCM and the CAN bus (SocketCAN vcan0 where it exists, the user-space bus otherwise). Console:
# progress; at the end a summary, written also to build/demo/summary.json, with an LCM log
# (polibot.lcmlog.zst: zstd -d gives the LCM log), a candump log (can.log) and a report picture (report.png) next to it.
set -euo pipefail
# From the source tree: run_demo.sh BUILD_DIR (programs in BUILD_DIR/bin, outputs in
# BUILD_DIR/demo). Installed: PREFIX/share/polibot/demo/run_demo.sh OUT_DIR (programs in PREFIX/bin).
B="${1:-build}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ -x "$B/bin/polibot-launch" ]; then BIN="$B/bin"; OUT="$B/demo"
else BIN="$(cd "$here/../../../bin" && pwd)"; OUT="$B"; fi
BIN="${POLIBOT_BIN_DIR:-$BIN}"
rm -rf "$OUT"; mkdir -p "$OUT"
can="udpbus:239.255.76.68:7668"
if [ -e /sys/class/net/vcan0 ] && grep -q "^can " /proc/modules 2>/dev/null; then can="socketcan:vcan0"; fi
echo "[demo] CAN transport: $can (SocketCAN needs AF_CAN + vcan0; this kernel: $([ "$can" = udpbus:239.255.76.68:7668 ] && echo 'no AF_CAN, user-space bus' || echo 'vcan0'))"
# Localization: as on the rover, polibot-odometry's pose from the CAN sensors (the simulator
# publishes no POLIBOT_POSE, only a surveyed start fix; its truth is for scoring). 2026-12-20:
# goal reached, final error 1.1 m after 173 m (0.65 %). POLIBOT_DEMO_LOCALIZATION=sim runs the
# stack on the simulator's noisy pose instead.
# Scenario: SCENARIO=name (a file of the share folder's scenarios/, default mars_default), e.g.
# `make demo SCENARIO=mars_hidden_sand` (the prior map is wrong: sand the map calls gravel/bedrock,
# issue 19). A scenario with planner_params brings its own prior map and goal (make_stack.sh).
# FEEDBACK=off runs the planner with replan.terrain_feedback false (the A/B's B side).
scenario="${SCENARIO:-mars_default}"
extra=()
case "${FEEDBACK:-on}" in
  # off: make_stack.sh writes an overlay of the planner parameters in use (the scenario's
  # planner_params, else planner.yaml of the config folder) with replan.terrain_feedback false.
  on|off) extra+=("terrain_feedback=${FEEDBACK:-on}") ;;
  *) echo "[demo] FEEDBACK must be on or off" >&2; exit 2 ;;
esac
echo "[demo] scenario: $scenario, terrain feedback: ${FEEDBACK:-on}"
# POLIBOT_DEMO_PATCH_KEYFRAME_S=S: a full terrain patch every S s (0: full patches only, a 6x
# larger log); default the simulator's patch_keyframe_s (10 s), deltas in between.
[ -n "${POLIBOT_DEMO_PATCH_KEYFRAME_S:-}" ] && extra+=("patch_keyframe_s=$POLIBOT_DEMO_PATCH_KEYFRAME_S")
# POLIBOT_DEMO_SIM_RT_PRIORITY=P: the simulator's stepping thread at SCHED_FIFO priority P
# (polibot-sim --rt-priority), default 20; 0: the default scheduler. The simulator is the world:
# with the default scheduler the stack's processes, woken by every message, preempt its steps
# (2-4 % of the steps over their 125 us budget at 8x on 2 cores, sim/README.md "Speed"). Needs
# CAP_SYS_NICE or an RLIMIT_RTPRIO: without it the simulator warns and runs on the default one.
extra+=("sim_rt_priority=${POLIBOT_DEMO_SIM_RT_PRIORITY:-20}")
# POLIBOT_DEMO_STACK_SCHED=normal|batch|idle: the scheduling policy of every process but the
# simulator (polibot-launch `sched:`, make_stack.sh stack_sched), default batch. A woken
# SCHED_BATCH process does not preempt the running one, so the stack no longer cuts into the
# simulator's steps; it needs no privilege, so it also holds where the FIFO priority above is
# refused. Measured both ways: sim/README.md "Speed".
extra+=("stack_sched=${POLIBOT_DEMO_STACK_SCHED:-batch}")
# POLIBOT_DEMO_LOG_EXCLUDE=REGEX: polibot.lcmlog without the channels whose whole name matches
# (lcm-logger -v -c REGEX; README "Logging"); default every channel.
[ -n "${POLIBOT_DEMO_LOG_EXCLUDE:-}" ] && extra+=("log_exclude=$POLIBOT_DEMO_LOG_EXCLUDE")
# POLIBOT_DEMO_LOG=zstd|raw: the LCM log compressed while it is written (polibot.lcmlog.zst,
# zstd_logger.sh; measured 2026-12-23: 46.5 MB raw, 17.5 MB at zstd -3; `zstd -d` gives the plain
# LCM log) or plain (polibot.lcmlog). Default zstd.
case "${POLIBOT_DEMO_LOG:-zstd}" in
  zstd) extra+=("log_zstd=1"); lcm_log="$OUT/polibot.lcmlog.zst" ;;
  raw) lcm_log="$OUT/polibot.lcmlog" ;;
  *) echo "[demo] POLIBOT_DEMO_LOG must be zstd or raw" >&2; exit 2 ;;
esac
# The simulator's truth (scoring only: drift, slip, metres on sand) at 20 Hz, not the sensors'
# 100 Hz: 4 MB instead of 19 MB of the log; the monitor scores the poses and slips whose time
# stamps the truth has (POLIBOT_DEMO_TRUTH_RATE=0: every sensor tick).
extra+=("truth_rate=${POLIBOT_DEMO_TRUTH_RATE:-20}")
bash "$here/make_stack.sh" "$B" "$OUT" "can=$can" "speed=${POLIBOT_DEMO_SPEED:-8}" \
  "localization=${POLIBOT_DEMO_LOCALIZATION:-odometry}" "scenario=$scenario" "${extra[@]}" >/dev/null
set +e
"$BIN/polibot-launch" "$OUT/stack.yaml" --bin-dir "$BIN" --log-dir "$OUT/logs"
rc=$?
set -e
[ -f "$lcm_log" ] && echo "[demo] LCM log: $lcm_log ($(( $(stat -c %s "$lcm_log") / 1000000 )) MB)"
echo "[demo] outputs: $OUT/summary.json $OUT/report.png $lcm_log $OUT/can.log (process logs in $OUT/logs)"
exit $rc
