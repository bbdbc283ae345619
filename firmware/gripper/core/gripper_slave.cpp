#include "gripper_slave.h"

#include <string.h>

#include "milabot/bus/bytes.h"

namespace milabot {
namespace gripper {
namespace {

using bus::Status;
namespace reg = bus::reg;

static_assert(static_cast<uint8_t>(State::kJammed) ==
                  static_cast<uint8_t>(bus::GripperState::kJammed) &&
              static_cast<uint8_t>(State::kHeld) == static_cast<uint8_t>(bus::GripperState::kHeld),
              "core states are the bus STATE values");
static_assert(kFaultJammed == bus::fault_mask(static_cast<uint8_t>(bus::GripperFault::kJammed)) &&
                  kFaultPotRange ==
                      bus::fault_mask(static_cast<uint8_t>(bus::GripperFault::kPotOutOfRange)) &&
                  kFaultStorage == bus::fault_mask(static_cast<uint8_t>(bus::GripperFault::kStorage)) &&
                  kFaultCalibration ==
                      bus::fault_mask(static_cast<uint8_t>(bus::GripperFault::kCalibrationInvalid)),
              "core fault bits are the bus FAULT_BITS");

const uint8_t kCalFirst = reg::kGripperEndpointOpenUs;  // 0x20..0x2D, u16 each, record order
const uint8_t kCalEnd = reg::kGripperCalibrationSave;
static_assert(kCalEnd - kCalFirst == 2 * kCalibrationFields, "calibration registers");

// True when the write [reg, end) covers the register of `size` bytes at `addr`.
bool covers(uint8_t reg, uint8_t end, uint8_t addr, uint8_t size) {
  return addr >= reg && addr + size <= end;
}

bool touches_calibration(uint8_t reg, uint8_t end) { return reg < kCalEnd && end > kCalFirst; }

Status status_of(Result r) {
  return r == Result::kOk ? Status::kOk
         : r == Result::kBadValue ? Status::kOutOfRange
                                  : Status::kRejected;
}

}  // namespace

GripperSlave::GripperSlave(uint8_t address, Gripper& core)
    : core_(core),
      regs_(address,
            core.kind() == Kind::kCarrier ? bus::ModuleKind::kCarrier : bus::ModuleKind::kFoot,
            bus::kGripperRegisters, bus::table_size(bus::kGripperRegisters), bytes_,
            sizeof bytes_, this) {}

void GripperSlave::begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms) {
  regs_.begin(uid, fw_version, now_ms);
  publish_calibration();
  publish_state();
}

void GripperSlave::poll(uint32_t now_ms) {
  regs_.service(now_ms);
  regs_.watchdog_expired(now_ms);  // a flag for the master; the gripper keeps its state
  publish_state();
}

Calibration GripperSlave::calibration_in(uint8_t reg, const uint8_t* data, uint8_t len) const {
  // The calibration registers as they would be after the write: present bytes, new ones on top.
  uint8_t raw[2 * kCalibrationFields];
  memcpy(raw, bytes_ + kCalFirst, sizeof raw);
  for (uint8_t i = 0; i < len; ++i) {
    const uint8_t addr = static_cast<uint8_t>(reg + i);
    if (addr >= kCalFirst && addr < kCalEnd) raw[addr - kCalFirst] = data[i];
  }
  uint16_t fields[kCalibrationFields];
  for (uint8_t i = 0; i < kCalibrationFields; ++i) fields[i] = bus::load_u16(raw + 2 * i);
  return calibration_from_fields(fields);
}

bool GripperSlave::unlocked_by(uint8_t reg, const uint8_t* data, uint8_t end) const {
  return covers(reg, end, reg::kGripperUnlock, 2) &&
         bus::load_u16(data + (reg::kGripperUnlock - reg)) == bus::kUnlockMagic;
}

Status GripperSlave::validate_write(uint8_t reg, const uint8_t* data, uint8_t len) {
  Status st = bus::check_gripper_unlock(regs_.kind(), reg, data, len);
  const uint8_t end = static_cast<uint8_t>(reg + len);
  const bool unlocked = unlocked_by(reg, data, end);
  if (st == Status::kOk && touches_calibration(reg, end)) {
    st = status_of(core_.check_calibration(calibration_in(reg, data, len), unlocked));
  }
  if (st == Status::kOk && covers(reg, end, reg::kGripperCommand, 1)) {
    const bool away = data[reg::kGripperCommand - reg] !=
                      static_cast<uint8_t>(bus::GripperCommand::kClose);
    st = status_of(core_.check_motion(away, unlocked));
  }
  return st;
}

void GripperSlave::on_write(uint8_t reg, uint8_t len) {
  // The bytes are applied; W registers (UNLOCK, CLEAR_FAULTS, CALIBRATION_SAVE) still hold the
  // written values here (the engine zeroes them afterwards).
  const uint8_t end = static_cast<uint8_t>(reg + len);
  const bool unlocked = unlocked_by(0, bytes_, bus::kGripperRegisterBytes);
  if (covers(reg, end, reg::kClearFaults, 2)) core_.clear_faults();
  if (touches_calibration(reg, end)) {
    const bool pot = reg < reg::kGripperPotTolerance && end > reg::kGripperPotOpen;
    core_.set_calibration(calibration_in(0, nullptr, 0), unlocked, pot);
  }
  if (covers(reg, end, reg::kGripperCommand, 1)) {
    const uint8_t command = bytes_[reg::kGripperCommand];
    if (command == static_cast<uint8_t>(bus::GripperCommand::kOpen)) {
      core_.open(unlocked);
    } else if (command == static_cast<uint8_t>(bus::GripperCommand::kClose)) {
      core_.close();
    } else {
      core_.hold_us(bus::load_u16(bytes_ + reg::kGripperHoldAngleUs), unlocked);
    }
  }
  if (covers(reg, end, reg::kGripperCalibrationSave, 2)) core_.save_calibration();
  publish_calibration();
  publish_state();
}

void GripperSlave::publish_calibration() {
  uint16_t fields[kCalibrationFields];
  calibration_to_fields(core_.calibration(), fields);
  for (uint8_t i = 0; i < kCalibrationFields; ++i) {
    bus::store_u16(bytes_ + kCalFirst + 2 * i, fields[i]);
  }
}

void GripperSlave::publish_state() {
  // Present values straight into the register bytes this module owns (read-only registers).
  bytes_[reg::kGripperState] = static_cast<uint8_t>(core_.state());
  bus::store_u16(bytes_ + reg::kGripperPosition, core_.pot_filtered());
  bus::store_u16(bytes_ + reg::kGripperPositionPermille, static_cast<uint16_t>(core_.position_pm()));
  bus::store_u16(bytes_ + reg::kGripperServoUs, core_.servo_us());
  uint8_t set = 0;
  if (core_.calibrated()) set |= bus::status_flag::kCalibrated;
  if (core_.moving()) set |= bus::status_flag::kMoving;
  if (core_.settled()) set |= bus::status_flag::kSettled;
  if (core_.config_dirty()) set |= bus::status_flag::kConfigDirty;
  const uint8_t mine = bus::status_flag::kCalibrated | bus::status_flag::kMoving |
                       bus::status_flag::kSettled | bus::status_flag::kConfigDirty;
  regs_.update_status_flags(set, static_cast<uint8_t>(mine & ~set));
  // FAULT_CODE: the first fault latched since the bits were last all clear.
  const uint8_t faults = core_.faults();
  uint8_t code = bytes_[reg::kFaultCode];
  if (faults == 0) {
    code = 0;
  } else if (code == 0) {
    while (!(faults & (1u << code))) ++code;
    code = bus::fault_code(code);
  }
  regs_.publish_faults(faults, code);
}

}  // namespace gripper
}  // namespace milabot
