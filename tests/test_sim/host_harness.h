// An in-process host for the C++ end-to-end tests: authenticates to a software robot's real
// Session with the pre-shared key, sends a program as job chunks within the robot's window, and
// records what the robot says. The network is left out (the Python e2e tests go through the
// WebSocket with the real host client); everything from the Envelope bytes down is the product.
#ifndef MILABOT_TESTS_SIM_HOST_HARNESS_H
#define MILABOT_TESTS_SIM_HOST_HARNESS_H

#include <pb_decode.h>
#include <pb_encode.h>
#include <string.h>

#include <string>
#include <vector>

#include "hmac.h"
#include "milabot.pb.h"
#include "pb_builders.h"
#include "simulation.h"

namespace milabot {
namespace sim_test {

using pb_builders::pose;
using pb_builders::vec;

// Builds a program step by step (ids from 1).
class Program {
 public:
  explicit Program(const milabot_v1_Pose& start) : start_(start) {}
  milabot_v1_Step& add(pb_size_t tag) {
    milabot_v1_Step s = milabot_v1_Step_init_zero;
    s.id = static_cast<uint32_t>(steps_.size() + 1);
    s.which_action = tag;
    steps_.push_back(s);
    return steps_.back();
  }
  void release(milabot_v1_Foot f) { add(milabot_v1_Step_release_tag).action.release.foot = f; }
  void grip(milabot_v1_Foot f) { add(milabot_v1_Step_grip_tag).action.grip.foot = f; }
  void move(milabot_v1_MoveKind kind, milabot_v1_Foot f, milabot_v1_Vec3i t, milabot_v1_Heading h) {
    milabot_v1_Step& s = add(milabot_v1_Step_move_tag);
    s.action.move.kind = kind;
    s.action.move.swing_foot = f;
    s.action.move.has_target = true;
    s.action.move.target = t;
    s.action.move.heading = h;
  }
  void pick(uint32_t carrier, uint32_t block, milabot_v1_Vec3i feed) {
    milabot_v1_Step& s = add(milabot_v1_Step_pick_tag);
    s.action.pick.carrier = carrier;
    s.action.pick.block_id = block;
    s.action.pick.has_feed = true;
    s.action.pick.feed = feed;
  }
  // `size`: the block's extent after rotation (docs/steps.md); all zero leaves it out.
  void place(uint32_t carrier, uint32_t block, milabot_v1_Vec3i origin, uint32_t rotation,
             milabot_v1_Vec3i size = vec(0, 0, 0)) {
    milabot_v1_Step& s = add(milabot_v1_Step_place_tag);
    s.action.place.carrier = carrier;
    s.action.place.block_id = block;
    s.action.place.has_origin = true;
    s.action.place.origin = origin;
    s.action.place.rotation = rotation;
    s.action.place.has_size = size.x != 0 || size.y != 0 || size.z != 0;
    s.action.place.size = size;
  }
  const milabot_v1_Pose& start() const { return start_; }
  const std::vector<milabot_v1_Step>& steps() const { return steps_; }

 private:
  milabot_v1_Pose start_;
  std::vector<milabot_v1_Step> steps_;
};

class Host final : public master::Transport {
 public:
  Host(sim::Simulation& s, size_t robot, std::string key) : sim_(s), robot_(robot), key_(key) {}

  bool send(const uint8_t* data, size_t n) override {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    pb_istream_t in = pb_istream_from_buffer(data, n);
    if (!pb_decode(&in, milabot_v1_Envelope_fields, &env)) ++undecodable;
    received.push_back(env);
    return true;
  }
  void close() override { ++closes; }

  sim::SoftwareRobot& robot() { return sim_.robot(robot_); }

