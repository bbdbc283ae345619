// The master under test on a simulated robot: fake register-level modules on the simulated I2C
// bus, the real BusMaster, BusManager, Interpreter and Session, one 10 ms cycle per tick().
#ifndef MILABOT_TESTS_MASTER_RIG_H
#define MILABOT_TESTS_MASTER_RIG_H

#include <math.h>
#include <pb_decode.h>
#include <pb_encode.h>
#include <string.h>

#include <vector>

#include "bus_manager.h"
#include "fake_modules.h"
#include "hmac.h"
#include "i2c_bus.h"
#include "interpreter.h"
#include "kinematics.h"
#include "milabot.pb.h"
#include "pb_builders.h"
#include "session.h"
#include "sim_clock.h"

namespace milabot {
namespace test {

// Deterministic nonces (a counter-seeded xorshift), different for every call.
class TestRandom final : public master::Random {
 public:
  explicit TestRandom(uint32_t seed = 12345) : s_(seed) {}
  void fill(uint8_t* out, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      s_ ^= s_ << 13;
      s_ ^= s_ >> 17;
      s_ ^= s_ << 5;
      out[i] = static_cast<uint8_t>(s_ >> 24);
    }
  }

 private:
  uint32_t s_;
};

// Records every message the robot sends, decoded.
class CaptureTransport final : public master::Transport {
 public:
  bool send(const uint8_t* data, size_t n) override {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    pb_istream_t in = pb_istream_from_buffer(data, n);
    if (!pb_decode(&in, milabot_v1_Envelope_fields, &env)) ++undecodable;
    sent.push_back(env);
    return true;
  }
  void close() override { ++closes; }
  std::vector<milabot_v1_Envelope> sent;
  int undecodable = 0;
  int closes = 0;
};

inline std::vector<uint8_t> encode(const milabot_v1_Envelope& env) {
  std::vector<uint8_t> buf(master::kMaxMessageSize + 64);
  pb_ostream_t out = pb_ostream_from_buffer(buf.data(), buf.size());
  if (!pb_encode(&out, milabot_v1_Envelope_fields, &env)) return {};
  buf.resize(out.bytes_written);
  return buf;
}

using pb_builders::pose;
using pb_builders::vec;

inline milabot_v1_Step grip_step(uint32_t id, milabot_v1_Foot f) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_grip_tag;
  s.action.grip.foot = f;
  return s;
}
inline milabot_v1_Step release_step(uint32_t id, milabot_v1_Foot f) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_release_tag;
  s.action.release.foot = f;
  return s;
}
inline milabot_v1_Step move_step(uint32_t id, milabot_v1_MoveKind kind, milabot_v1_Foot f,
                                 milabot_v1_Vec3i target, milabot_v1_Heading h) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_move_tag;
  s.action.move.kind = kind;
  s.action.move.swing_foot = f;
  s.action.move.has_target = true;
  s.action.move.target = target;
  s.action.move.heading = h;
  return s;
}
inline milabot_v1_Step carrier_step(uint32_t id, bool pick, uint32_t carrier) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  if (pick) {
    s.which_action = milabot_v1_Step_pick_tag;
    s.action.pick.carrier = carrier;
  } else {
    s.which_action = milabot_v1_Step_place_tag;
    s.action.place.carrier = carrier;
  }
  return s;
}
inline milabot_v1_Step stomp_step(uint32_t id, milabot_v1_Foot f) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_stomp_tag;
  s.action.stomp.foot = f;
  return s;
}
inline milabot_v1_Step sync_step(uint32_t id, uint32_t token) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_wait_sync_tag;
  s.action.wait_sync.token = token;
  s.action.wait_sync.parties = 2;
  return s;
}
inline milabot_v1_Step home_step(uint32_t id) {
  milabot_v1_Step s = milabot_v1_Step_init_zero;
  s.id = id;
  s.which_action = milabot_v1_Step_home_tag;
  return s;
}

// Standard start: foot A at (0,0,0), foot B two voxels ahead along +x, A anchored.
inline milabot_v1_Pose standard_start() {
  return pose(vec(0, 0, 0), vec(2, 0, 0), milabot_v1_Heading_HEADING_PLUS_X,
              milabot_v1_Foot_FOOT_A);
}

class Rig : public master::StepEventSink {
 public:
  explicit Rig(const milabot_v1_Pose& start = standard_start(), const uint8_t* key = nullptr,
               size_t key_len = 0)
      : bus_(&clock_),
        joints_{FakeJoint(0x10), FakeJoint(0x11), FakeJoint(0x12), FakeJoint(0x13),
                FakeJoint(0x14)},
        feet_{FakeGripper(0x20, bus::ModuleKind::kFoot), FakeGripper(0x21, bus::ModuleKind::kFoot)},
        carriers_{FakeGripper(0x28, bus::ModuleKind::kCarrier),
                  FakeGripper(0x29, bus::ModuleKind::kCarrier),
                  FakeGripper(0x2A, bus::ModuleKind::kCarrier)},
        monitor_(&feet_[0], &feet_[1]),
        master_(bus_),
        manager_(master_, master::BusManagerParams()),
        interpreter_(manager_, master::Geometry(), master::Calibration(),
                     master::InterpreterParams()) {
    for (auto& j : joints_) bus_.attach(j.regs().address(), &j);
    for (auto& f : feet_) {
      bus_.attach(f.regs().address(), &f);
      f.monitor = &monitor_;
    }
    for (auto& c : carriers_) bus_.attach(c.regs().address(), &c);
    place_joints(start);
    interpreter_.set_events(this);
    found = manager_.scan();
    (void)key;
    (void)key_len;
  }

