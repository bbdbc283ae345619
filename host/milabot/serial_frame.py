"""USB-serial framing of host messages, the twin of protocol/src/milabot/serial/frame.{h,cpp}.

A frame is ``COBS(payload | crc16_le) 0x00`` (docs/host-protocol.md, "USB serial framing"):
CRC-16/CCITT-FALSE of the payload, little-endian, appended before byte stuffing; the one 0x00
after the COBS bytes ends the frame. Empty frames (extra 0x00 bytes) are skipped, so a sender may
flush a receiver that joined mid-frame by sending a 0x00 first.

`FrameDecoder.feed(data)` takes any number of bytes (as they come off the port) and returns the
events of every frame that ended in them, in order: ("frame", payload), ("crc_error", b""),
("overrun", b"") or ("malformed", b"").
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import MilabotError

CRC_SIZE = 2
MAX_PAYLOAD = 4096  # a milabot.v1.Envelope encodes to at most 3327 bytes
DELIMITER = 0x00

FRAME = "frame"
CRC_ERROR = "crc_error"
OVERRUN = "overrun"
MALFORMED = "malformed"
EVENTS = (FRAME, CRC_ERROR, OVERRUN, MALFORMED)


def cobs_max_encoded(n: int) -> int:
    """Worst-case COBS size of n bytes (no delimiter)."""
    return n + n // 254 + 1


MAX_FRAME = cobs_max_encoded(MAX_PAYLOAD + CRC_SIZE) + 1  # delimiter included: 4116


def crc16_ccitt(data: bytes, init: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0 (check 0x29B1)."""
    crc = init
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        crc &= 0xFFFF
    return crc


class FrameError(MilabotError):
    """A frame that cannot be decoded; `kind` is one of crc_error, overrun, malformed."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


def cobs_encode(data: bytes) -> bytes:
    """COBS without the delimiter. A 254-byte run closes its block; a new block opens only when
    more bytes follow (so no spare 0x01 at the end), exactly as the C++ encoder does."""
    out = bytearray([0])
    code_at, code = 0, 1
    for index, byte in enumerate(data):
        if byte == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
            continue
        out.append(byte)
        code += 1
        if code == 0xFF and index + 1 < len(data):
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Inverse of cobs_encode (either end form of a 254-byte run is accepted)."""
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        code = data[i]
        i += 1
        if code == 0:
            raise FrameError(MALFORMED, f"COBS data holds a 0x00 at byte {i - 1}")
        block = data[i : i + code - 1]
        if len(block) != code - 1:
            raise FrameError(MALFORMED, f"COBS code 0x{code:02x} at byte {i - 1} points past the end")
        if 0 in block:
            raise FrameError(MALFORMED, f"COBS data holds a 0x00 at byte {i + block.index(0)}")
        out += block
        i += code - 1
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)


def encode_frame(payload: bytes) -> bytes:
    """The frame of one payload, delimiter included."""
    payload = bytes(payload)
    if len(payload) > MAX_PAYLOAD:
        raise FrameError(OVERRUN, f"payload of {len(payload)} bytes is over the {MAX_PAYLOAD}-byte limit")
    crc = crc16_ccitt(payload)
    return cobs_encode(payload + bytes((crc & 0xFF, crc >> 8))) + bytes((DELIMITER,))


def decode_frame(frame: bytes, max_payload: int = MAX_PAYLOAD) -> bytes:
    """The payload of one whole frame (the trailing 0x00 may be left off); FrameError if bad."""
    frame = bytes(frame)
    if frame.endswith(b"\x00"):
        frame = frame[:-1]
    if not frame:
        raise FrameError(MALFORMED, "empty frame")
    if len(frame) > cobs_max_encoded(max_payload + CRC_SIZE):
        raise FrameError(
            OVERRUN, f"frame of {len(frame)} bytes is over the limit for {max_payload}-byte payloads"
        )
    raw = cobs_decode(frame)
    if len(raw) < CRC_SIZE:
        raise FrameError(MALFORMED, f"frame decodes to {len(raw)} bytes, shorter than its CRC")
    if len(raw) > max_payload + CRC_SIZE:
        raise FrameError(
            OVERRUN, f"payload of {len(raw) - CRC_SIZE} bytes is over the {max_payload}-byte limit"
        )
    payload, sent = raw[:-CRC_SIZE], raw[-2] | (raw[-1] << 8)
    got = crc16_ccitt(payload)
    if got != sent:
        raise FrameError(CRC_ERROR, f"frame CRC 0x{sent:04x} does not match its payload (0x{got:04x})")
    return payload


@dataclass
class DecoderStats:
    frames: int = 0
    crc_errors: int = 0
    overruns: int = 0
    malformed: int = 0


class FrameDecoder:
    """Streaming decoder: the same state machine as the C++ FrameDecoder, a byte at a time.

    States: code (next byte is a COBS code byte), data (inside a block), discard (overrun, dropping
    bytes up to the delimiter); every 0x00 ends the frame and returns to code.
    """

    def __init__(self, max_payload: int = MAX_PAYLOAD):
        self.capacity = max_payload + CRC_SIZE
        self.stats = DecoderStats()
        self.reset()

    def reset(self) -> None:
        self._buffer = bytearray()
        self._state = "code"
        self._code = 0
        self._remaining = 0
        self._pending_zero = False
        self._started = False

    def _append(self, byte: int) -> bool:
        if len(self._buffer) >= self.capacity:
            self._state = "discard"
            return False
        self._buffer.append(byte)
        return True

    def feed_byte(self, byte: int) -> tuple[str, bytes] | None:
        if byte == DELIMITER:
            return self._end_of_frame()
        self._started = True
        if self._state == "discard":
            return None
        if self._state == "code":
            if self._pending_zero and not self._append(0):
                return None
            self._code, self._remaining = byte, byte - 1
            self._pending_zero = self._remaining == 0
            self._state = "code" if self._remaining == 0 else "data"
            return None
        if not self._append(byte):
            return None
        self._remaining -= 1
        if self._remaining == 0:
            self._pending_zero = self._code != 0xFF
            self._state = "code"
        return None

    def feed(self, data: bytes) -> list[tuple[str, bytes]]:
        events = []
        for byte in bytes(data):
            event = self.feed_byte(byte)
            if event is not None:
                events.append(event)
        return events

    def _end_of_frame(self) -> tuple[str, bytes] | None:
        state, started, raw = self._state, self._started, bytes(self._buffer)
        self.reset()
        if not started:
            return None
        if state == "discard":
            self.stats.overruns += 1
            return (OVERRUN, b"")
        if state == "data" or len(raw) < CRC_SIZE:
            self.stats.malformed += 1
            return (MALFORMED, b"")
        payload = raw[:-CRC_SIZE]
        if crc16_ccitt(payload) != (raw[-2] | (raw[-1] << 8)):
            self.stats.crc_errors += 1
            return (CRC_ERROR, b"")
        self.stats.frames += 1
        return (FRAME, payload)
