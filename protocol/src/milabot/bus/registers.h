// Register maps of the MILAbot I2C bus: ONE place for the C++ side (host mirror:
// host/milabot/bus/registers.py; both are checked against protocol/vectors/bus_vectors.json;
// human table: docs/bus.md). moteus style: 8-bit byte addresses, each register a name, a type
// (little-endian), an access, fixed units, a write range [min, max] and a reset value.
//
// Every register is a scaled integer (no f32): range checks and vectors are exact and the ATtiny
// needs no float code. Units: positions and angles 1e-4 rad (i32 0.0001 rad); velocities 1e-3
// rad/s; accelerations 1e-3 rad/s^2; gains 1e-3 of their SI unit; currents mA; voltages mV;
// times ms; servo pulses us. All joint values are on the OUTPUT shaft unless said otherwise.
//
// Layout: common block 0x00-0x13 (identity and config 0x00-0x0F, then the status header STATUS,
// FAULT_CODE, FAULT_BITS at 0x10-0x13), then the kind's block from 0x14 whose first registers are
// its present state, so ONE read from 0x10 returns status + faults + mode + state:
//   joint   READ 0x10 len 18: STATUS..SUPPLY_VOLTAGE (mode, position, velocity, current, ...)
//   gripper READ 0x10 len 11: STATUS..SERVO_US (state, pot counts, per mille, servo pulse)
// Writes that belong together are adjacent: joint TARGET_POSITION + MOVE_DURATION_MS (6 bytes);
// gripper COMMAND + UNLOCK (+ HOLD_ANGLE_US) so the foot unlock rides in the same frame.
//
// A read or write must start at a register's first byte and end at a register's last byte; it may
// span any run of adjacent registers (the maps have no gaps). W registers read as 0.
#ifndef MILABOT_BUS_REGISTERS_H
#define MILABOT_BUS_REGISTERS_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/status.h"

#include "milabot/bus/config.h"

// One table entry. Names and units exist where MILABOT_BUS_NAMES is 1 (not on the ATtiny).
#if MILABOT_BUS_NAMES
#define MILABOT_BUS_REG(addr, type, access, min, max, reset, name, unit) \
  {addr, RegType::type, Access::access, min, max, reset, name, unit}
#else
#define MILABOT_BUS_REG(addr, type, access, min, max, reset, name, unit) \
  {addr, RegType::type, Access::access, min, max, reset}
#endif

