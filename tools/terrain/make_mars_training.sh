#!/bin/sh
# Training traverses on synthetic Mars maps that are NOT the demo's (seeds other than 1): the whole
# stack runs (the planner drives the simulator across craters, slopes and bedrock/gravel/regolith
# patches), and the simulator logs its CAN bus and its LCM output (POLIBOT_SIM_TRUTH labels) on sim
# time. Appends "can.log lcm.log speed" lines to OUT/runs_mars.txt for polibot-terrain dataset.
# Runs inside a private network namespace (tools/netns_run.sh).
# usage: make_mars_training.sh BUILD_DIR OUT_DIR SEED...
set -eu
BUILD=$(cd "${1:?build dir}" && pwd); OUT=${2:?out dir}; shift 2
SRC=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT"; OUT=$(cd "$OUT" && pwd)
: > "$OUT/runs_mars.txt"
for seed in "$@"; do
  run="$OUT/mars_$seed"
  rm -rf "$run"; mkdir -p "$run"
  sed -e "s/^name: .*/name: mars_train_$seed/" -e "s/^  mars_seed: .*/  mars_seed: $seed/" \
    "$SRC/sim/scenarios/mars_default.yaml" > "$run/scenario.yaml"
  sed -e "s/^  synthetic_seed: .*/  synthetic_seed: $seed/" \
    -e "s|^thesis_reference: .*|thesis_reference: $SRC/data/thesis-reference.json|" \
    "$SRC/onboard/planner/params/planner.yaml" > "$run/planner.yaml"
  echo "[mars_training] seed $seed: driving the stack across map $seed" >&2
  bash "$SRC/tools/demo/make_stack.sh" "$BUILD" "$run" scenario="$run/scenario.yaml" \
    planner_params="$run/planner.yaml" sim_lcm_log="$run/sim.lcm" speed=8 timeout_wall=150 >/dev/null
  "$SRC/tools/netns_run.sh" "$BUILD/bin/polibot-launch" "$run/stack.yaml" --bin-dir "$BUILD/bin" \
    --log-dir "$run/logs" > "$run/launch.log" 2>&1 || true
  grep -h '"goal_reached"\|"distance_travelled_m"' "$run/summary.json" >&2 || true
  echo "mars_$seed/can.log mars_$seed/sim.lcm 0.4" >> "$OUT/runs_mars.txt"
done
