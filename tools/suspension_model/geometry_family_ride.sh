#!/usr/bin/env bash
# How much of the simulator's ride miss (issue 15) the unknown suspension geometry can explain:
# draws the family of Fig. A.1 geometries that close Table 4.7 (polibot-suspension-model identify
# --write-geometries), rests the simulator on each (a private config folder with that geometry
# file, POLIBOT_CONFIG_DIR; `validate --only static`), runs the full `polibot-sim validate` on
# those that rest within STATIC_MAX_PCT (10) % of Table 4.7 and prints, per geometry and over the
# family, the count of Tables 4.14-4.17 RMS figures within +-35 %, the four unlocked/locked
# ratios, the static deviation, the unlocked bump's share with the front spring at its top-out,
# the rest load N3 and the strips (geometry_family_summary.py, which reruns on an $OUT folder).
# A study tool (seconds per geometry to rest, ~2 min per full run and core at the ride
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
python3 "$(dirname "$0")/geometry_family_summary.py" "$out" "$static_max"
echo "geometry_family_ride: results in $out"
