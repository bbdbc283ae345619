#include "fake_modules.h"

#include <math.h>

namespace milabot {
namespace test {

using bus::Status;

FakeModule::FakeModule(uint8_t address, bus::ModuleKind kind, const bus::RegisterInfo* table,
                       size_t count, uint8_t* storage, size_t storage_size)
    : rf_(address, kind, table, count, storage, storage_size, this) {}

void FakeModule::on_write(const uint8_t* data, size_t n) {
  publish();
  rf_.receive(data, n);
  rf_.service(now_ms_);
  publish();
}

size_t FakeModule::on_read(uint8_t* data, size_t n) { return rf_.respond(data, n); }

void FakeModule::on_reset() {
  ++resets_;
  faults_ = 0;
  rf_.begin(0x1000u + rf_.address(), 0x0100, now_ms_);
  rebooted();
  publish();
}

Status FakeModule::validate_write(uint8_t reg, const uint8_t* data, uint8_t len) {
  return bus::check_gripper_unlock(rf_.kind(), reg, data, len);
}

void FakeModule::on_write(uint8_t reg, uint8_t len) {
  const uint8_t end = static_cast<uint8_t>(reg + len);
  if (reg <= bus::reg::kClearFaults && end > bus::reg::kClearFaults &&
      rf_.get_u16(bus::reg::kClearFaults) == bus::kClearFaultsMagic) {
    faults_ = 0;
  }
  written(reg, len);
}

// ---- Joint ----------------------------------------------------------------------------------

FakeJoint::FakeJoint(uint8_t address, float start_rad)
    : FakeModule(address, bus::ModuleKind::kJoint, bus::kJointRegisters,
                 bus::table_size(bus::kJointRegisters), storage_, sizeof(storage_)),
      position_(start_rad), target_(start_rad) {
  rf_.begin(0x1000u + address, 0x0100, 0);
  rebooted();
  publish();
}

void FakeJoint::rebooted() {
  target_ = position_;
  rf_.set_u8(bus::reg::kJointMode, static_cast<uint8_t>(bus::JointMode::kIdle));
}

void FakeJoint::latch_fault(bus::JointFault fault) {
  faults_ = static_cast<uint16_t>(faults_ | bus::fault_mask(static_cast<uint8_t>(fault)));
  publish();
}

void FakeJoint::written(uint8_t reg, uint8_t len) {
  const uint8_t end = static_cast<uint8_t>(reg + len);
  if (reg <= bus::reg::kJointTargetPosition && end > bus::reg::kJointTargetPosition) {
    target_ = static_cast<float>(rf_.get_i32(bus::reg::kJointTargetPosition)) * 1e-4f;
    ++targets_;
  }
}

void FakeJoint::step(uint32_t dt_ms) {
  const float dt = static_cast<float>(dt_ms) * 1e-3f;
  const bool tracking = rf_.get_u8(bus::reg::kJointMode) ==
                            static_cast<uint8_t>(bus::JointMode::kClosedLoop) && faults_ == 0;
  const float before = position_;
  if (tracking && !blocked_) {
    const float err = target_ - position_;
    const float maxd = max_speed * dt;
    position_ += err > maxd ? maxd : (err < -maxd ? -maxd : err);
  }
  velocity_ = dt > 0.0f ? (position_ - before) / dt : 0.0f;
  const float bound = static_cast<float>(rf_.get_u16(bus::reg::kJointTrackingErrorBound)) * 1e-4f;
  if (tracking && fabsf(target_ - position_) > bound) {
    latch_fault(bus::JointFault::kTrackingError);
  }
  publish();
}

void FakeJoint::publish() {
  rf_.publish_faults(faults_, faults_ != 0 ? 1 : 0);
  rf_.set_i32(bus::reg::kJointPresentPosition, static_cast<int32_t>(lroundf(position_ * 1e4f)));
  rf_.set_i16(bus::reg::kJointPresentVelocity, static_cast<int16_t>(lroundf(velocity_ * 1e3f)));
  rf_.set_i16(bus::reg::kJointPresentCurrent, static_cast<int16_t>(blocked_ ? 1500 : 200));
  rf_.set_i16(bus::reg::kJointTrackingError,
              static_cast<int16_t>(lroundf((target_ - position_) * 1e4f)));
  rf_.set_u16(bus::reg::kJointSupplyVoltage, 14000);
}

// ---- Gripper --------------------------------------------------------------------------------

FakeGripper::FakeGripper(uint8_t address, bus::ModuleKind kind, bool closed)
    : FakeModule(address, kind, bus::kGripperRegisters, bus::table_size(bus::kGripperRegisters),
                 storage_, sizeof(storage_)),
      state_(closed ? bus::GripperState::kClosed : bus::GripperState::kOpen) {
  rf_.begin(0x2000u + address, 0x0100, 0);
  publish();
}

void FakeGripper::rebooted() {}

void FakeGripper::written(uint8_t reg, uint8_t len) {
  const uint8_t end = static_cast<uint8_t>(reg + len);
  if (!(reg <= bus::reg::kGripperCommand && end > bus::reg::kGripperCommand)) return;
  const uint8_t cmd = rf_.get_u8(bus::reg::kGripperCommand);
  if (cmd == static_cast<uint8_t>(bus::GripperCommand::kOpen)) {
    if (state_ != bus::GripperState::kOpen && state_ != bus::GripperState::kOpening) {
      ++opens_;
      if (monitor != nullptr) monitor->on_open(this);
      state_ = bus::GripperState::kOpening;
      progress_ms_ = 0;
    }
  } else if (cmd == static_cast<uint8_t>(bus::GripperCommand::kClose)) {
    if (state_ != bus::GripperState::kClosed && state_ != bus::GripperState::kClosing) {
      state_ = bus::GripperState::kClosing;
      progress_ms_ = 0;
    }
  }
}

void FakeGripper::step(uint32_t dt_ms) {
  if (state_ == bus::GripperState::kOpening || state_ == bus::GripperState::kClosing) {
    progress_ms_ += dt_ms;
    if (jam_) {
      if (progress_ms_ > 1500) {
        state_ = bus::GripperState::kJammed;
        faults_ = static_cast<uint16_t>(
            faults_ | bus::fault_mask(static_cast<uint8_t>(bus::GripperFault::kJammed)));
      }
    } else if (progress_ms_ >= travel_ms) {
      state_ = state_ == bus::GripperState::kOpening ? bus::GripperState::kOpen
                                                     : bus::GripperState::kClosed;
    }
  }
  publish();
}

void FakeGripper::publish() {
  rf_.publish_faults(faults_, faults_ != 0 ? 1 : 0);
  const bus::GripperState shown = misreport_ ? reported_ : state_;
  rf_.set_u8(bus::reg::kGripperState, static_cast<uint8_t>(shown));
  const bool open = state_ == bus::GripperState::kOpen;
  rf_.set_i16(bus::reg::kGripperPositionPermille, static_cast<int16_t>(open ? 1000 : 0));
}

// ---- Monitor --------------------------------------------------------------------------------

void FootRuleMonitor::on_open(const FakeGripper* foot) {
  const FakeGripper* other = foot == a_ ? b_ : a_;
  if (!other->physically_closed()) ++violations_;
}

void FootRuleMonitor::check() {
  if (injected_slip) return;
  if (!a_->physically_closed() && !b_->physically_closed()) ++violations_;
}

}  // namespace test
}  // namespace milabot
