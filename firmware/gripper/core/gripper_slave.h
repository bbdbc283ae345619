// The gripper on the MILAbot I2C bus: the shared slave engine (milabot/bus/register_file.h) over
// the gripper register map (milabot/bus/registers.h, docs/bus.md), wired to the core.
//
//   reads   STATE, POSITION (filtered pot counts), POSITION_PERMILLE, SERVO_US, STATUS flags
//           (CALIBRATED, MOVING = opening/closing, SETTLED = open/closed/held, CONFIG_DIRTY) and
//           FAULT_BITS / FAULT_CODE are refreshed from the core on every poll().
//   writes  COMMAND (+ UNLOCK + HOLD_ANGLE_US in the same frame) -> open / close / hold_us;
//           ENDPOINT_*_US, POT_*, POT_TOLERANCE, SLEW_US_PER_S, JAM_TIMEOUT_MS -> set_calibration
//           (writing POT_OPEN or POT_CLOSED marks the module calibrated: write both in one frame);
//           CLEAR_FAULTS -> clear_faults; CALIBRATION_SAVE -> save_calibration.
//   refused before anything applies (validate_write), so a refused frame changes nothing:
//           REJECTED    a foot's OPEN / HOLD_ANGLE without UNLOCK = 0xA55A in the same frame
//                       (bus::check_gripper_unlock); a foot's change of ENDPOINT_*_US / POT_*
//                       without the unlock in the same frame (they decide where "closed" is);
//                       any motion command while JAMMED or POT_OUT_OF_RANGE is latched.
//           OUT_OF_RANGE a calibration that is inconsistent as a whole (endpoints closer than
//                       100 us, pot span not wider than twice the tolerance...).
//   watchdog WATCHDOG_TIMEOUT_MS of silence sets STATUS.WATCHDOG_EXPIRED and nothing else: the
//           gripper keeps its goal (a foot never opens, a carrier never drops its block).
#ifndef MILABOT_GRIPPER_GRIPPER_SLAVE_H
#define MILABOT_GRIPPER_GRIPPER_SLAVE_H

#include <stddef.h>
#include <stdint.h>

#include "gripper.h"
#include "milabot/bus/register_file.h"

namespace milabot {
namespace gripper {

// A module's kind follows from its bus address: carriers at 0x28..0x2A, everything else is treated
// as a foot (the kind that needs the unlock), so a misconfigured module errs on the safe side.
// constexpr: a module's Gripper is constant-initialized (no start-up code on the ATtiny).
constexpr Kind kind_for_bus_address(uint8_t address) {
  return bus::kind_for_address(address) == bus::ModuleKind::kCarrier ? Kind::kCarrier
                                                                      : Kind::kFoot;
}

class GripperSlave : public bus::RegisterHooks {
 public:
  GripperSlave(uint8_t address, Gripper& core);

  // After core.begin(): reset values, identity, then the core's calibration and state.
  void begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms);
  // I2C ISR side (Wire onReceive / onRequest).
  void receive(const uint8_t* data, size_t n) { regs_.receive(data, n); }
  size_t respond(uint8_t* out, size_t max) { return regs_.respond(out, max); }
  // Loop side: executes a pending request, runs the watchdog flag, publishes the core's state.
  void poll(uint32_t now_ms);

  bus::RegisterFile& registers() { return regs_; }

  bus::Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) override;
  void on_write(uint8_t reg, uint8_t len) override;

 private:
  void publish_state();
  void publish_calibration();
  Calibration calibration_in(uint8_t reg, const uint8_t* data, uint8_t len) const;
  bool unlocked_by(uint8_t reg, const uint8_t* data, uint8_t end) const;

  Gripper& core_;
  uint8_t bytes_[bus::kGripperRegisterBytes];
  bus::RegisterFile regs_;
};

}  // namespace gripper
}  // namespace milabot

#endif  // MILABOT_GRIPPER_GRIPPER_SLAVE_H
