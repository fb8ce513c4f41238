"""CRC-8 SAE J1850 of the Polibot CAN protocol (poly 0x1D, init 0xFF, xorout 0xFF) over
[id low byte, id high byte, data0..data6], written from the protocol definition (not from the C++
codec) so Python cross-checks stay independent of it. Shared by the Python test helpers."""


def crc8_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_checksum(can_id, data7):
    """Checksum byte of a frame with 11-bit id can_id and payload bytes 0..6."""
    return crc8_j1850(bytes([can_id & 0xFF, can_id >> 8]) + bytes(data7[:7]))
