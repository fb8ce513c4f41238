#!/usr/bin/env bash
# Writes a polibot-launch stack description for the embedded default scenario (synthetic Mars
# terrain with bedrock/gravel/regolith patches and obstacles): simulator + every onboard process on
# the simulation clock + an LCM logger + the demo monitor.
#   make_stack.sh BUILD_DIR OUT_DIR [key=value...]   ->  OUT_DIR/stack.yaml
# Nothing here reads the source tree: programs are bare names (polibot-launch finds them beside
# itself, or in --bin-dir), the scenario is a name the simulator finds in its share folder, and
# the stack's one world description is world.yaml of the config folder (`world:` below). The
# same script runs from the source tree and installed (PREFIX/share/polibot/demo/make_stack.sh).
# BUILD_DIR is only read to find odometry.yaml (localization=odometry) / planner.yaml in its
# etc/polibot and polibot-sim / polibot-campaign in its bin (installed: PREFIX/bin beside
# share/polibot; $POLIBOT_BIN_DIR first).
# The scenario's site: polibot-sim --print-planner-params / --print-terrain-files. The planner
# runs with planner_params=FILE if given, else the scenario's planner_params, else its default
# (planner.yaml of the config folder); the demo monitor scores on the scenario's dtm terrain
# (dtm_file / material_file, ${POLIBOT_MAP_DIR} = OUT_DIR/maps; none for other terrains).
# keys: planner_params=FILE, terrain_feedback=on|off (off: OUT_DIR/planner_feedback_off.yaml, an
#       overlay `base: <the planner file in use>` + replan.terrain_feedback false; the base must
#       have it true), sim_lcm_log=FILE (the simulator's own LCM log, on sim time),
#       can=URL (default udpbus:239.255.76.68:7668), lcm=URL, speed=X (sim pace, default 8),
#       timeout_wall=S, timeout_sim=S, scenario=FILE, sim_host_prefix=/onb_prefix= (command
#       prefixes, e.g. "ip netns exec NS" for the two-host test), candump=0|1,
#       sim_silence=NODE:FROM_S:DURATION_S (polibot-sim --silence-can: a CAN node silent, issue 16),
#       patch_keyframe_s=S (polibot-sim --patch-keyframe-s: a full terrain patch every S s, deltas
#       between; 0 = full patches only; default: the simulator's params file, 5 s),
#       sim_rt_priority=P (polibot-sim --rt-priority: SCHED_FIFO priority of the simulator's
#       stepping thread; default 0, the default scheduler: on an overloaded machine a FIFO
#       simulator keeps the world's pace while the stack falls behind and loses datagrams —
#       test_system_faults failed 3 of 3 runs with 20 on a loaded 2-core machine, passed with 0),
#       stack_sched=normal|batch|idle (polibot-launch `sched:` of every process but the simulator;
#       default normal. batch: a woken onboard process does not preempt the running simulator
#       step, the unprivileged stand-in for sim_rt_priority, see run_demo.sh),
#       truth_rate=HZ (polibot-sim --truth-rate: POLIBOT_SIM_TRUTH rate; default every sensor tick),
#       log_exclude=REGEX (lcm-logger -v -c REGEX: polibot.lcmlog without the channels whose whole
#       name matches; default: every channel),
#       log_zstd=0|1 (1: the LCM log compressed while written, polibot.lcmlog.zst, through
#       zstd_logger.sh; `zstd -d` gives the plain log; default 0: polibot.lcmlog, which the tests
#       and polibot-campaign read),
#       localization=odometry|sim (run_demo.sh: odometry; default here sim, as the system tests
#       expect. odometry: the simulator publishes no POLIBOT_POSE, only
#       a surveyed start fix on POLIBOT_POSE_FIX; polibot-odometry estimates the pose from CAN and
#       fuses no further fix; sim: the simulator's noisy POLIBOT_POSE, no estimator)
set -euo pipefail
BUILD_ARG="$1"; OUT="$2"; shift 2
mkdir -p "$OUT"; OUT="$(cd "$OUT" && pwd)"
can="udpbus:239.255.76.68:7668"; lcm="udpm://239.255.76.67:7667?ttl=0"; speed=8
timeout_wall=240; timeout_sim=900; scenario="mars_default"; candump=1; world="world.yaml"
sim_can=""; sim_lcm=""; planner_params=""; sim_lcm_log=""; without_sim=0; localization=sim
sim_silence=; patch_keyframe_s=; log_exclude=; sim_rt_priority=0; truth_rate=; log_zstd=0
terrain_feedback=on; stack_sched=normal
for kv in "$@"; do
  k="${kv%%=*}"; v="${kv#*=}"
  case "$k" in
    can) can="$v" ;; lcm) lcm="$v" ;; speed) speed="$v" ;; timeout_wall) timeout_wall="$v" ;;
    timeout_sim) timeout_sim="$v" ;; scenario) scenario="$v" ;; candump) candump="$v" ;;
    sim_can) sim_can="$v" ;; sim_lcm) sim_lcm="$v" ;;
    planner_params) planner_params="$v" ;; sim_lcm_log) sim_lcm_log="$v" ;;
    sim_silence) sim_silence="$v" ;; patch_keyframe_s) patch_keyframe_s="$v" ;;
    log_exclude) log_exclude="$v" ;; sim_rt_priority) sim_rt_priority="$v" ;;
    truth_rate) truth_rate="$v" ;; log_zstd) log_zstd="$v" ;; stack_sched) stack_sched="$v" ;;
    without_sim) without_sim="$v" ;; localization) localization="$v" ;; world) world="$v" ;;
    terrain_feedback) terrain_feedback="$v" ;;
    *) echo "make_stack.sh: unknown key $k" >&2; exit 2 ;;
  esac
