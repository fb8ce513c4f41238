#!/bin/sh
# make test: polibot-suspension-model validate / sweep / compare-x / wall with the thesis trend
# checks (--check), the validate JSON layout of issue 5, and identify (determinism, spread,
# --write-geometries).
set -eu
tool="$POLIBOT_BUILD_DIR/bin/polibot-suspension-model"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$tool" validate --json "$out/validate.json"
python3 - "$out/validate.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = d["tables"]
cases = {"4.7": {"static": ["X_A_mm", "Z_A_mm", "theta_deg", "theta1_deg", "theta2_deg", "theta3_deg", "theta4_deg"]},
         "4.8": {"payload_80kg": ["Z_A_mm", "theta_deg"]},
         "4.9": {"under_W3": ["Z_A_mm", "theta_deg"], "under_W6": ["Z_A_mm", "theta_deg"]}}
for tab, cs in cases.items():
    for c, vs in cs.items():
        for v in vs:
            e = t[tab][c][v]
            for k in ("ours", "thesis_model", "real"):
                assert isinstance(e[k], (int, float)), (tab, c, v, k)
assert d["heldout_mean_rel_err_vs_real_pct"] >= 0
assert d["baseline_mean_rel_err_vs_real_pct"] <= d["thesis_model_baseline_mean_rel_err_vs_real_pct"]
print("validate JSON ok; held-out mean rel err vs real %.2f %%" % d["heldout_mean_rel_err_vs_real_pct"])
PY
"$tool" sweep --out "$out/sweep" --check
for f in mass track_length fsa_length; do test -s "$out/sweep/$f.csv"; test -s "$out/sweep/${f}_tension.png"; done
"$tool" compare-x --out "$out/cx" --check
test -s "$out/cx/compare_x.csv"; test -s "$out/cx/compare_x_tension.png"
"$tool" wall --out "$out/wall" --check
test -s "$out/wall/wall.csv"; test -s "$out/wall/wall_pitch.png"
# Identifiability study: deterministic for a seed, and a spread (not one number) of held-out errors.
"$tool" identify --samples 3000 --seed 7 --trends --json "$out/id1.json"
"$tool" identify --samples 3000 --seed 7 --trends --json "$out/id2.json"
cmp "$out/id1.json" "$out/id2.json"
python3 - "$out/id1.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
p = d["physical"]
assert p["n"] >= 2 and d["reconstructed"] >= p["n"], d
assert p["min_pct"] <= p["median_pct"] <= p["max_pct"], d
assert p["max_pct"] > p["min_pct"], d
assert d["trend_consistent"]["n"] <= p["n"] and d["trend_consistent_w6"]["n"] <= d["trend_consistent"]["n"], d
print("identify: %d physical geometries, held-out %.1f-%.1f %% (median %.1f %%)" % (
    p["n"], p["min_pct"], p["max_pct"], p["median_pct"]))
PY
# --write-geometries: one complete geometry file per physical geometry, each closing Table 4.7 again
# when read back (the baseline error is the reconstruction's, not the shipped file's).
"$tool" identify --samples 3000 --seed 7 --json "$out/id3.json" --write-geometries "$out/geos"
n=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['physical']['n'])" "$out/id3.json")
test "$(ls "$out/geos" | wc -l)" -eq "$n"
"$tool" validate --geometry "$out/geos/geometry_1.yaml" --json "$out/geo1.json" >/dev/null
python3 - "$out/geo1.json" "$out/validate.json" <<'PY'
import json, sys
g, shipped = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert g["baseline_mean_rel_err_vs_real_pct"] < 0.05, g["baseline_mean_rel_err_vs_real_pct"]
assert g["heldout_mean_rel_err_vs_real_pct"] != shipped["heldout_mean_rel_err_vs_real_pct"], g
print("identify --write-geometries: geometry_1 closes Table 4.7, held-out %.1f %%"
      % g["heldout_mean_rel_err_vs_real_pct"])
PY
echo "suspension tool checks passed"
