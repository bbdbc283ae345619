"""Request and response frames of the bus, byte-exact with frame.h (docs/bus.md, "Frames").

request:  seq | op | reg | len | payload[len] (WRITE, WRITE_READ) | rreg rlen (WRITE_READ) | crc LE
response: seq | status | reg | len | payload[len] | crc LE
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from milabot.bus.crc import frame_crc
from milabot.bus.status import LAST_WIRE_STATUS, FrameError, Status

PROTOCOL_VERSION = 1
MAX_FRAME = 32
HEADER_SIZE = 4
CRC_SIZE = 2
MIN_FRAME = HEADER_SIZE + CRC_SIZE
MAX_PAYLOAD = MAX_FRAME - MIN_FRAME  # 26
MAX_WRITE_READ_PAYLOAD = MAX_PAYLOAD - 2  # 24
RESYNC_SEQ = 0


class Op(enum.IntEnum):
    READ = 1
    WRITE = 2
    WRITE_READ = 3


def next_seq(seq: int) -> int:
    """1..255 wrapping to 1; 0 is reserved for resync."""
    return 1 if seq == 255 else seq + 1


@dataclass(frozen=True)
class Request:
    seq: int
    op: Op
    reg: int
    len: int
    payload: bytes = b""
    read_reg: int = 0
    read_len: int = 0

    @classmethod
    def read(cls, seq: int, reg: int, length: int) -> Request:
        return cls(seq, Op.READ, reg, length)

    @classmethod
    def write(cls, seq: int, reg: int, payload: bytes) -> Request:
        return cls(seq, Op.WRITE, reg, len(payload), bytes(payload))

    @classmethod
    def write_read(cls, seq: int, reg: int, payload: bytes, read_reg: int, read_len: int):
        return cls(seq, Op.WRITE_READ, reg, len(payload), bytes(payload), read_reg, read_len)

    def encode(self, address: int) -> bytes:
        if self.op == Op.READ:
            if not 1 <= self.len <= MAX_PAYLOAD:
                raise ValueError(f"READ of {self.len} bytes: must be 1..{MAX_PAYLOAD}")
            body = bytes([self.seq, self.op, self.reg, self.len])
        else:
            limit = MAX_WRITE_READ_PAYLOAD if self.op == Op.WRITE_READ else MAX_PAYLOAD
            if len(self.payload) != self.len or not 1 <= self.len <= limit:
                raise ValueError(
                    f"{self.op.name} payload of {len(self.payload)} bytes: "
                    f"must be 1..{limit} and equal len ({self.len})"
                )
            body = bytes([self.seq, self.op, self.reg, self.len]) + self.payload
            if self.op == Op.WRITE_READ:
                if not 1 <= self.read_len <= MAX_PAYLOAD:
                    raise ValueError(f"WRITE_READ read_len {self.read_len}: must be 1..26")
                body += bytes([self.read_reg, self.read_len])
        return body + frame_crc(address, body).to_bytes(2, "little")


@dataclass(frozen=True)
class Response:
    seq: int
    status: Status
    reg: int
    payload: bytes = b""

    @property
    def len(self) -> int:
        return len(self.payload)

    def encode(self, address: int) -> bytes:
        if len(self.payload) > MAX_PAYLOAD:
            raise ValueError(f"response payload of {len(self.payload)} bytes: at most 26")
        body = bytes([self.seq, int(self.status), self.reg, len(self.payload)]) + self.payload
        return body + frame_crc(address, body).to_bytes(2, "little")


def decode_request(address: int, frame: bytes) -> Request:
    """Decode a received request (its exact bytes); raises FrameError with the bus status."""
    frame = bytes(frame)
    n = len(frame)
    seq = frame[0] if n >= 1 else 0
    reg = frame[2] if n >= 3 else 0
    if n < MIN_FRAME:
        raise FrameError(Status.SHORT_FRAME, f"{n} bytes, a frame has at least 6", seq, reg)
    if n > MAX_FRAME:
        raise FrameError(Status.BAD_LENGTH, f"{n} bytes, a frame has at most 32", seq, reg)
    if int.from_bytes(frame[-2:], "little") != frame_crc(address, frame[:-2]):
        raise FrameError(Status.BAD_CRC, f"CRC mismatch for address 0x{address:02X}", seq, reg)
    op, length = frame[1], frame[3]
    if op not in (1, 2, 3):
        raise FrameError(Status.BAD_OP, f"unknown op {op}", seq, reg)
    op = Op(op)
    if length == 0:
        raise FrameError(Status.BAD_LENGTH, "len 0", seq, reg)
    if op == Op.READ:
        if n != MIN_FRAME or length > MAX_PAYLOAD:
            raise FrameError(Status.BAD_LENGTH, f"READ frame of {n} bytes, len {length}", seq, reg)
        return Request(seq, op, reg, length)
    if op == Op.WRITE:
        if n != MIN_FRAME + length:
            raise FrameError(Status.BAD_LENGTH, f"WRITE of len {length} in {n} bytes", seq, reg)
        return Request(seq, op, reg, length, frame[4 : 4 + length])
    if n != MIN_FRAME + 2 + length:
        raise FrameError(Status.BAD_LENGTH, f"WRITE_READ of len {length} in {n} bytes", seq, reg)
    read_reg, read_len = frame[4 + length], frame[5 + length]
    if not 1 <= read_len <= MAX_PAYLOAD:
        raise FrameError(Status.BAD_LENGTH, f"WRITE_READ read_len {read_len}", seq, reg)
    return Request(seq, op, reg, length, frame[4 : 4 + length], read_reg, read_len)


def decode_response(address: int, data: bytes) -> Response:
    """Decode a response read from the bus (bytes after the frame are ignored)."""
    data = bytes(data)
    n = len(data)
    seq = data[0] if n >= 1 else 0
    reg = data[2] if n >= 3 else 0
    if n < MIN_FRAME:
        raise FrameError(Status.SHORT_FRAME, f"{n} bytes, a frame has at least 6", seq, reg)
    length = data[3]
    if length > MAX_PAYLOAD:
        raise FrameError(Status.BAD_LENGTH, f"len {length} > 26", seq, reg)
    if n < MIN_FRAME + length:
        raise FrameError(Status.SHORT_FRAME, f"{n} bytes for len {length}", seq, reg)
    body = data[: HEADER_SIZE + length]
    crc = int.from_bytes(data[HEADER_SIZE + length : MIN_FRAME + length], "little")
    if crc != frame_crc(address, body):
        raise FrameError(Status.BAD_CRC, f"CRC mismatch for address 0x{address:02X}", seq, reg)
    if data[1] > LAST_WIRE_STATUS:
        raise FrameError(Status.BAD_OP, f"unknown status code {data[1]}", seq, reg)
    return Response(seq, Status(data[1]), reg, body[HEADER_SIZE:])