done
[ -n "$sim_can" ] || sim_can="$can"; [ -n "$sim_lcm" ] || sim_lcm="$lcm"
maps="$OUT/maps"; mkdir -p "$maps"
candump_args=""; [ "$candump" = 1 ] && candump_args=", --candump, $OUT/can.log"
# the monitor integrates the motor energy from the same candump log at the end
monitor_args=""; [ "$candump" = 1 ] && monitor_args=", --candump, $OUT/can.log"
[ -n "$sim_lcm_log" ] && candump_args="$candump_args, --lcm-log, $sim_lcm_log"
[ -n "$sim_silence" ] && candump_args="$candump_args, --silence-can, \"$sim_silence\""
[ "$sim_rt_priority" != 0 ] && candump_args="$candump_args, --rt-priority, \"$sim_rt_priority\""
[ -n "$truth_rate" ] && candump_args="$candump_args, --truth-rate, \"$truth_rate\""
[ -n "$patch_keyframe_s" ] && candump_args="$candump_args, --patch-keyframe-s, \"$patch_keyframe_s\""
# The scenario's site (planner parameters, map files), as the simulator reads the scenario.
bin=""
for d in "${POLIBOT_BIN_DIR:-}" "$BUILD_ARG/bin" "$(dirname "$0")/../../../bin"; do
  [ -n "$d" ] && [ -x "$d/polibot-sim" ] && { bin="$(cd "$d" && pwd)"; break; }
done
die() { echo "make_stack.sh: $*" >&2; exit 2; }
[ -n "$bin" ] || die "polibot-sim not found (\$POLIBOT_BIN_DIR, $BUILD_ARG/bin, beside share/)"
site="$("$bin/polibot-sim" --scenario "$scenario" --print-planner-params --print-terrain-files)" ||
  die "cannot read the scenario $scenario"
site_planner="$(sed -n 1p <<<"$site")"; site_dtm="$(sed -n 2p <<<"$site")"
site_materials="$(sed -n 3p <<<"$site")"
map_dir_key='${POLIBOT_MAP_DIR}'  # what the simulator expands to $maps (its env below)
site_dtm="${site_dtm/#"$map_dir_key"/$maps}"
site_materials="${site_materials/#"$map_dir_key"/$maps}"
planner_in_use="${planner_params:-$site_planner}"

# terrain_feedback=off: OUT/planner_feedback_off.yaml, `base:` the planner file in use (absolute)
# and replan.terrain_feedback false. The base must have it true (through its own base: chain, as
# the planner reads it): otherwise the A/B's two sides would be the same run.
feedback_off_overlay() {
  local base="$planner_in_use" d fb
  if [ -z "$base" ]; then
    for d in "${POLIBOT_CONFIG_DIR:-}" "$BUILD_ARG/etc/polibot" \
             "$(dirname "$0")/../../../etc/polibot" /etc/polibot; do
      [ -n "$d" ] && [ -f "$d/planner.yaml" ] && { base="$d/planner.yaml"; break; }
    done
    [ -n "$base" ] || die "planner.yaml not found in the config folders"
  fi
  [ -f "$base" ] || die "planner parameters $base not found"
  base="$(cd "$(dirname "$base")" && pwd)/$(basename "$base")"
  fb="$("$bin/polibot-campaign" params "$base" --get replan.terrain_feedback 2>&1)" ||
    fb="absent ($fb)"
  [ "$fb" = true ] ||
    die "$base: replan.terrain_feedback is $fb, not true: terrain_feedback=off would change nothing"
  printf '# Generated by tools/demo/make_stack.sh (terrain_feedback=off)\nbase: "%s"\n%s\n' \
    "$base" "replan: {terrain_feedback: false}" > "$OUT/planner_feedback_off.yaml"
  planner_in_use="$OUT/planner_feedback_off.yaml"
}
case "$terrain_feedback" in
  on) ;;
  off) feedback_off_overlay ;;
  *) die "terrain_feedback must be on or off" ;;
