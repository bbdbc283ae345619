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

// True when the write [reg, reg + len) covers the register of `size` bytes at `addr`.
bool covers(uint8_t reg, uint8_t len, uint8_t addr, uint8_t size) {
  return addr >= reg && addr + size <= reg + len;
}

bool overlaps(uint8_t reg, uint8_t len, uint8_t first, uint8_t end) {
  return reg < end && reg + len > first;
}

Status status_of(Result r) {
  return r == Result::kOk ? Status::kOk
         : r == Result::kBadValue ? Status::kOutOfRange
                                  : Status::kRejected;
}

}  // namespace

Kind kind_for_bus_address(uint8_t address) {
  return bus::kind_for_address(address) == bus::ModuleKind::kCarrier ? Kind::kCarrier
                                                                      : Kind::kFoot;
}

GripperSlave::GripperSlave(uint8_t address, Gripper& core)
    : core_(core),
      regs_(address,
            core.kind() == Kind::kCarrier ? bus::ModuleKind::kCarrier : bus::ModuleKind::kFoot,
            bus::kGripperRegisters, bus::table_size(bus::kGripperRegisters), bytes_,
            sizeof bytes_, this) {}

void GripperSlave::begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms) {
  regs_.begin(uid, fw_version, now_ms);
  first_fault_code_ = 0;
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
  memcpy(raw, regs_.bytes() + kCalFirst, sizeof raw);
  for (uint8_t i = 0; i < len; ++i) {
    const uint8_t addr = static_cast<uint8_t>(reg + i);
    if (addr >= kCalFirst && addr < kCalEnd) raw[addr - kCalFirst] = data[i];
  }
  uint16_t fields[kCalibrationFields];
  for (uint8_t i = 0; i < kCalibrationFields; ++i) fields[i] = bus::load_u16(raw + 2 * i);
  return calibration_from_fields(fields);
}

Status GripperSlave::validate_write(uint8_t reg, const uint8_t* data, uint8_t len) {
  Status st = bus::check_gripper_unlock(regs_.kind(), reg, data, len);
  if (st != Status::kOk) return st;
  const bool unlocked = covers(reg, len, reg::kGripperUnlock, 2) &&
                        bus::load_u16(data + (reg::kGripperUnlock - reg)) == bus::kUnlockMagic;
  if (overlaps(reg, len, kCalFirst, kCalEnd)) {
    st = status_of(core_.check_calibration(calibration_in(reg, data, len), unlocked));
    if (st != Status::kOk) return st;
  }
  if (covers(reg, len, reg::kGripperCommand, 1)) {
    const bool away = data[reg::kGripperCommand - reg] !=
                      static_cast<uint8_t>(bus::GripperCommand::kClose);
    st = status_of(core_.check_motion(away, unlocked));
  }
  return st;
}

void GripperSlave::on_write(uint8_t reg, uint8_t len) {
  // W registers still hold the written values here (the engine zeroes them afterwards).
  const bool unlocked = regs_.get_u16(reg::kGripperUnlock) == bus::kUnlockMagic;
  if (covers(reg, len, reg::kClearFaults, 2)) {
    core_.clear_faults();
    first_fault_code_ = 0;
  }
  if (overlaps(reg, len, kCalFirst, kCalEnd)) {
    const bool pot = overlaps(reg, len, reg::kGripperPotOpen, reg::kGripperPotTolerance);
    core_.set_calibration(calibration_in(0, nullptr, 0), unlocked, pot);
  }
  if (covers(reg, len, reg::kGripperCommand, 1)) {
    const uint8_t command = regs_.get_u8(reg::kGripperCommand);
    if (command == static_cast<uint8_t>(bus::GripperCommand::kOpen)) {
      core_.open(unlocked);
    } else if (command == static_cast<uint8_t>(bus::GripperCommand::kClose)) {
      core_.close();
    } else {
      core_.hold_us(regs_.get_u16(reg::kGripperHoldAngleUs), unlocked);
    }
  }
  if (covers(reg, len, reg::kGripperCalibrationSave, 2)) core_.save_calibration();
  publish_calibration();
  publish_state();
}

void GripperSlave::publish_calibration() {
  uint16_t fields[kCalibrationFields];
  calibration_to_fields(core_.calibration(), fields);
  for (uint8_t i = 0; i < kCalibrationFields; ++i) {
    regs_.set_u16(static_cast<uint8_t>(kCalFirst + 2 * i), fields[i]);
  }
}

void GripperSlave::publish_state() {
  regs_.set_u8(reg::kGripperState, static_cast<uint8_t>(core_.state()));
  regs_.set_u16(reg::kGripperPosition, core_.pot_filtered());
  regs_.set_i16(reg::kGripperPositionPermille, core_.position_pm());
  regs_.set_u16(reg::kGripperServoUs, core_.servo_us());
  uint8_t set = 0;
  if (core_.calibrated()) set |= bus::status_flag::kCalibrated;
  if (core_.moving()) set |= bus::status_flag::kMoving;
  if (core_.settled()) set |= bus::status_flag::kSettled;
  if (core_.config_dirty()) set |= bus::status_flag::kConfigDirty;
  const uint8_t mine = bus::status_flag::kCalibrated | bus::status_flag::kMoving |
                       bus::status_flag::kSettled | bus::status_flag::kConfigDirty;
  regs_.update_status_flags(set, static_cast<uint8_t>(mine & ~set));
  const uint8_t faults = core_.faults();
  if (faults == 0) {
    first_fault_code_ = 0;
  } else if (first_fault_code_ == 0) {
    uint8_t bit = 0;
    while (!(faults & (1u << bit))) ++bit;
    first_fault_code_ = bus::fault_code(bit);
  }
  regs_.publish_faults(faults, first_fault_code_);
}

}  // namespace gripper
}  // namespace milabot
