#!/usr/bin/env bash
# Latency benchmark (make bench): the whole stack at real time on 2 cores (taskset -c 0,1) inside a
# private network namespace, measured from outside by polibot-latency-probe: CAN frame in ->
# terrain class out, and perceived patch in -> drive command (MOTOR_CMD) out; p50 / p99 / max.
#   run_latency.sh BUILD_DIR OUT_JSON [SECONDS]
set -euo pipefail
B="$(cd "$1" && pwd)"; json="$2"; secs="${3:-40}"
S="$(cd "$(dirname "$0")/../.." && pwd)"
out="$B/bench/latency"; rm -rf "$out"; mkdir -p "$out"
bash "$S/tools/demo/make_stack.sh" "$B" "$out" speed=1 timeout_wall=$((secs + 10)) candump=0 >/dev/null
"$S/tools/netns_run.sh" taskset -c 0,1 sh -c "
  '$B/bin/polibot-launch' '$out/stack.yaml' --bin-dir '$B/bin' --log-dir '$out/logs' > '$out/launch.log' 2>&1 &
  sleep 5
  '$B/bin/polibot-latency-probe' --duration $secs --json '$json'
  kill %1 2>/dev/null; wait"
