#!/usr/bin/env bash
# Issue 16: command lines a hostile user types. Each must end quickly with a clear message and a
# non-zero exit, never a crash (old: `polibot-plan generate --resolution nan` SIGSEGV, `--size nan`
# "vector::_M_default_append", "polibot-plan: stod", `--json` to an unwritable path exit 0, the
# benchmarks ran the whole benchmark on --help, "polibot-polibot-planner" as the process prefix).
set -euo pipefail
B="$POLIBOT_BUILD_DIR/bin"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
passed=0
source "$POLIBOT_SOURCE_DIR/tests/common/memory_bound.sh"
# expect RC PATTERN CMD...: runs with a 20 s / 2 GB bound, checks the exit code and the output.
expect() {
  local want=$1 pattern=$2; shift 2
  set +e
  out=$( (eval "$(memory_bound "$1" 2000000)"; timeout 20 "$@") 2>&1 ); rc=$?
  set -e
  [ "$rc" = "$want" ] || fail "$* -> exit $rc (want $want): $out"
  grep -q -- "$pattern" <<<"$out" || fail "$* -> no '$pattern' in: $out"
  passed=$((passed + 1))
}
expect 1 "not a finite number" "$B/polibot-plan" generate --seed 1 --out "$tmp/g" --resolution nan
expect 1 "not a finite number" "$B/polibot-plan" generate --seed 1 --out "$tmp/g" --size nan
expect 1 "'abc' is not a finite number" "$B/polibot-plan" generate --seed 1 --out "$tmp/g" --size abc
expect 1 "more than the DTM limit" "$B/polibot-plan" generate --seed 1 --out "$tmp/g" --size 100000
expect 1 "--seed" "$B/polibot-plan" generate --seed -3 --out "$tmp/g"
printf 'type octile\nheight 4\nwidth 4\nmap\n....\n....\n....\n....\n' > "$tmp/m.map"
expect 1 "cannot write" "$B/polibot-plan" plan --map "$tmp/m.map" --start 0.5 0.5 --goal 3.5 3.5 \
  --json /nonexistent-dir/x.json
for b in polibot-bench-planner polibot-bench-sim polibot-bench-suspension polibot-bench-proprio; do
  [ -x "$B/$b" ] || continue
  expect 0 "usage" "$B/$b" --help
  expect 2 "" "$B/$b" --no-such-flag
done
if [ -x "$B/polibot-planner" ]; then
  expect 2 "^polibot-planner: --duration wants a number" "$B/polibot-planner" --duration abc
fi
echo "$passed passed, 0 failed"
