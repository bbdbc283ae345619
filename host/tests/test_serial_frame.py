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
