// The joint module's bus slave: the shared register engine (bus::RegisterFile, docs/bus.md) on
// the joint register map, wired to the JointController.
//
// Contexts: on_receive()/on_request() are the I2C ISR entry points (Wire.onReceive/onRequest on
// the board): they only copy bytes in and out of the engine's mailbox. poll() runs in the loop,
// between control ticks: it executes the pending request (hooks call the controller), applies
// the bus watchdog and publishes the controller's state into the registers. So the controller is
// only ever touched from the loop, and a response never carries a half-updated value.
//
// Register semantics beyond the table (docs/joint-module.md "Registers"):
//   MODE write        -> controller command (refused with REJECTED when not allowed now)
//   TARGET_POSITION   -> a move starts (with MOVE_DURATION_MS of the same frame or the stored one);
//                        beyond the soft limits OUT_OF_RANGE, too short or not in CLOSED_LOOP
//                        REJECTED. A write of MOVE_DURATION_MS alone only stores it.
//   limits and gains  -> applied at once (the next move for velocity/acceleration)
//   CAL_* writes      -> only in IDLE; applied, CONFIG_DIRTY until CALIBRATION_SAVE
//   CLEAR_FAULTS      -> controller kClearFaults
//   watchdog          -> the engine's WATCHDOG_TIMEOUT_MS timer; on expiry CLOSED_LOOP -> HOLD
#ifndef MILABOT_JOINT_SLAVE_H
#define MILABOT_JOINT_SLAVE_H

#include <stddef.h>
#include <stdint.h>

#include "joint_controller.h"
#include "milabot/bus/register_file.h"
#include "milabot/bus/registers.h"

namespace milabot {
namespace joint {

// |reference - position| below this (and no profile running) counts as SETTLED.
static const float kSettledBand = 0.005f;

class JointSlave final : public bus::RegisterHooks {
 public:
  JointSlave(uint8_t address, JointController& core);

  // After core.boot(): resets the registers and publishes the core's parameters and state.
  void begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms);

  // ISR side.
  void on_receive(const uint8_t* data, size_t n) { rf_.receive(data, n); }
  size_t on_request(uint8_t* out, size_t max) { return rf_.respond(out, max); }

  // Loop side: the pending request only (call every loop pass, so answers are not BUSY long)...
  void service(uint32_t now_ms) { rf_.service(now_ms); }
  // ...and at each control tick: the pending request, the watchdog, the state into registers.
  void poll(uint32_t now_ms);
  // Publishes the controller's present state (poll() does it; call after a tick if needed).
  void publish();

  bus::RegisterFile& registers() { return rf_; }

  // bus::RegisterHooks
  bus::Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) override;
  void on_write(uint8_t reg, uint8_t len) override;

 private:
  void publish_config();
  bool watchdog_was_expired_ = false;

  uint8_t regs_[bus::kJointRegisterBytes];
  bus::RegisterFile rf_;
  JointController& core_;
  bool config_dirty_ = false;
};

// Bus status for a controller result (REJECTED for "not now", OUT_OF_RANGE for bad values).
bus::Status bus_status_for(Result result);

}  // namespace joint
}  // namespace milabot

#endif  // MILABOT_JOINT_SLAVE_H
