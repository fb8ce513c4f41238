#!/bin/sh
# The belt pretension shipped in sim/params/polibot_sim.yaml (and in the taut-belt overlay) is the one
# tools/sim_calibration/calibrate_pretension.sh picks on a 40 N grid around it (so a change of the
# geometry, contact or belt model that moves the rest pose off Table 4.7 fails here until the
# pretension is recalibrated), the printed best is the smallest printed deviation, and bad
# arguments exit 2 without running anything.
set -eu
src="$POLIBOT_SOURCE_DIR"
tool="$src/tools/sim_calibration/calibrate_pretension.sh"
params="$src/sim/params/polibot_sim.yaml"
dir="$(mktemp -d "${TMPDIR:-/tmp}/polibot_calibrate_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
cd "$src"
# The shipped parameters and the taut-belt overlay (its own calibrated pretension).
for file in "$params" "$src/sim/params/polibot_sim_taut_belt.yaml"; do
shipped=$(sed -nE 's/^  belt_pretension_n: ([0-9]+)(\.0*)?( .*)?$/\1/p' "$file")
[ -n "$shipped" ] || { echo "no integral belt_pretension_n in $file"; exit 1; }
rm -rf "$dir/run"
OUT="$dir/run" PARAMS="$file" "$tool" "$POLIBOT_BUILD_DIR" $((shipped - 40)) $((shipped + 40)) 40 \
  >"$dir/out.txt"
cat "$dir/out.txt"
python3 - "$dir/out.txt" "$shipped" "$file" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
rows = [(int(m.group(1)), float(m.group(2)))
        for m in re.finditer(r"^\s+(\d+)\s+([0-9.]+)\s", text, re.M)]
assert len(rows) == 3, rows
best = re.search(r"^best: belt_pretension_n (\d+) \(largest static deviation ([0-9.]+) %\)$",
                 text, re.M)
assert best, text
assert int(best.group(1)) == min(rows, key=lambda r: r[1])[0], (best.group(0), rows)
assert int(best.group(1)) == int(sys.argv[2]), (
    f"{sys.argv[3]}: calibration picks {best.group(1)} N, shipped {sys.argv[2]} N: recalibrate")
PY
done
# Bad arguments: exit 2, nothing run.
for args in "$POLIBOT_BUILD_DIR 700 600 20" "$POLIBOT_BUILD_DIR 600 700 0" "/nonexistent 600 700 20"; do
  rc=0
  # shellcheck disable=SC2086  # the arguments are split on purpose
  OUT="$dir/bad" "$tool" $args >"$dir/bad.txt" 2>&1 || rc=$?
  [ "$rc" = 2 ] || { echo "'$args': exit $rc, expected 2"; cat "$dir/bad.txt"; exit 1; }
  [ ! -e "$dir/bad" ] || { echo "'$args' ran anyway"; exit 1; }
done
sed 's/^  belt_pretension_n:.*$//' "$params" >"$dir/no_key.yaml"
rc=0
OUT="$dir/bad" PARAMS="$dir/no_key.yaml" "$tool" "$POLIBOT_BUILD_DIR" >"$dir/bad.txt" 2>&1 || rc=$?
[ "$rc" = 2 ] && grep -q "no 'belt_pretension_n:'" "$dir/bad.txt" || { echo "missing key: exit $rc"; exit 1; }
echo "calibrate_pretension: each shipped pretension is the best on its grid; bad arguments rejected"
