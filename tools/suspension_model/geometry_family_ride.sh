#!/usr/bin/env bash
# How much of the simulator's ride miss (issue 15) the unknown suspension geometry can explain:
# draws the family of Fig. A.1 geometries that close Table 4.7 (polibot-suspension-model identify
# --write-geometries), runs the full `polibot-sim validate` on each (a private config folder with
# that geometry file, POLIBOT_CONFIG_DIR) and prints, per geometry and over the family, the count of
# Tables 4.14-4.17 RMS figures within +-35 %, the four unlocked/locked ratios and the static
# deviation, over the geometries on which the simulator rests near Table 4.7 (STATIC_MAX_PCT, 10).
# A study tool (about 25 s per geometry and core), not part of make test.
#
# usage: tools/suspension_model/geometry_family_ride.sh [BUILD_DIR] [SAMPLES] [MAX_GEOMETRIES] [SEED]
#   defaults: build 30000 40 2; output in $OUT (default a new folder under /tmp).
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
run_one() {  # geometry file name -> $out/<name>.json
  local f=$1 cfg="$out/cfg_${1%.yaml}"
  rm -rf "$cfg" && cp -r "$etc" "$cfg" && cp "$out/geometries/$f" "$cfg/polibot_geometry.yaml"
  POLIBOT_CONFIG_DIR="$cfg" "$bin/polibot-sim" validate --json "$out/${f%.yaml}.json" --no-png \
    >"$out/${f%.yaml}.txt" 2>&1 || echo "geometry_family_ride: $f failed (see $out/${f%.yaml}.txt)" >&2
  rm -rf "$cfg"
}
export -f run_one
export out etc bin
printf '%s\n' "${files[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_one {}'
python3 - "$out" "${STATIC_MAX_PCT:-10}" <<'PY'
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
    rows.append((os.path.basename(p)[:-5], g["rms_within_35_pct"], r,
                 g["static_max_deviation_pct"], av, dv))
print("geometry        within  bump   ditch  step   iso_f  static%  bumpAV_u  ditchVA_l")
for name, n, r, st, av, dv in rows:
    print(f"{name:15s} {n:4d}   {f(r['bump'], '.2f')}  {f(r['ditch'], '5.2f')}  {f(r['step'], '.2f')}"
          f"  {f(r['iso_f'], '.2f')}  {f(st, '6.1f')}  {f(av, '8.2f')}  {f(dv, '8.3f')}")
ok = [x for x in rows if x[3] is not None and x[3] <= static_max]
print(f"{len(rows)} geometries run, {len(ok)} rest within {static_max:g} % of Table 4.7 in the simulator")
if ok:
    ns = [x[1] for x in ok]
    right = sum(all(v < 1 for v in x[2].values()) for x in ok)
    print(f"  of those: within +-35 % min {min(ns)}, median {statistics.median(ns)}, max {max(ns)} of 16;"
          f" all four ratios below 1 in {right}; ditch ratio {min(x[2]['ditch'] for x in ok):.2f}"
          f"..{max(x[2]['ditch'] for x in ok):.2f}; unlocked bump AV {min(x[4] for x in ok):.1f}"
          f"..{max(x[4] for x in ok):.1f} deg/s")
PY
echo "geometry_family_ride: results in $out"
