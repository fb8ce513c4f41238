#!/usr/bin/env bash
# Two separate executables on the user-space bus: polibot-canplay replays a candump log onto
# udpbus, polibot-candecode (another process) receives and decodes it. Run inside a private
# network namespace (NETNS).
set -euo pipefail
play=$1
decode=$2
url=udpbus:239.255.76.68:17020
dir=$(mktemp -d /tmp/polibot_udpbus_proc_XXXXXX)
trap 'rm -rf "$dir"' EXIT
python3 - "$dir/in.log" <<'PY'
import os, sys
sys.path.insert(0, os.path.join(os.environ["POLIBOT_SOURCE_DIR"], "tools/can"))
from polibot_crc import crc8_j1850 as crc8
with open(sys.argv[1], "w") as f:
    for i in range(20):
        # LOADCELL: AxleForceX = i * 0.1 N * 10 -> raw 10*i, counter i % 16
        d = bytes([(10 * i) & 0xFF, 0, 0, 0, 0, 0, (i % 16) << 4])
        d += bytes([crc8(bytes([0x50, 0x01]) + d)])
        f.write("(1700000000.%06d) vcan0 150#%s\n" % (i * 10000, d.hex().upper()))
PY
"$decode" "$url" --count 20 > "$dir/out.txt" 2> "$dir/err.txt" &
pid=$!
sleep 0.5   # let the receiver join the group
"$play" "$dir/in.log" "$url"
for _ in $(seq 50); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
if kill -0 $pid 2>/dev/null; then kill $pid; echo "FAIL: receiver did not get 20 frames"; cat "$dir/out.txt"; exit 1; fi
wait $pid
cat "$dir/out.txt" "$dir/err.txt"
test "$(grep -c LOADCELL "$dir/out.txt")" = 20
grep -q "(1700000000.190000) 0x150 LOADCELL .*AxleForceX=19.0 N" "$dir/out.txt"
grep -q "20 accepted, 0 rejected, 0 lost" "$dir/err.txt"
echo OK
