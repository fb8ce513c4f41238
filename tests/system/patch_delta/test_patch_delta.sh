#!/usr/bin/env bash
# Issue 17 item 6: the terrain patches sent as keyframes + deltas change nothing but the log size.
# The same deterministic lockstep closed loop on the demo scenario (polibot-closedloop: simulator
# and onboard nodes in one process) twice, with full patches only (--patch-keyframe-s 0) and with
# the simulator's default (a keyframe every patch_keyframe_s, deltas between). Every message on
# every other channel (planner status, paths, drive commands, suspension, odometry, truth...) must
# be byte-identical, the deltas must all have been applied (the planner's and the suspension's
# decoders rebuild the full patch), and the patch bytes must be at least 3x smaller (over the
# first 90 s, of which the first 10 s are all keyframes).
set -euo pipefail
B="$POLIBOT_BUILD_DIR"; S="$POLIBOT_SOURCE_DIR"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
sim_s="${PATCH_DELTA_SIM_S:-90}"
run() {  # $1 = name, then extra arguments
  local name="$1"; shift
  mkdir -p "$tmp/$name"
  POLIBOT_MAP_DIR="$tmp/$name/maps" "$B/bin/polibot-closedloop" \
    --scenario "$S/sim/scenarios/mars_default.yaml" --out "$tmp/$name" --timeout-sim "$sim_s" \
    --candump 0 "$@" > "$tmp/$name/run.log" 2>&1 || { tail -20 "$tmp/$name/run.log"; fail "$name run failed"; }
}
run full --patch-keyframe-s 0
run deltas
python3 - "$tmp/full/polibot.lcmlog" "$tmp/deltas/polibot.lcmlog" <<'PY'
import struct, sys

def events(path):
    f = open(path, "rb").read()
    pos, out = 0, []
    while pos + 28 <= len(f):
        sync, _seq, ut, clen, dlen = struct.unpack(">IqqII", f[pos:pos + 28])
        assert sync == 0xEDA1DA01, f"{path}: bad sync at {pos}"
        ch = f[pos + 28:pos + 28 + clen].decode()
        out.append((ut, ch, f[pos + 28 + clen:pos + 28 + clen + dlen]))
        pos += 28 + clen + dlen
    assert pos == len(f), f"{path}: does not end on a whole event"
    return out

full, deltas = events(sys.argv[1]), events(sys.argv[2])
patch = lambda e: e[1].startswith("POLIBOT_TERRAIN_PATCH")
count = lambda ev, ch: sum(1 for e in ev if e[1] == ch)
size = lambda ev: sum(len(e[2]) for e in ev if patch(e))
rest_f = [e for e in full if not patch(e)]
rest_d = [e for e in deltas if not patch(e)]
bad = []
n_full, n_key = count(full, "POLIBOT_TERRAIN_PATCH"), count(deltas, "POLIBOT_TERRAIN_PATCH")
n_delta = count(deltas, "POLIBOT_TERRAIN_PATCH_DELTA")
print(f"full patches only: {n_full} patches, {size(full) / 1e6:.2f} MB; keyframes + deltas: "
      f"{n_key} + {n_delta}, {size(deltas) / 1e6:.2f} MB")
if count(full, "POLIBOT_TERRAIN_PATCH_DELTA") != 0:
    bad.append("deltas sent with --patch-keyframe-s 0")
# the default: every patch a keyframe for the first patch_keyframe_startup_s (10 s), then one
# every patch_keyframe_s (5 s)
if n_key + n_delta != n_full or n_delta < 2 * n_key:
    bad.append("not one patch or delta per full patch, or too few deltas")
if size(deltas) * 3 > size(full):
    bad.append("patch bytes not 3x smaller")
if not any(e[1] == "POLIBOT_DRIVE_COMMAND" for e in rest_f):
    bad.append("no drive command in the run (the comparison compares nothing)")
if len(rest_f) != len(rest_d):
    bad.append(f"{len(rest_f)} other messages with full patches, {len(rest_d)} with deltas")
for i, (a, b) in enumerate(zip(rest_f, rest_d)):
    if a != b:
        bad.append(f"message {i} differs: {a[1]} at {a[0]} us vs {b[1]} at {b[0]} us")
        break
print(f"{len(rest_f)} messages on the other channels compared")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "PASS: byte-identical outputs with keyframes + deltas"
echo "1 passed, 0 failed"
