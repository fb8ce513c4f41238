#!/usr/bin/env bash
# Issue 16: SIGINT/SIGTERM stop polibot-sim after the current tick, and its candump and LCM logs end
# on a whole record (old: no handler, the last stdio buffer - up to 4 KiB - was lost, the candump
# log ended in a half line).
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
for sig in TERM INT; do
  "$B/bin/polibot-sim" --scenario "$S/sim/scenarios/flat.yaml" --mode realtime --duration 600 \
    --can none --lcm none --candump "$tmp/$sig.log" --lcm-log "$tmp/$sig.lcmlog" \
    2> "$tmp/$sig.err" &
  pid=$!
  sleep 1.5
  kill -"$sig" "$pid"
  set +e; timeout 10 tail --pid="$pid" -f /dev/null; wait "$pid"; rc=$?; set -e
  cat "$tmp/$sig.err"
  [ "$rc" = 0 ] || fail "SIG$sig: exit $rc"
  grep -q "stopped by signal" "$tmp/$sig.err" || fail "SIG$sig: not handled"
  [ -s "$tmp/$sig.log" ] || fail "SIG$sig: empty candump log"
  [ "$(tail -c 1 "$tmp/$sig.log" | od -An -c | tr -d ' ')" = '\n' ] || fail "SIG$sig: half line at the end"
  out=$("$B/bin/polibot-candecode" "$tmp/$sig.log" 2>&1 >/dev/null)
  echo "$out"
  grep -q " 0 malformed lines" <<<"$out" || fail "SIG$sig: candump log has malformed lines"
  n=$(python3 "$S/tests/system/replay/lcmlog_edit.py" "$tmp/$sig.lcmlog" count) \
    || fail "SIG$sig: LCM log does not end on a whole event"
  [ "$n" -gt 10 ] || fail "SIG$sig: only $n LCM events"
done
echo "2 passed, 0 failed"
