"""CRC-16/CCITT-FALSE of the bus: poly 0x1021, init 0xFFFF, no reflection, xorout 0.

check("123456789") == 0x29B1. A frame's CRC covers the 7-bit module address byte, then every frame
byte before the CRC (so a frame taken by the wrong module fails).
"""

from __future__ import annotations

CRC_INIT = 0xFFFF


def _table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return tuple(table)


_TABLE = _table()


def crc16_ccitt(data: bytes, init: int = CRC_INIT) -> int:
    crc = init
    for byte in data:
        crc = ((crc << 8) & 0xFFFF) ^ _TABLE[(crc >> 8) ^ byte]
    return crc


def frame_crc(address: int, frame: bytes) -> int:
    if not 0 <= address <= 0x7F:
        raise ValueError(f"bus address 0x{address:X} is not a 7-bit address")
    return crc16_ccitt(bytes([address]) + bytes(frame))
