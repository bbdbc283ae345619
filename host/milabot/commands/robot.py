"""`milabot robot keygen|provision|status`: set a robot up and look at it."""

from __future__ import annotations

import asyncio
import json
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "robot",
        help="provision a robot over USB, or show a robot's status",
        description="Set up and inspect robots (docs/host-protocol.md).",
    )
    sub = p.add_subparsers(dest="robot_command", metavar="ACTION", required=True)

    k = sub.add_parser("keygen", help="write a new random pre-shared key file (hex, mode 600)")
    k.add_argument("key_file", metavar="KEY_FILE")
    k.set_defaults(func=_keygen)

    v = sub.add_parser("provision", help="store Wi-Fi credentials, key and calibration over USB serial")
    v.add_argument("--port", required=True, help="serial port of the master (e.g. /dev/ttyACM0)")
    v.add_argument("--robot-id", required=True, help="robot id (also its mDNS name: ID.local)")
    v.add_argument("--ssid", required=True, help="Wi-Fi network name")
    v.add_argument("--password-file", help="file whose first line is the Wi-Fi password (else empty)")
    v.add_argument("--key-file", required=True, help="pre-shared key file (milabot robot keygen)")
    v.add_argument("--offsets", help="joint calibration offsets, 5 comma-separated rad values")
    v.add_argument("--timeout", type=float, default=5.0, help="seconds to wait for the answer")
    v.set_defaults(func=_provision)

    s = sub.add_parser("status", help="connect, authenticate and print the robot's status")
    s.add_argument("url", metavar="URL", help="robot WebSocket URL, e.g. ws://milabot-1.local:81/")
    s.add_argument("--key-file", required=True)
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_status)


def _keygen(args) -> int:
    from ..robot.protocol import write_key_file

    write_key_file(args.key_file)
    print(f"wrote a 32-byte key to {args.key_file}; provision it with `milabot robot provision`")
    return 0


def _provision(args) -> int:
    from ..errors import MilabotError
    from ..robot.protocol import load_key
    from ..robot.provision import build_request, provision

    password = ""
    if args.password_file:
        try:
            with open(args.password_file, encoding="utf-8") as f:
                password = f.readline().rstrip("\r\n")
        except OSError as error:
            raise MilabotError(f"cannot read password file {args.password_file}: {error.strerror}") from None
    offsets = None
    if args.offsets:
        try:
            offsets = [float(x) for x in args.offsets.split(",")]
        except ValueError:
            raise MilabotError(f"--offsets {args.offsets!r} is not 5 comma-separated numbers") from None
    request = build_request(args.robot_id, args.ssid, password, load_key(args.key_file), offsets)
    import serial

    try:
        port = serial.serial_for_url(args.port, baudrate=115200, timeout=0.1)
    except (serial.SerialException, ValueError) as error:
        raise MilabotError(f"cannot open serial port {args.port}: {error}") from None
    with port:
        answer = provision(port, request, timeout_s=args.timeout)
    print(f"robot {args.robot_id}: {answer}; it joins {args.ssid!r} as {args.robot_id}.local")
    return 0


def _status(args) -> int:
    from ..errors import MilabotError
    from ..proto import milabot_pb2 as pb
    from ..robot.client import LINK_ERRORS, RobotLink
    from ..robot.protocol import load_key

    async def fetch():
        link = RobotLink(args.url, load_key(args.key_file))
        try:
            await link.connect()
            telemetry = None
            for _ in range(20):
                env = await link.recv(2.0)
                if env.WhichOneof("body") == "telemetry":
                    telemetry = env.telemetry
                    break
            return link.hello, link.status, telemetry
        finally:
            await link.close()

    try:
        hello, status, telemetry = asyncio.run(fetch())
    except LINK_ERRORS as error:
        raise MilabotError(f"cannot reach robot at {args.url}: {error!r}") from None
    result = {
        "robot_id": hello.robot_id,
        "firmware_version": hello.firmware_version,
        "protocol_version": hello.protocol_version,
        "modules": [
            {"address": m.address, "kind": pb.ModuleKind.Name(m.kind), "present": m.present}
            for m in hello.modules
        ],
        "mode": pb.RobotMode.Name(status.mode),
        "job_id": status.job_id,
        "job_active": status.job_active,
        "last_done_step_id": status.last_done_step_id,
        "last_queued_step_id": status.last_queued_step_id,
        "queued_steps": status.queued_steps,
        "fault_bits": status.fault_bits,
    }
    if telemetry is not None:
        result["joints_rad"] = [round(j.position_rad, 4) for j in telemetry.joints]
        result["feet"] = [pb.GripperState.Name(s) for s in telemetry.feet]
        result["carriers"] = [pb.GripperState.Name(s) for s in telemetry.carriers]
    if args.json:
        print(json.dumps(result))
        return 0
    present = sum(1 for m in result["modules"] if m["present"])
    print(
        f"robot {result['robot_id']}: firmware 0x{result['firmware_version']:04x}, protocol "
        f"{result['protocol_version']}, {present}/{len(result['modules'])} modules present"
    )
    print(
        f"  mode {result['mode']}, job {result['job_id']} "
        f"({'active' if result['job_active'] else 'not active'}), last done step "
        f"{result['last_done_step_id']}, queued {result['queued_steps']}, faults 0x{result['fault_bits']:x}"
    )
    if telemetry is not None:
        print(f"  joints {result['joints_rad']} rad; feet {result['feet']}; carriers {result['carriers']}")
    sys.stdout.flush()
    return 0
