"""The MILAbot I2C bus protocol on the host (mirror of protocol/src/milabot/bus/, docs/bus.md).

One module per concept: crc (CRC-16/CCITT-FALSE), status (status codes), frame (request and
response frames), registers (register maps per module kind), register_file (the slave engine, a
byte-exact model of a module's bus side), vectors (the shared test vectors).
"""

from milabot.bus.crc import crc16_ccitt, frame_crc
from milabot.bus.frame import Op, Request, Response, decode_request, decode_response
from milabot.bus.registers import GRIPPER_MAP, JOINT_MAP, ModuleKind, map_for_kind
from milabot.bus.status import FrameError, Status

__all__ = [
    "GRIPPER_MAP",
    "JOINT_MAP",
    "FrameError",
    "ModuleKind",
    "Op",
    "Request",
    "Response",
    "Status",
    "crc16_ccitt",
    "decode_request",
    "decode_response",
    "frame_crc",
    "map_for_kind",
]