esac
planner_args=""; [ -n "$planner_in_use" ] && planner_args=", --params, \"$planner_in_use\""
monitor_maps=""; [ -n "$site_dtm" ] && monitor_maps=", --dtm, \"$site_dtm\""
[ -n "$site_dtm" ] && [ -n "$site_materials" ] && monitor_maps="$monitor_maps, --materials, \"$site_materials\""
logger_args=""; [ -n "$log_exclude" ] && logger_args=", -v, -c, \"$log_exclude\""
logger_command="lcm-logger, \"--lcm-url=$lcm\", --quiet, -f$logger_args, \"$OUT/polibot.lcmlog\""
case "$log_zstd" in
  0) ;;
  1) logger_command="bash, \"$(cd "$(dirname "$0")" && pwd)/zstd_logger.sh\", \"$OUT/polibot.lcmlog.zst\", \"--lcm-url=$lcm\", --quiet$logger_args" ;;
  *) echo "make_stack.sh: log_zstd must be 0 or 1" >&2; exit 2 ;;
esac
pose_args=""
case "$localization" in
  odometry)
    pose_args=", --no-pose, --pose-fix-rate, \"10\", --pose-fix-noise, \"0.01\", --pose-fix-yaw-noise, \"0.001\", --pose-fix-until, \"60\""
    # odometry.yaml of the config folder (build tree, install prefix or /etc), with fuse_fixes
    # off: the start fix initialises, then pure dead reckoning
    odo=""
    for d in "${POLIBOT_CONFIG_DIR:-}" "$BUILD_ARG/etc/polibot" "$(dirname "$0")/../../../etc/polibot" /etc/polibot; do
      [ -n "$d" ] && [ -f "$d/odometry.yaml" ] && { odo="$d/odometry.yaml"; break; }
    done
    [ -n "$odo" ] || { echo "make_stack.sh: odometry.yaml not found in the config folders" >&2; exit 2; }
    sed 's/^fuse_fixes: true/fuse_fixes: false/' "$odo" > "$OUT/odometry.yaml" ;;
  sim) ;;
  *) echo "make_stack.sh: localization must be odometry or sim" >&2; exit 2 ;;
esac
sim_cmd="[polibot-sim, --scenario, \"$scenario\", --mode, realtime, --speed-factor, \"$speed\", --can, \"$sim_can\", --lcm, \"$sim_lcm\"$candump_args$pose_args]"
echo "$sim_cmd" > "$OUT/sim_command.txt"
{
cat <<YAML
# Generated by tools/demo/make_stack.sh
grace_period_s: 3
stop_when: monitor
world: "$world"
processes:
YAML
[ "$without_sim" = 1 ] || cat <<YAML
  - name: sim
    command: $sim_cmd
    env: ["POLIBOT_MAP_DIR=$maps"]
    restart: false
    required: true
    log: sim.log
YAML
[ "$localization" = odometry ] && cat <<YAML
  - name: odometry
    command: [polibot-odometry, --clock, sim, --can, "$can", --lcm, "$lcm", --no-mlock, --params, "$OUT/odometry.yaml"]
    log: odometry.log
YAML
cat <<YAML
  - name: proprio
    command: [polibot-proprio, --clock, sim, --can, "$can", --lcm, "$lcm", --no-mlock]
    log: proprio.log
  - name: suspension
    command: [polibot-suspension, --clock, sim, --can, "$can", --lcm, "$lcm", --no-mlock]
    log: suspension.log
  - name: planner
    command: [polibot-planner, --clock, sim, --can, "$can", --lcm, "$lcm", --no-mlock$planner_args]
    required: true
    log: planner.log
  - name: logger
    command: [$logger_command]
    restart: false
    log: logger.log
  - name: monitor
    command: [polibot-demo-monitor$monitor_maps, --out, "$OUT", --lcm, "$lcm", --timeout-wall, "$timeout_wall", --timeout-sim, "$timeout_sim"$monitor_args]
    restart: false
YAML
} > "$OUT/stack.yaml"
case "$stack_sched" in
  normal) ;;
  batch|idle) sed -i "/^  - name: /{/^  - name: sim\$/!s/\$/\n    sched: $stack_sched/}" "$OUT/stack.yaml" ;;
  *) die "stack_sched must be normal, batch or idle" ;;
esac
echo "$OUT/stack.yaml"
