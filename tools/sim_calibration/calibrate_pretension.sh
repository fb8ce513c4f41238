#!/usr/bin/env bash
# Calibrates the simulator's belt pretension (vehicle.belt_pretension_n) against the static pose of
# Table 4.7 (issue 15). The thesis gives neither the equivalent belt's pretension nor the spring
# levers (Fig. A.1 is not in the thesis), so the pretension is the simulator's one free static
# parameter: this runs `polibot-sim validate --only static` per candidate, reads the static table's
# largest relative deviation (JSON goals.static_max_deviation_pct) and the pose, and prints the
# candidate with the smallest largest deviation. The candidates are a grid (the deviation is not
# smooth enough in the pretension for a bracketing search to pay; ~1 s per run).
#
# usage: tools/sim_calibration/calibrate_pretension.sh [BUILD_DIR] [FROM_N] [TO_N] [STEP_N]
#   defaults: build 500 800 20; parameters from $PARAMS (default sim/params/polibot_sim.yaml);
#   runs in parallel ($JOBS, default 2); output folder $OUT (default a new folder under /tmp).
set -euo pipefail
build=${1:-build}
from=${2:-500}
to=${3:-800}
step=${4:-20}
params=${PARAMS:-sim/params/polibot_sim.yaml}
sim="$build/bin/polibot-sim"
[[ -x $sim ]] || { echo "calibrate_pretension: build first (need $sim)" >&2; exit 2; }
[[ -r $params ]] || { echo "calibrate_pretension: cannot read $params" >&2; exit 2; }
grep -qE '^  belt_pretension_n: ' "$params" || {
  echo "calibrate_pretension: no 'belt_pretension_n:' key under vehicle in $params" >&2; exit 2; }
(( step > 0 && from <= to )) || { echo "calibrate_pretension: need STEP > 0, FROM <= TO" >&2; exit 2; }
out=${OUT:-$(mktemp -d /tmp/polibot_pretension_XXXXXX)}
mkdir -p "$out"
run_one() {  # pretension (N) -> $out/p<N>.json
  local p=$1
  sed -E "s/^(  belt_pretension_n: )[0-9.eE+-]+/\1$p.0/" "$params" >"$out/p$p.yaml"
  "$sim" validate --only static --no-png --json "$out/p$p.json" --params "$out/p$p.yaml" \
    >"$out/p$p.txt" 2>&1 || echo "calibrate_pretension: $p N failed (see $out/p$p.txt)" >&2
}
export -f run_one
export out params sim
seq "$from" "$step" "$to" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_one {}'
python3 - "$out" <<'PY'
import glob, json, os, sys
rows = []
for f in glob.glob(os.path.join(sys.argv[1], "p*.json")):
    j = json.load(open(f))
    s = j["scenarios"]["static"]
    rows.append((int(os.path.basename(f)[1:-5]), j["goals"]["static_max_deviation_pct"], s))
if not rows:
    sys.exit("calibrate_pretension: no run succeeded")
rows.sort()
keys = ["theta_deg", "theta1_deg", "theta2_deg", "theta3_deg", "theta4_deg", "Z_A_mm"]
print("pretension_N  max_dev_%  " + "  ".join(keys))
print("thesis                  " + "  ".join(f"{rows[0][2][k + '_thesis_unlocked']:.4g}" for k in keys))
for p, dev, s in rows:
    print(f"{p:12d}  {dev:9.2f}  " + "  ".join(f"{s[k + '_unlocked']:.4g}" for k in keys))
best = min(rows, key=lambda r: r[1])
print(f"best: belt_pretension_n {best[0]} (largest static deviation {best[1]:.2f} %)")
PY
