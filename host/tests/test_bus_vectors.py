"""The shared bus vectors (protocol/vectors/bus_vectors.json) against the Python implementation;
tests/test_bus checks the same file against the C++ one."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from milabot.bus import vectors
from milabot.bus.crc import crc16_ccitt
from milabot.bus.frame import Op, decode_request, decode_response
from milabot.bus.register_file import RegisterFile
from milabot.bus.registers import (
    COMMON_MAP,
    GRIPPER_MAP,
    JOINT_MAP,
    ModuleKind,
    check_gripper_unlock,
    kind_for_address,
)
from milabot.bus.status import FrameError, Status

VECTORS = Path(__file__).resolve().parents[2] / "protocol" / "vectors" / "bus_vectors.json"
DATA = json.loads(VECTORS.read_text())


def test_file_is_current():
    assert VECTORS.read_text() == vectors.render(), "run python -m milabot.bus.vectors --write"


def test_crc_check_value_and_vectors():
    assert crc16_ccitt(b"123456789") == 0x29B1
    for case in DATA["crc"]:
        assert crc16_ccitt(bytes.fromhex(case["hex"]), case["init"]) == case["crc"], case["name"]


@pytest.mark.parametrize("case", DATA["frames"], ids=lambda c: c["name"])
def test_valid_frames(case):
    data = bytes.fromhex(case["hex"])
    fields = case["fields"]
    if case["direction"] == "request":
        r = decode_request(case["address"], data)
        assert (r.seq, r.op, r.reg, r.len) == (
            fields["seq"],
            Op[fields["op"]],
            fields["reg"],
            fields["len"],
        )
        if "payload_hex" in fields:
            assert r.payload.hex() == fields["payload_hex"]
        if "read_reg" in fields:
            assert (r.read_reg, r.read_len) == (fields["read_reg"], fields["read_len"])
    else:
        r = decode_response(case["address"], data + b"\xff" * 4)  # trailing bytes ignored
        assert (r.seq, r.status.name, r.reg, r.len) == (
            fields["seq"],
            fields["status"],
            fields["reg"],
            fields["len"],
        )
        assert r.payload.hex() == fields["payload_hex"]
    assert r.encode(case["address"]) == data


@pytest.mark.parametrize("case", DATA["invalid_frames"], ids=lambda c: c["direction"] + " " + c["name"])
def test_invalid_frames(case):
    decode = decode_request if case["direction"] == "request" else decode_response
    with pytest.raises(FrameError) as err:
        decode(case["address"], bytes.fromhex(case["hex"]))
    assert err.value.status.name == case["status"]


@pytest.mark.parametrize("session", DATA["sessions"], ids=lambda s: s["name"])
def test_sessions(session):
    kind = kind_for_address(session["address"])
    assert kind.name == session["kind"]
    module = RegisterFile(
        session["address"], kind, validate_write=lambda reg, data: check_gripper_unlock(kind, reg, data)
    )
    module.begin(session["uid"], session["fw_version"], 0)
    for step in session["steps"]:
        if "receive_hex" in step:
            module.receive(bytes.fromhex(step["receive_hex"]))
        if step["service"]:
            module.service(0)
        response = module.respond()
        assert response.hex() == step["response_hex"], step["note"]
        assert Status(response[1]).name == step["status"], step["note"]


@pytest.mark.parametrize(
    "name,regmap", [("common", COMMON_MAP), ("joint", JOINT_MAP), ("gripper", GRIPPER_MAP)]
)
def test_register_maps(name, regmap):
    expected = DATA["register_maps"][name]
    assert len(expected) == len(regmap)
    for e, r in zip(expected, regmap, strict=True):
        assert (e["addr"], e["name"], e["type"], e["access"]) == (
            r.addr,
            r.name,
            r.type.name.lower(),
            r.access.name,
        )
        assert (e["min"], e["max"], e["reset"], e["unit"]) == (r.min, r.max, r.reset, r.unit)


def test_status_codes_and_addresses():
    assert DATA["status_codes"] == {s.name: int(s) for s in Status}
    for kind, addresses in DATA["addresses"].items():
        for a in addresses:
            assert kind_for_address(a) == ModuleKind[kind.upper()]


def test_vectors_cover_every_op_and_required_error():
    ops = {f["fields"]["op"] for f in DATA["frames"] if f["direction"] == "request"}
    assert ops == {"READ", "WRITE", "WRITE_READ"}
    statuses = {f["status"] for f in DATA["invalid_frames"]}
    statuses |= {step["status"] for s in DATA["sessions"] for step in s["steps"]}
    for required in (
        "BAD_CRC",
        "SHORT_FRAME",
        "BAD_OP",
        "UNKNOWN_REGISTER",
        "BAD_LENGTH",
        "READ_ONLY",
        "BAD_SEQUENCE",
        "OUT_OF_RANGE",
        "REJECTED",
        "BUSY",
    ):
        assert required in statuses, required
