#include "software_robot.h"

#include <math.h>
#include <pb_decode.h>
#include <string.h>

#include "calibration.h"
#include "milabot/bus/registers.h"

namespace milabot {
namespace sim {

namespace {

// Output encoder count at each joint's zero (the magnet is mounted anywhere; the core knows).
uint16_t output_zero(uint8_t address) {
  return static_cast<uint16_t>((3000u + 2311u * (address - bus::kJointAddressBase)) % 16384u);
}

// Milliseconds since boot from the simulated clock (no wrap for 49 days, like millis()).
uint32_t now_ms_of(const hil::SimClock& clock) { return static_cast<uint32_t>(clock.elapsed() / 1000u); }

hil::ServoParams servo_params(gripper::Kind kind) {
  return kind == gripper::Kind::kFoot ? hil::feetech_foot_params() : hil::mg90s_carrier_params();
}

}  // namespace

void OsRandom::fill(uint8_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(device_() & 0xFFu);
}

// ---- Joint module ---------------------------------------------------------------------------

namespace {
hil::MotorPlantParams joint_plant(bool yaw) {
  hil::MotorPlantParams p = hil::gm3506_joint_plant();
  if (yaw) p.gravity_torque = 0.0;  // a yaw axis is vertical: no gravity load
  return p;
}
}  // namespace

JointModule::JointModule(uint8_t address, hil::SimClock& clock, const hil::SimClock& bus_clock,
                         bool yaw, double start_rad, uint32_t seed)
    : address_(address), clock_(clock), bus_clock_(bus_clock), plant_(joint_plant(yaw)),
      output_encoder_(0x1000u + seed), motor_encoder_(0x2000u + seed) {
  plant_.set_output_angle(start_rad);
  output_encoder_.attach(plant_.output_angle_ptr());
  output_encoder_.set_mounting(output_zero(address), 1);
  motor_encoder_.attach(plant_.rotor_angle_ptr());
  motor_encoder_.set_mounting(static_cast<uint16_t>(777u + 97u * seed),
                              plant_.params().sensor_sign);
  boot();
}

void JointModule::boot() {
  joint::JointParams params = joint::default_joint_params();
  params.output_zero_raw = output_zero(address_);
  slave_.reset();
  core_.reset();
  core_.emplace(params, output_encoder_, motor_encoder_, plant_, clock_, flash_);
  core_->boot();
  // The factory step: a module fresh from assembly aligns its motor once and keeps it in flash.
  if (core_->warnings() & joint::kWarnUncalibrated) core_->command(joint::Command::kCalibrate);
  slave_.emplace(address_, *core_);
  slave_->begin(0x4A000000u + address_ * 0x101u + boots_, kFirmwareVersion, now_ms_of(clock_));
  ++boots_;
  pending_ = false;
}

void JointModule::tick(uint32_t now_ms) {
  core_->tick();
  slave_->poll(now_ms);
  pending_ = false;
}

void JointModule::on_write(const uint8_t* data, size_t n) {
  slave_->on_receive(data, n);
  pending_ = n > 0;
  received_at_us_ = bus_clock_.elapsed();
}

size_t JointModule::on_read(uint8_t* data, size_t n) {
  // The main loop ran between the write and this read if the bus was busy long enough.
  if (pending_ && bus_clock_.elapsed() - received_at_us_ >= kServiceLatencyUs) {
    slave_->poll(now_ms_of(clock_));
    pending_ = false;
  }
  return slave_->on_request(data, n);
}

void JointModule::on_reset() { boot(); }

// ---- Gripper module -------------------------------------------------------------------------

GripperModule::GripperModule(uint8_t address, hil::SimClock& clock, const hil::SimClock& bus_clock,
                             uint32_t seed)
    : address_(address), kind_(gripper::kind_for_bus_address(address)), clock_(clock),
      bus_clock_(bus_clock), model_(servo_params(kind_), 0x5E000u + seed), output_(model_),
      pot_(model_) {
  // A calibrated module (its EEPROM holds the record measured at assembly), closed at power-up.
  cal_ = gripper::default_calibration(kind_);
  uint8_t record[gripper::kRecordSize];
  gripper::encode_record(cal_, record);
  eeprom_.write(gripper::kRecordOffset, record, sizeof record);
  model_.set_angle(model_.angle_for_us(cal_.closed_us));
  boot();
}

void GripperModule::boot() {
  slave_.reset();
  core_.reset();
  core_.emplace(kind_, clock_, output_, pot_, eeprom_);
  core_->begin();
  slave_.emplace(address_, *core_);
  slave_->begin(0x47000000u + address_ * 0x101u + boots_, kFirmwareVersion, now_ms_of(clock_));
  ++boots_;
  pending_ = false;
}

void GripperModule::tick(uint32_t now_ms) {
  core_->update();
  slave_->poll(now_ms);
  pending_ = false;
}

double GripperModule::opening() const {
  const double closed = model_.angle_for_us(cal_.closed_us);
  const double open = model_.angle_for_us(cal_.open_us);
  return (model_.angle_deg() - closed) / (open - closed);
}

void GripperModule::on_write(const uint8_t* data, size_t n) {
  slave_->receive(data, n);
  pending_ = n > 0;
  received_at_us_ = bus_clock_.elapsed();
}

size_t GripperModule::on_read(uint8_t* data, size_t n) {
  if (pending_ && bus_clock_.elapsed() - received_at_us_ >= kServiceLatencyUs) {
    slave_->poll(now_ms_of(clock_));
    pending_ = false;
  }
  return slave_->respond(data, n);
}

void GripperModule::on_reset() { boot(); }

// ---- Robot ----------------------------------------------------------------------------------

SoftwareRobot::SoftwareRobot(const RobotSetup& setup, hil::SimClock& clock, World& world,
                             size_t world_index)
    : setup_(setup), clock_(clock), world_(world), world_index_(world_index),
      bus_(&bus_clock_, 400000), master_(bus_), manager_(master_, master::BusManagerParams()),
      interpreter_(manager_, world.config().geometry, master::Calibration(),
                   master::InterpreterParams()),
      session_(interpreter_, hmac_, random_, manager_,
               [&]() {
                 master::SessionConfig c;
                 c.robot_id = setup_.id.c_str();
                 c.key = reinterpret_cast<const uint8_t*>(setup_.key.data());
                 c.key_len = setup_.key.size();
                 c.firmware_version = kFirmwareVersion;
                 c.telemetry_period_ms = setup_.telemetry_ms;
                 return c;
               }()),
      hub_(interpreter_), rx_(new milabot_v1_Envelope), rng_(setup.faults.seed) {
  // The robot stands where the world put it: its joints at that stance.
  const RobotBody& body = world_.robots()[world_index_];
  master::JointVector q;
  const master::IkStatus st =
      master::solve(world_.config().geometry, body.feet[0].frame, body.feet[1].frame, true,
                    master::JointVector(), &q);
  (void)st;  // an impossible stance leaves the joints at zero; the master then refuses the job
  for (int j = 0; j < 5; ++j) {
    const uint8_t addr = static_cast<uint8_t>(bus::kJointAddressBase + j);
    joints_[j].reset(new JointModule(addr, clock_, bus_clock_, j == 0 || j == 4, q.q[j],
                                     setup.faults.seed * 16u + static_cast<uint32_t>(j)));
    bus_.attach(addr, joints_[j].get());
  }
  for (int g = 0; g < 5; ++g) {
    const uint8_t addr = static_cast<uint8_t>(
        g < 2 ? bus::kFootAddressBase + g : bus::kCarrierAddressBase + (g - 2));
    grippers_[g].reset(
        new GripperModule(addr, clock_, bus_clock_, setup.faults.seed * 16u + 8u + g));
    bus_.attach(addr, grippers_[g].get());
  }
  hub_.add(&session_);
  interpreter_.set_events(&hub_);
  found_ = manager_.scan();
}

master::JointVector SoftwareRobot::joint_angles() const {
  master::JointVector q;
  for (int j = 0; j < 5; ++j) q.q[j] = static_cast<float>(joints_[j]->angle());
  return q;
}

void SoftwareRobot::advance_physics(double dt_s) {
  for (auto& j : joints_) j->advance(dt_s);
  for (auto& g : grippers_) g->advance(dt_s);
}

bool SoftwareRobot::busy() const {
  using S = master::Interpreter::State;
  switch (interpreter_.state()) {
    case S::kIdle:
    case S::kHolding:
    case S::kFault:
    case S::kWaitSync:
      return false;
    default:
      return true;
  }
}

const SoftwareRobot::StepInfo* SoftwareRobot::current_step() const {
  const uint32_t id = interpreter_.current_step_id();
  if (id == 0) return nullptr;
  auto it = steps_.find({interpreter_.job_id(), id});
  return it == steps_.end() ? nullptr : &it->second;
}

void SoftwareRobot::watch_grippers(double now_s) {
  // Hysteresis: closed below 15 % of the travel, open above 50 %.
  for (int g = 0; g < 5; ++g) {
    const double o = grippers_[g]->opening();
    if (closed_[g] && o > 0.5) {
      closed_[g] = false;
      if (g < 2) {
        world_.foot_opened(world_index_, g, now_s);
      } else {
        World::PlaceIntent intent;
        const StepInfo* s = current_step();
        if (s != nullptr && s->action == milabot_v1_Step_place_tag &&
            s->carrier == static_cast<uint32_t>(g - 1)) {
          intent.valid = true;
          intent.origin = s->origin;
          intent.rotation = s->rotation;
          intent.block_id = s->block_id;
          intent.job_id = interpreter_.job_id();
          intent.step_id = interpreter_.current_step_id();
        }
        world_.carrier_opened(world_index_, g - 2, intent, now_s);
      }
    } else if (!closed_[g] && o < 0.15) {
      closed_[g] = true;
      if (g < 2) {
        world_.foot_closed(world_index_, g, now_s);
      } else {
        const StepInfo* s = current_step();
        const bool pick = s != nullptr && s->action == milabot_v1_Step_pick_tag &&
                          s->carrier == static_cast<uint32_t>(g - 1);
        world_.carrier_closed(world_index_, g - 2, pick ? s->block_id : 0, now_s);
      }
    }
  }
}

void SoftwareRobot::inject_faults(uint32_t now_ms) {
  const FaultConfig& f = setup_.faults;
  if (stuck_until_ms_ != 0 && now_ms >= stuck_until_ms_) {
    bus_.set_stuck(false);
    stuck_until_ms_ = 0;
  }
  // Per-transaction faults: one draw per module and poll cycle (each module has one transaction
  // of each kind per cycle).
  if (f.nack > 0.0 || f.corrupt > 0.0) {
    for (int m = 0; m < bus::kModuleCount; ++m) {
      const uint8_t addr = static_cast<uint8_t>(
          m < 5 ? bus::kJointAddressBase + m
                : (m < 7 ? bus::kFootAddressBase + (m - 5) : bus::kCarrierAddressBase + (m - 7)));
      if (f.nack > 0.0 && uniform() < 2.0 * f.nack) {
        bus_.nack(addr, 1);
        ++injected_.nacks;
      }
      if (f.corrupt > 0.0 && uniform() < 2.0 * f.corrupt) {
        if (uniform() < 0.5) {
          bus_.corrupt_write(addr, 1);
        } else {
          bus_.corrupt_read(addr, 1);
        }
        ++injected_.corruptions;
      }
    }
  }
  const double per_cycle = 1.0 / 6000.0;  // a 10 ms cycle is 1/6000 of a minute
  if (f.stuck_per_min > 0.0 && stuck_until_ms_ == 0 && uniform() < f.stuck_per_min * per_cycle) {
    bus_.set_stuck(true);
    stuck_until_ms_ = now_ms + (f.stuck_ms > 0 ? f.stuck_ms : 1);
    ++injected_.stucks;
  }
  if (f.reset_per_min > 0.0 && uniform() < f.reset_per_min * per_cycle) {
    const int m = static_cast<int>(uniform() * 10.0) % 10;
    const uint8_t addr = static_cast<uint8_t>(
        m < 5 ? bus::kJointAddressBase + m
              : (m < 7 ? bus::kFootAddressBase + (m - 5) : bus::kCarrierAddressBase + (m - 7)));
    bus_.reset(addr);
    ++injected_.resets;
  }
  if (f.drop_per_min > 0.0 && transport_ != nullptr && uniform() < f.drop_per_min * per_cycle) {
    ++injected_.drops;
    if (drop_handler_ != nullptr) drop_handler_(drop_context_);
  }
}

void SoftwareRobot::tick() {
  const uint32_t now_ms = now_ms_of(clock_);
  const double now_s = clock_.seconds();
  for (auto& j : joints_) j->tick(now_ms);
  for (auto& g : grippers_) g->tick(now_ms);
  world_.update_pose(world_index_, joint_angles(), now_s);
  watch_grippers(now_s);
  if (++ms_ >= master::BusManagerParams().poll_period_ms) {
    ms_ = 0;
    inject_faults(now_ms);
    manager_.poll(now_ms);
    interpreter_.tick(now_ms);
    hub_.update();
    session_.tick(now_ms);
  }
}

void SoftwareRobot::host_connected(master::Transport& transport) {
  transport_ = &transport;
  session_.connect(transport, now_ms_of(clock_));
  hub_.update();
}

void SoftwareRobot::host_disconnected() {
  transport_ = nullptr;
  session_.disconnect();
  hub_.update();
}

void SoftwareRobot::host_message(const uint8_t* data, size_t n) {
  // Note the steps of every job chunk (the world needs the block and place of the running step).
  if (n <= master::kMaxMessageSize) {
    *rx_ = milabot_v1_Envelope_init_zero;
    pb_istream_t in = pb_istream_from_buffer(data, n);
    if (pb_decode(&in, milabot_v1_Envelope_fields, rx_.get()) &&
        rx_->which_body == milabot_v1_Envelope_job_tag) {
      const milabot_v1_Job& job = rx_->body.job;
      for (pb_size_t i = 0; i < job.steps_count; ++i) {
        const milabot_v1_Step& s = job.steps[i];
        StepInfo info;
        info.action = s.which_action;
        if (s.which_action == milabot_v1_Step_pick_tag) {
          info.carrier = s.action.pick.carrier;
          info.block_id = s.action.pick.block_id;
        } else if (s.which_action == milabot_v1_Step_place_tag) {
          info.carrier = s.action.place.carrier;
          info.block_id = s.action.place.block_id;
          info.origin = {s.action.place.origin.x, s.action.place.origin.y,
                         s.action.place.origin.z};
          info.rotation = s.action.place.rotation;
        }
        steps_[{job.job_id, s.id}] = info;
      }
    }
  }
  session_.receive(data, n, now_ms_of(clock_));
  hub_.update();
}

}  // namespace sim
}  // namespace milabot
