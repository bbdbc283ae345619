"""Provisioning over USB serial (docs/host-protocol.md, "Provisioning"): one Provision Envelope in a
COBS frame (docs/host-protocol.md, "USB serial framing"), answered by ProvisionResult. Physical
access is the trust anchor: the robot takes provisioning on its USB port only, never over Wi-Fi,
and never sends the key back.
"""

from __future__ import annotations

import time

from ..errors import MilabotError
from ..proto import milabot_pb2 as pb
from ..serial_frame import FRAME, FrameDecoder, encode_frame
from . import protocol


def build_request(robot_id: str, ssid: str, password: str, key: bytes, offsets=None):
    if not robot_id or len(robot_id.encode()) > 31:
        raise MilabotError("robot id must be 1 to 31 bytes")
    if not ssid or len(ssid.encode()) > 32:
        raise MilabotError("Wi-Fi SSID must be 1 to 32 bytes")
    if len(password.encode()) > 63:
        raise MilabotError("Wi-Fi password must be at most 63 bytes")
    if not protocol.MIN_KEY <= len(key) <= protocol.MAX_KEY:
        raise MilabotError(f"key must be {protocol.MIN_KEY} to {protocol.MAX_KEY} bytes")
    offsets = list(offsets or [])
    if offsets and len(offsets) != 5:
        raise MilabotError(f"joint offsets need 5 values (chain order), got {len(offsets)}")
    return pb.Provision(
        robot_id=robot_id, wifi_ssid=ssid, wifi_password=password, key=key, joint_offsets_rad=offsets
    )


def provision(port, request, timeout_s: float = 5.0) -> str:
    """Sends `request` over an open serial port (pyserial-like: write, read, timeout) and returns
    the robot's answer; raises MilabotError when it refuses or does not answer."""
    env = pb.Envelope(seq=1)
    env.provision.CopyFrom(request)
    port.write(b"\x00" + encode_frame(env.SerializeToString()))
    decoder = FrameDecoder()
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        chunk = port.read(256)
        for kind, payload in decoder.feed(chunk or b""):
            if kind != FRAME:
                continue
            reply = protocol.decode(payload)
            body = reply.WhichOneof("body")
            if body == "provision_result":
                if not reply.provision_result.ok:
                    raise MilabotError(f"robot refused provisioning: {reply.provision_result.detail}")
                return reply.provision_result.detail
            if body == "error":
                code = pb.ErrorCode.Name(reply.error.code)
                raise MilabotError(f"robot refused provisioning: {code} ({reply.error.detail})")
    raise MilabotError(f"no answer from the robot within {timeout_s:.0f} s (right port? firmware running?)")
