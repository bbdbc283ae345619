"""The shared bus test vectors, protocol/vectors/bus_vectors.json (docs/bus.md, "Test vectors").

Built from hand-written cases: each case states the status it must produce, and generation fails
if the Python implementation disagrees, so the file records intended behaviour, not whatever the
code did. The C++ suite (tests/test_bus) and the Python suite check byte-exact agreement.

    python -m milabot.bus.vectors --write    # regenerate the file
    python -m milabot.bus.vectors --check    # exit 1 if the file is stale
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from milabot.bus.crc import crc16_ccitt, frame_crc
from milabot.bus.frame import Op, Request, Response, decode_request, decode_response
from milabot.bus.register_file import RegisterFile
from milabot.bus.registers import (
    CALIBRATION_SAVE_MAGIC,
    CLEAR_FAULTS_MAGIC,
    COMMON_MAP,
    GRIPPER_MAP,
    JOINT_MAP,
    UNLOCK_MAGIC,
    ModuleKind,
    check_gripper_unlock,
    kind_for_address,
)
from milabot.bus.status import FrameError, Status

VECTORS_PATH = Path(__file__).resolve().parents[3] / "protocol" / "vectors" / "bus_vectors.json"
JOINT = 0x12
FOOT = 0x20
CARRIER = 0x29
UID = 0x4D494C41
FW_VERSION = 0x0102


def _u16(v: int) -> bytes:
    return v.to_bytes(2, "little")


def _i32(v: int) -> bytes:
    return v.to_bytes(4, "little", signed=True)


def _crc_vectors() -> list[dict]:
    cases = [
        ("check string", b"123456789"),
        ("empty", b""),
        ("one zero byte", b"\x00"),
        ("address 0x12 + READ 0x10 len 18, seq 1", bytes([0x12, 1, 1, 0x10, 18])),
        ("all 0xFF", b"\xff" * 8),
    ]
    out = [{"name": n, "hex": d.hex(), "init": 0xFFFF, "crc": crc16_ccitt(d)} for n, d in cases]
    if out[0]["crc"] != 0x29B1:
        raise AssertionError("CRC-16/CCITT-FALSE check value must be 0x29B1")
    return out


def _request_fields(r: Request) -> dict:
    fields = {"seq": r.seq, "op": r.op.name, "reg": r.reg, "len": r.len}
    if r.op != Op.READ:
        fields["payload_hex"] = r.payload.hex()
    if r.op == Op.WRITE_READ:
        fields["read_reg"] = r.read_reg
        fields["read_len"] = r.read_len
    return fields


def _frame_vectors() -> list[dict]:
    state = bytes(range(1, 19))
    requests = [
        ("READ joint state block", JOINT, Request.read(1, 0x10, 18)),
        ("READ common block, resync", JOINT, Request.read(0, 0x00, 20)),
        ("WRITE joint targets", JOINT, Request.write(7, 0x22, _i32(-12345) + _u16(1500))),
        (
            "WRITE_READ targets in, state out",
            0x14,
            Request.write_read(255, 0x22, _i32(31416) + _u16(800), 0x10, 18),
        ),
        ("WRITE foot open with unlock", FOOT, Request.write(3, 0x1B, b"\x01" + _u16(UNLOCK_MAGIC))),
        ("WRITE largest payload (26)", JOINT, Request.write(9, 0x22, bytes(range(26)))),
        ("WRITE_READ largest payload (24)", JOINT, Request.write_read(9, 0x22, bytes(24), 0x10, 26)),
    ]
    responses = [
        ("READ response, joint state", JOINT, Response(1, Status.OK, 0x10, state)),
        ("WRITE response", JOINT, Response(7, Status.OK, 0x22)),
        ("error response UNKNOWN_REGISTER", JOINT, Response(4, Status.UNKNOWN_REGISTER, 0x90)),
        ("BUSY response", CARRIER, Response(200, Status.BUSY, 0x10)),
        ("REJECTED foot", FOOT, Response(3, Status.REJECTED, 0x1B)),
        ("largest response (26)", JOINT, Response(2, Status.OK, 0x10, bytes(range(26)))),
    ]
    out = []
    for name, address, r in requests:
        data = r.encode(address)
        if decode_request(address, data) != r:
            raise AssertionError(name)
        out.append(
            {
                "name": name,
                "direction": "request",
                "address": address,
                "hex": data.hex(),
                "fields": _request_fields(r),
            }
        )
    for name, address, r in responses:
        data = r.encode(address)
        if decode_response(address, data) != r:
            raise AssertionError(name)
        fields = {"seq": r.seq, "status": r.status.name, "reg": r.reg, "len": r.len}
        fields["payload_hex"] = r.payload.hex()
        out.append(
            {
                "name": name,
                "direction": "response",
                "address": address,
                "hex": data.hex(),
                "fields": fields,
            }
        )
    return out


def _seal(address: int, body: bytes) -> bytes:
    return body + _u16(frame_crc(address, body))


def _invalid_vectors() -> list[dict]:
    good = Request.read(1, 0x10, 18).encode(JOINT)
    good_write = Request.write(2, 0x22, _i32(5) + _u16(0)).encode(JOINT)
    corrupted = bytearray(good)
    corrupted[2] ^= 0x01
    bad_crc_byte = bytearray(good)
    bad_crc_byte[-1] ^= 0x80
    cases = [
        ("request", "empty", JOINT, b"", Status.SHORT_FRAME),
        ("request", "one byte", JOINT, b"\x05", Status.SHORT_FRAME),
        ("request", "five bytes", JOINT, good[:5], Status.SHORT_FRAME),
        ("request", "corrupted register byte", JOINT, bytes(corrupted), Status.BAD_CRC),
        ("request", "corrupted CRC byte", JOINT, bytes(bad_crc_byte), Status.BAD_CRC),
        ("request", "frame for another module", JOINT + 1, good, Status.BAD_CRC),
        ("request", "truncated write", JOINT, good_write[:-3] + good_write[-2:], Status.BAD_CRC),
        ("request", "unknown op 0", JOINT, _seal(JOINT, bytes([1, 0, 0x10, 2])), Status.BAD_OP),
        ("request", "unknown op 9", JOINT, _seal(JOINT, bytes([1, 9, 0x10, 2])), Status.BAD_OP),
        ("request", "READ len 0", JOINT, _seal(JOINT, bytes([1, 1, 0x10, 0])), Status.BAD_LENGTH),
        ("request", "READ len 27", JOINT, _seal(JOINT, bytes([1, 1, 0x10, 27])), Status.BAD_LENGTH),
        (
            "request",
            "READ with a payload",
            JOINT,
            _seal(JOINT, bytes([1, 1, 0x10, 2, 0xAA])),
            Status.BAD_LENGTH,
        ),
        (
            "request",
            "WRITE len disagrees with frame",
            JOINT,
            _seal(JOINT, bytes([1, 2, 0x22, 4, 1, 2])),
            Status.BAD_LENGTH,
        ),
        (
            "request",
            "WRITE_READ read_len 0",
            JOINT,
            _seal(JOINT, bytes([1, 3, 0x22, 2, 0, 0, 0x10, 0])),
            Status.BAD_LENGTH,
        ),
        (
            "request",
            "WRITE_READ read_len 27",
            JOINT,
            _seal(JOINT, bytes([1, 3, 0x26, 2, 0, 0, 0x10, 27])),
            Status.BAD_LENGTH,
        ),
        (
            "request",
            "frame over 32 bytes",
            JOINT,
            _seal(JOINT, bytes([1, 2, 0x22, 27]) + bytes(27)),
            Status.BAD_LENGTH,
        ),
        ("response", "empty", JOINT, b"", Status.SHORT_FRAME),
        ("response", "five bytes", JOINT, bytes(5), Status.SHORT_FRAME),
        (
            "response",
            "len beyond the bytes read",
            JOINT,
            Response(1, Status.OK, 0x10, bytes(18)).encode(JOINT)[:20],
            Status.SHORT_FRAME,
        ),
        ("response", "len 27", JOINT, _seal(JOINT, bytes([1, 0, 0x10, 27]) + bytes(27)), Status.BAD_LENGTH),
        (
            "response",
            "from another module",
            JOINT,
            Response(1, Status.OK, 0x10, b"\x01").encode(JOINT + 1),
            Status.BAD_CRC,
        ),
        ("response", "unknown status 11", JOINT, _seal(JOINT, bytes([1, 11, 0x10, 0])), Status.BAD_OP),
        ("response", "master-only status", JOINT, _seal(JOINT, bytes([1, 0x80, 0x10, 0])), Status.BAD_OP),
    ]
    out = []
    for direction, name, address, data, status in cases:
        decode = decode_request if direction == "request" else decode_response
        try:
            decode(address, data)
            got = Status.OK
        except FrameError as e:
            got = e.status
        if got != status:
            raise AssertionError(f"{direction} {name}: expected {status.name}, got {got.name}")
        out.append(
            {
                "name": name,
                "direction": direction,
                "address": address,
                "hex": bytes(data).hex(),
                "status": status.name,
            }
        )
    return out


class _Session:
    """Runs hand-written steps on a fresh module and records bytes in and out."""

    def __init__(self, name: str, address: int):
        self.name = name
        self.address = address
        self.kind = kind_for_address(address)
        self.file = RegisterFile(
            address,
            self.kind,
            validate_write=lambda reg, data: check_gripper_unlock(self.kind, reg, data),
        )
        self.file.begin(UID, FW_VERSION, 0)
        self.steps: list[dict] = []

    def _record(self, receive: bytes | None, service: bool, status: Status, note: str, payload):
        if receive is not None:
            self.file.receive(receive)
        if service:
            self.file.service(0)
        response = self.file.respond()
        got = Status(response[1])
        if got != status:
            raise AssertionError(f"{self.name} / {note}: expected {status.name}, got {got.name}")
        if payload is not None and response[4 : 4 + response[3]] != payload:
            raise AssertionError(f"{self.name} / {note}: payload {response[4:-2].hex()}")
        step = {"note": note}
        if receive is not None:
            step["receive_hex"] = receive.hex()
        step.update(service=service, response_hex=response.hex(), status=got.name)
        self.steps.append(step)
        return response

    def send(self, request, status: Status, note: str, payload: bytes | None = None):
        data = request.encode(self.address) if isinstance(request, Request) else request
        return self._record(data, True, status, note, payload)

    def receive_only(self, request: Request, status: Status, note: str):
        return self._record(request.encode(self.address), False, status, note, None)

    def service_only(self, status: Status, note: str):
        return self._record(None, True, status, note, None)

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "address": self.address,
            "kind": self.kind.name,
            "uid": UID,
            "fw_version": FW_VERSION,
            "steps": self.steps,
        }


def _sessions() -> list[dict]:
    sessions = []
    ok, S = Status.OK, Status

    s = _Session("identity and state after reset", JOINT)
    common = (
        bytes([ModuleKind.JOINT, 1])
        + _u16(FW_VERSION)
        + UID.to_bytes(4, "little")
        + _u16(200)
        + _u16(0)
        + _u16(0)
        + bytes([0, JOINT, 0x01, 0])
        + _u16(0)
    )
    s.send(Request.read(0, 0x00, 20), ok, "resync READ common block", common)
    s.send(Request.read(1, 0x10, 18), ok, "READ joint state block")
    s.send(Request.write(2, 0x10, b"\x01"), ok, "clear RESET (write 1 to clear)")
    s.send(Request.read(3, 0x10, 1), ok, "STATUS now 0", b"\x00")
    s.send(Request.write(4, 0x10, b"\x04"), S.OUT_OF_RANGE, "FAULT bit is not writable")
    s.send(Request.read(5, 0x0C, 3), ok, "BUS_ERRORS 1, LAST_ERROR OUT_OF_RANGE", b"\x01\x00\x08")
    sessions.append(s)

    s = _Session("retry replays without executing", JOINT)
    s.send(Request.read(1, 0x0C, 2), ok, "READ BUS_ERRORS = 0", _u16(0))
    bad = bytearray(Request.read(2, 0x0C, 2).encode(JOINT))
    bad[3] ^= 0x40
    s.send(bytes(bad), S.BAD_CRC, "damaged frame: counted, not executed")
    s.send(Request.read(1, 0x0C, 2), ok, "same seq + CRC: replay shows the OLD value", _u16(0))
    s.send(Request.read(2, 0x0C, 2), ok, "new seq executes: BUS_ERRORS = 1", _u16(1))
    s.send(Request.write(3, 0x22, _i32(1000)), ok, "WRITE TARGET_POSITION")
    s.send(Request.write(3, 0x22, _i32(1000)), ok, "retry of the write: replayed, not re-applied")
    s.send(Request.write(3, 0x22, _i32(2000)), S.BAD_SEQUENCE, "same seq, other CRC")
    s.send(Request.read(4, 0x22, 4), ok, "TARGET_POSITION = 1000", _i32(1000))
    sessions.append(s)

    s = _Session("sequence rules", JOINT)
    s.send(Request.read(5, 0x00, 1), S.BAD_SEQUENCE, "fresh module expects 0 or 1")
    s.send(Request.read(0, 0x00, 1), ok, "resync with the same request", b"\x01")
    s.send(Request.read(3, 0x00, 1), S.BAD_SEQUENCE, "skipping a seq")
    s.send(Request.read(1, 0x00, 1), ok, "BAD_SEQUENCE did not consume 1")
    s.send(Request.read(2, 0x01, 1), ok, "next seq", b"\x01")
    s.send(Request.read(0, 0x01, 1), ok, "resync accepted at any time", b"\x01")
    s.send(Request.read(0, 0x01, 1), ok, "identical resync is a retry (replay)", b"\x01")
    s.send(Request.read(1, 0x0C, 2), ok, "continue from 1", _u16(2))
    sessions.append(s)

    s = _Session("block and value checks", JOINT)
    s.send(Request.read(1, 0x90, 2), S.UNKNOWN_REGISTER, "READ outside the map")
    s.send(Request.read(2, 0x17, 2), S.BAD_LENGTH, "READ starting inside PRESENT_POSITION")
    s.send(Request.read(3, 0x16, 3), S.BAD_LENGTH, "READ ending inside PRESENT_POSITION")
    s.send(Request.read(4, 0x4E, 4), S.BAD_LENGTH, "READ past the end of the map")
    s.send(Request.write(5, 0x16, _i32(1)), S.READ_ONLY, "WRITE PRESENT_POSITION")
    s.send(Request.write(6, 0x14, b"\x04"), S.OUT_OF_RANGE, "WRITE MODE = BOOT (read-only state)")
    s.send(Request.write(7, 0x22, _i32(125665)), S.OUT_OF_RANGE, "TARGET beyond +4 pi")
    s.send(Request.write(8, 0x22, _i32(-125664)), ok, "TARGET at -4 pi")
    s.send(
        Request.write(9, 0x22, _i32(777) + _u16(60001)),
        S.OUT_OF_RANGE,
        "atomic: MOVE_DURATION out of range",
    )
    s.send(Request.read(10, 0x22, 6), ok, "nothing applied", _i32(-125664) + _u16(0))
    s.send(Request.write(11, 0x44, b"\xff\x01"), ok, "CAL_DIRECTION -1, CAL_VALID 1")
    s.send(Request.write(12, 0x44, b"\xfe"), S.OUT_OF_RANGE, "CAL_DIRECTION -2 (i8)")
    s.send(Request.write(13, 0x0A, _u16(0x1234)), S.OUT_OF_RANGE, "CLEAR_FAULTS wrong magic")
    s.send(Request.write(14, 0x0A, _u16(CLEAR_FAULTS_MAGIC)), ok, "CLEAR_FAULTS magic")
    s.send(Request.read(15, 0x0A, 2), ok, "W register reads 0", _u16(0))
    s.send(Request.write(16, 0x48, _u16(CALIBRATION_SAVE_MAGIC)), ok, "CALIBRATION_SAVE magic")
    s.send(Request.write(17, 0x12, _u16(0)), S.READ_ONLY, "FAULT_BITS is read-only")
    s.send(Request.write(18, 0x10, b"\x00\x00"), S.READ_ONLY, "block with STATUS and FAULT_CODE")
    s.send(Request.read(19, 0x0C, 3), ok, "BUS_ERRORS 12, LAST_ERROR READ_ONLY", b"\x0c\x00\x06")
    sessions.append(s)

    s = _Session("write_read: targets in, state out", 0x10)
    s.send(
        Request.write_read(1, 0x22, _i32(-5000) + _u16(1200), 0x22, 6),
        ok,
        "write then read back the same block",
        _i32(-5000) + _u16(1200),
    )
    s.send(
        Request.write_read(2, 0x22, _i32(100) + _u16(0), 0x91, 4),
        S.UNKNOWN_REGISTER,
        "bad read block: write not applied",
    )
    s.send(Request.read(3, 0x22, 4), ok, "still -5000", _i32(-5000))
    s.send(
        Request.write_read(4, 0x14, b"\x07", 0x10, 18),
        S.OUT_OF_RANGE,
        "bad write value: nothing read",
    )
    s.send(Request.write_read(5, 0x14, b"\x02", 0x10, 18), ok, "MODE = HOLD, state block back")
    sessions.append(s)

    s = _Session("foot unlock rule", FOOT)
    unlock = _u16(UNLOCK_MAGIC)
    s.send(Request.write(1, 0x1B, b"\x01"), S.REJECTED, "OPEN without unlock")
    s.send(Request.write(2, 0x1B, b"\x01" + _u16(0xA55B)), S.REJECTED, "OPEN with a wrong unlock")
    s.send(Request.write(3, 0x1B, b"\x03"), S.REJECTED, "HOLD_ANGLE without unlock")
    s.send(Request.read(4, 0x1B, 1), ok, "COMMAND still NONE", b"\x00")
    s.send(Request.write(5, 0x1B, b"\x01" + unlock), ok, "OPEN + UNLOCK in one frame")
    s.send(Request.read(6, 0x1B, 3), ok, "COMMAND OPEN, UNLOCK reads 0", b"\x01\x00\x00")
    s.send(Request.write(7, 0x1B, b"\x02"), ok, "CLOSE needs no unlock")
    s.send(Request.write(8, 0x1B, b"\x03" + unlock + _u16(1700)), ok, "HOLD_ANGLE + unlock + angle")
    s.send(Request.write(9, 0x1E, _u16(2600)), S.OUT_OF_RANGE, "HOLD_ANGLE_US beyond 2500 us")
    s.send(Request.write(10, 0x1B, b"\x00"), S.OUT_OF_RANGE, "COMMAND NONE is not writable")
    s.send(Request.write(11, 0x14, b"\x02"), S.READ_ONLY, "STATE is measured")
    sessions.append(s)

    s = _Session("carrier opens without unlock", CARRIER)
    s.send(Request.read(0, 0x00, 1), ok, "MODULE_KIND carrier", bytes([ModuleKind.CARRIER]))
    s.send(Request.write(1, 0x1B, b"\x01"), ok, "OPEN alone")
    s.send(Request.read(2, 0x10, 11), ok, "gripper state block")
    sessions.append(s)

    s = _Session("mailbox handoff and BUSY", JOINT)
    s.receive_only(Request.read(1, 0x01, 1), S.BUSY, "received, loop has not serviced yet")
    s.receive_only(Request.read(2, 0x01, 1), S.BUSY, "second frame while full: dropped")
    s.service_only(ok, "serviced: the answer to seq 1")
    s.send(Request.read(2, 0x01, 1), ok, "seq 2 sent again after the drop", b"\x01")
    s.send(b"", ok, "zero-byte write (probe) ignored: last response stays")
    sessions.append(s)

    s = _Session("frame errors answered and counted", JOINT)
    s.send(b"\x07\x01\x10", S.SHORT_FRAME, "3 bytes: seq and reg echoed")
    s.send(_seal(JOINT, bytes([1, 4, 0x10, 1])), S.BAD_OP, "op 4")
    s.send(_seal(JOINT, bytes([1, 1, 0x10, 1, 0])), S.BAD_LENGTH, "READ with a stray byte")
    s.send(Request.read(1, 0x0C, 3), ok, "BUS_ERRORS 3, LAST_ERROR BAD_LENGTH", b"\x03\x00\x05")
    sessions.append(s)
    return [x.as_dict() for x in sessions]


def _register_maps() -> dict:
    def entries(m):
        return [
            {
                "addr": r.addr,
                "name": r.name,
                "type": r.type.name.lower(),
                "access": r.access.name,
                "min": r.min,
                "max": r.max,
                "reset": r.reset,
                "unit": r.unit,
            }
            for r in m
        ]

    return {"common": entries(COMMON_MAP), "joint": entries(JOINT_MAP), "gripper": entries(GRIPPER_MAP)}


def build() -> dict:
    return {
        "description": "MILAbot I2C bus shared test vectors (docs/bus.md). Generated by "
        "python -m milabot.bus.vectors --write; checked by tests/test_bus and host/tests.",
        "protocol_version": 1,
        "crc": _crc_vectors(),
        "frames": _frame_vectors(),
        "invalid_frames": _invalid_vectors(),
        "sessions": _sessions(),
        "status_codes": {s.name: int(s) for s in Status},
        "addresses": {
            "joint": [0x10 + i for i in range(5)],
            "foot": [0x20, 0x21],
            "carrier": [0x28, 0x29, 0x2A],
        },
        "register_maps": _register_maps(),
    }


def render() -> str:
    return json.dumps(build(), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="MILAbot bus test vectors")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", action="store_true", help="regenerate the vectors file")
    group.add_argument("--check", action="store_true", help="fail if the file is stale")
    args = parser.parse_args(argv)
    text = render()
    if args.write:
        VECTORS_PATH.parent.mkdir(parents=True, exist_ok=True)
        VECTORS_PATH.write_text(text)
        print(f"wrote {VECTORS_PATH}")
        return 0
    if not VECTORS_PATH.exists() or VECTORS_PATH.read_text() != text:
        print(f"{VECTORS_PATH} is stale: run python -m milabot.bus.vectors --write")
        return 1
    print("bus vectors up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
