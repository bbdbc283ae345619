"""USB-serial framing (milabot.serial_frame) against protocol/vectors/serial_frames.json, the same
vectors the C++ tests (tests/test_proto/test_serial_frame.cpp) check."""

import json
import random
from pathlib import Path

import pytest

from milabot import serial_frame as S

ROOT = Path(__file__).resolve().parents[2]
DOC = json.loads((ROOT / "protocol" / "vectors" / "serial_frames.json").read_text())


def test_constants_and_crc():
    assert DOC["max_payload"] == S.MAX_PAYLOAD
    assert DOC["max_frame"] == S.MAX_FRAME == 4116
    assert S.crc16_ccitt(b"123456789") == 0x29B1
    assert S.crc16_ccitt(b"") == 0xFFFF
    # chaining: the CRC of a whole equals the CRC of its second part continued from the first
    assert S.crc16_ccitt(b"6789", S.crc16_ccitt(b"12345")) == 0x29B1


@pytest.mark.parametrize("vector", DOC["frames"], ids=[v["name"] for v in DOC["frames"]])
def test_frame_vectors(vector):
    payload, frame = bytes.fromhex(vector["payload"]), bytes.fromhex(vector["frame"])
    assert S.encode_frame(payload) == frame
    assert S.decode_frame(frame) == payload
    assert 0 not in frame[:-1] and frame[-1] == 0
    assert S.FrameDecoder().feed(frame) == [(S.FRAME, payload)]


@pytest.mark.parametrize("vector", DOC["streams"], ids=[v["name"] for v in DOC["streams"]])
def test_stream_vectors(vector):
    decoder = S.FrameDecoder(vector["max_payload"])
    events = decoder.feed(bytes.fromhex(vector["stream"]))
    assert [[kind, payload.hex()] for kind, payload in events] == vector["events"]
    # byte at a time gives the same events
    one = S.FrameDecoder(vector["max_payload"])
    again = [e for b in bytes.fromhex(vector["stream"]) if (e := one.feed_byte(b)) is not None]
    assert again == events
    stats = decoder.stats
    assert stats.frames + stats.crc_errors + stats.overruns + stats.malformed == len(events)


def test_decode_frame_errors_name_the_problem():
    frame = bytearray(S.encode_frame(b"hello"))
    frame[3] ^= 0x01
    with pytest.raises(S.FrameError, match="CRC") as error:
        S.decode_frame(bytes(frame))
    assert error.value.kind == S.CRC_ERROR
    with pytest.raises(S.FrameError, match="points past the end") as error:
        S.decode_frame(b"\x05\x01\x02\x00")
    assert error.value.kind == S.MALFORMED
    with pytest.raises(S.FrameError, match="shorter than its CRC"):
        S.decode_frame(b"\x02\x07\x00")
    with pytest.raises(S.FrameError, match="empty frame"):
        S.decode_frame(b"\x00")
    with pytest.raises(S.FrameError, match="holds a 0x00"):
        S.decode_frame(b"\x03\x01\x00\x02")
    with pytest.raises(S.FrameError, match="over the 4096-byte limit") as error:
        S.encode_frame(bytes(S.MAX_PAYLOAD + 1))
    assert error.value.kind == S.OVERRUN
    big = S.encode_frame(bytes(100))
    with pytest.raises(S.FrameError, match="over the limit"):
        S.decode_frame(big, max_payload=10)


def test_cobs_round_trip_random():
    rng = random.Random(7)
    for _ in range(300):
        n = rng.choice([0, 1, 253, 254, 255, 508, 509, rng.randrange(0, 1200)])
        data = bytes(rng.choice([0, rng.randrange(1, 256)]) for _ in range(n))
        encoded = S.cobs_encode(data)
        assert 0 not in encoded
        assert len(encoded) <= S.cobs_max_encoded(n)
        assert S.cobs_decode(encoded) == data


def test_maximum_payload_and_overrun_recovery():
    payload = bytes(i % 251 for i in range(S.MAX_PAYLOAD))
    frame = S.encode_frame(payload)
    assert len(frame) <= S.MAX_FRAME
    decoder = S.FrameDecoder()
    assert decoder.feed(frame) == [(S.FRAME, payload)]
    small = S.FrameDecoder(max_payload=16)
    assert small.feed(frame + S.encode_frame(b"ok")) == [(S.OVERRUN, b""), (S.FRAME, b"ok")]


