// Swings that used to stop the 4x4x4 cube on the software robot (real joint cores: they follow a
// streamed setpoint within 0.6 rad/s and 3 rad/s^2 and refuse a target past their +-2.8 rad soft
// limits). Each replays the stance and steps of the cube's plan where the master faulted:
//   * placing block 1 (2x4x2 at (12,12,0)) from foot B at (13,11) with leg A behind it at (13,7):
//     leg A had to come half a turn round foot B; the master swung it in a line over foot B (the
//     joint-space path between the waypoints either side went through the floor, 0.38 m below
//     it), at 0.8 rad/s peak (the joints lag at 0.6 and trip the 0.35 rad deviation check), and
//     then asked foot B's yaw joint for -pi (past the joint's soft limit): FAIL_TRACKING;
//   * a pick over foot B at d = 2 (foot B's yaw joint to 2.82 rad, past its limit);
//   * a turn of leg A whose yaw joint is a quarter turn wound: the landing yaw is half a turn from
//     the foot's, and wrapping chose the way round that winds the yaw joint past its limit
//     (FAIL_UNREACHABLE).
#include <gtest/gtest.h>
#include <math.h>

#include "host_harness.h"
#include "simulation.h"

namespace milabot {
namespace sim_test {
namespace {

constexpr auto A = milabot_v1_Foot_FOOT_A;
constexpr auto B = milabot_v1_Foot_FOOT_B;
const std::string kKey = "0123456789abcdef";

sim::WorldSpec cube_world() {
  sim::WorldSpec w;
  for (uint32_t id = 1; id <= 2; ++id) {
    sim::BlockSpec b;
    b.id = id;
    b.type = "4x2x2";
    b.sx = 2;
    b.sy = 4;
    b.layers = 2;
    w.stock.push_back(b);
  }
  w.feeds.push_back({"feed1", {12, 9, 0}});
  w.robots.push_back({"r1", {13, 7, 0}, {13, 11, 0}});
  return w;
}

struct Outcome {
  bool done = false;
  int realignments = 0;
  float peak_yaw = 0.0f;       // largest |yaw joint| (true angle, either yaw)
  double lowest_sole = 1e9;    // lowest sole of a foot in the air (m, world z)
  std::string failure;
};

Outcome run(sim::Simulation& s, const Program& p) {
  Host host(s, 0, kKey);
  EXPECT_TRUE(host.connect());
  Outcome r;
  EXPECT_EQ(host.send_chunk(p, 1, 0, p.steps().size(), true), milabot_v1_ErrorCode_ERROR_NONE);
  const double end = s.time_s() + 400.0;
  while (s.time_s() < end) {
    s.step();
    const master::JointVector q = s.robot(0).joint_angles();
    r.peak_yaw = fmaxf(r.peak_yaw, fmaxf(fabsf(q.q[master::kYawA]), fabsf(q.q[master::kYawB])));
    for (const sim::FootBody& f : s.world().robots()[0].feet) {
      if (!f.attached) r.lowest_sole = fmin(r.lowest_sole, f.frame.z);
    }
    const auto st = s.robot(0).interpreter().state();
    if (st == master::Interpreter::State::kFault) break;
    if (st == master::Interpreter::State::kIdle) {
      r.done = true;
      break;
    }
  }
  for (const auto& e : host.received) {
    if (e.which_body != milabot_v1_Envelope_step_event_tag) continue;
    if (e.body.step_event.kind == milabot_v1_StepEventKind_STEP_REALIGNING) ++r.realignments;
    if (e.body.step_event.kind == milabot_v1_StepEventKind_STEP_FAILED) {
      r.failure = "step " + std::to_string(e.body.step_event.step_id) + " failed, reason " +
                  std::to_string(e.body.step_event.reason);
    }
  }
  return r;
}

sim::SimOptions options() {
  sim::SimOptions o;
  o.key = kKey;
  o.telemetry_ms = 500;
  return o;
}

TEST(SimExcursions, APlaceBehindTheAnchoredFootSwivelsRoundItWithinTheJointLimits) {
  sim::Simulation s(cube_world(), options());
  Program p(pose(vec(13, 7, 0), vec(13, 11, 0), milabot_v1_Heading_HEADING_MINUS_Y, B));
  p.release(A);
  p.pick(1, 1, vec(12, 9, 0));
  p.place(1, 1, vec(12, 12, 0), 0, vec(2, 4, 2));
  p.grip(A);
  const Outcome r = run(s, p);
  ASSERT_TRUE(r.done) << r.failure;
  EXPECT_EQ(r.realignments, 0);
  EXPECT_LE(r.peak_yaw, 2.8f);
  EXPECT_GE(r.lowest_sole, -1e-3);  // never through the floor
  ASSERT_EQ(s.world().placed().size(), 1u);
  const sim::PlacedBlock& b = s.world().placed()[0];
  EXPECT_EQ(b.origin, (sim::Cell{12, 12, 0}));
  EXPECT_TRUE(b.as_commanded);
  // Foot A is back where it was and grips; so does foot B.
  const sim::RobotBody& body = s.world().robots()[0];
  EXPECT_TRUE(body.feet[0].attached);
  EXPECT_EQ(body.feet[0].vertex, (sim::Cell{13, 7, 0}));
  EXPECT_TRUE(body.feet[1].attached);
  EXPECT_EQ(body.feet[1].vertex, (sim::Cell{13, 11, 0}));
}

TEST(SimExcursions, APickOverTheAnchoredFootReindexesItForRoomFirst) {
  sim::WorldSpec w = cube_world();
  w.feeds[0].cell = {17, 10, 0};
  w.robots[0] = {"r1", {18, 7, 0}, {18, 9, 0}};
  sim::Simulation s(w, options());
  Program p(pose(vec(18, 7, 0), vec(18, 9, 0), milabot_v1_Heading_HEADING_MINUS_Y, B));
  p.release(A);
  p.pick(1, 2, vec(17, 10, 0));
  p.pick(2, 1, vec(17, 10, 0));
  p.grip(A);
  const Outcome r = run(s, p);
  ASSERT_TRUE(r.done) << r.failure;
  EXPECT_EQ(r.realignments, 0);
  EXPECT_LE(r.peak_yaw, 2.8f);
  EXPECT_GE(r.lowest_sole, -1e-3);
  const sim::RobotBody& body = s.world().robots()[0];
  ASSERT_TRUE(body.carriers[0].has_value());
  ASSERT_TRUE(body.carriers[1].has_value());
  EXPECT_EQ(body.carriers[0]->id, 2u);
  EXPECT_EQ(body.carriers[1]->id, 1u);
  EXPECT_EQ(body.feet[0].vertex, (sim::Cell{18, 7, 0}));
  EXPECT_EQ(body.feet[1].vertex, (sim::Cell{18, 9, 0}));
}

TEST(SimMoves, ATurnOfAWoundLegUnwindsItsYawJointTheShortWay) {
  sim::Simulation s(cube_world(), options());
  Program p(pose(vec(13, 7, 0), vec(13, 11, 0), milabot_v1_Heading_HEADING_MINUS_Y, B));
  // As the cube's steps 34-41: foot B turns about A (A's yaw joint winds a quarter turn), steps
  // back half a step, then leg A turns about B.
  p.release(B);
  p.move(milabot_v1_MoveKind_MOVE_TURN_RIGHT, B, vec(17, 7, 0), milabot_v1_Heading_HEADING_PLUS_X);
  p.grip(B);
  p.release(B);
  p.move(milabot_v1_MoveKind_MOVE_STEP_HALF, B, vec(16, 7, 0), milabot_v1_Heading_HEADING_PLUS_X);
  p.grip(B);
  p.release(A);
  p.move(milabot_v1_MoveKind_MOVE_TURN_RIGHT, A, vec(16, 10, 0), milabot_v1_Heading_HEADING_PLUS_Y);
  p.grip(A);
  const Outcome r = run(s, p);
  ASSERT_TRUE(r.done) << r.failure;
  EXPECT_EQ(r.realignments, 0);
  EXPECT_LE(r.peak_yaw, 2.8f);
  const sim::RobotBody& body = s.world().robots()[0];
  EXPECT_EQ(body.feet[0].vertex, (sim::Cell{16, 10, 0}));
  EXPECT_EQ(body.feet[1].vertex, (sim::Cell{16, 7, 0}));
  EXPECT_TRUE(body.feet[0].attached);
  EXPECT_TRUE(body.feet[1].attached);
}

}  // namespace
}  // namespace sim_test
}  // namespace milabot
