#!/usr/bin/env bash
# How much of the simulator's ride miss (issue 15) the unknown suspension geometry can explain:
# draws the family of Fig. A.1 geometries that close Table 4.7 (polibot-suspension-model identify
# --write-geometries), rests the simulator on each (a private config folder with that geometry
# file, POLIBOT_CONFIG_DIR; `validate --only static`), runs the full `polibot-sim validate` on
# those that rest within STATIC_MAX_PCT (10) % of Table 4.7 and prints, per geometry and over the
# family, the count of Tables 4.14-4.17 RMS figures within +-35 %, the four unlocked/locked
# ratios, the static deviation and the unlocked bump's share with the front spring at its
# top-out. A study tool (a few s per geometry to rest, ~2 min per full run and core at the ride
# scenarios' 0.25 ms step), not part of make test.
#
# usage: tools/suspension_model/geometry_family_ride.sh [BUILD_DIR] [SAMPLES] [MAX_GEOMETRIES] [SEED]
#   defaults: build 30000 40 2; output in $OUT (default a new folder under /tmp); JOBS (2) at once.
set -euo pipefail
build=${1:-build}
samples=${2:-30000}
max=${3:-40}
seed=${4:-2}
bin="$build/bin"
etc="$build/etc/polibot"
[[ -x $bin/polibot-sim && -x $bin/polibot-suspension-model && -d $etc ]] || {
  echo "geometry_family_ride: build first (need $bin/polibot-sim, $bin/polibot-suspension-model, $etc)" >&2
  exit 2
}
out=${OUT:-$(mktemp -d /tmp/polibot_geometry_family_XXXXXX)}
mkdir -p "$out/geometries"
"$bin/polibot-suspension-model" identify --samples "$samples" --seed "$seed" \
  --write-geometries "$out/geometries" | tee "$out/identify.txt"
mapfile -t files < <(ls "$out/geometries" | sort -t_ -k2 -n | head -n "$max")
run_one() {  # geometry file name -> $out/static_<name>.json, and $out/<name>.json if it rests
  local f=$1 cfg="$out/cfg_${1%.yaml}" n=${1%.yaml}
  rm -rf "$cfg" && cp -r "$etc" "$cfg" && cp "$out/geometries/$f" "$cfg/polibot_geometry.yaml"
  # The static pose first (seconds): the full validation (minutes) only where it rests near
  # Table 4.7, the only geometries the summary counts.
  if POLIBOT_CONFIG_DIR="$cfg" "$bin/polibot-sim" validate --only static --no-png \
      --json "$out/static_$n.json" >"$out/static_$n.txt" 2>&1 &&
     python3 -c 'import json,sys; d=json.load(open(sys.argv[1]))["goals"]["static_max_deviation_pct"];
sys.exit(0 if d is not None and d <= float(sys.argv[2]) else 1)' "$out/static_$n.json" "$static_max"; then
    POLIBOT_CONFIG_DIR="$cfg" "$bin/polibot-sim" validate --json "$out/$n.json" --no-png \
      >"$out/$n.txt" 2>&1 || echo "geometry_family_ride: $f failed (see $out/$n.txt)" >&2
  fi
  rm -rf "$cfg"
}
export -f run_one
static_max=${STATIC_MAX_PCT:-10}
export out etc bin static_max
printf '%s\n' "${files[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_one {}'
python3 - "$out" "$static_max" <<'PY'
# Only geometries on which the simulator rests within STATIC_MAX_PCT of Table 4.7 are summarised:
# the simulator's own parameters (belt pretension, arm travel stops) were set on the shipped
# geometry, and on many others the vehicle does not rest near Table 4.7 (or folds its arms).
import glob, json, math, os, statistics, sys
out, static_max = sys.argv[1], float(sys.argv[2])
def f(v, spec):
    return format(v, spec) if isinstance(v, (int, float)) and math.isfinite(v) else "nan"
rows = []
for p in sorted(glob.glob(os.path.join(out, "geometry_*.json")),
                key=lambda p: int(p.rsplit("_", 1)[1].split(".")[0])):
    try:
        d = json.load(open(p))
    except (OSError, ValueError):
        continue
    g = d["goals"]
    r = {x["scenario"]: x["ours"] if x["ours"] is not None else float("nan")
         for x in g["suspension_ratio"]}
    av = d["scenarios"]["bump"]["AV_deg_s_rms_unlocked"]
    dv = d["scenarios"]["ditch"]["VA_rms_locked"]
    # the front spring's share of the unlocked bump at its top-out (spring_top_out; older JSON: nan)
    s3 = [x["unlocked"] for x in d.get("spring_top_out", [])
          if x["scenario"] == "bump" and x["spring"] == "S3"]
    rows.append((os.path.basename(p)[:-5], g["rms_within_35_pct"], r,
                 g["static_max_deviation_pct"], av, dv, s3[0] if s3 else float("nan")))
print("geometry        within  bump   ditch  step   iso_f  static%  bumpAV_u  ditchVA_l  bumpS3top")
for name, n, r, st, av, dv, s3 in rows:
    print(f"{name:15s} {n:4d}   {f(r['bump'], '.2f')}  {f(r['ditch'], '5.2f')}  {f(r['step'], '.2f')}"
          f"  {f(r['iso_f'], '.2f')}  {f(st, '6.1f')}  {f(av, '8.2f')}  {f(dv, '8.3f')}  {f(s3, '9.2f')}")
ok = [x for x in rows if x[3] is not None and x[3] <= static_max]
n_static = len(glob.glob(os.path.join(out, "static_geometry_*.json")))
print(f"{n_static} geometries rested, {len(rows)} within {static_max:g} % of Table 4.7 run in full"
      f" ({len(ok)} summarised)")
if ok:
    ns = [x[1] for x in ok]
    right = sum(all(v < 1 for v in x[2].values()) for x in ok)
    print(f"  of those: within +-35 % min {min(ns)}, median {statistics.median(ns)}, max {max(ns)} of 16;"
          f" all four ratios below 1 in {right}; ditch ratio {min(x[2]['ditch'] for x in ok):.2f}"
          f"..{max(x[2]['ditch'] for x in ok):.2f}; unlocked bump AV {min(x[4] for x in ok):.1f}"
          f"..{max(x[4] for x in ok):.1f} deg/s")
PY
echo "geometry_family_ride: results in $out"
