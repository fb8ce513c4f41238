#!/usr/bin/env bash
# polibot-launch: restarts a dying process with a log line and a counter, stops the stack when the
# stop_when process ends, stops everything cleanly on SIGTERM, rejects a bad stack file, and
# starts a process on the scheduling policy its `sched:` names.
set -euo pipefail
launch="$POLIBOT_BUILD_DIR/bin/polibot-launch"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# 1. restart counting and stop_when
cat > "$tmp/stack.yaml" <<YAML
grace_period_s: 1
stop_when: main
processes:
  - name: flaky
    command: [sh, -c, "sleep 0.2; exit 3"]
    max_restarts: 2
    required: true
    restart_delay_s: 0.05
  - name: main
    command: [sh, -c, "sleep 2"]
  - name: sleeper
    command: [sleep, "100"]
YAML
set +e; out="$("$launch" "$tmp/stack.yaml" 2>&1)"; rc=$?; set -e
echo "$out"
echo "$out" | grep -q "flaky exited with status 3: restart 1/2" || fail "no restart line"
echo "$out" | grep -q "restarted 2 times already: giving up" || fail "no give-up line"
# giving up on flaky stops the stack before main ends: exit code 1
[ "$rc" = 1 ] || fail "expected exit 1 after giving up, got $rc"
echo "$out" | grep -q "sleeper stopped" || fail "sleeper was not stopped"
echo "$out" | grep -q "restarts: flaky=2 main=0 sleeper=0" || fail "restart counters"

# 2. SIGTERM stops all processes cleanly
cat > "$tmp/stack2.yaml" <<YAML
processes:
  - name: a
    command: [sleep, "100"]
  - name: b
    command: [sleep, "100"]
YAML
"$launch" "$tmp/stack2.yaml" > "$tmp/out2" 2>&1 & lp=$!
sleep 0.5; kill -TERM $lp; wait $lp || true
cat "$tmp/out2"
grep -q "signal received" "$tmp/out2" || fail "signal not handled"
[ "$(grep -c 'stopped (killed by signal Terminated)' "$tmp/out2")" = 2 ] || fail "children not terminated"
pgrep -f "sleep 100" >/dev/null && { pkill -f "sleep 100"; fail "orphan children left"; } || true

# 3. configuration errors name the key
printf 'processes:\n  - name: x\n    comand: [true]\n' > "$tmp/bad.yaml"
set +e; out="$("$launch" "$tmp/bad.yaml" 2>&1)"; rc=$?; set -e
[ "$rc" = 2 ] || fail "bad stack should exit 2"
echo "$out" | grep -q "processes\[0\].command" || fail "error does not name the key: $out"
# 4. crash-loop backoff, and an optional process that is given up on does not stop the others
cat > "$tmp/stack4.yaml" <<YAML
grace_period_s: 1
stop_when: main
processes:
  - name: crashy
    command: [sh, -c, "date +%s.%N >> $tmp/starts; exit 1"]
    max_restarts: 3
    restart_delay_s: 0.2
  - name: main
    command: [sh, -c, "sleep 3"]
YAML
set +e; out="$("$launch" "$tmp/stack4.yaml" 2>&1)"; rc=$?; set -e
echo "$out"
echo "$out" | grep -q "crashy exited with status 1; restarted 3 times already: giving up, the rest of the stack keeps running" \
  || fail "optional process: no give-up line"
echo "$out" | grep -q "main exited with status 0: stopping the stack (stop_when)" || fail "main did not run to its end"
[ "$rc" = 1 ] || fail "a process was given up on: expected exit 1, got $rc"
[ "$(wc -l < "$tmp/starts")" = 4 ] || fail "expected 4 starts of crashy"
# delays 0.2, 0.4, 0.8 s between the starts (each at least the delay)
python3 - "$tmp/starts" <<'PY' || fail "no crash-loop backoff"
import sys
t = [float(x) for x in open(sys.argv[1])]
gaps = [b - a for a, b in zip(t, t[1:])]
print("gaps between starts:", ["%.2f" % g for g in gaps])
sys.exit(0 if all(g >= d - 0.02 for g, d in zip(gaps, [0.2, 0.4, 0.8])) else 1)
PY
# 5. sched: the child runs on the named policy (/proc/PID/stat field 41: 0 normal, 3 batch,
# 5 idle); a policy that is not one of the three is a configuration error naming it
cat > "$tmp/stack5.yaml" <<YAML
stop_when: last
processes:
  - name: b
    sched: batch
    command: [sh, -c, "cut -d' ' -f41 /proc/self/stat > $tmp/policy_b"]
    restart: false
  - name: i
    sched: idle
    command: [sh, -c, "cut -d' ' -f41 /proc/self/stat > $tmp/policy_i"]
    restart: false
  - name: n
    command: [sh, -c, "cut -d' ' -f41 /proc/self/stat > $tmp/policy_n"]
    restart: false
  - name: last
    command: [sleep, "0.5"]
YAML
"$launch" "$tmp/stack5.yaml" > "$tmp/out5" 2>&1 || { cat "$tmp/out5"; fail "sched stack failed"; }
[ "$(cat "$tmp/policy_b")" = 3 ] || fail "sched: batch ran on policy $(cat "$tmp/policy_b")"
[ "$(cat "$tmp/policy_i")" = 5 ] || fail "sched: idle ran on policy $(cat "$tmp/policy_i")"
[ "$(cat "$tmp/policy_n")" = 0 ] || fail "default policy is $(cat "$tmp/policy_n")"
printf 'processes:\n  - name: x\n    sched: fifo\n    command: [true]\n' > "$tmp/bad5.yaml"
set +e; out="$("$launch" "$tmp/bad5.yaml" 2>&1)"; rc=$?; set -e
[ "$rc" = 2 ] || fail "sched: fifo should exit 2, got $rc"
echo "$out" | grep -q "process 'x': sched must be normal, batch or idle, not 'fifo'" ||
  fail "bad sched not named: $out"
echo "5 passed, 0 failed"
