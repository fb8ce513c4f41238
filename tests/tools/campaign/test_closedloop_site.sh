#!/usr/bin/env bash
# polibot-closedloop and a scenario's site: without --planner-params the planner reads the
# scenario's planner_params (an overlay of planner.yaml; shown by one with a misspelt key, which
# must stop the run naming that file), --planner-params wins, and the fixture site runs.
# Scenario and planner files are overlays of the fixtures (params.hpp `base:`). ~3 s.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
fx="$S/tests/fixtures/site"
cl() { "$B/bin/polibot-closedloop" --timeout-sim 3 --log monitor "$@"; }

cl --scenario "$fx/site_flat.yaml" --out "$tmp/site" > "$tmp/site.log" 2>&1 ||
  { cat "$tmp/site.log"; fail "the fixture site does not run"; }
printf 'base: planner.yaml\ndrive: {max_sped: 1}\n' > "$tmp/typo.yaml"
printf 'base: "%s"\nplanner_params: typo.yaml\n' "$fx/site_flat.yaml" > "$tmp/scenario.yaml"
rc=0; cl --scenario "$tmp/scenario.yaml" --out "$tmp/typo" > "$tmp/typo.log" 2>&1 || rc=$?
[ "$rc" = 2 ] || { cat "$tmp/typo.log"; fail "the scenario's planner_params were not read (rc $rc)"; }
grep -q "$tmp/typo.yaml: unknown parameter(s): drive.max_sped" "$tmp/typo.log" ||
  fail "error does not name the site's file: $(cat "$tmp/typo.log")"
cl --scenario "$tmp/scenario.yaml" --out "$tmp/explicit" \
  --planner-params "$B/etc/polibot/planner.yaml" > "$tmp/explicit.log" 2>&1 ||
  { cat "$tmp/explicit.log"; fail "--planner-params did not win over the scenario's"; }
echo "PASS: polibot-closedloop runs the scenario's planner_params unless --planner-params"
