#!/usr/bin/env bash
# polibot-closedloop --localization odometry refuses, before running, a set-up whose estimator
# could never start (it would publish no pose, the planner would never drive and the run would
# only time out): no pose fixes at all, or fixes without yaw while odometry.yaml waits for one
# with yaw. Exit 2 naming the missing option; with yaw in the fixes it runs. ~3 s.
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cl() { "$B/bin/polibot-closedloop" --scenario "$S/tests/fixtures/site/site_flat.yaml" \
  --timeout-sim 2 --log monitor --localization odometry "$@"; }
expect_refusal() {  # $1 = name, $2 = text the error must contain, rest = options
  local name=$1 text=$2; shift 2
  local rc=0; cl --out "$tmp/$name" "$@" > "$tmp/$name.log" 2>&1 || rc=$?
  [ "$rc" = 2 ] || { cat "$tmp/$name.log"; fail "$name: exit $rc, expected 2"; }
  grep -q -- "$text" "$tmp/$name.log" || fail "$name: error does not say '$text': $(cat "$tmp/$name.log")"
  [ ! -e "$tmp/$name/polibot.lcmlog" ] || fail "$name: it ran anyway"
}
expect_refusal no_fixes "--pose-fix-rate"
expect_refusal no_yaw "--pose-fix-yaw-noise" --pose-fix-rate 10 --pose-fix-until 1
cl --out "$tmp/ok" --pose-fix-rate 10 --pose-fix-until 1 --pose-fix-yaw-noise 0.02 \
  > "$tmp/ok.log" 2>&1 || { cat "$tmp/ok.log"; fail "fixes with yaw: did not run"; }
[ -s "$tmp/ok/polibot.lcmlog" ] || fail "fixes with yaw: no log"
echo "PASS: polibot-closedloop refuses an odometry that cannot start, runs one that can"