def test_random_noise_never_loses_the_next_frame():
    rng = random.Random(4115)
    decoder = S.FrameDecoder(600)
    for _ in range(400):
        noise = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 900)))
        good = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64)))
        events = decoder.feed(noise + b"\x00" + S.encode_frame(good))
        assert events[-1] == (S.FRAME, good)


# --- the byte-at-a-time state machine of frame.cpp, transcribed, as the reference ---------------
def reference_encode(data: bytes) -> bytes:
    out, code_at, code = bytearray([0]), 0, 1
    for index, byte in enumerate(data):
        if byte == 0:
            out[code_at], code_at, code = code, len(out), 1
            out.append(0)
            continue
        out.append(byte)
        code += 1
        if code == 0xFF and index + 1 < len(data):
            out[code_at], code_at, code = code, len(out), 1
            out.append(0)
    out[code_at] = code
    return bytes(out)


class ReferenceDecoder:
    def __init__(self, max_payload):
        self.capacity = max_payload + S.CRC_SIZE
        self.buf, self.state, self.code, self.left, self.zero, self.started = (
            bytearray(),
            "code",
            0,
            0,
            False,
            False,
        )

    def _append(self, byte):
        if len(self.buf) >= self.capacity:
            self.state = "discard"
            return False
        self.buf.append(byte)
        return True

    def feed(self, data):
        events = []
        for byte in data:
            if byte == 0:
                state, started, raw = self.state, self.started, bytes(self.buf)
                self.__init__(self.capacity - S.CRC_SIZE)
                if not started:
                    continue
                if state == "discard":
                    events.append((S.OVERRUN, b""))
                elif state == "data" or len(raw) < 2:
                    events.append((S.MALFORMED, b""))
                elif S.crc16_ccitt(raw[:-2]) != raw[-2] | raw[-1] << 8:
                    events.append((S.CRC_ERROR, b""))
                else:
                    events.append((S.FRAME, raw[:-2]))
                continue
            self.started = True
            if self.state == "discard":
                continue
            if self.state == "code":
                if self.zero and not self._append(0):
                    continue
                self.code, self.left = byte, byte - 1
                self.zero = self.left == 0
                self.state = "code" if self.left == 0 else "data"
                continue
            if not self._append(byte):
                continue
            self.left -= 1
            if self.left == 0:
                self.zero, self.state = self.code != 0xFF, "code"
        return events


def test_encoder_matches_the_reference_state_machine():
    rng = random.Random(254)
    for _ in range(500):
        n = rng.choice([0, 1, 253, 254, 255, 507, 508, 509, rng.randrange(0, 1000)])
        zero_rate = rng.choice([0.0, 0.01, 0.3, 1.0])
        data = bytes(0 if rng.random() < zero_rate else rng.randrange(1, 256) for _ in range(n))
        assert S.cobs_encode(data) == reference_encode(data)


def test_decoder_matches_the_reference_state_machine_on_random_streams():
    rng = random.Random(2026)
    seen = set()
    for _ in range(300):
        max_payload = rng.choice([0, 1, 5, 40, 300])
        pieces = []
        for _ in range(rng.randrange(1, 8)):
            payload = bytes(
                rng.randrange(256) if rng.random() < 0.8 else 0 for _ in range(rng.randrange(0, 400))
            )
            if rng.random() < 0.7:
                frame = bytearray(S.encode_frame(payload))
            else:  # a CRC that is most likely wrong
                frame = bytearray(S.cobs_encode(payload + bytes((rng.randrange(256), 0))) + b"\x00")
            if rng.random() < 0.3 and len(frame) > 2:
                frame[rng.randrange(len(frame) - 1)] = rng.randrange(256)
            if rng.random() < 0.2:
                frame = frame[: rng.randrange(len(frame))]
            pieces.append(bytes(frame))
        stream = b"".join(pieces)
        want = ReferenceDecoder(max_payload).feed(stream)
        decoder = S.FrameDecoder(max_payload)
        got, pos = [], 0
        while pos < len(stream):  # in random-sized reads, as a serial port delivers them
            size = rng.randrange(1, 300)
            got += decoder.feed(stream[pos : pos + size])
            pos += size
        assert got == want
        seen |= {kind for kind, _ in want}
    assert seen == set(S.EVENTS)
