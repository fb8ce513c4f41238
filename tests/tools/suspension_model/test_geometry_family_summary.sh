#!/usr/bin/env bash
# geometry_family_summary.py on a synthetic results folder: three geometries with known figures.
#  geometry_1: rests on four wheels, S3 working, 9 of 16, ditch ratio 2.0, bump AV 15;
#  geometry_2: W3 off the ground at rest (N3 0), 11 of 16, bump AV 12, strips 0.5;
#  geometry_3: rests 20 % off Table 4.7 (outside the 10 % filter: listed, not summarised).
set -euo pipefail
src=${POLIBOT_SOURCE_DIR:?}
dir=$(mktemp -d "${TMPDIR:-/tmp}/polibot_family_summary_XXXXXX")
trap 'rm -rf "$dir"' EXIT
python3 - "$dir" <<'PY'
import json, os, sys
d = sys.argv[1]
def write(n, within, static, ditch_ratio, av, strips, s3, loads):
    ratios = [("bump", 0.6), ("ditch", ditch_ratio), ("step", 0.7), ("iso_f", 0.8)]
    doc = {"goals": {"rms_within_35_pct": within, "static_max_deviation_pct": static,
                     "suspension_ratio": [{"scenario": s, "ours": r} for s, r in ratios]},
           "scenarios": {"bump": {"AV_deg_s_rms_unlocked": av},
                         "ditch": {"VA_rms_unlocked": 0.6, "VA_rms_locked": 0.6 / ditch_ratio},
                         "strips_0.1": {"VA_rms_unlocked": strips},
                         "strips_0.2": {"VA_rms_unlocked": 2 * strips}},
           "spring_top_out": [{"scenario": "bump", "spring": "S3", "unlocked": s3},
                              {"scenario": "ditch", "spring": "S3", "unlocked": 1.0}]}
    json.dump(doc, open(os.path.join(d, f"geometry_{n}.json"), "w"))
    json.dump({"static_normal_load_n": loads}, open(os.path.join(d, f"static_geometry_{n}.json"), "w"))
write(1, 9, 4.0, 2.0, 15.0, 0.05, 0.1, [100, 120, 130, 120])
write(2, 11, 5.0, 3.0, 12.0, 0.5, 0.0, [0, 150, 150, 170])
write(3, 12, 20.0, 0.5, 10.0, 0.04, 0.0, [100, 120, 130, 120])
json.dump({"static_normal_load_n": [0, 0, 0, 0]}, open(os.path.join(d, "static_geometry_4.json"), "w"))
PY
out=$(python3 "$src/tools/suspension_model/geometry_family_summary.py" "$dir" 10)
echo "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
grep -q '^4 geometries rested, 3 within 10 % of Table 4.7 run in full (2 summarised)$' <<<"$out" ||
  fail "counts"
grep -q '^  all of those: 2; within +-35 % min 9, median 10.0, max 11 of 16; all four ratios below 1 in 0; ditch ratio 2.00..3.00;' <<<"$out" ||
  fail "all summarised (geometry_3 must be filtered out by its static deviation)"
grep -q '^  on four road wheels at rest: 1; within +-35 % min 9, median 9, max 9 of 16;.* unlocked bump AV 15.0..15.0' <<<"$out" ||
  fail "four wheels down"
grep -q '^    of which S3 off its top-out (< 0.5 of the bump): 1;' <<<"$out" || fail "S3 subset"
grep -q '^  W3 off the ground at rest: 1; within +-35 % min 11,.* strips 0.1 m/s VA 0.500..0.500$' <<<"$out" ||
  fail "W3 hanging"
grep -q '^geometry_2 .* 0.00       0$' <<<"$out" || fail "per-geometry row of geometry_2 (S3top 0.00, N3 0)"
echo "geometry_family_summary OK"
