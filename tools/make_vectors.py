#!/usr/bin/env python3
"""Regenerate the shared protocol vectors: step programs and Envelopes, and USB-serial frames.

    .venv/bin/python tools/make_vectors.py            # rewrite protocol/vectors/steps/ and
                                                      # protocol/vectors/serial_frames.json
    .venv/bin/python tools/make_vectors.py --check    # exit 1 if the committed files differ
    .venv/bin/python tools/make_vectors.py --out DIR  # write into DIR instead (DIR/steps/...)

The vectors are the contract between the robot (C++, nanopb: tests/test_proto/) and the host
(Python, protobuf: host/tests/test_steps_vectors.py, host/tests/test_serial_frame.py). Both test
suites read the committed files; a Python test runs this script into a temporary folder and checks
that it reproduces them byte for byte. The formats are in docs/steps.md ("Shared vectors") and
docs/host-protocol.md ("USB serial framing").
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from milabot import programs as P
from milabot import serial_frame as S
from milabot.proto import milabot_pb2 as m

VECTORS = ROOT / "protocol" / "vectors"
# Fixed durations so the vectors do not follow every retune of the robot model's time model.
DURATIONS = {"release": 1500, "grip": 1500, "step_full": 6000, "step_half": 4500, "turn": 5000,
             "climb_up": 7000, "climb_down": 6500, "turn_climb_up": 8500, "turn_climb_down": 8000,
             "pick": 8000, "place": 12000, "stomp": 4000, "wait_sync": 0, "home": 3000}
A, B = P.FOOT_A, P.FOOT_B


def builder(robot_id: str, foot_a, foot_b, anchored=A) -> P.ProgramBuilder:
    return P.ProgramBuilder(robot_id, P.pose(foot_a, foot_b, anchored), DURATIONS)


def stride(b: P.ProgramBuilder, foot: int, kind: int, target) -> None:
    b.release(foot)
    b.move(kind, target)
    b.grip(foot)


# --- step programs ----------------------------------------------------------------------------
def program_walk():
    """Straight inchworm walk along +x: stretch with B, contract with A, then a half step."""
    b = builder("milabot-1", (0, 0, 0), (2, 0, 0))
    stride(b, B, m.MOVE_STEP_FULL, (4, 0, 0))
    stride(b, A, m.MOVE_STEP_FULL, (2, 0, 0))
    stride(b, B, m.MOVE_STEP_HALF, (5, 0, 0))
    stride(b, A, m.MOVE_STEP_HALF, (3, 0, 0))
    b.home()
    return b.build()


def program_turn_climb():
    """Turns both ways, a climb up a level, a turn-and-climb down, negative coordinates."""
    b = builder("milabot-2", (-3, -2, 0), (-1, -2, 0))
    b.release(B)
    b.move(m.MOVE_TURN_LEFT, (-3, 0, 0))
    b.move(m.MOVE_STEP_FULL, (-3, 2, 0))
    b.grip(B)
    b.release(A)
    b.move(m.MOVE_CLIMB_UP, (-3, -1, 1))
    b.grip(A)
    b.release(B)
    b.move(m.MOVE_TURN_RIGHT, (0, -1, 0))
    b.move(m.MOVE_CLIMB_UP, (-1, -1, 2))
    b.grip(B)
    b.release(A)
    b.move(m.MOVE_TURN_CLIMB_DOWN, (-1, -3, 0))
    b.grip(A)
    b.home()
    return b.build()


def program_trip():
    """One trip: three 4x2x2 blocks into carriers 1..3 at the feed, three placements with stomps."""
    b = builder("milabot-1", (0, 0, 0), (2, 0, 0), anchored=B)
    b.release(A)
    for carrier, block in ((1, 11), (2, 12), (3, 13)):
        b.pick(carrier, block, (0, -2, 0))
    b.grip(A)
    stride(b, B, m.MOVE_STEP_FULL, (4, 0, 0))
    b.release(A)
    b.move(m.MOVE_STEP_FULL, (2, 0, 0))
    for carrier, block, origin, rotation in ((1, 11, (4, 2, 0), 0), (2, 12, (6, 2, 0), 0),
                                             (3, 13, (4, -3, 0), 1)):
        b.place(carrier, block, origin, rotation)
        b.stomp(A)
    b.grip(A)
    b.home()
    return b.build()


def program_sync():
    """Two blocks that must go in together: a wait-for-sync before the placement."""
    b = builder("milabot-3", (10, 4, 2), (10, 7, 2), anchored=B)
    b.release(A)
    b.pick(2, 40, (12, 0, 0))
    b.grip(A)
    b.wait_sync(7, 2)
    b.release(A)
    b.move(m.MOVE_STEP_HALF, (10, 5, 2))
    b.place(2, 40, (8, 4, 2), 3)
    b.stomp(A)
    b.grip(A)
    b.wait_sync(8, 3)
    b.home()
    return b.build()


def program_long(count: int = 64):
    """A long walk of exactly `count` steps (nanopb's StepProgram.steps max_count), ending in homes."""
    b = builder("milabot-long-walker-0123456789a", (0, 0, 0), (2, 0, 0))
    feet = {A: 0, B: 2}
    foot = B
    while len(b.program.steps) + 3 < count:
        feet[foot] += 2
        stride(b, foot, m.MOVE_STEP_FULL, (feet[foot], 0, 0))
        foot = A if foot == B else B
    while len(b.program.steps) < count:
        b.home()
    return b.build()


# --- envelopes --------------------------------------------------------------------------------
def envelope(seq: int, **body):
    env = m.Envelope(seq=seq)
    for key, value in body.items():
        getattr(env, key).CopyFrom(value)
    return env


def envelope_hello():
    hello = m.Hello(robot_id="milabot-1", firmware_version=0x000100, protocol_version=1,
                    nonce=bytes(range(0x10, 0x20)))
    for address, kind in ((0x10, m.MODULE_JOINT), (0x11, m.MODULE_JOINT), (0x12, m.MODULE_JOINT),
                          (0x13, m.MODULE_JOINT), (0x14, m.MODULE_JOINT), (0x20, m.MODULE_FOOT),
                          (0x21, m.MODULE_FOOT), (0x30, m.MODULE_CARRIER), (0x31, m.MODULE_CARRIER),
                          (0x32, m.MODULE_CARRIER)):
        hello.modules.add(address=address, kind=kind, firmware_version=3, present=address != 0x31)
    return envelope(1, hello=hello)


def envelope_auth_response():
    return envelope(1, auth_response=m.AuthResponse(client_nonce=bytes(range(0xA0, 0xB0)),
                                                    mac=bytes((i * 37 + 5) & 0xFF for i in range(32))))


def envelope_auth_result():
    return envelope(2, auth_result=m.AuthResult(ok=True, mac=bytes((255 - i * 7) & 0xFF for i in range(32))))


def envelope_job_first():
    job = P.chunk(program_trip(), job_id=17, max_steps=16)[0]
    return envelope(5, job=job)


def envelope_job_full():
    jobs = P.chunk(program_long(64), job_id=0xFFFFFFFF)
    assert len(jobs) == 2 and len(jobs[1].steps) == 32 and jobs[1].last_chunk
    return envelope(4000000000, job=jobs[1])


def envelope_step_event():
    return envelope(300, step_event=m.StepEvent(job_id=17, step_id=9, kind=m.STEP_FAILED,
                                                reason=m.FAIL_TRACKING, attempt=3))


def envelope_telemetry():
    t = m.Telemetry(time_ms=123456, mode=m.ROBOT_RUNNING, job_id=17, step_id=9, last_done_step_id=8,
                    fault_bits=0x0102)
    for i, (target, pos, vel, cur) in enumerate(((0.5, 0.5, 0.0, 0.25), (-1.25, -1.2421875, 0.1, 1.5),
                                                 (2.2, 2.19, -0.015625, -0.75), (0.0, 0.001, 0.0, 0.0),
                                                 (-3.140625, -3.14, 1e-3, 2.0))):
        t.joints.add(target_rad=target, position_rad=pos, velocity_rad_s=vel, current_a=cur,
                     fault_bits=1 << i if i == 2 else 0)
    t.feet.extend([m.GRIPPER_CLOSED, m.GRIPPER_OPENING])
    t.carriers.extend([m.GRIPPER_CLOSED, m.GRIPPER_CLOSED, m.GRIPPER_OPEN])
    t.pose.CopyFrom(P.pose((4, 0, 0), (2, 0, 0), anchored=A))
    return envelope(301, telemetry=t)


def envelope_command():
    return envelope(6, command=m.Command(kind=m.COMMAND_SYNC_RELEASE, argument=7))


def envelope_status():
    return envelope(7, status=m.Status(mode=m.ROBOT_HOLDING, job_id=17, last_done_step_id=21,
                                       queued_steps=11, fault_bits=0, authenticated=True,
                                       last_queued_step_id=32, step_id=22, ref_seq=6, job_active=True))


def envelope_error():
    return envelope(8, error=m.Error(code=m.ERROR_OUT_OF_ORDER, ref_seq=5,
                                     detail="job chunk 3 before chunk 2"))


def envelope_provision():
    return envelope(1, provision=m.Provision(robot_id="milabot-2", wifi_ssid="lattice-lab",
                                             wifi_password="correct horse battery", key=bytes(range(32)),
                                             joint_offsets_rad=[0.0, 0.0125, -0.03125, 0.5, -1.0]))


def envelope_provision_result():
    return envelope(2, provision_result=m.ProvisionResult(ok=False, detail="key must be 16..32 bytes"))


def envelope_seq_only():
    return m.Envelope(seq=1)


# Messages the robot must refuse: each is over a nanopb static limit (protocol/proto/milabot.options).
def reject_job_33_steps():
    program = program_long(64)
    job = m.Job(job_id=1, last_chunk=True)
    job.start.CopyFrom(program.start)
    job.steps.extend(program.steps[:33])
    return envelope(9, job=job)


def reject_robot_id_32():
    return envelope(1, hello=m.Hello(robot_id="x" * 32, protocol_version=1, nonce=bytes(16)))


def reject_nonce_15():
    return envelope(1, hello=m.Hello(robot_id="milabot-1", protocol_version=1, nonce=bytes(range(1, 16))))


def reject_detail_48():
    return envelope(3, error=m.Error(code=m.ERROR_MALFORMED, detail="d" * 48))


def reject_key_33():
    return envelope(1, provision=m.Provision(robot_id="milabot-2", key=bytes(33)))


def reject_telemetry_6_joints():
    t = m.Telemetry(time_ms=1)
    for _ in range(6):
        t.joints.add(position_rad=1.0)
    return envelope(2, telemetry=t)


def reject_program_65_steps():
    program = program_long(64)
    program.steps.add(id=65).home.SetInParent()
    return program


# name, factory, nanopb verdict ("accept" or "reject"), note
STEP_VECTORS = [
    ("program_walk", program_walk, "accept", "straight walk: full and half steps, then home"),
    ("program_turn_climb", program_turn_climb, "accept", "turns, climbs, a turn-climb, negative x/y"),
    ("program_trip", program_trip, "accept", "pick into carriers 1..3, place and stomp each"),
    ("program_sync", program_sync, "accept", "wait-for-sync tokens around a placement"),
    ("program_64_steps", program_long, "accept", "64 steps: StepProgram.steps max_count"),
    ("envelope_hello", envelope_hello, "accept", "Hello with 10 modules and a 16-byte nonce"),
    ("envelope_auth_response", envelope_auth_response, "accept", "AuthResponse"),
    ("envelope_auth_result", envelope_auth_result, "accept", "AuthResult"),
    ("envelope_job_first", envelope_job_first, "accept", "first chunk of a job (start pose, 16 steps)"),
    ("envelope_job_full", envelope_job_full, "accept", "last chunk with 32 steps, 32-bit ids and seq"),
    ("envelope_step_event", envelope_step_event, "accept", "StepEvent: failed, realignment attempt 3"),
    ("envelope_telemetry", envelope_telemetry, "accept", "Telemetry: 5 joints, floats, feet, carriers"),
    ("envelope_command", envelope_command, "accept", "Command: release sync token 7"),
    ("envelope_status", envelope_status, "accept", "Status"),
    ("envelope_error", envelope_error, "accept", "Error with a detail string"),
    ("envelope_provision", envelope_provision, "accept", "Provision (USB serial only)"),
    ("envelope_provision_result", envelope_provision_result, "accept", "ProvisionResult"),
    ("envelope_seq_only", envelope_seq_only, "accept", "an Envelope with no body"),
    ("reject_job_33_steps", reject_job_33_steps, "reject", "Job.steps over max_count 32"),
    ("reject_robot_id_32", reject_robot_id_32, "reject", "Hello.robot_id of 32 bytes (max 31 + NUL)"),
    ("reject_nonce_15", reject_nonce_15, "reject", "Hello.nonce of 15 bytes (fixed length 16)"),
    ("reject_detail_48", reject_detail_48, "reject", "Error.detail of 48 bytes (max 47 + NUL)"),
    ("reject_key_33", reject_key_33, "reject", "Provision.key of 33 bytes (max 32)"),
    ("reject_telemetry_6_joints", reject_telemetry_6_joints, "reject", "Telemetry.joints over max 5"),
    ("reject_program_65_steps", reject_program_65_steps, "reject", "StepProgram.steps over max 64"),
]


def step_vectors() -> dict[str, bytes]:
    files: dict[str, bytes] = {}
    index = []
    for name, factory, verdict, note in STEP_VECTORS:
        msg = factory()
        if isinstance(msg, m.StepProgram) and verdict == "accept":
            problems = P.validate(msg)
            assert not problems, f"{name}: {problems}"
        files[f"{name}.bin"] = P.to_binary(msg)
        files[f"{name}.json"] = P.to_json(msg).encode()
        index.append({"name": name, "type": msg.DESCRIPTOR.full_name, "bin": f"{name}.bin",
                      "json": f"{name}.json", "nanopb": verdict, "note": note})
    head = {"format": "milabot-vectors", "version": 1,
            "comment": "Step programs and Envelopes of milabot.proto, binary (protobuf) and JSON "
                       "(protobuf JSON mapping). Regenerate with tools/make_vectors.py; format in "
                       "docs/steps.md. nanopb=reject: over a static limit of milabot.options, so the "
                       "robot must refuse it.",
            "vectors": index}
    files["vectors.json"] = (json.dumps(head, indent=2) + "\n").encode()
    return files


# --- serial frames ----------------------------------------------------------------------------
def _pattern(n: int, zero_every: int = 0) -> bytes:
    out = bytearray()
    for i in range(n):
        out.append(0 if zero_every and i % zero_every == zero_every - 1 else (i * 7 + 1) % 255 + 1)
    return bytes(out)


def serial_frames() -> bytes:
    hello = P.to_binary(envelope_hello())
    payloads = [
        ("empty", b""),
        ("one_zero", b"\x00"),
        ("two_zeros", b"\x00\x00"),
        ("check_string", b"123456789"),
        ("ends_in_zero", b"\x11\x22\x00"),
        ("run_252", _pattern(252)),
        ("run_253", _pattern(253)),
        ("run_254", _pattern(254)),
        ("run_255", _pattern(255)),
        ("run_254_then_zero", _pattern(254) + b"\x00"),
        ("mixed_600", _pattern(600, zero_every=97)),
        ("envelope_hello", hello),
    ]
    frames = []
    for name, payload in payloads:
        frame = S.encode_frame(payload)
        assert S.decode_frame(frame) == payload
        frames.append({"name": name, "payload": payload.hex(), "frame": frame.hex()})

    good = S.encode_frame(b"\x01\x02\x03")
    hello_frame = S.encode_frame(hello)
    bad_crc = bytearray(S.encode_frame(b"hello"))
    bad_crc[2] ^= 0x20  # a data byte, still non-zero: COBS is intact, the CRC is not
    streams_in = [
        ("two_frames_and_flushes", 0, b"\x00" + good + b"\x00\x00" + hello_frame, None),
        ("joined_mid_frame", 0, bytes(hello_frame[40:]) + good, [S.MALFORMED, S.FRAME]),
        ("corrupted_crc", 0, bytes(bad_crc) + good, [S.CRC_ERROR, S.FRAME]),
        ("code_past_delimiter", 0, b"\x05\x01\x02\x00" + good, [S.MALFORMED, S.FRAME]),
        ("shorter_than_crc", 0, b"\x02\x07\x00" + good, [S.MALFORMED, S.FRAME]),
        ("overrun_then_good", 8, S.encode_frame(_pattern(20)) + good, [S.OVERRUN, S.FRAME]),
        ("exactly_max_payload", 8, S.encode_frame(_pattern(8)) + S.encode_frame(_pattern(9)),
         [S.FRAME, S.OVERRUN]),
        ("lost_delimiter", 0, good[:-1] + b"\x01" + good, [S.CRC_ERROR]),
    ]
    streams = []
    for name, max_payload, stream, expect in streams_in:
        decoder = S.FrameDecoder(max_payload or S.MAX_PAYLOAD)
        events = decoder.feed(stream)
        kinds = [kind for kind, _ in events]
        if expect is not None:
            assert kinds == expect, f"{name}: {kinds}"
        streams.append({"name": name, "max_payload": max_payload or S.MAX_PAYLOAD, "stream": stream.hex(),
                        "events": [[kind, payload.hex()] for kind, payload in events]})
    doc = {
        "format": "milabot-serial-frames", "version": 1,
        "comment": "USB-serial frames: COBS(payload | crc16 little-endian) 0x00. Regenerate with "
                   "tools/make_vectors.py; format in docs/host-protocol.md, 'USB serial framing'.",
        "crc": {"name": "CRC-16/CCITT-FALSE", "poly": "0x1021", "init": "0xffff", "xorout": "0x0000",
                "reflected": False, "check_123456789": f"0x{S.crc16_ccitt(b'123456789'):04x}"},
        "max_payload": S.MAX_PAYLOAD, "max_frame": S.MAX_FRAME,
        "frames": frames, "streams": streams,
    }
    return (json.dumps(doc, indent=2) + "\n").encode()


def all_files() -> dict[str, bytes]:
    files = {f"steps/{name}": data for name, data in step_vectors().items()}
    files["serial_frames.json"] = serial_frames()
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=VECTORS, help="vectors folder to write")
    parser.add_argument("--check", action="store_true", help="compare with the folder, write nothing")
    args = parser.parse_args(argv)
    files = all_files()
    if args.check:
        stale = [name for name, data in files.items()
                 if not (args.out / name).is_file() or (args.out / name).read_bytes() != data]
        extra = sorted(str(p.relative_to(args.out)) for p in (args.out / "steps").glob("*")
                       if f"steps/{p.name}" not in files) if (args.out / "steps").is_dir() else []
        for name in stale:
            print(f"differs: {name}")
        for name in extra:
            print(f"not generated: {name}")
        return 1 if stale or extra else 0
    for name, data in files.items():
        path = args.out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    print(f"wrote {len(files)} files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
