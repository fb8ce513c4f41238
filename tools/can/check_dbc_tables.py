#!/usr/bin/env python3
"""Compare the C++ codec tables (JSON written by tests/firmware/can/test_dbc_tables.cpp) with the
DBC parsed by cantools. Exit 0 when every frame and signal matches, 1 with a list of differences."""
import argparse
import json
import math
import sys

import cantools


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--tables", required=True)
    a = ap.parse_args()
    db = cantools.database.load_file(a.dbc)
    tables = json.load(open(a.tables))
    errors = []
    cpp_ids = {f["id"] for f in tables["frames"]}
    for m in db.messages:
        if m.frame_id not in cpp_ids:
            errors.append(f"DBC frame {m.name} 0x{m.frame_id:X} missing in the C++ tables")
    for f in tables["frames"]:
        try:
            m = db.get_message_by_frame_id(f["id"])
        except KeyError:
            errors.append(f"C++ frame {f['name']} 0x{f['id']:X} not in the DBC")
            continue
        where = f"{m.name} (0x{m.frame_id:X})"
        if m.is_extended_frame:
            errors.append(f"{where}: DBC frame is extended")
        if m.name != f["name"]:
            errors.append(f"{where}: name C++ {f['name']}")
        if m.length != f["dlc"]:
            errors.append(f"{where}: DLC DBC {m.length} C++ {f['dlc']}")
        if m.senders != [f["sender"]]:
            errors.append(f"{where}: senders DBC {m.senders} C++ {f['sender']}")
        dbc_names = [s.name for s in m.signals]
        cpp_names = [s["name"] for s in f["signals"]]
        if sorted(dbc_names) != sorted(cpp_names):
            errors.append(f"{where}: signals DBC {dbc_names} C++ {cpp_names}")
        for s in f["signals"]:
            if s["name"] not in dbc_names:
                continue
            d = m.get_signal_by_name(s["name"])
            w = f"{where}.{s['name']}"
            checks = [
                ("start", d.start, s["start"]),
                ("length", d.length, s["length"]),
                ("signed", d.is_signed, s["signed"]),
                ("byte_order", d.byte_order, "little_endian"),
            ]
            for key, dv, cv in checks:
                if dv != cv:
                    errors.append(f"{w}: {key} DBC {dv} C++ {cv}")
            for key, dv, cv in (("scale", d.scale, s["scale"]), ("offset", d.offset, s["offset"]),
                                ("min", d.minimum, s["min"]), ("max", d.maximum, s["max"])):
                if dv is None or not math.isclose(float(dv), cv, rel_tol=1e-12, abs_tol=1e-12):
                    errors.append(f"{w}: {key} DBC {dv} C++ {cv}")
            if (d.unit or "") != s["unit"]:
                errors.append(f"{w}: unit DBC {d.unit!r} C++ {s['unit']!r}")
    for e in errors:
        print("MISMATCH", e)
    print(f"checked {len(tables['frames'])} frames against {a.dbc}: {len(errors)} mismatches")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
