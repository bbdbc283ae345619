// The master's side of the I2C bus: finds the modules at boot, polls every one of them each
// cycle (100 Hz at 400 kHz: one scatter/gather round of WRITE_READs, CRC and bounded retries in
// milabot/bus/bus_master.h), keeps each module's latest state for the interpreter, notices a
// module that vanished or rebooted, aggregates faults, and feeds every module's watchdog (any
// request with a good CRC does; every present module gets one every cycle).
//
// Per-module states and transitions:
//   kAbsent      --scan() or a poll answered, kind and protocol right--> kConfiguring
//   kConfiguring --target = present position, STATUS.RESET cleared, joints CLOSED_LOOP--> kOnline
//   kOnline      --STATUS.RESET seen (module rebooted)--> kOnline with was_reset latched
//                   (the interpreter faults; clear_all_faults() reconfigures it)
//   kOnline      --`lost_after` consecutive failed polls--> kAbsent (present = false)
// Each cycle: joints WRITE TARGET_POSITION + MOVE_DURATION_MS and READ the state block in one
// WRITE_READ; grippers READ their state block, or WRITE_READ COMMAND (+ UNLOCK for a foot opening)
// when a command is pending.
#ifndef MILABOT_MASTER_BUS_MANAGER_H
#define MILABOT_MASTER_BUS_MANAGER_H

#include <stdint.h>

#include "milabot/bus/bus_master.h"
#include "milabot/bus/registers.h"
#include "robot_io.h"
#include "session.h"

namespace milabot {
namespace master {

struct BusManagerParams {
  uint16_t poll_period_ms = 10;   // 100 Hz
  uint8_t lost_after = 3;         // consecutive failed polls before a module counts as gone
  uint16_t watchdog_timeout_ms = 200;
};

class BusManager final : public RobotIo, public ModuleList {
 public:
  enum class Link : uint8_t { kAbsent, kConfiguring, kOnline };

  BusManager(bus::BusMaster& master, const BusManagerParams& params);

  // Probes every MILAbot address and configures what answers. Returns the modules found.
  uint8_t scan();
  // One poll cycle over every module (absent ones are probed again, one per cycle).
  void poll(uint32_t now_ms);

  // RobotIo.
  void joint(uint8_t index, JointReport* out) const override;
  void foot(uint8_t index, GripperReport* out) const override;
  void carrier(uint8_t index, GripperReport* out) const override;
  void set_joint_targets(const float target_rad[5]) override;
  bool command_foot(uint8_t index, bool open) override;
  void command_carrier(uint8_t index, bool open) override;
  void clear_joint_faults(uint8_t index) override;
  void clear_all_faults() override;

  // ModuleList.
  uint8_t module_info(milabot_v1_ModuleInfo* out, uint8_t max) const override;

  Link link(uint8_t module) const { return modules_[module].link; }
  uint32_t cycles() const { return cycles_; }
  uint32_t failed_polls() const { return failed_polls_; }
  uint32_t refused_opens() const { return refused_opens_; }

 private:
  struct Module {
    uint8_t address = 0;
    bus::ModuleKind kind = bus::ModuleKind::kUnknown;
    Link link = Link::kAbsent;
    uint16_t firmware_version = 0;
    uint8_t failures = 0;
    bool was_reset = false;
    bool clear_pending = false;
    // Latest state.
    uint8_t status = 0;
    uint16_t fault_bits = 0;
    uint8_t mode = 0;
    int32_t position = 0;  // 1e-4 rad
    int16_t velocity = 0;  // 1e-3 rad/s
    int16_t current = 0;   // mA
    uint8_t grip_state = 0;
    // Commands.
    int32_t target = 0;    // 1e-4 rad
    bool target_valid = false;
    uint8_t command = 0;   // GripperCommand pending (0: none)
    bool open_cmd = false;
  };

  bool probe(Module& m);
  bool configure(Module& m);
  void parse_joint(Module& m, const uint8_t* block);
  void parse_gripper(Module& m, const uint8_t* block);
  void gripper_report(const Module& m, GripperReport* out) const;

  bus::BusMaster& master_;
  BusManagerParams params_;
  Module modules_[bus::kModuleCount];
  bus::Transfer transfers_[bus::kModuleCount];
  uint8_t probe_next_ = 0;
  uint32_t cycles_ = 0;
  uint32_t failed_polls_ = 0;
  uint32_t refused_opens_ = 0;
};

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_BUS_MANAGER_H
