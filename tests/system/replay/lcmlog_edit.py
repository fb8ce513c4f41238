#!/usr/bin/env python3
"""Edits an LCM log for the hostile-input replay tests (issue 16).

  lcmlog_edit.py IN OUT shift-event N DELTA_US   event N gets timestamp + DELTA_US
  lcmlog_edit.py IN OUT huge-length N            event N's data length field becomes 0x7FFFFFFF
  lcmlog_edit.py IN OUT bad-sync N               event N's sync word is corrupted
  lcmlog_edit.py IN OUT truncate BYTES           the last BYTES bytes are cut
  lcmlog_edit.py IN count                        prints the number of events
"""
import struct
import sys

SYNC = 0xEDA1DA01


def events(buf):
    """(offset, header offset) of every event, by walking the well-formed log."""
    out, pos = [], 0
    while pos + 28 <= len(buf):
        sync, _num, _ts, clen, dlen = struct.unpack(">IqqII", buf[pos:pos + 28])
        assert sync == SYNC, "input log is not well formed at %d" % pos
        out.append(pos)
        pos += 28 + clen + dlen
    assert pos == len(buf), "log does not end on a whole event (%d of %d bytes)" % (pos, len(buf))
    return out


def main():
    buf = bytearray(open(sys.argv[1], "rb").read())
    offs = events(buf)
    if sys.argv[2] == "count":
        print(len(offs))
        return
    out, op = sys.argv[2], sys.argv[3]
    if op == "shift-event":
        o = offs[int(sys.argv[4])]
        ts = struct.unpack(">q", buf[o + 12:o + 20])[0]
        buf[o + 12:o + 20] = struct.pack(">q", ts + int(sys.argv[5]))
    elif op == "huge-length":
        o = offs[int(sys.argv[4])]
        buf[o + 24:o + 28] = struct.pack(">I", 0x7FFFFFFF)
    elif op == "bad-sync":
        o = offs[int(sys.argv[4])]
        buf[o] ^= 0xFF
    elif op == "truncate":
        buf = buf[:len(buf) - int(sys.argv[4])]
    else:
        sys.exit("unknown operation " + op)
    open(out, "wb").write(buf)


if __name__ == "__main__":
    main()
