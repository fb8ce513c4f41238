#!/bin/sh
# Builds the simulator training set and the default terrain model:
#   1. runs polibot-sim (lockstep, deterministic) on every training scenario
#      sim/scenarios/{paved,gravel,sand}_{0.1,0.15}_{fwd,rev}*.yaml, logging the CAN bus (candump)
#      and the LCM traffic (POLIBOT_SIM_TRUTH = labels);
#   2. polibot-terrain dataset (manifest of the runs) -> dataset CSV;
#   3. polibot-terrain eval (generalization, Table 4.1 layout) and extrapolate 0.1 -> 0.15 m/s
#      (Table 4.3), on all signals and on the load/speed-normalised ones (S14..S17, S19, S20);
#   4. the same for the rough-terrain runs at the demo's speeds (train_rough_*.yaml, ISO 8608 class
#      C profiles at 0.25 and 0.4 m/s): the shipped model is trained on campaign + rough runs, so
#      it covers the conditions the planner drives in;
#   5. polibot-terrain train -> the model file polibot-proprio loads: all 80 features (20 signals x
#      4 moments) on campaign + rough + Mars runs; the thesis-style best set of the campaign is
#      written too (terrain_best_all_signals.pbtm).
# usage: make_sim_model.sh BUILD_DIR OUT_DIR [MODEL_PATH]
#   MODEL_PATH default: OUT_DIR/terrain_default.pbtm (copy it to onboard/proprio/models/ to ship it)
set -eu
BUILD=${1:?build dir}
OUT=${2:?output dir}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
MODEL=${3:-$OUT/terrain_default.pbtm}
SIM=$BUILD/bin/polibot-sim
TERRAIN=$BUILD/bin/polibot-terrain
mkdir -p "$OUT"
MANIFEST=$OUT/runs.txt
: > "$MANIFEST"
for f in "$SRC"/sim/scenarios/paved_*.yaml "$SRC"/sim/scenarios/gravel_*.yaml "$SRC"/sim/scenarios/sand_*.yaml; do
  [ -f "$f" ] || continue
  name=$(basename "$f" .yaml)
  speed=$(echo "$name" | sed -n 's/^[a-z]*_\([0-9.]*\)_.*$/\1/p')
  echo "[make_sim_model] $name (speed $speed m/s)" >&2
  "$SIM" --scenario "$f" --mode lockstep --can none --lcm none \
    --candump "$OUT/$name.log" --lcm-log "$OUT/$name.lcm" >&2
  echo "$name.log $name.lcm $speed" >> "$MANIFEST"
done
"$TERRAIN" dataset --manifest "$MANIFEST" --out "$OUT/sim_dataset.csv"
ROUGH=$OUT/runs_all.txt
cp "$MANIFEST" "$ROUGH"
for f in "$SRC"/sim/scenarios/train_rough_*.yaml; do
  [ -f "$f" ] || continue
  name=$(basename "$f" .yaml)
  speed=$(echo "$name" | sed -n 's/^.*_\([0-9.]*\)$/\1/p')
  echo "[make_sim_model] $name (speed $speed m/s)" >&2
  "$SIM" --scenario "$f" --mode lockstep --can none --lcm none \
    --candump "$OUT/$name.log" --lcm-log "$OUT/$name.lcm" >&2
  echo "$name.log $name.lcm $speed" >> "$ROUGH"
done
# Traverses of the whole stack on Mars maps other than the demo's (seeds 2 and 3; the demo drives
# map 1): the slopes, crater rims and mixed patches the planner meets.
MARS_SEEDS=${MARS_SEEDS:-"2 3"}
if [ -n "$MARS_SEEDS" ]; then
  sh "$SRC/tools/terrain/make_mars_training.sh" "$BUILD" "$OUT" $MARS_SEEDS
  cat "$OUT/runs_mars.txt" >> "$ROUGH"
fi
"$TERRAIN" dataset --manifest "$ROUGH" --out "$OUT/sim_dataset_all.csv"
NORM=S14,S15,S16,S17,S19,S20
"$TERRAIN" eval --data "$OUT/sim_dataset.csv" --json "$OUT/sim_eval.json"
"$TERRAIN" eval --data "$OUT/sim_dataset.csv" --signals $NORM --json "$OUT/sim_eval_normalised.json"
"$TERRAIN" extrapolate --data "$OUT/sim_dataset.csv" --train-speed 0.1 --test-speed 0.15 \
  --json "$OUT/sim_extrapolate.json"
"$TERRAIN" extrapolate --data "$OUT/sim_dataset.csv" --train-speed 0.1 --test-speed 0.15 \
  --signals $NORM --features full --json "$OUT/sim_extrapolate_normalised.json"
"$TERRAIN" eval --data "$OUT/sim_dataset_all.csv" --signals $NORM --json "$OUT/sim_eval_all_normalised.json"
"$TERRAIN" train --data "$OUT/sim_dataset.csv" --features best --out "$OUT/terrain_best_all_signals.pbtm"
"$TERRAIN" eval --data "$OUT/sim_dataset_all.csv" --json "$OUT/sim_eval_all.json"
# Shipped model: every feature of all 20 signals on campaign + rough + Mars traverses (it beats the
# normalised signals alone on slopes and crater rims; see onboard/proprio/models/README.md).
"$TERRAIN" train --data "$OUT/sim_dataset_all.csv" --features full --out "$MODEL"
echo "[make_sim_model] model: $MODEL" >&2
