#!/bin/sh
# `polibot-sim validate` reports a run that does not get through its window instead of an RMS
# over a stuck rover: with the ditch scenario cut to 12 s (the rover is then still short of the
# far edge), both ditch runs are listed in incomplete_windows with how far they got, their
# figures have the verdict "incomplete" and are not counted within, the ditch ratio is marked
# incomplete, and the text report says WINDOW NOT COMPLETED. ISO F's window is open-ended: a
# rover commanded to stop after 4 s (under half the speed on average) is listed too, with no
# window end. The shipped scenarios complete.
set -eu
dir="$(mktemp -d "${TMPDIR:-/tmp}/polibot_sim_incomplete_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
cp -r "$POLIBOT_SOURCE_DIR/sim/scenarios" "$dir/scenarios"
sed -i 's/^duration_s: .*/duration_s: 12.0/' "$dir/scenarios/ditch.yaml"
sed -i 's/^  t_s: \[0.0\]/  t_s: [0.0, 4.0]/; s/^  v_m_s: \[0.5\]/  v_m_s: [0.5, 0.0]/' \
  "$dir/scenarios/iso_f.yaml"
grep -q "v_m_s: \[0.5, 0.0\]" "$dir/scenarios/iso_f.yaml"
bin="$POLIBOT_BUILD_DIR/bin/polibot-sim"
"$bin" validate --reduced --only ditch,iso_f --no-png --scenario-dir "$dir/scenarios" --json "$dir/short.json" \
  > "$dir/short.txt"
grep -q "WINDOW NOT COMPLETED: ditch unlocked" "$dir/short.txt"
grep -q "WINDOW NOT COMPLETED: ditch locked" "$dir/short.txt"
"$bin" validate --reduced --only ditch,iso_f --no-png --json "$dir/full.json" > "$dir/full.txt"
grep -q "WINDOW NOT COMPLETED: iso_f unlocked averaged under half" "$dir/short.txt"
if grep -q "WINDOW NOT COMPLETED" "$dir/full.txt"; then
  echo "a shipped scenario did not complete its window"; exit 1
fi
python3 - "$dir/short.json" "$dir/full.json" <<'PY'
import json, sys
short, full = (json.load(open(f)) for f in sys.argv[1:3])
inc = {(w["scenario"], w["mode"]): w for w in short["incomplete_windows"]}
assert set(inc) == {("ditch", "unlocked"), ("ditch", "locked"), ("iso_f", "unlocked"),
                    ("iso_f", "locked")}, inc
for (sc, _), w in inc.items():
    if sc == "ditch":
        assert w["x_reached_m"] < w["x_end_m"], w
    else:
        assert w["x_end_m"] is None, w  # open-ended: no end to reach
g = short["goals"]
assert g["rms_within_35_pct"] == 0, g["rms_within_35_pct"]
assert g["figure_verdicts"]["incomplete"] == 6, g["figure_verdicts"]  # ditch VA, LA; ISO F VA
assert all(f["verdict"] == "incomplete" for f in g["figures"]), g["figures"]
assert all(not r["complete"] for r in g["suspension_ratio"]), g["suspension_ratio"]
assert full["incomplete_windows"] == [], full["incomplete_windows"]
assert full["goals"]["figure_verdicts"]["incomplete"] == 0
assert all(r["complete"] for r in full["goals"]["suspension_ratio"])
d = [w for (sc, _), w in inc.items() if sc == "ditch"]
print("short ditch: both windows incomplete (reached", [round(w["x_reached_m"], 3) for w in d],
      "of", round(d[0]["x_end_m"], 3), "m); stopped ISO F listed; shipped ditch and ISO F complete")
PY
echo PASS
