#!/usr/bin/env bash
# tools/demo/make_stack.sh and a scenario's site: the planner runs with the scenario's
# planner_params unless planner_params= is given, the demo monitor scores on the scenario's dtm
# terrain files (${POLIBOT_MAP_DIR} = OUT/maps), and terrain_feedback=off writes a two-key overlay
# of the planner file in use (no edited copy), refusing a base whose terrain feedback is not on;
# stack_sched=batch puts every process but the simulator on `sched: batch`.
# Writes stack files only; runs nothing but polibot-sim --print-* and polibot-campaign params.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
fx="$S/tests/fixtures/site"
stack() {  # $1 = out dir, rest = keys; prints the stack file's planner and monitor lines
  bash "$S/tools/demo/make_stack.sh" "$B" "$@" > /dev/null
  python3 - "$1/stack.yaml" <<'PY'
import sys, yaml
for p in yaml.safe_load(open(sys.argv[1]))["processes"]:
    if p["name"] in ("planner", "monitor"):
        print(p["name"], " ".join(p["command"][1:]))
PY
}
want() {  # $1 = text, $2 = substring, $3 = what
  case "$1" in *"$2"*) ;; *) fail "$3: '$2' not in: $1" ;; esac
}

# Default scenario: the planner's own parameters, the synthetic Mars map of the run's maps folder.
out="$(stack "$tmp/default")"
want "$out" "monitor --dtm $tmp/default/maps/mars_default_dtm.tif --materials $tmp/default/maps/mars_default_materials.tif" "default monitor"
case "$out" in *"planner --clock sim"*"--params"*) fail "default planner got --params: $out" ;; esac

# A site with planner_params and a flat terrain: its planner file, a monitor without a map.
out="$(stack "$tmp/flat" "scenario=$fx/site_flat.yaml")"
want "$out" "--params $fx/planner_site.yaml" "site planner"
case "$out" in *"--dtm"*) fail "flat site: the monitor got a map: $out" ;; esac
# planner_params= given: it wins.
out="$(stack "$tmp/mine" "scenario=$fx/site_flat.yaml" "planner_params=$B/etc/polibot/planner.yaml")"
want "$out" "--params $B/etc/polibot/planner.yaml" "explicit planner"

# A dtm site: its map files, relative to the scenario and in the run's maps folder.
out="$(stack "$tmp/dtm" "scenario=$fx/site_dtm.yaml")"
want "$out" "monitor --dtm $fx/maps/site_dtm.tif --materials $tmp/dtm/maps/site_materials.tif" "dtm site monitor"

# terrain_feedback=off: an overlay of planner.yaml of the config folder ...
out="$(stack "$tmp/off" terrain_feedback=off)"
ov="$tmp/off/planner_feedback_off.yaml"
want "$out" "--params $ov" "feedback-off planner"
[ "$(grep -vc '^#' "$ov")" = 2 ] || fail "overlay is not two keys: $(cat "$ov")"
grep -q "^base: \"$(cd "$B/etc/polibot" && pwd)/planner.yaml\"$" "$ov" || fail "overlay base: $(cat "$ov")"
[ "$("$B/bin/polibot-campaign" params "$ov" --get replan.terrain_feedback)" = false ] ||
  fail "overlay does not switch terrain feedback off"
[ "$("$B/bin/polibot-campaign" params "$ov" --get drive.max_speed_m_s)" = \
  "$("$B/bin/polibot-campaign" params "$B/etc/polibot/planner.yaml" --get drive.max_speed_m_s)" ] ||
  fail "overlay changed another key"
# ... of an explicit file ...
cp "$B/etc/polibot/planner.yaml" "$tmp/planner_copy.yaml"
stack "$tmp/off2" terrain_feedback=off "planner_params=$tmp/planner_copy.yaml" > /dev/null
grep -q "^base: \"$tmp/planner_copy.yaml\"$" "$tmp/off2/planner_feedback_off.yaml" ||
  fail "explicit base: $(cat "$tmp/off2/planner_feedback_off.yaml")"
# ... and refused when the site's planner file has terrain feedback off already.
if bash "$S/tools/demo/make_stack.sh" "$B" "$tmp/off3" "scenario=$fx/site_flat.yaml" \
    terrain_feedback=off > "$tmp/off3.log" 2>&1; then
  fail "terrain_feedback=off accepted a base with terrain feedback off"
fi
grep -q "replan.terrain_feedback is false, not true" "$tmp/off3.log" || fail "message: $(cat "$tmp/off3.log")"
# stack_sched: every process but the simulator gets the policy; the default names none; a bad
# value is refused.
bash "$S/tools/demo/make_stack.sh" "$B" "$tmp/sched" stack_sched=batch localization=odometry > /dev/null
python3 - "$tmp/sched/stack.yaml" <<'PY' || fail "stack_sched=batch: $(cat "$tmp/sched/stack.yaml")"
import sys, yaml
procs = yaml.safe_load(open(sys.argv[1]))["processes"]
assert len(procs) >= 6, procs
for p in procs:
    assert p.get("sched") == (None if p["name"] == "sim" else "batch"), p
PY
! grep -q "sched:" "$tmp/off2/stack.yaml" || fail "default stack names a sched"
if bash "$S/tools/demo/make_stack.sh" "$B" "$tmp/sched2" stack_sched=fifo > "$tmp/sched2.log" 2>&1; then
  fail "stack_sched=fifo accepted"
fi
grep -q "stack_sched must be normal, batch or idle" "$tmp/sched2.log" || fail "message: $(cat "$tmp/sched2.log")"
echo "PASS: make_stack.sh takes the site's planner parameters and map, feedback off as an overlay, stack_sched"