  // Puts the fake joints where the stance of `p` needs them (the robot stands there).
  void place_joints(const milabot_v1_Pose& p) {
    master::Geometry g;
    const float dx = static_cast<float>(p.foot_b.x - p.foot_a.x);
    const float dy = static_cast<float>(p.foot_b.y - p.foot_a.y);
    const float beta = master::round_quarter(atan2f(dy, dx));
    master::JointVector q;
    master::solve(g, master::lattice_foot(g, p.foot_a.x, p.foot_a.y, p.foot_a.z, beta),
                  master::lattice_foot(g, p.foot_b.x, p.foot_b.y, p.foot_b.z,
                                       master::wrap_angle(beta + master::kPi)),
                  true, master::JointVector(), &q);
    for (int j = 0; j < 5; ++j) joints_[j].set_position(q.q[j]);
  }

  void on_step_event(const milabot_v1_StepEvent& e) override { events.push_back(e); }

  // One 10 ms cycle: physics, poll, interpreter.
  void tick() {
    clock_.advance_us(10000);
    now_ms_ += 10;
    for (auto& j : joints_) {
      j.set_time(now_ms_);
      j.step(10);
    }
    for (auto& f : feet_) {
      f.set_time(now_ms_);
      f.step(10);
    }
    for (auto& c : carriers_) {
      c.set_time(now_ms_);
      c.step(10);
    }
    manager_.poll(now_ms_);
    interpreter_.tick(now_ms_);
    monitor_.check();
    if (after_tick) after_tick();
  }
  void run_ms(uint32_t ms) {
    for (uint32_t t = 0; t < ms; t += 10) tick();
  }
  // Runs until the interpreter is idle or faulted (or the time runs out); true if idle.
  bool run_until_idle(uint32_t max_ms = 600000) {
    for (uint32_t t = 0; t < max_ms; t += 10) {
      tick();
      if (interpreter_.state() == master::Interpreter::State::kIdle) return true;
      if (interpreter_.state() == master::Interpreter::State::kFault) return false;
    }
    return false;
  }

  milabot_v1_ErrorCode submit(uint32_t job_id, const std::vector<milabot_v1_Step>& steps,
                              bool last, const milabot_v1_Pose* start = nullptr) {
    milabot_v1_Job job = milabot_v1_Job_init_zero;
    job.job_id = job_id;
    if (start != nullptr) {
      job.has_start = true;
      job.start = *start;
    }
    job.steps_count = static_cast<pb_size_t>(steps.size());
    for (size_t i = 0; i < steps.size(); ++i) job.steps[i] = steps[i];
    job.last_chunk = last;
    const char* detail = "";
    return interpreter_.accept_job(job, now_ms_, &detail);
  }

  // The job most fault tests run: from the standard start, foot B one full step forward
  // (release B, move B to (4,0,0), grip B). Returns once the swing is under way (kMove).
  void start_one_step_forward() {
    const milabot_v1_Pose start = standard_start();
    ASSERT_EQ(submit(1,
                     {release_step(1, milabot_v1_Foot_FOOT_B),
                      move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, milabot_v1_Foot_FOOT_B,
                                vec(4, 0, 0), milabot_v1_Heading_HEADING_PLUS_X),
                      grip_step(3, milabot_v1_Foot_FOOT_B)},
                     true, &start),
              milabot_v1_ErrorCode_ERROR_NONE);
    for (int ticks = 0; interpreter_.state() != master::Interpreter::State::kMove && ticks < 2000;
         ++ticks) {
      tick();
    }
    ASSERT_EQ(interpreter_.state(), master::Interpreter::State::kMove);
  }

  std::vector<uint32_t> done_ids() const {
    std::vector<uint32_t> ids;
    for (const auto& e : events) {
      if (e.kind == milabot_v1_StepEventKind_STEP_DONE) ids.push_back(e.step_id);
    }
    return ids;
  }
  int count_events(milabot_v1_StepEventKind kind) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind ? 1 : 0;
    return n;
  }

  uint32_t now_ms() const { return now_ms_; }

  hil::SimClock clock_;
  hil::SimI2cBus bus_;
  FakeJoint joints_[5];
  FakeGripper feet_[2];
  FakeGripper carriers_[3];
  FootRuleMonitor monitor_;
  bus::BusMaster master_;
  master::BusManager manager_;
  master::Interpreter interpreter_;
  std::vector<milabot_v1_StepEvent> events;
  uint8_t found = 0;
  uint32_t now_ms_ = 0;
  void (*after_tick)() = nullptr;
};

}  // namespace test
}  // namespace milabot

#endif  // MILABOT_TESTS_MASTER_RIG_H
