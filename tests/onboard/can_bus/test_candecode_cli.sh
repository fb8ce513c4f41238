#!/usr/bin/env bash
# polibot-candecode prints a candump log with physical units and names rejected frames.
set -euo pipefail
bin=$1
log=$(mktemp /tmp/polibot_candecode_XXXXXX.log)
trap 'rm -f "$log"' EXIT
# MC_L_STATUS3: Temperature raw 65 (25 degC), Faults 0x08, State 0, counter 0, CRC computed below.
python3 - "$log" <<'PY'
import os, sys
sys.path.insert(0, os.path.join(os.environ["POLIBOT_SOURCE_DIR"], "tools/can"))
from polibot_crc import crc8_j1850 as crc8
def frame(i, d):
    d = bytes(d[:7])
    return d + bytes([crc8(bytes([i & 0xFF, i >> 8]) + d)])
with open(sys.argv[1], "w") as f:
    f.write("(1690000000.000100) vcan0 130#%s\n" % frame(0x130, [65, 8, 0, 0, 0, 0, 0]).hex().upper())
    bad = bytearray(frame(0x140, [1, 0, 0, 0, 0, 0, 0])); bad[7] ^= 1
    f.write("(1690000000.000200) vcan0 140#%s\n" % bytes(bad).hex().upper())
PY
out=$("$bin" "$log" 2>&1)
echo "$out"
grep -q "MC_L_STATUS3" <<<"$out"
grep -q "Temperature=25 degC" <<<"$out"
grep -q "Faults=\[command_watchdog\]" <<<"$out"
grep -q "State=Disabled" <<<"$out"
grep -q "IMU_ACCEL .*REJECTED bad_checksum" <<<"$out"
grep -q "1 accepted, 1 rejected" <<<"$out"
grep -q "0 malformed lines" <<<"$out"
# Issue 16: garbage lines are counted, not silently skipped.
printf 'garbage\n(17.5) vcan0\n' >> "$log"
out=$("$bin" "$log" 2>&1)
grep -q "2 malformed lines" <<<"$out" || { echo "garbage lines not counted: $out"; exit 1; }
echo OK
