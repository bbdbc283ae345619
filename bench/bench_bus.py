#!/usr/bin/env python3
"""Bus-time budget of a 100 Hz full-robot refresh at 400 kHz, from the frames the code builds.

Prints the bits and microseconds of each transaction (START + address + 9 bits a byte + STOP),
the full cycle with WRITE_READ against separate WRITE + READ, and the Python engine's speed.
"""

from __future__ import annotations

import time

from milabot.bus.frame import Request
from milabot.bus.register_file import RegisterFile
from milabot.bus.registers import (
    GRIPPER_STATE_BLOCK,
    JOINT_STATE_BLOCK,
    JOINT_TARGET_BLOCK,
    ModuleKind,
)

BIT_US = 1e6 / 400_000


def transfer_bits(n_bytes: int) -> int:
    return 1 + 9 + 9 * n_bytes + 1  # START, address + ACK, bytes + ACKs, STOP


def transaction(request: Request, response_len: int, address: int = 0x10) -> int:
    return transfer_bits(len(request.encode(address))) + transfer_bits(6 + response_len)


def main() -> None:
    targets = bytes(JOINT_TARGET_BLOCK[1])
    wr = transaction(
        Request.write_read(1, JOINT_TARGET_BLOCK[0], targets, *JOINT_STATE_BLOCK), 18
    )
    w = transaction(Request.write(1, JOINT_TARGET_BLOCK[0], targets), 0)
    r = transaction(Request.read(1, *JOINT_STATE_BLOCK), JOINT_STATE_BLOCK[1])
    g = transaction(Request.read(1, *GRIPPER_STATE_BLOCK), GRIPPER_STATE_BLOCK[1], 0x20)
    print("transaction                          bits      us")
    for name, bits in (
        ("joint WRITE_READ", wr),
        ("joint WRITE + READ", w + r),
        ("joint READ", r),
        ("gripper READ state", g),
    ):
        print(f"{name:<34}{bits:>6}{bits * BIT_US:>9.1f}")
    for name, joint in (("WRITE_READ", wr), ("WRITE + READ", w + r)):
        cycle = 5 * joint + 5 * g
        us = cycle * BIT_US
        print(
            f"full refresh with {name:<14}: {us:7.1f} us = {us / 100:5.1f} % of a 10 ms cycle "
            f"(max rate {1e6 / us:5.0f} Hz on a perfect bus)"
        )
    m = RegisterFile(0x10, ModuleKind.JOINT)
    seq, n = 0, 20000
    frames = []
    for _ in range(n):
        frames.append(
            Request.write_read(seq, 0x22, targets, *JOINT_STATE_BLOCK).encode(0x10)
        )
        seq = 1 if seq == 255 else seq + 1
    t0 = time.perf_counter()
    for f in frames:
        m.transact(f)
    dt = time.perf_counter() - t0
    print(
        f"python engine: {n / dt:,.0f} WRITE_READ transactions/s (log replay, simulation)"
    )


if __name__ == "__main__":
    main()
