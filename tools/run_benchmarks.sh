#!/usr/bin/env bash
# make bench: every benchmark executable (build/bin/polibot-bench-*) and the full-length reports.
# Results (stdout of each, plus JSON where a tool writes one) go to BUILD/bench/.
set -uo pipefail
build="${1:-build}"
out="$build/bench"; mkdir -p "$out"
status=0
run() {
  local name="$1"; shift
  echo "=== $name: $*"
  local t0=$(date +%s.%N)
  if "$@" 2>&1 | tee "$out/$name.txt"; then :; else echo "!!! $name failed"; status=1; fi
  echo "=== $name took $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
}
# One core each (taskset -c 0), as the goals are stated. Sim and planner also write JSON.
for b in "$build"/bin/polibot-bench-*; do
  [ -x "$b" ] || continue
  n="$(basename "$b")"
  case "$n" in
    polibot-bench-sim|polibot-bench-planner) run "$n" taskset -c 0 "$b" --json "$out/$n.json" ;;
    *) run "$n" taskset -c 0 "$b" ;;
  esac
done
# Full-length validation / evaluation reports (the tests run reduced versions).
[ -x "$build/bin/polibot-sim" ] && run sim-validate "$build/bin/polibot-sim" validate --json "$out/sim_validate.json"
# The same with the taut-belt overlay (sim/params/polibot_sim_taut_belt.yaml: why it is not the
# default there), side by side with the default's report.
[ -x "$build/bin/polibot-sim" ] && run sim-validate-taut-belt "$build/bin/polibot-sim" validate \
  --json "$out/sim_validate_taut_belt.json" --params "$build/etc/polibot/polibot_sim_taut_belt.yaml"
[ -x "$build/bin/polibot-suspension-model" ] && run suspension-validate "$build/bin/polibot-suspension-model" validate --json "$out/suspension_validate.json"
[ -x "$build/bin/polibot-suspension-model" ] && run suspension-identify "$build/bin/polibot-suspension-model" identify --samples 150000 --seed 2 --trends --json "$out/suspension_identify.json"
[ -x "$build/bin/polibot-terrain" ] && [ -d data/vulpi ] && run terrain-eval-vulpi "$build/bin/polibot-terrain" eval --data data/vulpi --repeats 10 --nested-repeats 2 --n-train 5 --json "$out/terrain_eval_vulpi.json"
[ -x "$build/bin/polibot-latency-probe" ] && run latency bash tools/bench_latency/run_latency.sh "$build" "$out/latency.json" 40
# Planner success over 20 random maps: closed-loop lockstep runs through polibot-campaign (local
# backend, one run per core), then the report (success rate with its Wilson interval).
if [ -x "$build/bin/polibot-campaign" ] && [ -x "$build/bin/polibot-closedloop" ]; then
  rm -rf "$out/campaign_planner_success"  # a fresh measurement, not a resumed one
  run campaign-planner-success "$build/bin/polibot-campaign" --build-dir "$build" run \
    tools/campaign/campaigns/planner_success.yaml --out "$out/campaign_planner_success"
  run campaign-planner-success-report "$build/bin/polibot-campaign" report \
    "$out/campaign_planner_success"
fi
echo "benchmark outputs in $out"
exit $status
