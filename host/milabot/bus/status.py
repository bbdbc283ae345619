"""Status codes of the bus (docs/bus.md, "Status codes"); the same numbers as status.h."""

from __future__ import annotations

import enum


class Status(enum.IntEnum):
    OK = 0
    BAD_CRC = 1
    SHORT_FRAME = 2
    BAD_OP = 3
    UNKNOWN_REGISTER = 4
    BAD_LENGTH = 5
    READ_ONLY = 6
    BAD_SEQUENCE = 7
    OUT_OF_RANGE = 8
    REJECTED = 9
    BUSY = 10
    # Master side only, never on the wire.
    NACK = 0x80
    BAD_RESPONSE = 0x81
    TIMEOUT = 0x82
    BAD_ARGUMENT = 0x83

    @property
    def on_wire(self) -> bool:
        return self <= LAST_WIRE_STATUS


LAST_WIRE_STATUS = Status.BUSY


class FrameError(ValueError):
    """A frame that does not decode; `status` is the code the bus answers with."""

    def __init__(self, status: Status, message: str, seq: int = 0, reg: int = 0):
        super().__init__(f"{status.name}: {message}")
        self.status = status
        self.seq = seq
        self.reg = reg
