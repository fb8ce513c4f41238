#!/usr/bin/env bash
# tools/demo/zstd_logger.sh (the demo's compressed LCM log, issue 17): stopped as polibot-launch
# stops it (SIGTERM to its process group) while messages arrive, it exits 0 and leaves one whole
# zstd frame that decompresses to a plain LCM log holding every message sent before the stop, in
# order. Runs in a private network namespace (NETNS).
set -euo pipefail
S="$POLIBOT_SOURCE_DIR"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
url='udpm://239.255.76.67:7667?ttl=0'
setsid bash "$S/tools/demo/zstd_logger.sh" "$tmp/run.lcmlog.zst" "--lcm-url=$url" --quiet \
  > "$tmp/logger.out" 2>&1 &
pid=$!
# Wait until lcm-logger has bound the LCM port (under make test's parallel load its start can
# take over a second), then one more 0.2 s for the multicast join.
for _ in $(seq 100); do ss -Hnul 'sport = :7667' | grep -q . && break; sleep 0.1; done
ss -Hnul 'sport = :7667' | grep -q . || { cat "$tmp/logger.out"; fail "lcm-logger never bound the LCM port"; }
sleep 0.2
# 2000 short LCM packets (LC02 header, channel, payload = sequence number), paced at 1 kHz: the
# logger's socket buffer must hold what arrives while make test's other jobs keep it off the CPU
# (at 4 kHz a lone-clone make test lost 9 of 2000 datagrams, 2026-12-24).
python3 - <<'PY'
import socket, struct, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
for i in range(2000):
    s.sendto(struct.pack(">II", 0x4C433032, i) + b"TEST_ZSTD\0" + struct.pack(">I", i) + bytes(96),
             ("239.255.76.67", 7667))
    time.sleep(0.001)
PY
sleep 0.5
kill -TERM -- "-$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 0 ] || { cat "$tmp/logger.out"; fail "zstd_logger.sh exited $rc on SIGTERM"; }
zstd -tq "$tmp/run.lcmlog.zst" || fail "not one whole zstd frame"
zstd -dq "$tmp/run.lcmlog.zst" -o "$tmp/run.lcmlog"
python3 - "$tmp/run.lcmlog" <<'PY' || fail "the decompressed log is not the messages sent"
import struct, sys
d = open(sys.argv[1], "rb").read(); i = 0; seqs = []
while i < len(d):
    sync, _, _, cl, dl = struct.unpack(">IqqII", d[i:i + 28])
    assert sync == 0xEDA1DA01, "bad event sync at %d" % i
    ch = d[i + 28:i + 28 + cl].decode()
    if ch == "TEST_ZSTD":
        seqs.append(struct.unpack(">I", d[i + 28 + cl:i + 32 + cl])[0])
    i += 28 + cl + dl
assert i == len(d), "the log ends in a partial event"
print("events: %d TEST_ZSTD of 2000 sent" % len(seqs))
missing = sorted(set(range(2000)) - set(seqs))
if missing:
    print("missing: %d, first %s, last %d" % (len(missing), missing[:10], missing[-1]))
sys.exit(0 if seqs == list(range(2000)) else 1)
PY
echo "1 passed, 0 failed"
