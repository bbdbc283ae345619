// What the interpreter sees of the robot's modules: the latest polled state of each, and the
// commands it may give. The bus manager implements it over I2C (bus_manager.h); tests may
// implement it directly. Indices: joints 0..4 in chain order (kinematics.h), feet 0 = A, 1 = B,
// carriers 0..2 = carrier 1..3.
#ifndef MILABOT_MASTER_ROBOT_IO_H
#define MILABOT_MASTER_ROBOT_IO_H

#include <stdint.h>

namespace milabot {
namespace master {

constexpr uint8_t kFootCount = 2;
constexpr uint8_t kCarrierCount = 3;

// Same numbering as milabot.v1.GripperState.
enum class GripState : uint8_t {
  kUnknown = 0,
  kOpening = 1,
  kOpen = 2,
  kClosing = 3,
  kClosed = 4,
  kJammed = 5,
  kHeld = 6,  // at its hold angle: not closed, so it never satisfies the foot rule
};

struct JointReport {
  bool present = false;      // answered the last polls (false: vanished or never found)
  float position_rad = 0.0f; // output shaft, module frame (calibration offset not removed)
  float velocity_rad_s = 0.0f;
  float current_a = 0.0f;
  uint32_t fault_bits = 0;   // the module's latched fault register
  bool tracking_fault = false;  // blocked / tracking error: realignment may recover it
  bool hard_fault = false;      // anything else latched (driver, temperature, encoder...)
  bool was_reset = false;       // the module rebooted since the master configured it
};

struct GripperReport {
  bool present = false;
  GripState state = GripState::kUnknown;
  uint32_t fault_bits = 0;
  bool was_reset = false;
};

class RobotIo {
 public:
  virtual void joint(uint8_t index, JointReport* out) const = 0;
  virtual void foot(uint8_t index, GripperReport* out) const = 0;
  virtual void carrier(uint8_t index, GripperReport* out) const = 0;
  // Position setpoints of all five joints (module frame), sent on the next poll.
  virtual void set_joint_targets(const float target_rad[5]) = 0;
  // Opening a foot is only ever asked by the interpreter after its foot rule passed; the
  // implementation checks the rule again (defence in depth) and returns false if it refuses.
  virtual bool command_foot(uint8_t index, bool open) = 0;
  virtual void command_carrier(uint8_t index, bool open) = 0;
  // Clears the latched faults of one joint (realignment) or of every module (CLEAR_FAULT).
  virtual void clear_joint_faults(uint8_t index) = 0;
  virtual void clear_all_faults() = 0;

 protected:
  ~RobotIo() = default;
};

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_ROBOT_IO_H
