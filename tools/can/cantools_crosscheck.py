#!/usr/bin/env python3
"""Decode a candump -L log with cantools and the Polibot DBC, independently of the C++ codec.

Prints JSON: {"frames": [{"index", "id", "name", "timestamp", "crc_ok", "counter", "signals": {...}}]}
with physical values (scaled, no value-table names). The log is read with python-can's
CanutilsLogReader (a third, independent reader of the candump format); CRC-8 SAE J1850 is recomputed
here from the protocol definition. Used by tests/firmware/can/test_cantools_crosscheck.cpp.

usage: cantools_crosscheck.py --dbc firmware/can/polibot.dbc LOG [--out FILE]
"""
import argparse
import json
import sys

import os

import cantools
from can.io import CanutilsLogReader

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from polibot_crc import crc8_j1850  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--out", default="-")
    ap.add_argument("log")
    a = ap.parse_args()
    db = cantools.database.load_file(a.dbc)
    frames = []
    for index, msg in enumerate(CanutilsLogReader(a.log)):
        data = bytes(msg.data)
        entry = {"index": index, "id": msg.arbitration_id, "timestamp": msg.timestamp}
        try:
            m = db.get_message_by_frame_id(msg.arbitration_id)
        except KeyError:
            entry["name"] = None
            frames.append(entry)
            continue
        entry["name"] = m.name
        idb = bytes([msg.arbitration_id & 0xFF, (msg.arbitration_id >> 8) & 0xFF])
        entry["crc_ok"] = len(data) == 8 and crc8_j1850(idb + data[:7]) == data[7]
        # decode_choices=False: numbers, not value-table names; no range check (we compare values).
        sig = m.decode(data, decode_choices=False, scaling=True)
        entry["counter"] = int(sig["Counter"])
        entry["signals"] = {k: float(v) for k, v in sig.items() if k not in ("Counter", "Checksum")}
        frames.append(entry)
    text = json.dumps({"dbc": a.dbc, "frames": frames})
    if a.out == "-":
        sys.stdout.write(text + "\n")
    else:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
