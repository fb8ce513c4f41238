#!/bin/sh
# Runs `polibot-sim validate --reduced` and checks the JSON report's structure: every thesis
# scenario present with the _unlocked/_locked/_thesis_unlocked/_thesis_locked keys and a
# positive realtime_factor; a PNG per scenario; and that the suspension lowers the vertical-acceleration RMS on the
# bump (the values themselves are reported, not asserted against the thesis).
set -eu
dir="$(mktemp -d "${TMPDIR:-/tmp}/polibot_sim_validate_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
out="$dir/validate.json"
"$POLIBOT_BUILD_DIR/bin/polibot-sim" validate --json "$out" --reduced
# One PNG per scenario next to the JSON (issue 15 item 5).
for sc in static bump ditch step iso_f strips_0.1 strips_0.2; do
  test -s "$dir/validate_$sc.png" || { echo "missing $dir/validate_$sc.png"; exit 1; }
done
python3 - "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["realtime_factor"] > 0, d["realtime_factor"]
need = {"static": "theta_deg", "bump": "BA_m_s2_rms", "ditch": "VA_rms", "step": "VA_rms",
        "iso_f": "VA_rms", "strips_0.1": "VA_rms", "strips_0.2": "VA_rms"}
for sc, metric in need.items():
    s = d["scenarios"][sc]
    for suffix in ("_unlocked", "_locked", "_thesis_unlocked", "_thesis_locked"):
        assert metric + suffix in s, (sc, metric + suffix)
    assert s[metric + "_unlocked"] is not None, (sc, metric)
b = d["scenarios"]["bump"]
assert b["BA_m_s2_rms_unlocked"] < b["BA_m_s2_rms_locked"], b
print("validate --reduced OK, RTF", d["realtime_factor"])
PY