  // Connects and answers the Hello; true when the robot accepted and proved the key.
  bool connect() {
    tx_seq_ = 0;
    received.clear();
    robot().host_connected(*this);
    if (received.empty() || received.back().which_body != milabot_v1_Envelope_hello_tag) {
      return false;
    }
    const milabot_v1_Hello hello = received.back().body.hello;
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    env.which_body = milabot_v1_Envelope_auth_response_tag;
    for (size_t i = 0; i < 16; ++i) env.body.auth_response.client_nonce[i] = static_cast<uint8_t>(i * 7);
    static const char kLabel[] = "milabot-auth-v1";
    const master::ByteSpan parts[3] = {{reinterpret_cast<const uint8_t*>(kLabel), 15},
                                       {hello.nonce, 16},
                                       {env.body.auth_response.client_nonce, 16}};
    master::MbedTlsHmac hmac;
    hmac.sha256(reinterpret_cast<const uint8_t*>(key_.data()), key_.size(), parts, 3,
                env.body.auth_response.mac);
    deliver(env);
    for (const auto& e : received) {
      if (e.which_body == milabot_v1_Envelope_auth_result_tag) return e.body.auth_result.ok;
    }
    return false;
  }
  void disconnect() { robot().host_disconnected(); }

  void deliver(milabot_v1_Envelope& env) {
    env.seq = ++tx_seq_;
    std::vector<uint8_t> buf(master::kMaxMessageSize + 16);
    pb_ostream_t out = pb_ostream_from_buffer(buf.data(), buf.size());
    if (!pb_encode(&out, milabot_v1_Envelope_fields, &env)) return;
    robot().host_message(buf.data(), out.bytes_written);
  }

  void command(milabot_v1_CommandKind kind, uint32_t argument = 0) {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    env.which_body = milabot_v1_Envelope_command_tag;
    env.body.command.kind = kind;
    env.body.command.argument = argument;
    deliver(env);
  }

  // Sends steps [from, to) of `program` as one chunk of job `job_id` (the start pose on the
  // first chunk). Returns the error code of the answer (ERROR_NONE on a Status).
  milabot_v1_ErrorCode send_chunk(const Program& program, uint32_t job_id, size_t from, size_t to,
                                  bool first) {
    auto env = std::make_unique<milabot_v1_Envelope>();
    *env = milabot_v1_Envelope_init_zero;
    env->which_body = milabot_v1_Envelope_job_tag;
    milabot_v1_Job& job = env->body.job;
    job.job_id = job_id;
    if (first) {
      job.has_start = true;
      job.start = program.start();
    }
    for (size_t i = from; i < to; ++i) job.steps[job.steps_count++] = program.steps()[i];
    job.last_chunk = to == program.steps().size();
    const size_t before = received.size();
    deliver(*env);
    for (size_t i = before; i < received.size(); ++i) {
      if (received[i].which_body == milabot_v1_Envelope_error_tag) return received[i].body.error.code;
    }
    return milabot_v1_ErrorCode_ERROR_NONE;
  }

  const milabot_v1_Status* last_status() const {
    for (auto it = received.rbegin(); it != received.rend(); ++it) {
      if (it->which_body == milabot_v1_Envelope_status_tag) return &it->body.status;
    }
    return nullptr;
  }

  std::vector<milabot_v1_Envelope> received;
  int undecodable = 0;
  int closes = 0;

 private:
  sim::Simulation& sim_;
  size_t robot_;
  std::string key_;
  uint32_t tx_seq_ = 0;
};

// Runs a whole program on robot `host`: chunks of 32 steps kept within the robot's window, until
// the robot is idle with the job done (true) or faulted / out of time (false).
inline bool run_program(sim::Simulation& s, Host& host, const Program& p, uint32_t job_id,
                        double max_s) {
  size_t sent = 0;
  bool first = true;
  const double end = s.time_s() + max_s;
  while (s.time_s() < end) {
    if (sent < p.steps().size()) {
      const master::Interpreter& in = host.robot().interpreter();
      if (first || in.queued_steps() + 32 <= master::kQueueCapacity) {
        const size_t to = sent + 32 < p.steps().size() ? sent + 32 : p.steps().size();
        if (host.send_chunk(p, job_id, sent, to, first) != milabot_v1_ErrorCode_ERROR_NONE) {
          return false;
        }
        sent = to;
        first = false;
      }
    }
    for (int k = 0; k < 10; ++k) s.step();
    const auto st = host.robot().interpreter().state();
    if (st == master::Interpreter::State::kFault) return false;
    if (sent == p.steps().size() && st == master::Interpreter::State::kIdle) return true;
  }
  return false;
}

}  // namespace sim_test
}  // namespace milabot

#endif  // MILABOT_TESTS_SIM_HOST_HARNESS_H
