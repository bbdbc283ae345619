#include "bus_manager.h"

#include <math.h>
#include <string.h>

#include "milabot/bus/bytes.h"

namespace milabot {
namespace master {

namespace {

using bus::ModuleKind;
using bus::Status;

constexpr uint8_t kJointModules = bus::kJointCount;
constexpr uint8_t kFootFirst = bus::kJointCount;
constexpr uint8_t kCarrierFirst = bus::kJointCount + bus::kFootCount;

int32_t to_units(float rad) {
  float v = rad * 10000.0f;
  const float lim = static_cast<float>(bus::kJointPositionRange);
  if (v > lim) v = lim;
  if (v < -lim) v = -lim;
  return static_cast<int32_t>(lroundf(v));
}

GripState map_grip(uint8_t s) {
  switch (static_cast<bus::GripperState>(s)) {
    case bus::GripperState::kOpening: return GripState::kOpening;
    case bus::GripperState::kOpen: return GripState::kOpen;
    case bus::GripperState::kClosing: return GripState::kClosing;
    case bus::GripperState::kClosed: return GripState::kClosed;
    case bus::GripperState::kJammed: return GripState::kJammed;
    case bus::GripperState::kHeld: return GripState::kHeld;
    default: return GripState::kUnknown;  // implausible: not closed
  }
}

constexpr uint16_t kTrackingBits =
    bus::fault_mask(static_cast<uint8_t>(bus::JointFault::kTrackingError));

}  // namespace

BusManager::BusManager(bus::BusMaster& master, const BusManagerParams& params)
    : master_(master), params_(params) {
  for (uint8_t i = 0; i < bus::kModuleCount; ++i) {
    Module& m = modules_[i];
    if (i < kJointModules) {
      m.address = static_cast<uint8_t>(bus::kJointAddressBase + i);
      m.kind = ModuleKind::kJoint;
    } else if (i < kCarrierFirst) {
      m.address = static_cast<uint8_t>(bus::kFootAddressBase + (i - kFootFirst));
      m.kind = ModuleKind::kFoot;
    } else {
      m.address = static_cast<uint8_t>(bus::kCarrierAddressBase + (i - kCarrierFirst));
      m.kind = ModuleKind::kCarrier;
    }
  }
  memset(transfers_, 0, sizeof(transfers_));
}

bool BusManager::probe(Module& m) {
  uint8_t id[4];
  if (master_.read(m.address, bus::reg::kModuleKind, 4, id) != Status::kOk) return false;
  if (id[0] != static_cast<uint8_t>(m.kind) || id[1] != bus::kProtocolVersion) return false;
  m.firmware_version = bus::load_u16(&id[2]);
  m.link = Link::kConfiguring;
  return configure(m);
}

// Puts a module into service: the watchdog, a target equal to where it is (no jump), RESET
// acknowledged, joints tracking.
bool BusManager::configure(Module& m) {
  if (master_.write_u16(m.address, bus::reg::kWatchdogTimeoutMs, params_.watchdog_timeout_ms) !=
      Status::kOk) {
    return false;
  }
  if (m.kind == ModuleKind::kJoint) {
    uint8_t block[bus::kJointStateBlockLen];
    if (master_.read(m.address, bus::reg::kStatus, bus::kJointStateBlockLen, block) !=
        Status::kOk) {
      return false;
    }
    parse_joint(m, block);
    m.target = m.position;
    m.target_valid = true;
    uint8_t target[bus::kJointTargetBlockLen];
    bus::store_u32(target, static_cast<uint32_t>(m.target));
    bus::store_u16(&target[4], 0);
    // CLOSED_LOOP first: a joint refuses a target in any other mode (docs/joint-module.md);
    // entering it holds where the joint is, so the target equal to that is no jump.
    if (master_.write_u8(m.address, bus::reg::kJointMode,
                         static_cast<uint8_t>(bus::JointMode::kClosedLoop)) != Status::kOk ||
        master_.write(m.address, bus::reg::kJointTargetPosition, target, sizeof(target)) !=
            Status::kOk) {
      return false;
    }
  } else {
    uint8_t block[bus::kGripperStateBlockLen];
    if (master_.read(m.address, bus::reg::kStatus, bus::kGripperStateBlockLen, block) !=
        Status::kOk) {
      return false;
    }
    parse_gripper(m, block);
  }
  if (master_.write_u8(m.address, bus::reg::kStatus, bus::status_flag::kWriteToClear) !=
      Status::kOk) {
    return false;
  }
  m.status = static_cast<uint8_t>(m.status & ~bus::status_flag::kWriteToClear);
  m.failures = 0;
  m.was_reset = false;
  m.link = Link::kOnline;
  return true;
}

uint8_t BusManager::scan() {
  uint8_t found = 0;
  for (Module& m : modules_) {
    m.link = Link::kAbsent;
    if (probe(m)) ++found;
  }
  return found;
}

void BusManager::parse_joint(Module& m, const uint8_t* b) {
  m.status = b[0];
  m.fault_bits = bus::load_u16(&b[2]);
  m.mode = b[4];
  m.position = static_cast<int32_t>(bus::load_u32(&b[6]));
  m.velocity = static_cast<int16_t>(bus::load_u16(&b[10]));
  m.current = static_cast<int16_t>(bus::load_u16(&b[12]));
}

void BusManager::parse_gripper(Module& m, const uint8_t* b) {
  m.status = b[0];
  m.fault_bits = bus::load_u16(&b[2]);
  m.grip_state = b[4];
}

void BusManager::poll(uint32_t now_ms) {
  (void)now_ms;
  ++cycles_;
  // Probe one absent module per cycle (a module plugged in or back after a brown-out).
  for (uint8_t tries = 0; tries < bus::kModuleCount; ++tries) {
    Module& m = modules_[probe_next_];
    probe_next_ = static_cast<uint8_t>((probe_next_ + 1) % bus::kModuleCount);
    if (m.link != Link::kOnline) {
      probe(m);
      break;
    }
  }
  // Fault clears asked for since the last cycle.
  for (Module& m : modules_) {
    if (m.link != Link::kOnline || !m.clear_pending) continue;
    if (master_.write_u16(m.address, bus::reg::kClearFaults, bus::kClearFaultsMagic) ==
        Status::kOk) {
      m.clear_pending = false;
      if (m.was_reset) {
        configure(m);
      } else if (m.kind == ModuleKind::kJoint) {
        master_.write_u8(m.address, bus::reg::kJointMode,
                         static_cast<uint8_t>(bus::JointMode::kClosedLoop));
      }
    }
  }
  // One scatter/gather round over every online module.
  uint8_t index[bus::kModuleCount];
  size_t n = 0;
  for (uint8_t i = 0; i < bus::kModuleCount; ++i) {
    Module& m = modules_[i];
    if (m.link != Link::kOnline) continue;
    bus::Transfer& t = transfers_[n];
    memset(&t, 0, sizeof(t));
    t.address = m.address;
    bus::Request& r = t.request;
    if (m.kind == ModuleKind::kJoint) {
      r.op = bus::Op::kWriteRead;
      r.reg = bus::reg::kJointTargetPosition;
      r.len = bus::kJointTargetBlockLen;
      bus::store_u32(r.payload, static_cast<uint32_t>(m.target));
      // MOVE_DURATION_MS = 0: the joint follows the streamed setpoint as fast as its limits allow.
      // A duration of one poll period would ask its profile to arrive AT REST in 10 ms, which
      // the real joint refuses (REJECTED) for anything but a tiny step (found by milabot-sim).
      bus::store_u16(&r.payload[4], 0);
      r.read_reg = bus::reg::kStatus;
      r.read_len = bus::kJointStateBlockLen;
    } else if (m.command != 0) {
      r.op = bus::Op::kWriteRead;
      r.reg = bus::reg::kGripperCommand;
      r.len = bus::kGripperCommandBlockLen;
      r.payload[0] = m.command;
      const bool unlock = m.kind == ModuleKind::kFoot &&
                          m.command == static_cast<uint8_t>(bus::GripperCommand::kOpen);
      bus::store_u16(&r.payload[1], unlock ? bus::kUnlockMagic : 0);
      r.read_reg = bus::reg::kStatus;
      r.read_len = bus::kGripperStateBlockLen;
    } else {
      r.op = bus::Op::kRead;
      r.reg = bus::reg::kStatus;
      r.len = bus::kGripperStateBlockLen;
    }
    index[n++] = i;
  }
  if (n == 0) return;
  master_.run(transfers_, n);
  for (size_t k = 0; k < n; ++k) {
    Module& m = modules_[index[k]];
    const bus::Transfer& t = transfers_[k];
    if (t.result != Status::kOk) {
      ++failed_polls_;
      if (bus::is_wire_status(static_cast<uint8_t>(t.result))) {
        // The module answered and refused (e.g. a foot without unlock): alive, command dropped.
        m.failures = 0;
        if (t.request.op == bus::Op::kWriteRead && m.kind != ModuleKind::kJoint) {
          m.command = 0;
          ++refused_opens_;
        }
      } else if (++m.failures >= params_.lost_after) {
        m.link = Link::kAbsent;
      }
      continue;
    }
    m.failures = 0;
    if (m.kind == ModuleKind::kJoint) {
      parse_joint(m, t.response.payload);
    } else {
      parse_gripper(m, t.response.payload);
      if (t.request.op == bus::Op::kWriteRead) m.command = 0;  // delivered
    }
    if ((m.status & bus::status_flag::kReset) != 0) m.was_reset = true;
  }
}

void BusManager::joint(uint8_t index, JointReport* out) const {
  *out = JointReport();
  if (index >= kJointModules) return;
  const Module& m = modules_[index];
  out->present = m.link == Link::kOnline;
  out->position_rad = static_cast<float>(m.position) * 1e-4f;
  out->velocity_rad_s = static_cast<float>(m.velocity) * 1e-3f;
  out->current_a = static_cast<float>(m.current) * 1e-3f;
  out->fault_bits = m.fault_bits;
  out->tracking_fault = (m.fault_bits & kTrackingBits) != 0;
  // A latched tracking error alone may be recovered (realignment); any other bit, or FAULT mode
  // with no bit to say why, may not.
  out->hard_fault = (m.fault_bits & ~kTrackingBits) != 0 ||
                    (m.fault_bits == 0 && m.mode == static_cast<uint8_t>(bus::JointMode::kFault));
  out->was_reset = m.was_reset;
}

void BusManager::gripper_report(const Module& m, GripperReport* out) const {
  *out = GripperReport();
  out->present = m.link == Link::kOnline;
  out->state = out->present ? map_grip(m.grip_state) : GripState::kUnknown;
  out->fault_bits = m.fault_bits;
  out->was_reset = m.was_reset;
}

void BusManager::foot(uint8_t index, GripperReport* out) const {
  if (index >= bus::kFootCount) {
    *out = GripperReport();
    return;
  }
  gripper_report(modules_[kFootFirst + index], out);
}

void BusManager::carrier(uint8_t index, GripperReport* out) const {
  if (index >= bus::kCarrierCount) {
    *out = GripperReport();
    return;
  }
  gripper_report(modules_[kCarrierFirst + index], out);
}

void BusManager::set_joint_targets(const float target_rad[5]) {
  for (uint8_t j = 0; j < kJointModules; ++j) {
    modules_[j].target = to_units(target_rad[j]);
    modules_[j].target_valid = true;
  }
}

bool BusManager::command_foot(uint8_t index, bool open) {
  if (index >= bus::kFootCount) return false;
  Module& m = modules_[kFootFirst + index];
  if (open) {
    // The foot rule again, on the freshest polled state: the other foot closed and staying so.
    const Module& other = modules_[kFootFirst + (index == 0 ? 1 : 0)];
    if (other.link != Link::kOnline || other.was_reset || other.open_cmd ||
        map_grip(other.grip_state) != GripState::kClosed) {
      ++refused_opens_;
      return false;
    }
  }
  m.open_cmd = open;
  m.command = static_cast<uint8_t>(open ? bus::GripperCommand::kOpen : bus::GripperCommand::kClose);
  return true;
}

void BusManager::command_carrier(uint8_t index, bool open) {
  if (index >= bus::kCarrierCount) return;
  Module& m = modules_[kCarrierFirst + index];
  m.open_cmd = open;
  m.command = static_cast<uint8_t>(open ? bus::GripperCommand::kOpen : bus::GripperCommand::kClose);
}

void BusManager::clear_joint_faults(uint8_t index) {
  if (index < kJointModules) modules_[index].clear_pending = true;
}

void BusManager::clear_all_faults() {
  for (Module& m : modules_) m.clear_pending = true;
}

uint8_t BusManager::module_info(milabot_v1_ModuleInfo* out, uint8_t max) const {
  uint8_t n = 0;
  for (const Module& m : modules_) {
    if (n >= max) break;
    milabot_v1_ModuleInfo& info = out[n++];
    info.address = m.address;
    info.kind = static_cast<milabot_v1_ModuleKind>(m.kind);
    info.firmware_version = m.firmware_version;
    info.present = m.link == Link::kOnline;
  }
  return n;
}

}  // namespace master
}  // namespace milabot