namespace milabot {
namespace bus {

// ---- Bus addresses (7-bit) -------------------------------------------------------------------
constexpr uint8_t kJointAddressBase = 0x10;    // joints 0..4 = 0x10..0x14 (J0 = yaw at foot A)
constexpr uint8_t kJointCount = 5;
constexpr uint8_t kFootAddressBase = 0x20;     // foot A = 0x20, foot B = 0x21
constexpr uint8_t kFootCount = 2;
constexpr uint8_t kCarrierAddressBase = 0x28;  // carriers 0..2 = 0x28..0x2A
constexpr uint8_t kCarrierCount = 3;
constexpr uint8_t kModuleCount = kJointCount + kFootCount + kCarrierCount;  // 10

// ---- Types -----------------------------------------------------------------------------------
enum class RegType : uint8_t { kU8 = 0, kI8 = 1, kU16 = 2, kI16 = 3, kU32 = 4, kI32 = 5 };
enum class Access : uint8_t { kR = 0, kRW = 1, kW = 2 };

constexpr uint8_t type_size(RegType t) {
  return (t == RegType::kU8 || t == RegType::kI8)     ? 1
         : (t == RegType::kU16 || t == RegType::kI16) ? 2
                                                      : 4;
}
constexpr bool is_signed(RegType t) {
  return t == RegType::kI8 || t == RegType::kI16 || t == RegType::kI32;
}

struct RegisterInfo {
  uint8_t addr;
  RegType type;
  Access access;
  int32_t min;    // writes outside [min, max] are OUT_OF_RANGE (not checked for R registers)
  int32_t max;
  int32_t reset;  // value after begin(); the module overwrites identity, state, calibration
#if MILABOT_BUS_NAMES
  const char* name;
  const char* unit;
#endif
};

enum class ModuleKind : uint8_t { kUnknown = 0, kJoint = 1, kFoot = 2, kCarrier = 3 };

// Kind expected at a bus address (kUnknown for an address no MILAbot module uses).
constexpr ModuleKind kind_for_address(uint8_t address) {
  return address >= kJointAddressBase && address < kJointAddressBase + kJointCount
             ? ModuleKind::kJoint
         : address >= kFootAddressBase && address < kFootAddressBase + kFootCount
             ? ModuleKind::kFoot
         : address >= kCarrierAddressBase && address < kCarrierAddressBase + kCarrierCount
             ? ModuleKind::kCarrier
             : ModuleKind::kUnknown;
}

// ---- Magic values ----------------------------------------------------------------------------
constexpr uint16_t kClearFaultsMagic = 0xC1EA;      // CLEAR_FAULTS
constexpr uint16_t kUnlockMagic = 0xA55A;           // gripper UNLOCK (a foot opens only with it)
constexpr uint16_t kCalibrationSaveMagic = 0x5AFE;  // CALIBRATION_SAVE

// ---- Common block ----------------------------------------------------------------------------
namespace reg {
constexpr uint8_t kModuleKind = 0x00;        // u8  R   ModuleKind
constexpr uint8_t kProtocolVersion = 0x01;   // u8  R   kProtocolVersion (1)
constexpr uint8_t kFwVersion = 0x02;         // u16 R   major << 8 | minor
constexpr uint8_t kUid = 0x04;               // u32 R   unique id (chip serial hash)
constexpr uint8_t kWatchdogTimeoutMs = 0x08; // u16 RW  ms of bus silence before WATCHDOG_EXPIRED
constexpr uint8_t kClearFaults = 0x0A;       // u16 W   write kClearFaultsMagic to clear faults
constexpr uint8_t kBusErrors = 0x0C;         // u16 R   error responses sent (saturates)
constexpr uint8_t kLastError = 0x0E;         // u8  R   Status of the last error response
constexpr uint8_t kBusAddress = 0x0F;        // u8  R   the module's own 7-bit address
constexpr uint8_t kStatus = 0x10;            // u8  RW  status_flag bits; write 1s to clear
constexpr uint8_t kFaultCode = 0x11;         // u8  R   first latched fault: bit index + 1, 0 none
constexpr uint8_t kFaultBits = 0x12;         // u16 R   latched fault bits (per-kind enum)
}  // namespace reg

namespace status_flag {
constexpr uint8_t kReset = 1u << 0;            // set at boot; master clears it (W1C)
constexpr uint8_t kWatchdogExpired = 1u << 1;  // bus silent > WATCHDOG_TIMEOUT_MS (W1C)
constexpr uint8_t kFault = 1u << 2;            // FAULT_BITS != 0
constexpr uint8_t kCalibrated = 1u << 3;       // calibration valid
constexpr uint8_t kMoving = 1u << 4;           // joint moving / gripper opening or closing
constexpr uint8_t kSettled = 1u << 5;          // joint at target / gripper at its commanded end
constexpr uint8_t kConfigDirty = 1u << 6;      // calibration or config changed, not yet saved
constexpr uint8_t kWriteToClear = kReset | kWatchdogExpired;  // the bits a STATUS write clears
}  // namespace status_flag

// Fault code from a fault bit index (FAULT_CODE = bit + 1; 0 = no fault).
constexpr uint8_t fault_code(uint8_t bit) { return static_cast<uint8_t>(bit + 1u); }
constexpr uint16_t fault_mask(uint8_t bit) { return static_cast<uint16_t>(1u << bit); }

// clang-format off
#define MILABOT_BUS_COMMON_REGISTERS                                                            \
  MILABOT_BUS_REG(0x00, kU8,  kR,  0, 0, 0, "MODULE_KIND", "enum ModuleKind"), \
  MILABOT_BUS_REG(0x01, kU8,  kR,  0, 0, 1, "PROTOCOL_VERSION", ""),           \
  MILABOT_BUS_REG(0x02, kU16, kR,  0, 0, 0, "FW_VERSION", "major<<8|minor"),  \
  MILABOT_BUS_REG(0x04, kU32, kR,  0, 0, 0, "UID", ""),                       \
  MILABOT_BUS_REG(0x08, kU16, kRW, 0, 10000, 200, "WATCHDOG_TIMEOUT_MS", "ms, 0 = off"), \
  MILABOT_BUS_REG(0x0A, kU16, kW,  0xC1EA, 0xC1EA, 0, "CLEAR_FAULTS", "magic 0xC1EA"), \
  MILABOT_BUS_REG(0x0C, kU16, kR,  0, 0, 0, "BUS_ERRORS", "count"),            \
  MILABOT_BUS_REG(0x0E, kU8,  kR,  0, 0, 0, "LAST_ERROR", "enum Status"),      \
  MILABOT_BUS_REG(0x0F, kU8,  kR,  0, 0, 0, "BUS_ADDRESS", "7-bit address"),   \
  MILABOT_BUS_REG(0x10, kU8,  kRW, 0, 0x03, 0x01, "STATUS", "flags, write 1 to clear"), \
  MILABOT_BUS_REG(0x11, kU8,  kR,  0, 0, 0, "FAULT_CODE", "fault bit + 1, 0 = none"), \
  MILABOT_BUS_REG(0x12, kU16, kR,  0, 0, 0, "FAULT_BITS", "bit field")
// clang-format on

constexpr RegisterInfo kCommonRegisters[] = {MILABOT_BUS_COMMON_REGISTERS};

// ---- Joint (MODULE_KIND = kJoint) ------------------------------------------------------------
// MODE state machine (the joint core's header lists the transitions): IDLE (motor off), CLOSED_LOOP
// (tracking TARGET_POSITION), HOLD (holding where it is; also what watchdog expiry does),
// CALIBRATE (runs the calibration, then IDLE). BOOT and FAULT are read-only states the module
// reports; writing them is OUT_OF_RANGE.
enum class JointMode : uint8_t {
  kIdle = 0,
  kClosedLoop = 1,
  kHold = 2,
  kCalibrate = 3,
  kBoot = 4,   // read-only
  kFault = 5,  // read-only: a fault is latched, motor held or off
};

// Bit indexes in FAULT_BITS of a joint (FAULT_CODE = index + 1).
enum class JointFault : uint8_t {
  kDriverFault = 0,        // DRV8316 reported a fault (DRIVER_STATUS has the raw bits)
  kOverTemperature = 1,
  kEncoderMotor = 2,       // motor-shaft AS5047 unreadable / error flag
  kEncoderOutput = 3,      // output-shaft AS5047 unreadable / error flag
  kEncoderMagnitude = 4,   // a magnet's CORDIC magnitude outside its window
  kTrackingError = 5,      // |TRACKING_ERROR| > TRACKING_ERROR_BOUND too long
  kSlip = 6,               // motor/ratio vs output disagree by more than SLIP_BOUND
  kSoftLimit = 7,          // measured position beyond POSITION_MIN/MAX
  kOverCurrent = 8,
  kUnderVoltage = 9,
  kCalibrationInvalid = 10,
  kWatchdog = 11,          // bus silence in CLOSED_LOOP (the joint holds)
};
constexpr uint8_t kJointFaultCount = 12;

namespace temperature_flag {
constexpr uint8_t kWarning = 1u << 0;   // DRV8316 over-temperature warning
constexpr uint8_t kShutdown = 1u << 1;  // DRV8316 over-temperature shutdown
}  // namespace temperature_flag

constexpr int32_t kJointPositionRange = 125664;  // +-4 pi rad in 1e-4 rad

namespace reg {
// State block (contiguous after the common status header).
constexpr uint8_t kJointMode = 0x14;             // u8  RW  JointMode (write 0..3)
constexpr uint8_t kJointTemperatureFlags = 0x15; // u8  R   temperature_flag bits
constexpr uint8_t kJointPresentPosition = 0x16;  // i32 R   1e-4 rad
constexpr uint8_t kJointPresentVelocity = 0x1A;  // i16 R   1e-3 rad/s
constexpr uint8_t kJointPresentCurrent = 0x1C;   // i16 R   mA (q axis)
constexpr uint8_t kJointTrackingError = 0x1E;    // i16 R   1e-4 rad (reference - measured), saturated
constexpr uint8_t kJointSupplyVoltage = 0x20;    // u16 R   mV
// Targets (one WRITE of 6 bytes).
constexpr uint8_t kJointTargetPosition = 0x22;   // i32 RW  1e-4 rad
constexpr uint8_t kJointMoveDurationMs = 0x26;   // u16 RW  ms; 0 = as fast as the limits allow
// Limits and gains.
constexpr uint8_t kJointVelocityLimit = 0x28;    // u16 RW  1e-3 rad/s
constexpr uint8_t kJointAccelLimit = 0x2A;       // u16 RW  1e-3 rad/s^2
constexpr uint8_t kJointPositionMin = 0x2C;      // i32 RW  1e-4 rad (soft limit)
constexpr uint8_t kJointPositionMax = 0x30;      // i32 RW  1e-4 rad (soft limit)
constexpr uint8_t kJointCurrentLimit = 0x34;     // u16 RW  mA
constexpr uint8_t kJointVoltageLimit = 0x36;     // u16 RW  mV (phase voltage)
constexpr uint8_t kJointKp = 0x38;               // u16 RW  1e-3 (rad/s)/rad
constexpr uint8_t kJointKi = 0x3A;               // u16 RW  1e-3 (rad/s)/(rad s)
constexpr uint8_t kJointKd = 0x3C;               // u16 RW  1e-3 (rad/s)/(rad/s)
constexpr uint8_t kJointTrackingErrorBound = 0x3E;  // u16 RW 1e-4 rad
constexpr uint8_t kJointSlipBound = 0x40;        // u16 RW  1e-4 rad
// Calibration.
constexpr uint8_t kJointCalZeroElectricAngle = 0x42;  // u16 RW 1e-4 rad (electrical)
constexpr uint8_t kJointCalDirection = 0x44;     // i8  RW  -1 / +1 (0 = unknown)
constexpr uint8_t kJointCalValid = 0x45;         // u8  RW  0 / 1
constexpr uint8_t kJointCalOutputOffset = 0x46;  // u16 RW  output AS5047 raw count at zero
constexpr uint8_t kJointCalibrationSave = 0x48;  // u16 W   kCalibrationSaveMagic
// Diagnostics.
constexpr uint8_t kJointDriverStatus = 0x4A;     // u32 R   DRV8316 IC_STAT | STAT1<<8 | STAT2<<16
constexpr uint8_t kJointMotorOutputSlip = 0x4E;  // i16 R   1e-4 rad (output), measured
}  // namespace reg

constexpr uint8_t kJointStateBlockLen = 18;   // READ 0x10..0x21
constexpr uint8_t kJointTargetBlockLen = 6;   // WRITE 0x22..0x27

// clang-format off
constexpr RegisterInfo kJointRegisters[] = {
  MILABOT_BUS_COMMON_REGISTERS,
  MILABOT_BUS_REG(0x14, kU8,  kRW, 0, 3, 4, "MODE", "enum JointMode"),
  MILABOT_BUS_REG(0x15, kU8,  kR,  0, 0, 0, "TEMPERATURE_FLAGS", "bits"),
  MILABOT_BUS_REG(0x16, kI32, kR,  0, 0, 0, "PRESENT_POSITION", "1e-4 rad"),
  MILABOT_BUS_REG(0x1A, kI16, kR,  0, 0, 0, "PRESENT_VELOCITY", "1e-3 rad/s"),
  MILABOT_BUS_REG(0x1C, kI16, kR,  0, 0, 0, "PRESENT_CURRENT", "mA"),
  MILABOT_BUS_REG(0x1E, kI16, kR,  0, 0, 0, "TRACKING_ERROR", "1e-4 rad"),
  MILABOT_BUS_REG(0x20, kU16, kR,  0, 0, 0, "SUPPLY_VOLTAGE", "mV"),
  MILABOT_BUS_REG(0x22, kI32, kRW, -125664, 125664, 0, "TARGET_POSITION", "1e-4 rad"),
  MILABOT_BUS_REG(0x26, kU16, kRW, 0, 60000, 0, "MOVE_DURATION_MS", "ms, 0 = fastest"),
  MILABOT_BUS_REG(0x28, kU16, kRW, 1, 20000, 600, "VELOCITY_LIMIT", "1e-3 rad/s"),
  MILABOT_BUS_REG(0x2A, kU16, kRW, 1, 60000, 3000, "ACCEL_LIMIT", "1e-3 rad/s^2"),
  MILABOT_BUS_REG(0x2C, kI32, kRW, -125664, 125664, -28000, "POSITION_MIN", "1e-4 rad"),
  MILABOT_BUS_REG(0x30, kI32, kRW, -125664, 125664, 28000, "POSITION_MAX", "1e-4 rad"),
  MILABOT_BUS_REG(0x34, kU16, kRW, 0, 5000, 1200, "CURRENT_LIMIT", "mA"),
  MILABOT_BUS_REG(0x36, kU16, kRW, 0, 12000, 7000, "VOLTAGE_LIMIT", "mV"),
  MILABOT_BUS_REG(0x38, kU16, kRW, 0, 65535, 20000, "KP", "1e-3 1/s"),
  MILABOT_BUS_REG(0x3A, kU16, kRW, 0, 65535, 40000, "KI", "1e-3 1/s^2"),
  MILABOT_BUS_REG(0x3C, kU16, kRW, 0, 65535, 0, "KD", "1e-3"),
  MILABOT_BUS_REG(0x3E, kU16, kRW, 1, 31416, 1500, "TRACKING_ERROR_BOUND", "1e-4 rad"),
  MILABOT_BUS_REG(0x40, kU16, kRW, 1, 31416, 800, "SLIP_BOUND", "1e-4 rad"),
  MILABOT_BUS_REG(0x42, kU16, kRW, 0, 62831, 0, "CAL_ZERO_ELECTRIC_ANGLE", "1e-4 rad electrical"),
  MILABOT_BUS_REG(0x44, kI8,  kRW, -1, 1, 0, "CAL_DIRECTION", "-1/+1, 0 = unknown"),
  MILABOT_BUS_REG(0x45, kU8,  kRW, 0, 1, 0, "CAL_VALID", "0/1"),
  MILABOT_BUS_REG(0x46, kU16, kRW, 0, 16383, 0, "CAL_OUTPUT_OFFSET", "AS5047 counts"),
  MILABOT_BUS_REG(0x48, kU16, kW,  0x5AFE, 0x5AFE, 0, "CALIBRATION_SAVE", "magic 0x5AFE"),
  MILABOT_BUS_REG(0x4A, kU32, kR,  0, 0, 0, "DRIVER_STATUS", "DRV8316 raw"),
  MILABOT_BUS_REG(0x4E, kI16, kR,  0, 0, 0, "MOTOR_OUTPUT_SLIP", "1e-4 rad"),
};
// clang-format on

// ---- Gripper: foot and carrier (MODULE_KIND = kFoot or kCarrier) -----------------------------
// STATE is measured (the gripper core's header lists the transitions).
enum class GripperState : uint8_t {
  kUnknown = 0,   // potentiometer implausible
  kOpening = 1,
  kOpen = 2,
  kClosing = 3,
  kClosed = 4,
  kHeld = 5,      // holding HOLD_ANGLE_US (or where it was found at boot)
  kJammed = 6,
};

enum class GripperCommand : uint8_t {
  kNone = 0,       // read-only: nothing commanded since boot
  kOpen = 1,       // a FOOT needs UNLOCK = kUnlockMagic in the same frame
  kClose = 2,
  kHoldAngle = 3,  // go to HOLD_ANGLE_US; a FOOT needs the unlock too (it moves off closed)
};

// Bit indexes in FAULT_BITS of a gripper.
enum class GripperFault : uint8_t {
  kJammed = 0,              // setpoint reached, measurement did not follow within JAM_TIMEOUT_MS
  kPotOutOfRange = 1,       // potentiometer reading implausible
  kStorage = 2,             // a calibration save did not verify
  kCalibrationInvalid = 3,  // endpoints / pot calibration missing or inconsistent
  kWatchdog = 4,            // reserved: silence does not move a gripper (it keeps its grip)
};
constexpr uint8_t kGripperFaultCount = 5;

namespace reg {
// State block.
constexpr uint8_t kGripperState = 0x14;          // u8  R   GripperState
constexpr uint8_t kGripperPosition = 0x15;       // u16 R   pot ADC counts (12-bit)
constexpr uint8_t kGripperPositionPermille = 0x17;  // i16 R 0 = closed .. 1000 = open endpoint
constexpr uint8_t kGripperServoUs = 0x19;        // u16 R   present servo pulse, us
// Command (one WRITE: COMMAND + UNLOCK [+ HOLD_ANGLE_US]).
constexpr uint8_t kGripperCommand = 0x1B;        // u8  RW  GripperCommand (write 1..3)
constexpr uint8_t kGripperUnlock = 0x1C;         // u16 W   kUnlockMagic to let a foot open
constexpr uint8_t kGripperHoldAngleUs = 0x1E;    // u16 RW  us
// Calibration and tuning.
constexpr uint8_t kGripperEndpointOpenUs = 0x20;   // u16 RW us
constexpr uint8_t kGripperEndpointClosedUs = 0x22; // u16 RW us
constexpr uint8_t kGripperPotOpen = 0x24;        // u16 RW  counts at the open endpoint
constexpr uint8_t kGripperPotClosed = 0x26;      // u16 RW  counts at the closed endpoint
constexpr uint8_t kGripperPotTolerance = 0x28;   // u16 RW  counts: band that counts as arrived
constexpr uint8_t kGripperSlewUsPerS = 0x2A;     // u16 RW  us/s; 0 = no slew limit
constexpr uint8_t kGripperJamTimeoutMs = 0x2C;   // u16 RW  ms
constexpr uint8_t kGripperCalibrationSave = 0x2E;  // u16 W kCalibrationSaveMagic
}  // namespace reg

constexpr uint8_t kGripperStateBlockLen = 11;  // READ 0x10..0x1A
constexpr uint8_t kGripperCommandBlockLen = 3;  // WRITE 0x1B..0x1D (COMMAND + UNLOCK)

// clang-format off
constexpr RegisterInfo kGripperRegisters[] = {
  MILABOT_BUS_COMMON_REGISTERS,
  MILABOT_BUS_REG(0x14, kU8,  kR,  0, 0, 0, "STATE", "enum GripperState"),
  MILABOT_BUS_REG(0x15, kU16, kR,  0, 0, 0, "POSITION", "ADC counts"),
  MILABOT_BUS_REG(0x17, kI16, kR,  0, 0, 0, "POSITION_PERMILLE", "0 closed..1000 open"),
  MILABOT_BUS_REG(0x19, kU16, kR,  0, 0, 0, "SERVO_US", "us"),
  MILABOT_BUS_REG(0x1B, kU8,  kRW, 1, 3, 0, "COMMAND", "enum GripperCommand"),
  MILABOT_BUS_REG(0x1C, kU16, kW,  0, 65535, 0, "UNLOCK", "magic 0xA55A"),
  MILABOT_BUS_REG(0x1E, kU16, kRW, 500, 2500, 1500, "HOLD_ANGLE_US", "us"),
  MILABOT_BUS_REG(0x20, kU16, kRW, 500, 2500, 2000, "ENDPOINT_OPEN_US", "us"),
  MILABOT_BUS_REG(0x22, kU16, kRW, 500, 2500, 1000, "ENDPOINT_CLOSED_US", "us"),
  MILABOT_BUS_REG(0x24, kU16, kRW, 0, 4095, 3000, "POT_OPEN", "ADC counts"),
  MILABOT_BUS_REG(0x26, kU16, kRW, 0, 4095, 1000, "POT_CLOSED", "ADC counts"),
  MILABOT_BUS_REG(0x28, kU16, kRW, 1, 1000, 40, "POT_TOLERANCE", "ADC counts"),
  MILABOT_BUS_REG(0x2A, kU16, kRW, 0, 60000, 1000, "SLEW_US_PER_S", "us/s, 0 = no limit"),
  MILABOT_BUS_REG(0x2C, kU16, kRW, 50, 10000, 1500, "JAM_TIMEOUT_MS", "ms"),
  MILABOT_BUS_REG(0x2E, kU16, kW,  0x5AFE, 0x5AFE, 0, "CALIBRATION_SAVE", "magic 0x5AFE"),
};
// clang-format on

// ---- Table helpers -----------------------------------------------------------------------------
template <size_t N>
constexpr size_t table_size(const RegisterInfo (&)[N]) { return N; }

// Bytes of register space a table covers (last register's end).
constexpr uint8_t register_space(const RegisterInfo* table, size_t count) {
  return static_cast<uint8_t>(table[count - 1].addr + type_size(table[count - 1].type));
}

constexpr uint8_t kCommonRegisterBytes = 0x14;
constexpr uint8_t kJointRegisterBytes = 0x50;
constexpr uint8_t kGripperRegisterBytes = 0x30;

// The table of a kind (joint or gripper; common for kUnknown), with its length. Inline so that a
// module that never calls it does not carry the other kinds' tables.
inline const RegisterInfo* registers_for_kind(ModuleKind kind, size_t* count) {
  if (kind == ModuleKind::kJoint) {
    *count = table_size(kJointRegisters);
    return kJointRegisters;
  }
  if (kind == ModuleKind::kFoot || kind == ModuleKind::kCarrier) {
    *count = table_size(kGripperRegisters);
    return kGripperRegisters;
  }
  *count = table_size(kCommonRegisters);
  return kCommonRegisters;
}

// The foot unlock rule, shared by the gripper core's write hook and the tests: a FOOT refuses
// (REJECTED) a write that sets COMMAND to OPEN or HOLD_ANGLE unless the same write sets UNLOCK to
// kUnlockMagic. `data` are the bytes to be written at [reg, reg + len). Carriers always pass.
Status check_gripper_unlock(ModuleKind kind, uint8_t reg, const uint8_t* data, uint8_t len);

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_REGISTERS_H
