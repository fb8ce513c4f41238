#!/usr/bin/env bash
# Issue 19: the map is wrong. The same seeded lockstep run (polibot-closedloop, deterministic)
# twice, terrain feedback on and off. Two cases (argument):
#  mars  (default; reduced length) mars_hidden_sand, sand the prior material map calls
#        bedrock/gravel across the best prior path, started ~20 m before the sand and cut at
#        FEEDBACK_SIM_S (120 s) of simulated time. Since the avoid-cross-or-keep rule
#        (planner_node.hpp) the planner crosses this sand (avoiding means backing out and going
#        west of the big crater): the less-sand margin comes from the first decision's new crossing
#        path, re-ranked by the felt sand's c4 (2026-12-22: 17.9 vs 20.7 m).
#  climb (whole run, ~400 s simulated) climb_hidden_sand, a sand lane up a climb of grade 0.2 that
#        the prior calls paved: where avoiding pays. Also asserts the goal of the issue on the
#        scenario's seed: both reach the goal, with feedback in less time and with less motor
#        energy (the candump's MC_L/R_STATUS2 frames), not stuck.
# Both assert: with feedback at least one terrain-triggered replan (COST_INCREASE, detail
# "terrain: sand felt ..."), fewer metres driven on sand (simulator truth) than without; without
# feedback no terrain replan at all (the switch works).
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
# FEEDBACK_OUT=DIR keeps the runs (summaries, report.png) there instead of a removed temporary folder.
if [ -n "${FEEDBACK_OUT:-}" ]; then tmp="$FEEDBACK_OUT"; mkdir -p "$tmp"
else tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT; fi
fail() { echo "FAIL: $*"; exit 1; }
case="${1:-mars}"
case "$case" in
  mars)
    sim_s="${FEEDBACK_SIM_S:-120}"
    # The shipped scenario with the start moved onto the prior path ~20 m before the sand: an
    # overlay of it (params.hpp `base:`), so its own relative paths stay valid.
    printf 'base: "%s"\nstart: {from_terrain: false, x_m: 154.8, y_m: 35.3, yaw_deg: 52.0}\n' \
      "$S/sim/scenarios/mars_hidden_sand.yaml" > "$tmp/scenario.yaml" ;;
  climb)
    sim_s="${FEEDBACK_SIM_S:-900}"
    printf 'base: "%s"\n' "$S/sim/scenarios/climb_hidden_sand.yaml" > "$tmp/scenario.yaml" ;;
  *) fail "unknown case '$case' (mars or climb)" ;;
esac
# On: the planner parameters the site runs with (its planner_params, else planner.yaml); off: the
# same with replan.terrain_feedback false, an overlay (no edited copy).
pl="$("$B/bin/polibot-sim" --scenario "$tmp/scenario.yaml" --print-planner-params)" ||
  fail "cannot read the scenario overlay"
[ -n "$pl" ] || pl="$B/etc/polibot/planner.yaml"
fb="$("$B/bin/polibot-campaign" params "$pl" --get replan.terrain_feedback)" || fb="absent"
[ "$fb" = true ] || fail "$pl: replan.terrain_feedback is $fb, not true"
printf 'base: "%s"\n' "$pl" > "$tmp/planner_on.yaml"
printf 'base: "%s"\nreplan: {terrain_feedback: false}\n' "$pl" > "$tmp/planner_off.yaml"

run() {  # $1 = on|off
  mkdir -p "$tmp/$1"
  local maps; maps="$("$B/bin/polibot-sim" --scenario "$tmp/scenario.yaml" --print-terrain-files)"
  maps="${maps//\$\{POLIBOT_MAP_DIR\}/$tmp/$1/maps}"
  POLIBOT_MAP_DIR="$tmp/$1/maps" "$B/bin/polibot-closedloop" --scenario "$tmp/scenario.yaml" \
    --out "$tmp/$1" --planner-params "$tmp/planner_$1.yaml" --timeout-sim "$sim_s" --log monitor \
    --candump 1 > "$tmp/$1/run.log" 2>&1
  "$B/bin/polibot-demo-monitor" --lcm-log "$tmp/$1/polibot.lcmlog" --out "$tmp/$1" \
    --dtm "$(sed -n 1p <<< "$maps")" --materials "$(sed -n 2p <<< "$maps")" \
    --candump "$tmp/$1/can.log" --timeout-sim "$sim_s" >> "$tmp/$1/run.log" 2>&1 ||
    true   # exit 1: goal not reached (the mars case is cut)
}
run on & p_on=$!
run off & p_off=$!
wait $p_on || { tail -20 "$tmp/on/run.log"; fail "feedback-on run failed"; }
wait $p_off || { tail -20 "$tmp/off/run.log"; fail "feedback-off run failed"; }
for s in on off; do [ -s "$tmp/$s/summary.json" ] || { tail -20 "$tmp/$s/run.log"; fail "no summary ($s)"; }; done

python3 - "$tmp/on/summary.json" "$tmp/off/summary.json" "$case" <<'PY'
import json, sys
on, off = (json.load(open(p)) for p in sys.argv[1:3])
whole_run = sys.argv[3] == "climb"
def terrain_replans(s):
    return [e for e in s["replan_events"]
            if e["reason"] == "COST_INCREASE" and e["detail"].startswith("terrain: sand felt")]
r_on, r_off = terrain_replans(on), terrain_replans(off)
sand_on, sand_off = on["terrain_truth"]["metres_on_sand"], off["terrain_truth"]["metres_on_sand"]
print(f"feedback on : {len(r_on)} terrain replans, {sand_on:.1f} m on sand, "
      f"{on['distance_travelled_m']:.1f} m driven in {on['sim_time_s']:.1f} s")
for e in r_on:
    print(f"   t={e['t_s']:.1f} s at ({e['x_m']:.1f}, {e['y_m']:.1f}): {e['detail']}")
print(f"feedback off: {len(r_off)} terrain replans, {sand_off:.1f} m on sand, "
      f"{off['distance_travelled_m']:.1f} m driven in {off['sim_time_s']:.1f} s")
bad = []
if not r_on:
    bad.append("no terrain-triggered replan with feedback on")
if r_off:
    bad.append("terrain-triggered replan with feedback off")
if sand_off <= 0:
    bad.append("the run without feedback never reached the sand (the test does not test)")
if not sand_on < sand_off:
    bad.append(f"feedback did not reduce the sand driven ({sand_on:.1f} vs {sand_off:.1f} m)")
if whole_run:  # the goal of the issue on this seed
    t_on, t_off = on["sim_time_s"], off["sim_time_s"]
    e_on, e_off = (s["motor_energy"]["joules"] / 1e3 for s in (on, off))
    print(f"time to goal {t_on:.1f} vs {t_off:.1f} s, motor energy {e_on:.2f} vs {e_off:.2f} kJ")
    for name, s in (("on", on), ("off", off)):
        if not s["goal_reached"]:
            bad.append(f"feedback {name}: goal not reached")
        if s["terrain_truth"]["stuck"]:
            bad.append(f"feedback {name}: stuck")
    if not t_on < t_off:
        bad.append(f"feedback did not save time ({t_on:.1f} vs {t_off:.1f} s)")
    if not e_on < e_off:
        bad.append(f"feedback did not save motor energy ({e_on:.2f} vs {e_off:.2f} kJ)")
if bad:
    print("FAIL: " + "; ".join(bad))
    sys.exit(1)
print("PASS: terrain feedback replans and drives less sand than the same seed without it"
      + (", in less time and energy" if whole_run else ""))
PY
