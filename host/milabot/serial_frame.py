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

from .bus.crc import crc16_ccitt  # the one CRC of the project (bus frames and serial frames)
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


class FrameError(MilabotError):
    """A frame that cannot be decoded; `kind` is one of crc_error, overrun, malformed."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


def cobs_encode(data: bytes) -> bytes:
    """COBS without the delimiter. A 254-byte run closes its block; a new block opens only when
    more bytes follow (so no spare 0x01 at the end), exactly as the C++ encoder does."""
    out = bytearray()
    segments = bytes(data).split(b"\x00")
    last = len(segments) - 1
    for index, segment in enumerate(segments):
        full = len(segment) - len(segment) % 254
        for begin in range(0, full, 254):
            out.append(0xFF)
            out += segment[begin : begin + 254]
        # The rest of the segment ends in its implied zero, unless this is the end of the data
        # and the segment ended exactly on a full block.
        if index < last or full < len(segment) or not segment:
            out.append(len(segment) - full + 1)
            out += segment[full:]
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
    """Streaming decoder with the events of the C++ FrameDecoder, fed any number of bytes at once.

    It keeps the COBS bytes of the frame in progress and decodes them when the delimiter comes,
    in the same order the C++ decoder appends bytes, so both report the same event for every
    stream: overrun as soon as the decoded bytes would pass the buffer (even if the frame is also
    broken), then malformed (the last block is cut short, or fewer bytes than a CRC), then the CRC.
    A frame whose COBS bytes alone already prove an overrun stops being buffered (discard state).
    """

    def __init__(self, max_payload: int = MAX_PAYLOAD):
        self.capacity = max_payload + CRC_SIZE
        # COBS bytes beyond this always decode to more than `capacity` bytes (each 255 of them
        # hold at least 254 data bytes), so the frame is an overrun whatever follows.
        self._raw_limit = self.capacity + self.capacity // 254 + 8
        self.stats = DecoderStats()
        self.reset()

    def reset(self) -> None:
        """Drops any partial frame (the stats are kept)."""
        self._raw = bytearray()
        self._discard = False

    def feed_byte(self, byte: int) -> tuple[str, bytes] | None:
        events = self.feed(bytes((byte,)))
        return events[0] if events else None

    def feed(self, data: bytes) -> list[tuple[str, bytes]]:
        events = []
        parts = bytes(data).split(b"\x00")
        for index, part in enumerate(parts):
            if not self._discard:
                self._raw += part
                if len(self._raw) > self._raw_limit:
                    self._discard = True
                    self._raw = bytearray()
            if index == len(parts) - 1:
                break  # no delimiter after this part (yet)
            event = self._end_of_frame()
            if event is not None:
                events.append(event)
        return events

    def _end_of_frame(self) -> tuple[str, bytes] | None:
        raw, discard = bytes(self._raw), self._discard
        self.reset()
        if discard:
            self.stats.overruns += 1
            return (OVERRUN, b"")
        if not raw:
            return None  # an empty frame: a flush, not an error
        kind, decoded = self._decode(raw)
        if kind == FRAME:
            payload = decoded[:-CRC_SIZE]
            if crc16_ccitt(payload) != (decoded[-2] | (decoded[-1] << 8)):
                kind = CRC_ERROR
        if kind == FRAME:
            self.stats.frames += 1
            return (FRAME, payload)
        if kind == OVERRUN:
            self.stats.overruns += 1
        elif kind == CRC_ERROR:
            self.stats.crc_errors += 1
        else:
            self.stats.malformed += 1
        return (kind, b"")

    def _decode(self, raw: bytes) -> tuple[str, bytes]:
        out = bytearray()
        i, n = 0, len(raw)
        while i < n:
            code = raw[i]
            i += 1
            block = raw[i : i + code - 1]
            i += len(block)
            out += block
            if len(out) > self.capacity:
                return OVERRUN, b""
            if len(block) < code - 1:
                return MALFORMED, b""  # the last code byte points past the delimiter
            if code != 0xFF and i < n:
                out.append(0)
                if len(out) > self.capacity:
                    return OVERRUN, b""
        if len(out) < CRC_SIZE:
            return MALFORMED, b""
        return FRAME, bytes(out)
