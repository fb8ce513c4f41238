#!/usr/bin/env bash
# polibot-track-study on flat ground for 6 s (2 s at rest, then 0.1 m/s): the loop of 56 shoes
# is within 2 % of the geometry file's L_nom, the sprocket drives the hull at the commanded speed
# (window mean within 0.07..0.14 m/s: a slipping drive or a broken chain falls outside), the run
# reports the window as not completed (exit 1: 6 s is too short for it), two runs print the same
# bytes, the bending stiffness does not drive the chain with the sprocket held, the tooth drive
# engages at least three pins and drives the hull at the speed as the friction drive does, a towed
# hull keeps the speed with the sprocket free, a ditch run short of the ditch puts its whole
# mean square in the approach phase, and bad options exit 2.
set -euo pipefail
bin=${POLIBOT_BUILD_DIR:?}/bin/polibot-track-study
geo=${POLIBOT_BUILD_DIR}/etc/polibot/polibot_geometry.yaml
fail() { echo "FAIL: $*" >&2; exit 1; }
run() { set +e; "$bin" --geometry "$geo" --flat --duration 6 "$@"; echo "exit $?"; set -e; }
a=$(run)
echo "$a"
b=$(run)
[ "$a" = "$b" ] || fail "two identical runs differ"
echo "$a" | grep -q "^exit 1$" || fail "expected exit 1 (window not completed in 6 s)"
echo "$a" | grep -q "WINDOW NOT COMPLETED" || fail "the incomplete window is not reported"
python3 - "$a" <<'PY'
import re, sys
out = sys.argv[1]
m = re.search(r"loop ([0-9.]+) m \(L_nom ([0-9.]+) m\)", out)
assert m, "no loop length line"
loop, nom = float(m.group(1)), float(m.group(2))
assert abs(loop / nom - 1) < 0.02, f"loop {loop} m vs L_nom {nom} m"
m = re.search(r"VA rms ([0-9.]+) .* vx mean ([0-9.]+)", out)
assert m, "no VA / vx line"
va, vx = float(m.group(1)), float(m.group(2))
assert 0.07 <= vx <= 0.14, f"window mean speed {vx} m/s, commanded 0.1"
assert 0 < va < 50, f"VA rms {va}"
print(f"loop {loop} m (L_nom {nom}), mean speed {vx} m/s, VA rms {va}")
PY
# The pins' bending stiffness (Table 3.11, as a torque-limited servo) must not drive the chain:
# with the sprocket held still the unlocked rover stays put and quiet.
c=$(run --speed 0 --bend 8.27 --unlocked --duration 4)
python3 - "$c" <<'PY'
import re, sys
m = re.search(r"VA rms ([0-9.]+) .* vx mean (-?[0-9.]+)", sys.argv[1])
assert m, "no VA / vx line"
va, vx = float(m.group(1)), float(m.group(2))
assert abs(vx) < 0.005 and va < 0.1, f"held sprocket: mean speed {vx} m/s, VA rms {va}"
print(f"held sprocket with bending stiffness: mean speed {vx} m/s, VA rms {va}")
PY
# The diagnostic drives: pins in tooth seats (--teeth), and the hull towed (--tow).
t=$(run --teeth --duration 5)
w=$(run --tow --duration 5)
python3 - "$t" "$w" <<'PY'
import re, sys
teeth, tow = sys.argv[1], sys.argv[2]
m = re.search(r"tooth drive: ([0-9]+) pins on the sprocket", teeth)
assert m and int(m.group(1)) >= 3, "the tooth drive does not report three or more seated pins"
for name, out in (("teeth", teeth), ("tow", tow)):
    m = re.search(r"vx mean (-?[0-9.]+)", out)
    assert m, f"{name}: no vx line"
    assert 0.07 <= float(m.group(1)) <= 0.14, f"{name}: window mean speed {m.group(1)} m/s"
    print(f"{name}: mean speed {m.group(1)} m/s")
PY
# The ditch's phase split: in 6 s W3 is still 0.4 m short of the ditch, so the whole mean
# square is the approach's.
set +e
d=$("$bin" --geometry "$geo" --duration 6)
set -e
python3 - "$d" <<'PY'
import re, sys
m = re.search(r"VA shares ([0-9. ]+)  LA shares ([0-9. ]+)", sys.argv[1])
assert m, "no phases line on the ditch"
for name, grp in (("VA", m.group(1)), ("LA", m.group(2))):
    sh = [float(x) for x in grp.split()]
    assert len(sh) == 5 and abs(sum(sh) - 1) < 0.03, f"{name} shares {sh}"
    assert sh[0] == 1.0, f"{name}: W3 before the ditch, yet shares {sh}"
print("ditch phases before W3 reaches it: all approach")
PY
set +e
"$bin" --geometry "$geo" --idler-r 0.5 >/dev/null 2>&1; [ $? -eq 2 ] || fail "--idler-r 0.5: expected exit 2"
"$bin" >/dev/null 2>&1; [ $? -eq 2 ] || fail "no arguments: expected exit 2"
"$bin" --geometry "$geo" --shoes 3 >/dev/null 2>&1; [ $? -eq 2 ] || fail "--shoes 3: expected exit 2"
"$bin" --geometry "$geo" --iterations 12x >/dev/null 2>&1; [ $? -eq 2 ] || fail "--iterations 12x: expected exit 2"
"$bin" --geometry "$geo" --trace-every abc >/dev/null 2>&1; [ $? -eq 2 ] || fail "--trace-every abc: expected exit 2"
"$bin" --geometry "$geo" --dt nan >/dev/null 2>&1; [ $? -eq 2 ] || fail "--dt nan: expected exit 2"
"$bin" --geometry /nonexistent.yaml --flat >/dev/null 2>&1; [ $? -eq 2 ] || fail "missing geometry: expected exit 2"
"$bin" --geometry "$geo" --bogus 1 >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown option: expected exit 2"
"$bin" --geometry "$geo" --terrain moon >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown terrain: expected exit 2"
"$bin" --geometry "$geo" --tension -5 >/dev/null 2>&1; [ $? -eq 2 ] || fail "negative tension: expected exit 2"
set -e
echo PASS
