#!/usr/bin/env python3
"""Changes one CAN frame of a candump -L log into another *valid* frame (correct CRC-8 J1850 and
the same rolling counter): the IMU_ACCEL frame nearest to the given time gets AccelZ += delta.
Usage: perturb_frame.py IN.log OUT.log TIME_S DELTA_M_S2"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../tools/can"))
from polibot_crc import frame_checksum  # noqa: E402


def main():
    src, dst, t_s, delta = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    lines = open(src).read().splitlines()
    best, best_dt = None, None
    for i, line in enumerate(lines):
        ts, _, frame = line.split()
        if frame.split('#')[0] != '140':
            continue
        dt = abs(float(ts.strip('()')) - t_s)
        if best is None or dt < best_dt:
            best, best_dt = i, dt
    if best is None:
        sys.exit("no IMU_ACCEL frame in the log")
    ts, iface, frame = lines[best].split()
    can_id, hexdata = frame.split('#')
    data = bytearray.fromhex(hexdata)
    az = int.from_bytes(data[4:6], 'little', signed=True) + int(round(delta / 0.001))
    data[4:6] = max(-32768, min(32767, az)).to_bytes(2, 'little', signed=True)
    ident = int(can_id, 16)
    data[7] = frame_checksum(ident, data)
    lines[best] = f"{ts} {iface} {can_id}#{data.hex().upper()}"
    open(dst, 'w').write('\n'.join(lines) + '\n')
    print(f"perturbed line {best + 1}: {lines[best]}")


if __name__ == '__main__':
    main()
