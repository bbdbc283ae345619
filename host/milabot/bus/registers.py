"""Register maps of the MILAbot I2C bus, mirror of protocol/src/milabot/bus/registers.h.

One table per module kind (common block first), checked against
protocol/vectors/bus_vectors.json by both test suites; docs/bus.md has the same tables for people.
Every register is a scaled little-endian integer; units are in each entry.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass

# Bus addresses (7-bit).
JOINT_ADDRESS_BASE = 0x10
JOINT_COUNT = 5
FOOT_ADDRESS_BASE = 0x20
FOOT_COUNT = 2
CARRIER_ADDRESS_BASE = 0x28
CARRIER_COUNT = 3

CLEAR_FAULTS_MAGIC = 0xC1EA
UNLOCK_MAGIC = 0xA55A
CALIBRATION_SAVE_MAGIC = 0x5AFE


class ModuleKind(enum.IntEnum):
    UNKNOWN = 0
    JOINT = 1
    FOOT = 2
    CARRIER = 3


class RegType(enum.IntEnum):
    U8 = 0
    I8 = 1
    U16 = 2
    I16 = 3
    U32 = 4
    I32 = 5

    @property
    def size(self) -> int:
        return {0: 1, 1: 1, 2: 2, 3: 2, 4: 4, 5: 4}[int(self)]

    @property
    def struct_code(self) -> str:
        return "<" + "BbHhIi"[int(self)]

    def decode(self, data: bytes) -> int:
        return struct.unpack(self.struct_code, data)[0]

    def encode(self, value: int) -> bytes:
        return struct.pack(self.struct_code, value)


class Access(enum.IntEnum):
    R = 0
    RW = 1
    W = 2


class StatusFlag(enum.IntFlag):
    RESET = 1 << 0
    WATCHDOG_EXPIRED = 1 << 1
    FAULT = 1 << 2
    CALIBRATED = 1 << 3
    MOVING = 1 << 4
    SETTLED = 1 << 5
    CONFIG_DIRTY = 1 << 6


STATUS_WRITE_TO_CLEAR = StatusFlag.RESET | StatusFlag.WATCHDOG_EXPIRED


class JointMode(enum.IntEnum):
    IDLE = 0
    CLOSED_LOOP = 1
    HOLD = 2
    CALIBRATE = 3
    BOOT = 4
    FAULT = 5


class JointFault(enum.IntEnum):
    """Bit indexes of a joint's FAULT_BITS (FAULT_CODE = index + 1)."""

    DRIVER_FAULT = 0
    OVER_TEMPERATURE = 1
    ENCODER_MOTOR = 2
    ENCODER_OUTPUT = 3
    ENCODER_MAGNITUDE = 4
    TRACKING_ERROR = 5
    SLIP = 6
    SOFT_LIMIT = 7
    OVER_CURRENT = 8
    UNDER_VOLTAGE = 9
    CALIBRATION_INVALID = 10
    WATCHDOG = 11


class GripperState(enum.IntEnum):
    UNKNOWN = 0
    OPENING = 1
    OPEN = 2
    CLOSING = 3
    CLOSED = 4
    HELD = 5
    JAMMED = 6


class GripperCommand(enum.IntEnum):
    NONE = 0
    OPEN = 1
    CLOSE = 2
    HOLD_ANGLE = 3


class GripperFault(enum.IntEnum):
    """Bit indexes of a gripper's FAULT_BITS (FAULT_CODE = index + 1)."""

    JAMMED = 0
    POT_OUT_OF_RANGE = 1
    STORAGE = 2
    CALIBRATION_INVALID = 3
    WATCHDOG = 4


@dataclass(frozen=True)
class Register:
    addr: int
    type: RegType
    access: Access
    min: int
    max: int
    reset: int
    name: str
    unit: str

    @property
    def size(self) -> int:
        return self.type.size

    @property
    def end(self) -> int:
        return self.addr + self.size


def _r(addr, type_, access, lo, hi, reset, name, unit) -> Register:
    return Register(addr, RegType[type_], Access[access], lo, hi, reset, name, unit)


COMMON_REGISTERS: tuple[Register, ...] = (
    _r(0x00, "U8", "R", 0, 0, 0, "MODULE_KIND", "enum ModuleKind"),
    _r(0x01, "U8", "R", 0, 0, 1, "PROTOCOL_VERSION", ""),
    _r(0x02, "U16", "R", 0, 0, 0, "FW_VERSION", "major<<8|minor"),
    _r(0x04, "U32", "R", 0, 0, 0, "UID", ""),
    _r(0x08, "U16", "RW", 0, 10000, 200, "WATCHDOG_TIMEOUT_MS", "ms, 0 = off"),
    _r(0x0A, "U16", "W", 0xC1EA, 0xC1EA, 0, "CLEAR_FAULTS", "magic 0xC1EA"),
    _r(0x0C, "U16", "R", 0, 0, 0, "BUS_ERRORS", "count"),
    _r(0x0E, "U8", "R", 0, 0, 0, "LAST_ERROR", "enum Status"),
    _r(0x0F, "U8", "R", 0, 0, 0, "BUS_ADDRESS", "7-bit address"),
    _r(0x10, "U8", "RW", 0, 0x03, 0x01, "STATUS", "flags, write 1 to clear"),
    _r(0x11, "U8", "R", 0, 0, 0, "FAULT_CODE", "fault bit + 1, 0 = none"),
    _r(0x12, "U16", "R", 0, 0, 0, "FAULT_BITS", "bit field"),
)

