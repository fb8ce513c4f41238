#!/bin/sh
# `polibot-sim validate` reports a run that does not get through its window instead of an RMS
# over a stuck rover: with the ditch scenario cut to 12 s (the rover is then still short of the
# far edge), both ditch runs are listed in incomplete_windows with how far they got, their
# figures have the verdict "incomplete" and are not counted within, the ditch ratio is marked
# incomplete, and the text report says WINDOW NOT COMPLETED. The shipped scenario completes.
set -eu
dir="$(mktemp -d "${TMPDIR:-/tmp}/polibot_sim_incomplete_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
cp -r "$POLIBOT_SOURCE_DIR/sim/scenarios" "$dir/scenarios"
sed -i 's/^duration_s: .*/duration_s: 12.0/' "$dir/scenarios/ditch.yaml"
bin="$POLIBOT_BUILD_DIR/bin/polibot-sim"
"$bin" validate --reduced --only ditch --no-png --scenario-dir "$dir/scenarios" --json "$dir/short.json" \
  > "$dir/short.txt"
grep -q "WINDOW NOT COMPLETED: ditch unlocked" "$dir/short.txt"
grep -q "WINDOW NOT COMPLETED: ditch locked" "$dir/short.txt"
"$bin" validate --reduced --only ditch --no-png --json "$dir/full.json" > "$dir/full.txt"
if grep -q "WINDOW NOT COMPLETED" "$dir/full.txt"; then
  echo "the shipped ditch scenario did not complete its window"; exit 1
fi
python3 - "$dir/short.json" "$dir/full.json" <<'PY'
import json, sys
short, full = (json.load(open(f)) for f in sys.argv[1:3])
inc = {(w["scenario"], w["mode"]): w for w in short["incomplete_windows"]}
assert set(inc) == {("ditch", "unlocked"), ("ditch", "locked")}, inc
for w in inc.values():
    assert w["x_reached_m"] < w["x_end_m"], w
g = short["goals"]
assert g["rms_within_35_pct"] == 0, g["rms_within_35_pct"]
assert g["figure_verdicts"]["incomplete"] == 4, g["figure_verdicts"]
assert all(f["verdict"] == "incomplete" for f in g["figures"]), g["figures"]
assert all(not r["complete"] for r in g["suspension_ratio"]), g["suspension_ratio"]
assert full["incomplete_windows"] == [], full["incomplete_windows"]
assert full["goals"]["figure_verdicts"]["incomplete"] == 0
assert all(r["complete"] for r in full["goals"]["suspension_ratio"])
print("short ditch: both windows incomplete (reached", [round(w["x_reached_m"], 3) for w in inc.values()],
      "of", round(next(iter(inc.values()))["x_end_m"], 3), "m); shipped ditch complete")
PY
echo PASS
