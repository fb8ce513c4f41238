#!/usr/bin/env bash
# polibot-plan plan (issue 13 item 5): the phase lines with the memory per cell once the command
# has run --progress-after S of CPU (1 s by default), --downsample K
# plans on a K x coarser grid (cells in the JSON), and a mistyped option is an error that names it.
set -euo pipefail
B="$POLIBOT_BUILD_DIR/bin"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/polibot-plan" generate --seed 1 --out "$tmp/map" > /dev/null
plan() { "$B/polibot-plan" plan --dem "$tmp/map/dtm.tif" --start 145.24 21.49 --goal 132.5 173.66 "$@"; }
plan --json "$tmp/a.json" --progress-after 0 2> "$tmp/a.err"
for phase in "DEM loaded" "planning grid built" "planned"; do
  grep -Eq "^polibot-plan: $phase after [0-9.]+ s CPU; peak memory [0-9]+ MB \([0-9]+ B per cell, 640000 cells\)$" \
    "$tmp/a.err" || { cat "$tmp/a.err"; fail "no '$phase' progress line"; }
done
# From inside the plan (the planner's ProgressHook): the first report at once, then at most one
# line per second of CPU.
grep -Eq "^polibot-plan: planning: (backbone|multigrid setup|PCG iteration|streamlines)" \
  "$tmp/a.err" || { cat "$tmp/a.err"; fail "no progress line from inside the plan"; }
python3 - "$tmp/a.err" <<'PY' || fail "progress lines from inside the plan less than 1 s apart"
import re, sys
t = [float(x) for x in re.findall(r"^polibot-plan: planning: .* after ([0-9.]+) s CPU", open(sys.argv[1]).read(), re.M)]
sys.exit(0 if all(b - a >= 1.0 - 1e-9 for a, b in zip(t, t[1:])) else 1)
PY
# The threshold gates the lines (no timing assumed: a Debug + ASan build takes ~9 s of CPU here)
plan --json "$tmp/b.json" --progress-after 1e9 2> "$tmp/b.err"
! grep -q "after .* s CPU" "$tmp/b.err" || fail "progress lines before --progress-after"
plan --json "$tmp/f.json" 2> "$tmp/f.err"  # default 1 s: a line, if any, comes after >= 1 s
python3 - "$tmp/f.err" <<'PY' || fail "a progress line before 1 s of CPU by default"
import re, sys
times = [float(t) for t in re.findall(r"after ([0-9.]+) s CPU", open(sys.argv[1]).read())]
sys.exit(0 if all(t >= 1.0 for t in times) else 1)
PY
plan --json "$tmp/c.json" --downsample 2 2> /dev/null
python3 - "$tmp/f.json" "$tmp/c.json" <<'PY' || fail "--downsample 2 did not plan on a quarter of the cells"
import json, sys
full, half = (json.load(open(f)) for f in sys.argv[1:])
print("cells: %d full, %d with --downsample 2" % (full["cells"], half["cells"]))
sys.exit(0 if full["cells"] == 640000 and half["cells"] == 160000 else 1)
PY
rc=0; plan --json "$tmp/d.json" --downsampel 2 2> "$tmp/d.err" || rc=$?
[ "$rc" != 0 ] || fail "a mistyped option was accepted"
grep -q "unknown option --downsampel (known: .*--downsample" "$tmp/d.err" || { cat "$tmp/d.err"; fail "the error does not name the option"; }
rc=0; plan --json "$tmp/e.json" --progress-after -1 2> "$tmp/e.err" || rc=$?
[ "$rc" != 0 ] && grep -q "progress-after" "$tmp/e.err" || fail "a negative --progress-after was accepted"
echo "1 passed, 0 failed"
