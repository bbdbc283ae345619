"""Python bus engine semantics, frame building errors, decoder fuzz, and docs/bus.md tables."""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest

from milabot.bus.frame import Op, Request, Response, decode_request, decode_response, next_seq
from milabot.bus.register_file import RegisterFile
from milabot.bus.registers import (
    COMMON_MAP,
    GRIPPER_MAP,
    JOINT_MAP,
    JOINT_STATE_BLOCK,
    JOINT_TARGET_BLOCK,
    ModuleKind,
    StatusFlag,
)
from milabot.bus.status import FrameError, Status

DOCS = Path(__file__).resolve().parents[2] / "docs" / "bus.md"
J = 0x10


def send(module: RegisterFile, request: Request, now_ms: int = 0) -> Response:
    return decode_response(module.address, module.transact(request.encode(module.address), now_ms))


def test_seq_wraps_255_to_1():
    m = RegisterFile(J, ModuleKind.JOINT)
    seq = 0
    for _ in range(600):
        assert send(m, Request.read(seq, 0x01, 1)).status == Status.OK
        seq = next_seq(seq)
    assert next_seq(255) == 1
    assert m.get("BUS_ERRORS") == 0


def test_retry_does_not_execute_again():
    writes = []
    m = RegisterFile(J, ModuleKind.JOINT, on_write=lambda reg, n: writes.append((reg, n)))
    w = Request.write(1, 0x22, (4242).to_bytes(4, "little", signed=True))
    assert send(m, w).status == Status.OK
    m.set("TARGET_POSITION", 7)
    assert send(m, w).status == Status.OK
    assert writes == [(0x22, 4)]
    assert m.get("TARGET_POSITION") == 7


def test_block_helpers_round_trip():
    addr, data = JOINT_MAP.encode_block({"TARGET_POSITION": -31416, "MOVE_DURATION_MS": 900})
    assert (addr, len(data)) == JOINT_TARGET_BLOCK
    m = RegisterFile(J, ModuleKind.JOINT)
    assert send(m, Request.write(1, addr, data)).status == Status.OK
    state = send(m, Request.read(2, *JOINT_STATE_BLOCK))
    values = JOINT_MAP.decode_block(state.reg, state.payload)
    assert values["MODE"] == 4 and values["STATUS"] == StatusFlag.RESET
    assert JOINT_MAP.decode_block(0x22, data) == {"TARGET_POSITION": -31416, "MOVE_DURATION_MS": 900}
    with pytest.raises(ValueError, match="not adjacent"):
        JOINT_MAP.encode_block({"TARGET_POSITION": 1, "KP": 2})
    with pytest.raises(ValueError, match="does not end on a register"):
        JOINT_MAP.decode_block(0x16, b"\x00\x00")


def test_watchdog():
    m = RegisterFile(J, ModuleKind.JOINT)
    send(m, Request.read(1, 0, 1), now_ms=1000)
    assert not m.watchdog_expired(1200)
    assert m.watchdog_expired(1201)
    assert m.get("STATUS") & StatusFlag.WATCHDOG_EXPIRED


def test_hook_busy_keeps_seq():
    answers = [Status.BUSY, Status.OK]
    m = RegisterFile(J, ModuleKind.JOINT, validate_write=lambda reg, data: answers.pop(0))
    w = Request.write(1, 0x14, b"\x01")
    assert send(m, w).status == Status.BUSY
    assert send(m, w).status == Status.OK
    assert m.get("MODE") == 1


def test_request_encode_refuses_what_no_frame_carries():
    with pytest.raises(ValueError, match="READ of 27 bytes"):
        Request.read(1, 0, 27).encode(J)
    with pytest.raises(ValueError, match="payload of 27 bytes"):
        Request.write(1, 0x22, bytes(27)).encode(J)
    with pytest.raises(ValueError, match="payload of 25 bytes"):
        Request.write_read(1, 0x22, bytes(25), 0x10, 4).encode(J)
    with pytest.raises(ValueError, match="7-bit"):
        Request.read(1, 0, 1).encode(0x80)
    with pytest.raises(ValueError, match="at most 26"):
        Response(1, Status.OK, 0, bytes(27)).encode(J)


def test_decoder_fuzz_always_defined():
    rng = random.Random(7)
    m = RegisterFile(0x20, ModuleKind.FOOT)
    for _ in range(5000):
        if rng.random() < 0.5:
            frame = bytes(rng.randrange(256) for _ in range(rng.randrange(40)))
        else:
            op = Op(rng.randrange(1, 4))
            n = rng.randrange(1, 25)
            req = Request(
                rng.randrange(256),
                op,
                rng.randrange(0x40),
                n if op != Op.READ else n,
                bytes(rng.randrange(256) for _ in range(n)) if op != Op.READ else b"",
                rng.randrange(0x40) if op == Op.WRITE_READ else 0,
                rng.randrange(1, 27) if op == Op.WRITE_READ else 0,
            )
            frame = bytearray(req.encode(0x20))
            frame[rng.randrange(len(frame))] ^= 1 << rng.randrange(8) if rng.random() < 0.5 else 0
            frame = bytes(frame)
        try:
            r = decode_request(0x20, frame)
            assert r.encode(0x20) == frame
        except FrameError as e:
            assert e.status.on_wire
        out = decode_response(0x20, m.transact(frame))
        assert out.status.on_wire and out.status != Status.BUSY


def _doc_tables() -> dict[str, list[tuple]]:
    text = DOCS.read_text()
    tables = {}
    for title, key in (("### Common block", "common"), ("### Joint", "joint"), ("### Gripper", "gripper")):
        section = text[text.index(title) :]
        rows = []
        for line in section.splitlines()[1:]:
            if line.startswith("###") or line.startswith("## "):
                break
            m = re.match(r"\| 0x([0-9A-F]{2}) \| (\w+) \| (\w+) \| (\w+) \|", line)
            if m:
                rows.append((int(m.group(1), 16), m.group(2), m.group(3), m.group(4)))
        tables[key] = rows
    return tables


def test_docs_register_tables_match_the_maps():
    tables = _doc_tables()
    n_common = len(COMMON_MAP)
    expected = {
        "common": COMMON_MAP.registers,
        "joint": JOINT_MAP.registers[n_common:],
        "gripper": GRIPPER_MAP.registers[n_common:],
    }
    for key, regs in expected.items():
        assert tables[key] == [(r.addr, r.name, r.type.name.lower(), r.access.name) for r in regs], key
