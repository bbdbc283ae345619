// Register-level fake modules for the master tests: each one is a real bus::RegisterFile (the
// shared slave engine) behind hil::I2cSlave, with a tiny physical model: a joint follows its
// target at a top speed and can be blocked; a gripper opens and closes in `travel_ms` and can
// jam or misreport. A FootRuleMonitor watches both feet physically: any moment both are not
// closed, or an OPEN accepted while the other foot is not closed, is a violation.
#ifndef MILABOT_TESTS_MASTER_FAKE_MODULES_H
#define MILABOT_TESTS_MASTER_FAKE_MODULES_H

#include <stdint.h>

#include "i2c_bus.h"
#include "milabot/bus/register_file.h"
#include "milabot/bus/registers.h"

namespace milabot {
namespace test {

class FakeModule : public hil::I2cSlave, public bus::RegisterHooks {
 public:
  FakeModule(uint8_t address, bus::ModuleKind kind, const bus::RegisterInfo* table, size_t count,
             uint8_t* storage, size_t storage_size);
  void on_write(const uint8_t* data, size_t n) override;
  size_t on_read(uint8_t* data, size_t n) override;
  void on_reset() override;
  bus::Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) override;
  void on_write(uint8_t reg, uint8_t len) override;
  void set_time(uint32_t now_ms) { now_ms_ = now_ms; }
  bus::RegisterFile& regs() { return rf_; }
  uint32_t resets() const { return resets_; }

 protected:
  virtual void publish() = 0;      // model -> registers
  virtual void written(uint8_t reg, uint8_t len) = 0;
  virtual void rebooted() = 0;
  bus::RegisterFile rf_;
  uint32_t now_ms_ = 0;
  uint32_t resets_ = 0;
  uint16_t faults_ = 0;
};

class FakeJoint final : public FakeModule {
 public:
  explicit FakeJoint(uint8_t address, float start_rad = 0.0f);
  void step(uint32_t dt_ms);
  void set_blocked(bool blocked) { blocked_ = blocked; }
  void set_position(float rad) { position_ = rad; target_ = rad; }
  void latch_fault(bus::JointFault fault);
  float position() const { return position_; }
  float target() const { return target_; }
  uint32_t targets_received() const { return targets_; }
  float max_speed = 4.0f;  // rad/s: the fake follows the streamed setpoints closely

 protected:
  void publish() override;
  void written(uint8_t reg, uint8_t len) override;
  void rebooted() override;

 private:
  uint8_t storage_[bus::kJointRegisterBytes];
  float position_;
  float target_;
  float velocity_ = 0.0f;
  bool blocked_ = false;
  uint32_t targets_ = 0;
};

class FakeGripper final : public FakeModule {
 public:
  FakeGripper(uint8_t address, bus::ModuleKind kind, bool closed = true);
  void step(uint32_t dt_ms);
  // Physical state (what is true), whatever the registers say.
  bool physically_closed() const { return state_ == bus::GripperState::kClosed; }
  bus::GripperState state() const { return state_; }
  void set_jam(bool jam) { jam_ = jam; }
  // Reports this state instead of the true one (a lying sensor) while set.
  void set_misreport(bool on, bus::GripperState reported) { misreport_ = on; reported_ = reported; }
  void slip_open() { state_ = bus::GripperState::kOpen; }
  uint32_t opens_accepted() const { return opens_; }
  uint32_t opens_rejected() const { return rejected_; }
  uint32_t travel_ms = 300;
  class FootRuleMonitor* monitor = nullptr;

 protected:
  void publish() override;
  void written(uint8_t reg, uint8_t len) override;
  void rebooted() override;

 private:
  uint8_t storage_[bus::kGripperRegisterBytes];
  bus::GripperState state_;
  uint32_t progress_ms_ = 0;
  bool jam_ = false;
  bool misreport_ = false;
  bus::GripperState reported_ = bus::GripperState::kClosed;
  uint32_t opens_ = 0;
  uint32_t rejected_ = 0;
};

class FootRuleMonitor {
 public:
  FootRuleMonitor(FakeGripper* a, FakeGripper* b) : a_(a), b_(b) {}
  // A foot accepted OPEN: the other must be physically closed at that moment.
  void on_open(const FakeGripper* foot);
  // Called every simulated tick.
  void check();
  uint32_t violations() const { return violations_; }
  bool injected_slip = false;  // a test made a foot slip: not the master's fault

 private:
  FakeGripper* a_;
  FakeGripper* b_;
  uint32_t violations_ = 0;
};

}  // namespace test
}  // namespace milabot

#endif  // MILABOT_TESTS_MASTER_FAKE_MODULES_H