JOINT_REGISTERS: tuple[Register, ...] = COMMON_REGISTERS + (
    _r(0x14, "U8", "RW", 0, 3, 4, "MODE", "enum JointMode"),
    _r(0x15, "U8", "R", 0, 0, 0, "TEMPERATURE_FLAGS", "bits"),
    _r(0x16, "I32", "R", 0, 0, 0, "PRESENT_POSITION", "1e-4 rad"),
    _r(0x1A, "I16", "R", 0, 0, 0, "PRESENT_VELOCITY", "1e-3 rad/s"),
    _r(0x1C, "I16", "R", 0, 0, 0, "PRESENT_CURRENT", "mA"),
    _r(0x1E, "I16", "R", 0, 0, 0, "TRACKING_ERROR", "1e-4 rad"),
    _r(0x20, "U16", "R", 0, 0, 0, "SUPPLY_VOLTAGE", "mV"),
    _r(0x22, "I32", "RW", -125664, 125664, 0, "TARGET_POSITION", "1e-4 rad"),
    _r(0x26, "U16", "RW", 0, 60000, 0, "MOVE_DURATION_MS", "ms, 0 = fastest"),
    _r(0x28, "U16", "RW", 1, 20000, 600, "VELOCITY_LIMIT", "1e-3 rad/s"),
    _r(0x2A, "U16", "RW", 1, 60000, 3000, "ACCEL_LIMIT", "1e-3 rad/s^2"),
    _r(0x2C, "I32", "RW", -125664, 125664, -28000, "POSITION_MIN", "1e-4 rad"),
    _r(0x30, "I32", "RW", -125664, 125664, 28000, "POSITION_MAX", "1e-4 rad"),
    _r(0x34, "U16", "RW", 0, 5000, 1200, "CURRENT_LIMIT", "mA"),
    _r(0x36, "U16", "RW", 0, 12000, 7000, "VOLTAGE_LIMIT", "mV"),
    _r(0x38, "U16", "RW", 0, 65535, 20000, "KP", "1e-3 1/s"),
    _r(0x3A, "U16", "RW", 0, 65535, 40000, "KI", "1e-3 1/s^2"),
    _r(0x3C, "U16", "RW", 0, 65535, 0, "KD", "1e-3"),
    _r(0x3E, "U16", "RW", 1, 31416, 1500, "TRACKING_ERROR_BOUND", "1e-4 rad"),
    _r(0x40, "U16", "RW", 1, 31416, 800, "SLIP_BOUND", "1e-4 rad"),
    _r(0x42, "U16", "RW", 0, 62831, 0, "CAL_ZERO_ELECTRIC_ANGLE", "1e-4 rad electrical"),
    _r(0x44, "I8", "RW", -1, 1, 0, "CAL_DIRECTION", "-1/+1, 0 = unknown"),
    _r(0x45, "U8", "RW", 0, 1, 0, "CAL_VALID", "0/1"),
    _r(0x46, "U16", "RW", 0, 16383, 0, "CAL_OUTPUT_OFFSET", "AS5047 counts"),
    _r(0x48, "U16", "W", 0x5AFE, 0x5AFE, 0, "CALIBRATION_SAVE", "magic 0x5AFE"),
    _r(0x4A, "U32", "R", 0, 0, 0, "DRIVER_STATUS", "DRV8316 raw"),
    _r(0x4E, "I16", "R", 0, 0, 0, "MOTOR_OUTPUT_SLIP", "1e-4 rad"),
)

GRIPPER_REGISTERS: tuple[Register, ...] = COMMON_REGISTERS + (
    _r(0x14, "U8", "R", 0, 0, 0, "STATE", "enum GripperState"),
    _r(0x15, "U16", "R", 0, 0, 0, "POSITION", "ADC counts"),
    _r(0x17, "I16", "R", 0, 0, 0, "POSITION_PERMILLE", "0 closed..1000 open"),
    _r(0x19, "U16", "R", 0, 0, 0, "SERVO_US", "us"),
    _r(0x1B, "U8", "RW", 1, 3, 0, "COMMAND", "enum GripperCommand"),
    _r(0x1C, "U16", "W", 0, 65535, 0, "UNLOCK", "magic 0xA55A"),
    _r(0x1E, "U16", "RW", 500, 2500, 1500, "HOLD_ANGLE_US", "us"),
    _r(0x20, "U16", "RW", 500, 2500, 2000, "ENDPOINT_OPEN_US", "us"),
    _r(0x22, "U16", "RW", 500, 2500, 1000, "ENDPOINT_CLOSED_US", "us"),
    _r(0x24, "U16", "RW", 0, 4095, 3000, "POT_OPEN", "ADC counts"),
    _r(0x26, "U16", "RW", 0, 4095, 1000, "POT_CLOSED", "ADC counts"),
    _r(0x28, "U16", "RW", 1, 1000, 40, "POT_TOLERANCE", "ADC counts"),
    _r(0x2A, "U16", "RW", 0, 60000, 1000, "SLEW_US_PER_S", "us/s, 0 = no limit"),
    _r(0x2C, "U16", "RW", 50, 10000, 1500, "JAM_TIMEOUT_MS", "ms"),
    _r(0x2E, "U16", "W", 0x5AFE, 0x5AFE, 0, "CALIBRATION_SAVE", "magic 0x5AFE"),
)

