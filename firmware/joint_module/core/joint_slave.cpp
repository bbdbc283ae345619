#include "joint_slave.h"

#include <math.h>
#include <string.h>

#include "milabot/bus/bytes.h"

namespace milabot {
namespace joint {
namespace {

using bus::Status;
namespace reg = bus::reg;

const float kTwoPi = 6.28318530718f;

int32_t to_fixed(float value, float scale, int32_t lo, int32_t hi) {
  if (!isfinite(value)) return 0;
  const float x = value * scale;
  if (x <= static_cast<float>(lo)) return lo;
  if (x >= static_cast<float>(hi)) return hi;
  return static_cast<int32_t>(lroundf(x));
}

int16_t to_i16(float value, float scale) {
  return static_cast<int16_t>(to_fixed(value, scale, -32768, 32767));
}

// Does [reg, reg + len) overlap [first, first + size)?
bool touches(uint8_t reg, uint8_t len, uint8_t first, uint8_t size) {
  return reg < first + size && first < reg + len;
}

bus::JointMode mode_for(State s) {
  switch (s) {
    case State::kBoot: return bus::JointMode::kBoot;
    case State::kIdle: return bus::JointMode::kIdle;
    case State::kCalibrate: return bus::JointMode::kCalibrate;
    case State::kClosedLoop: return bus::JointMode::kClosedLoop;
    case State::kHold: return bus::JointMode::kHold;
    case State::kFault: return bus::JointMode::kFault;
  }
  return bus::JointMode::kFault;
}

bool command_for(uint8_t mode, Command* out) {
  switch (static_cast<bus::JointMode>(mode)) {
    case bus::JointMode::kIdle: *out = Command::kIdle; return true;
    case bus::JointMode::kClosedLoop: *out = Command::kClosedLoop; return true;
    case bus::JointMode::kHold: *out = Command::kHold; return true;
    case bus::JointMode::kCalibrate: *out = Command::kCalibrate; return true;
    default: return false;
  }
}

// Register values of an image (the current registers with a pending write laid over them).
struct Image {
  uint8_t b[bus::kJointRegisterBytes];
  uint16_t u16(uint8_t r) const { return bus::load_u16(b + r); }
  int32_t i32(uint8_t r) const { return static_cast<int32_t>(bus::load_u32(b + r)); }
  int8_t i8(uint8_t r) const { return static_cast<int8_t>(b[r]); }
};

Calibration calibration_from(const Image& img) {
  Calibration cal{};
  cal.alignment.zero_electric_angle =
      static_cast<float>(img.u16(reg::kJointCalZeroElectricAngle)) * 1e-4f;
  cal.alignment.direction = img.i8(reg::kJointCalDirection);
  cal.output_zero_raw = img.u16(reg::kJointCalOutputOffset);
  return cal;
}

}  // namespace

bus::Status bus_status_for(Result result) {
  switch (result) {
    case Result::kOk: return Status::kOk;
    case Result::kOutOfLimits:
    case Result::kBadValue: return Status::kOutOfRange;
    case Result::kWrongState:
    case Result::kNotCalibrated:
    case Result::kFaulted:
    case Result::kTooShort:
    case Result::kStorageFailed: return Status::kRejected;
  }
  return Status::kRejected;
}

JointSlave::JointSlave(uint8_t address, JointController& core)
    : rf_(address, bus::ModuleKind::kJoint, bus::kJointRegisters,
          bus::table_size(bus::kJointRegisters), regs_, sizeof(regs_), this),
      core_(core) {
  memset(regs_, 0, sizeof(regs_));
}

void JointSlave::begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms) {
  rf_.begin(uid, fw_version, now_ms);
  // The bus engine's timer is the watchdog; the core's own one stays off to avoid two clocks.
  rf_.set_u16(reg::kWatchdogTimeoutMs, core_.params().watchdog_ms);
  core_.set_watchdog_ms(0);
  config_dirty_ = false;
  publish_config();
  rf_.set_i32(reg::kJointTargetPosition, to_fixed(core_.position(), 1e4f, -125664, 125664));
  publish();
}

void JointSlave::publish_config() {
  const JointParams& p = core_.params();
  rf_.set_u16(reg::kJointVelocityLimit, static_cast<uint16_t>(to_fixed(p.velocity_limit, 1e3f, 1, 20000)));
  rf_.set_u16(reg::kJointAccelLimit, static_cast<uint16_t>(to_fixed(p.accel_limit, 1e3f, 1, 60000)));
  rf_.set_i32(reg::kJointPositionMin, to_fixed(p.position_min, 1e4f, -125664, 125664));
  rf_.set_i32(reg::kJointPositionMax, to_fixed(p.position_max, 1e4f, -125664, 125664));
  rf_.set_u16(reg::kJointCurrentLimit, static_cast<uint16_t>(to_fixed(p.current_limit, 1e3f, 0, 5000)));
  rf_.set_u16(reg::kJointVoltageLimit, static_cast<uint16_t>(to_fixed(p.voltage_limit, 1e3f, 0, 12000)));
  rf_.set_u16(reg::kJointKp, static_cast<uint16_t>(to_fixed(p.kp, 1e3f, 0, 65535)));
  rf_.set_u16(reg::kJointKi, static_cast<uint16_t>(to_fixed(p.ki, 1e3f, 0, 65535)));
  rf_.set_u16(reg::kJointKd, static_cast<uint16_t>(to_fixed(p.kd, 1e3f, 0, 65535)));
  rf_.set_u16(reg::kJointTrackingErrorBound,
              static_cast<uint16_t>(to_fixed(p.tracking_limit, 1e4f, 1, 31416)));
  rf_.set_u16(reg::kJointSlipBound, static_cast<uint16_t>(to_fixed(p.slip_limit, 1e4f, 1, 31416)));
}

void JointSlave::poll(uint32_t now_ms) {
  rf_.service(now_ms);
  const bool expired = rf_.watchdog_expired(now_ms);
  if (expired) core_.bus_timeout();  // only CLOSED_LOOP changes (to HOLD)
  watchdog_was_expired_ = expired;
  publish();
}

void JointSlave::publish() {
  const Telemetry t = core_.telemetry();
  rf_.set_u8(reg::kJointMode, static_cast<uint8_t>(mode_for(t.state)));
  uint8_t temp = 0;
  if (t.warnings & kWarnTemperature) temp |= bus::temperature_flag::kWarning;
  if (t.faults & kFaultOverTemperature) temp |= bus::temperature_flag::kShutdown;
  rf_.set_u8(reg::kJointTemperatureFlags, temp);
  rf_.set_i32(reg::kJointPresentPosition, to_fixed(t.position, 1e4f, -2147483647, 2147483647));
  rf_.set_i16(reg::kJointPresentVelocity, to_i16(t.velocity, 1e3f));
  rf_.set_i16(reg::kJointPresentCurrent, to_i16(t.current, 1e3f));
  rf_.set_i16(reg::kJointTrackingError, to_i16(t.reference - t.position, 1e4f));
  rf_.set_u16(reg::kJointSupplyVoltage, static_cast<uint16_t>(to_fixed(t.supply_voltage, 1e3f, 0, 65535)));
  rf_.set_u32(reg::kJointDriverStatus, t.driver_raw);
  rf_.set_i16(reg::kJointMotorOutputSlip, to_i16(t.gear_error, 1e4f));
  const Calibration& cal = core_.calibration();
  const bool valid = core_.calibrated();
  rf_.set_u16(reg::kJointCalZeroElectricAngle,
              static_cast<uint16_t>(to_fixed(valid ? cal.alignment.zero_electric_angle : 0.0f, 1e4f, 0, 62831)));
  rf_.set_i8(reg::kJointCalDirection, valid ? cal.alignment.direction : 0);
  rf_.set_u8(reg::kJointCalValid, valid ? 1 : 0);
  rf_.set_u16(reg::kJointCalOutputOffset, cal.output_zero_raw);
  rf_.publish_faults(static_cast<uint16_t>(t.faults), core_.first_fault_code());

  uint8_t set = 0;
  uint8_t clear = 0;
  const bool holding = t.state == State::kClosedLoop || t.state == State::kHold;
  const bool moving = (t.warnings & kWarnMoving) != 0;
  (valid ? set : clear) |= bus::status_flag::kCalibrated;
  (moving ? set : clear) |= bus::status_flag::kMoving;
  const bool settled = holding && !moving && fabsf(t.reference - t.position) < kSettledBand;
  (settled ? set : clear) |= bus::status_flag::kSettled;
  (config_dirty_ ? set : clear) |= bus::status_flag::kConfigDirty;
  rf_.update_status_flags(set, clear);
}

Status JointSlave::validate_write(uint8_t reg, const uint8_t* data, uint8_t len) {
  Image img;
  memcpy(img.b, rf_.bytes(), sizeof(img.b));
  if (static_cast<size_t>(reg) + len > sizeof(img.b)) return Status::kBadLength;
  memcpy(img.b + reg, data, len);

  if (touches(reg, len, reg::kJointMode, 1)) {
    Command cmd;
    if (!command_for(img.b[reg::kJointMode], &cmd)) return Status::kOutOfRange;
    const Status st = bus_status_for(core_.check_command(cmd));
    if (st != Status::kOk) return st;
  }
  if (touches(reg, len, reg::kJointTargetPosition, 4)) {
    const float target = static_cast<float>(img.i32(reg::kJointTargetPosition)) * 1e-4f;
    const float duration = static_cast<float>(img.u16(reg::kJointMoveDurationMs)) * 1e-3f;
    const Status st = bus_status_for(core_.check_move(target, duration));
    if (st != Status::kOk) return st;
  }
  if (touches(reg, len, reg::kJointVelocityLimit, 4) &&
      !JointController::valid_motion_limits(
          static_cast<float>(img.u16(reg::kJointVelocityLimit)) * 1e-3f,
          static_cast<float>(img.u16(reg::kJointAccelLimit)) * 1e-3f)) {
    return Status::kOutOfRange;
  }
  if (touches(reg, len, reg::kJointPositionMin, 8) &&
      !JointController::valid_soft_limits(
          static_cast<float>(img.i32(reg::kJointPositionMin)) * 1e-4f,
          static_cast<float>(img.i32(reg::kJointPositionMax)) * 1e-4f)) {
    return Status::kOutOfRange;
  }
  if (touches(reg, len, reg::kJointCurrentLimit, 4) &&
      !JointController::valid_drive_limits(
          static_cast<float>(img.u16(reg::kJointVoltageLimit)) * 1e-3f,
          static_cast<float>(img.u16(reg::kJointCurrentLimit)) * 1e-3f)) {
    return Status::kOutOfRange;
  }
  if (touches(reg, len, reg::kJointKp, 6) &&
      !JointController::valid_gains(static_cast<float>(img.u16(reg::kJointKp)) * 1e-3f,
                                    static_cast<float>(img.u16(reg::kJointKi)) * 1e-3f,
                                    static_cast<float>(img.u16(reg::kJointKd)) * 1e-3f)) {
    return Status::kOutOfRange;
  }
  if (touches(reg, len, reg::kJointTrackingErrorBound, 2) &&
      !JointController::valid_bound(
          static_cast<float>(img.u16(reg::kJointTrackingErrorBound)) * 1e-4f)) {
    return Status::kOutOfRange;
  }
  if (touches(reg, len, reg::kJointSlipBound, 2) &&
      !JointController::valid_bound(static_cast<float>(img.u16(reg::kJointSlipBound)) * 1e-4f)) {
    return Status::kOutOfRange;
  }
  const bool cal_write = touches(reg, len, reg::kJointCalZeroElectricAngle, 6);
  const bool cal_save = touches(reg, len, reg::kJointCalibrationSave, 2);
  if ((cal_write || cal_save) && core_.state() != State::kIdle) {
    return Status::kRejected;  // flash writes and new alignments only with the motor off
  }
  if (cal_write && img.b[reg::kJointCalValid] == 1) {
    const int8_t dir = img.i8(reg::kJointCalDirection);
    const float angle = static_cast<float>(img.u16(reg::kJointCalZeroElectricAngle)) * 1e-4f;
    if ((dir != 1 && dir != -1) || !(angle < kTwoPi)) return Status::kOutOfRange;
  }
  return Status::kOk;
}

void JointSlave::on_write(uint8_t reg, uint8_t len) {
  Image img;
  memcpy(img.b, rf_.bytes(), sizeof(img.b));
  if (touches(reg, len, reg::kClearFaults, 2) &&
      img.u16(reg::kClearFaults) == bus::kClearFaultsMagic) {
    core_.command(Command::kClearFaults);
  }
  if (touches(reg, len, reg::kJointVelocityLimit, 4)) {
    core_.set_motion_limits(static_cast<float>(img.u16(reg::kJointVelocityLimit)) * 1e-3f,
                            static_cast<float>(img.u16(reg::kJointAccelLimit)) * 1e-3f);
  }
  if (touches(reg, len, reg::kJointPositionMin, 8)) {
    core_.set_soft_limits(static_cast<float>(img.i32(reg::kJointPositionMin)) * 1e-4f,
                          static_cast<float>(img.i32(reg::kJointPositionMax)) * 1e-4f);
  }
  if (touches(reg, len, reg::kJointCurrentLimit, 4)) {
    core_.set_drive_limits(static_cast<float>(img.u16(reg::kJointVoltageLimit)) * 1e-3f,
                           static_cast<float>(img.u16(reg::kJointCurrentLimit)) * 1e-3f);
  }
  if (touches(reg, len, reg::kJointKp, 6)) {
    core_.set_gains(static_cast<float>(img.u16(reg::kJointKp)) * 1e-3f,
                    static_cast<float>(img.u16(reg::kJointKi)) * 1e-3f,
                    static_cast<float>(img.u16(reg::kJointKd)) * 1e-3f);
  }
  if (touches(reg, len, reg::kJointTrackingErrorBound, 2)) {
    core_.set_tracking_limit(static_cast<float>(img.u16(reg::kJointTrackingErrorBound)) * 1e-4f);
  }
  if (touches(reg, len, reg::kJointSlipBound, 2)) {
    core_.set_slip_limit(static_cast<float>(img.u16(reg::kJointSlipBound)) * 1e-4f);
  }
  if (touches(reg, len, reg::kJointCalZeroElectricAngle, 6)) {
    if (core_.set_calibration(calibration_from(img), img.b[reg::kJointCalValid] == 1) ==
        Result::kOk) {
      config_dirty_ = true;
    }
  }
  if (touches(reg, len, reg::kJointCalibrationSave, 2) &&
      img.u16(reg::kJointCalibrationSave) == bus::kCalibrationSaveMagic) {
    if (core_.save_calibration_now() == Result::kOk) config_dirty_ = false;
  }
  // Commands last, so a frame's limits apply to the move it starts.
  if (touches(reg, len, reg::kJointMode, 1)) {
    Command cmd;
    if (command_for(img.b[reg::kJointMode], &cmd)) core_.command(cmd);
  }
  if (touches(reg, len, reg::kJointTargetPosition, 4)) {
    core_.move_to(static_cast<float>(img.i32(reg::kJointTargetPosition)) * 1e-4f,
                  static_cast<float>(img.u16(reg::kJointMoveDurationMs)) * 1e-3f);
  }
  publish();
}

}  // namespace joint
}  // namespace milabot
