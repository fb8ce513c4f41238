#!/usr/bin/env bash
# Issue 16: polibot-replay on hostile logs. A time jump in one record must not make the nodes step
# through the gap (old: 512 MB in 8 s for one candump line stamped 1e5 s); a damaged LCM log must
# be replayed past the damage and reported (exit 3), never crash (old: SIGSEGV inside liblcm on a
# data length of 0x7FFFFFFF) or stop silently with exit 0; a text file is not an LCM log (exit 2).
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
edit="python3 $S/tests/system/replay/lcmlog_edit.py"
passed=0

"$B/bin/polibot-sim" --scenario "$S/sim/scenarios/flat.yaml" --mode lockstep --can none \
  --lcm none --duration 4 --candump "$tmp/in.log" --lcm-log "$tmp/in.lcmlog" 2>/dev/null
# replay NAME ARGS...: runs with a time and memory bound, keeps stdout+stderr and the exit code.
source "$S/tests/common/memory_bound.sh"
bound="$(memory_bound "$B/bin/polibot-replay" 4000000)"
replay() {
  local name=$1; shift
  set +e
  ( eval "$bound"; timeout 60 "$B/bin/polibot-replay" --out "$tmp/$name.out.lcmlog" "$@" ) \
    > "$tmp/$name.txt" 2>&1
  echo $? > "$tmp/$name.rc"
  set -e
  cat "$tmp/$name.txt"
}
steps() { sed -n 's/.* \([0-9]*\) steps,.*/\1/p' "$tmp/$1.txt"; }
lcm_in() { sed -n 's/.*CAN frames, \([0-9]*\) LCM events in.*/\1/p' "$tmp/$1.txt"; }
rc() { cat "$tmp/$1.rc"; }

replay base --candump "$tmp/in.log" --lcm-log "$tmp/in.lcmlog" --nodes proprio,suspension
[ "$(rc base)" = 0 ] || fail "clean replay exit $(rc base)"
base_steps=$(steps base); base_lcm=$(lcm_in base)
[ "$base_steps" -gt 100 ] || fail "clean replay made $base_steps steps"

# 1. one candump line stamped 1e5 s later, in the middle
n=$(wc -l < "$tmp/in.log"); half=$((n / 2))
awk -v h="$half" 'NR==h { split($1, a, "[(.)]"); printf "(%010d.%s) %s %s\n", a[2] + 100000, a[3], $2, $3 } { print }' \
  "$tmp/in.log" > "$tmp/jump.log"
replay canjump --candump "$tmp/jump.log" --lcm-log "$tmp/in.lcmlog" --nodes proprio,suspension
[ "$(rc canjump)" = 0 ] || fail "candump time jump: exit $(rc canjump)"
[ "$(steps canjump)" -le $((base_steps + 2)) ] || fail "stepped through the gap: $(steps canjump) vs $base_steps"
grep -q "1 events with a time jump dropped" "$tmp/canjump.txt" || fail "jump not reported"
passed=$((passed + 1))

# 2. one LCM event +1e13 us
$edit "$tmp/in.lcmlog" "$tmp/jump.lcmlog" shift-event 100 10000000000000
replay lcmjump --candump "$tmp/in.log" --lcm-log "$tmp/jump.lcmlog" --nodes proprio,suspension
[ "$(rc lcmjump)" = 0 ] || fail "LCM time jump: exit $(rc lcmjump)"
[ "$(steps lcmjump)" -le $((base_steps + 2)) ] || fail "stepped through the LCM gap: $(steps lcmjump)"
grep -q "1 events with a time jump dropped" "$tmp/lcmjump.txt" || fail "LCM jump not reported"
passed=$((passed + 1))

# 3. damaged LCM logs: replayed past the damage, reported, exit 3
events=$($edit "$tmp/in.lcmlog" count)
$edit "$tmp/in.lcmlog" "$tmp/huge.lcmlog" huge-length 50
replay huge --lcm-log "$tmp/huge.lcmlog" --nodes suspension
[ "$(rc huge)" = 3 ] || fail "huge data length: exit $(rc huge) (want 3)"
grep -q "bad event headers" "$tmp/huge.txt" || fail "huge length not reported"
[ "$(lcm_in huge)" = $((events - 1)) ] || fail "huge length: $(lcm_in huge) events, want $((events - 1))"
$edit "$tmp/in.lcmlog" "$tmp/sync.lcmlog" bad-sync 50
replay sync --lcm-log "$tmp/sync.lcmlog" --nodes suspension
[ "$(rc sync)" = 3 ] || fail "bad sync: exit $(rc sync)"
[ "$(lcm_in sync)" = $((events - 1)) ] || fail "bad sync: $(lcm_in sync) events, want $((events - 1))"
$edit "$tmp/in.lcmlog" "$tmp/trunc.lcmlog" truncate 7
replay trunc --lcm-log "$tmp/trunc.lcmlog" --nodes suspension
[ "$(rc trunc)" = 3 ] || fail "truncated: exit $(rc trunc)"
grep -q "truncated last event" "$tmp/trunc.txt" || fail "truncation not reported"
passed=$((passed + 1))

# 4. a text file is not an LCM log; garbage candump lines are counted
printf 'hello\nworld\n' > "$tmp/text.lcmlog"
replay text --lcm-log "$tmp/text.lcmlog" --nodes suspension
[ "$(rc text)" = 2 ] || fail "text file: exit $(rc text)"
grep -q "not an LCM log" "$tmp/text.txt" || fail "text file not named"
{ head -n 100 "$tmp/in.log"; echo "garbage"; tail -n +101 "$tmp/in.log"; } > "$tmp/garbage.log"
replay garbage --candump "$tmp/garbage.log" --nodes proprio
[ "$(rc garbage)" = 3 ] || fail "garbage candump line: exit $(rc garbage)"
grep -q "1 malformed candump lines" "$tmp/garbage.txt" || fail "garbage line not counted"
passed=$((passed + 1))
echo "$passed passed, 0 failed"