JOINT_STATE_BLOCK = (0x10, 18)  # STATUS .. SUPPLY_VOLTAGE
JOINT_TARGET_BLOCK = (0x22, 6)  # TARGET_POSITION + MOVE_DURATION_MS
GRIPPER_STATE_BLOCK = (0x10, 11)  # STATUS .. SERVO_US
GRIPPER_COMMAND_BLOCK = (0x1B, 3)  # COMMAND + UNLOCK


class RegisterMap:
    """A kind's table with lookups by address and by name."""

    def __init__(self, name: str, registers: tuple[Register, ...]):
        self.name = name
        self.registers = registers
        self.by_addr = {r.addr: r for r in registers}
        self.by_name = {r.name: r for r in registers}
        self.space = registers[-1].end

    def __iter__(self):
        return iter(self.registers)

    def __len__(self) -> int:
        return len(self.registers)

    def __getitem__(self, name: str) -> Register:
        return self.by_name[name]

    def containing(self, addr: int) -> Register | None:
        """The register whose bytes include `addr`, or None."""
        for r in self.registers:
            if r.addr <= addr < r.end:
                return r
        return None

    def decode_block(self, addr: int, data: bytes) -> dict[str, int]:
        """Register values of a block read from `addr` (whole registers only)."""
        values = {}
        offset = 0
        while offset < len(data):
            r = self.by_addr.get(addr + offset)
            if r is None or offset + r.size > len(data):
                raise ValueError(f"{self.name}: block at 0x{addr:02X} does not end on a register")
            values[r.name] = r.type.decode(data[offset : offset + r.size])
            offset += r.size
        return values

    def encode_block(self, values: dict[str, int]) -> tuple[int, bytes]:
        """(first address, bytes) of adjacent registers given by name; raises on a gap."""
        regs = sorted((self[name] for name in values), key=lambda r: r.addr)
        for a, b in zip(regs, regs[1:], strict=False):
            if a.end != b.addr:
                raise ValueError(f"{self.name}: {a.name} and {b.name} are not adjacent")
        return regs[0].addr, b"".join(r.type.encode(values[r.name]) for r in regs)


COMMON_MAP = RegisterMap("common", COMMON_REGISTERS)
JOINT_MAP = RegisterMap("joint", JOINT_REGISTERS)
GRIPPER_MAP = RegisterMap("gripper", GRIPPER_REGISTERS)


def map_for_kind(kind: ModuleKind) -> RegisterMap:
    if kind == ModuleKind.JOINT:
        return JOINT_MAP
    if kind in (ModuleKind.FOOT, ModuleKind.CARRIER):
        return GRIPPER_MAP
    return COMMON_MAP


def kind_for_address(address: int) -> ModuleKind:
    if JOINT_ADDRESS_BASE <= address < JOINT_ADDRESS_BASE + JOINT_COUNT:
        return ModuleKind.JOINT
    if FOOT_ADDRESS_BASE <= address < FOOT_ADDRESS_BASE + FOOT_COUNT:
        return ModuleKind.FOOT
    if CARRIER_ADDRESS_BASE <= address < CARRIER_ADDRESS_BASE + CARRIER_COUNT:
        return ModuleKind.CARRIER
    return ModuleKind.UNKNOWN


def check_gripper_unlock(kind: ModuleKind, reg: int, data: bytes):
    """The foot unlock rule (same as check_gripper_unlock in registers.h).

    A FOOT refuses (REJECTED) a write that sets COMMAND to OPEN or HOLD_ANGLE unless the same
    write sets UNLOCK to 0xA55A. Returns the Status to answer (OK when the rule does not apply).
    """
    from milabot.bus.status import Status

    if kind != ModuleKind.FOOT:
        return Status.OK
    command_addr = GRIPPER_MAP["COMMAND"].addr
    unlock_addr = GRIPPER_MAP["UNLOCK"].addr
    end = reg + len(data)
    if not reg <= command_addr < end:
        return Status.OK
    if data[command_addr - reg] not in (GripperCommand.OPEN, GripperCommand.HOLD_ANGLE):
        return Status.OK
    if reg <= unlock_addr and unlock_addr + 2 <= end:
        offset = unlock_addr - reg
        if int.from_bytes(data[offset : offset + 2], "little") == UNLOCK_MAGIC:
            return Status.OK
    return Status.REJECTED
