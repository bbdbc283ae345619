// Inverse kinematics and swing planning of the five-joint inchworm.
#include <gtest/gtest.h>
#include <math.h>
#include <stdlib.h>

#include <fstream>
#include <sstream>
#include <string>

#include "../../firmware/joint_module/core/joint_params.h"
#include "kinematics.h"
#include "motion.h"

namespace milabot {
namespace master {
namespace {

Geometry g;

void expect_flat_stance(const FootFrame& a, const FootFrame& b, bool anchored_a) {
  JointVector q;
  ASSERT_EQ(solve(g, a, b, anchored_a, JointVector(), &q), IkStatus::kOk);
  // Both soles flat: the pitch angles add up to half a turn.
  EXPECT_NEAR(fabsf(q.q[kPitchA] + q.q[kPitchMid] + q.q[kPitchB]), kPi, 1e-4f);
  FootFrame fb;
  forward(g, a, q, &fb);
  EXPECT_NEAR(fb.x, b.x, 1e-4f);
  EXPECT_NEAR(fb.y, b.y, 1e-4f);
  EXPECT_NEAR(fb.z, b.z, 1e-4f);
  EXPECT_NEAR(wrap_angle(fb.yaw - b.yaw), 0.0f, 1e-4f);
}

TEST(Kinematics, StanceTwoVoxelsApartIsSymmetric) {
  const FootFrame a = lattice_foot(g, 0, 0, 0, 0.0f);
  const FootFrame b = lattice_foot(g, 2, 0, 0, kPi);
  JointVector q;
  ASSERT_EQ(solve(g, a, b, true, JointVector(), &q), IkStatus::kOk);
  // r = 130 mm between the ankles; links 140 + 140: law of cosines by hand.
  const float bend = kPi - acosf((2 * 0.14f * 0.14f - 0.13f * 0.13f) / (2 * 0.14f * 0.14f));
  EXPECT_NEAR(q.q[kPitchMid], bend, 1e-4f);
  EXPECT_NEAR(q.q[kPitchA], q.q[kPitchB], 1e-4f);
  EXPECT_NEAR(q.q[kYawA], 0.0f, 1e-5f);
  EXPECT_NEAR(q.q[kYawB], 0.0f, 1e-5f);
  expect_flat_stance(a, b, true);
}

TEST(Kinematics, EveryAllowedStanceSolvesAndRoundTrips) {
  // docs/robot-model.md: d in {2,3,4} on one level, {2,3} one or two levels up or down.
  const int spans[] = {2, 3, 4};
  for (int d : spans) {
    for (int dz = -2; dz <= 2; ++dz) {
      if (dz != 0 && d == 4) continue;
      for (int h = 0; h < 4; ++h) {
        const float beta = static_cast<float>(h) * 0.5f * kPi;
        const int bx = static_cast<int>(lroundf(cosf(beta))) * d;
        const int by = static_cast<int>(lroundf(sinf(beta))) * d;
        SCOPED_TRACE(::testing::Message() << "d=" << d << " dz=" << dz << " h=" << h);
        const FootFrame a = lattice_foot(g, 0, 0, 2, beta);
        const FootFrame b = lattice_foot(g, bx, by, 2 + dz, wrap_angle(beta + kPi));
        expect_flat_stance(a, b, true);
        expect_flat_stance(a, b, false);
      }
    }
  }
}

TEST(Kinematics, OutOfReachAndTooCloseAreReported) {
  JointVector q;
  const FootFrame a = lattice_foot(g, 0, 0, 0, 0.0f);
  EXPECT_EQ(solve(g, a, lattice_foot(g, 5, 0, 0, kPi), true, JointVector(), &q),
            IkStatus::kTooFar);
  EXPECT_EQ(solve(g, a, lattice_foot(g, 4, 0, 2, kPi), true, JointVector(), &q),
            IkStatus::kTooFar);
  EXPECT_EQ(solve(g, a, lattice_foot(g, 1, 0, 0, kPi), true, JointVector(), &q),
            IkStatus::kTooClose);
  EXPECT_STREQ(ik_status_name(IkStatus::kTooFar), "foot out of reach");
}

TEST(Kinematics, TurnRotatesTheAnchoredYawOnly) {
  const FootFrame a = lattice_foot(g, 0, 0, 0, 0.0f);
  JointVector q;
  // Foot B from +x to +y about foot A, landing turned with the body.
  ASSERT_EQ(solve(g, a, lattice_foot(g, 0, 2, 0, wrap_angle(0.5f * kPi + kPi)), true,
                  JointVector(), &q),
            IkStatus::kOk);
  EXPECT_NEAR(q.q[kYawA], 0.5f * kPi, 1e-4f);
  EXPECT_NEAR(q.q[kYawB], 0.0f, 1e-4f);
}

TEST(Kinematics, CalibrationDefaultsMatchTheRobotModelFile) {
  const char* root = getenv("MILABOT_SOURCE_DIR");
  ASSERT_NE(root, nullptr);
  std::ifstream in(std::string(root) + "/protocol/robot/milabot_robot.json");
  ASSERT_TRUE(in.good()) << "protocol/robot/milabot_robot.json missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  auto number = [&](const std::string& key, size_t from = 0) {
    const size_t k = text.find("\"" + key + "\"", from);
    EXPECT_NE(k, std::string::npos) << key;
    return strtod(text.c_str() + text.find(':', k) + 1, nullptr);
  };
  EXPECT_NEAR(g.pitch_m * 1000.0, number("pitch_mm"), 1e-3);
  EXPECT_NEAR(g.ankle_height_m * 1000.0, number("ankle_height_mm"), 1e-3);
  EXPECT_NEAR(g.link_a_m * 1000.0, number("link_a_mm"), 1e-3);
  EXPECT_NEAR(g.link_b_m * 1000.0, number("link_b_mm"), 1e-3);
  const char* names[] = {"yaw_a", "pitch_a", "pitch_mid", "pitch_b", "yaw_b"};
  for (int j = 0; j < kJointCount; ++j) {
    const size_t at = text.find(std::string("\"") + names[j] + "\"");
    ASSERT_NE(at, std::string::npos) << names[j];
    EXPECT_NEAR(g.joint_min_rad[j], number("min_rad", at), 1e-5) << names[j];
    EXPECT_NEAR(g.joint_max_rad[j], number("max_rad", at), 1e-5) << names[j];
  }
}

TEST(Motion, SwingLiftsTransfersAndLandsFlat) {
  MotionParams p;
  const FootFrame a = lattice_foot(g, 0, 0, 0, 0.0f);
  const FootFrame from = lattice_foot(g, 2, 0, 0, kPi);
  const FootFrame to = lattice_foot(g, 4, 0, 0, kPi);
  JointVector start;
  ASSERT_EQ(solve(g, a, from, true, JointVector(), &start), IkStatus::kOk);
  MotionPlan plan;
  ASSERT_EQ(plan_swing(g, p, a, true, from, to, start, &plan), IkStatus::kOk);
  ASSERT_EQ(plan.count, 2 + 1 + p.transfer_points + 1);
  for (int i = 1; i < plan.count - 1; ++i) {
    FootFrame f;
    forward(g, a, plan.points[i], &f);
    EXPECT_NEAR(f.z, p.lift_m, 1e-3f) << "waypoint " << i << " not at the hover level";
  }
  FootFrame end;
  forward(g, a, plan.points[plan.count - 1], &end);
  EXPECT_NEAR(end.x, to.x, 1e-4f);
  EXPECT_NEAR(end.z, 0.0f, 1e-4f);
}

// From a wide flat stance (d = 4) to a turn two levels up (d = 3, dz = 2): the upper patch's
// hover level is out of reach above the lower foot, so the foot hovers over its own level first
// and ramps up during the transfer (the cube's plan does this).
TEST(Motion, ClimbFromAWideStanceRampsTheHoverLevel) {
  MotionParams p;
  const FootFrame a = lattice_foot(g, 0, 0, 0, -0.5f * kPi);
  const FootFrame from = lattice_foot(g, 0, -4, 0, 0.5f * kPi);
  const FootFrame to = lattice_foot(g, 3, 0, 2, kPi);
  JointVector start;
  ASSERT_EQ(solve(g, a, from, true, JointVector(), &start), IkStatus::kOk);
  MotionPlan plan;
  ASSERT_EQ(plan_swing(g, p, a, true, from, to, start, &plan), IkStatus::kOk);
  float last_z = -1.0f;
  for (int i = 1; i < plan.count - 1; ++i) {
    FootFrame f;
    forward(g, a, plan.points[i], &f);
    EXPECT_GE(f.z, p.lift_m - 1e-3f) << "waypoint " << i << " below the lower hover level";
    EXPECT_GE(f.z, last_z - 1e-3f) << "waypoint " << i << " goes down on the way up";
    last_z = f.z;
  }
  EXPECT_NEAR(last_z, 2 * g.pitch_m + p.lift_m, 1e-3f);
  FootFrame end;
  forward(g, a, plan.points[plan.count - 1], &end);
  EXPECT_NEAR(end.x, to.x, 1e-4f);
  EXPECT_NEAR(end.y, to.y, 1e-4f);
  EXPECT_NEAR(end.z, to.z, 1e-4f);
}

TEST(Motion, SegmentsAreTimeSynchronised) {
  MotionParams p;
  JointVector a, b;
  b.q[0] = 0.4f;
  b.q[2] = -0.1f;
  Segment s;
  s.start(a, b, p, 1.0f, 1000);
  EXPECT_EQ(s.duration_ms(),
            static_cast<uint32_t>(lroundf(0.5f * kPi * 0.4f / p.max_joint_speed_rad_s * 1000.0f)));
  JointVector mid;
  EXPECT_FALSE(s.sample(1000 + s.duration_ms() / 2, &mid));
  // Every joint is half way at half time: same duration for all joints.
  EXPECT_NEAR(mid.q[0] / b.q[0], mid.q[2] / b.q[2], 1e-5f);
  EXPECT_NEAR(mid.q[0] / b.q[0], 0.5f, 5e-3f);
  JointVector end;
  EXPECT_TRUE(s.sample(1000 + s.duration_ms(), &end));
  EXPECT_FLOAT_EQ(end.q[0], 0.4f);
}

// The joint modules follow the streamed setpoint within their own speed and acceleration limits
// (joint_params.h); a segment faster than those makes a joint lag behind its setpoint and trips
// the deviation check (the cube's first place on milabot-sim, at 0.8 rad/s against 0.6). Every
// segment, short or long, stays within both the master's and the joints' limits.
TEST(Motion, SegmentsStayWithinTheJointModulesSpeedAndAcceleration) {
  const MotionParams p;
  const joint::JointParams jp = joint::default_joint_params();
  EXPECT_LT(p.max_joint_speed_rad_s, jp.velocity_limit);
  EXPECT_LT(p.max_joint_accel_rad_s2, jp.accel_limit);
  for (float travel : {0.005f, 0.05f, 0.2f, 0.6f, 1.5f, 3.0f}) {
    SCOPED_TRACE(travel);
    JointVector a, b;
    b.q[kPitchA] = travel;
    Segment s;
    s.start(a, b, p, 1.0f, 0);
    float v_max = 0.0f, a_max = 0.0f, prev_q = 0.0f, prev_v = 0.0f;
    for (uint32_t t = 1; t <= s.duration_ms(); ++t) {
      JointVector q;
      s.sample(t, &q);
      const float v = (q.q[kPitchA] - prev_q) * 1000.0f;
      if (t > 1) a_max = fmaxf(a_max, fabsf(v - prev_v) * 1000.0f);
      v_max = fmaxf(v_max, fabsf(v));
      prev_q = q.q[kPitchA];
      prev_v = v;
    }
    EXPECT_LE(v_max, p.max_joint_speed_rad_s * 1.01f);
    if (s.duration_ms() > p.min_segment_ms) {
      EXPECT_LE(a_max, p.max_joint_accel_rad_s2 * 1.05f);
    }
  }
}

// Leg A half a turn round foot B on an explicit arc (pick and place): its yaw joint stays still,
// foot B's turns by the arc, every waypoint is on the arc and the foot is flat.
TEST(Motion, AnArcSwivelsOnTheAnchorsYawJointOnly) {
  const MotionParams p;
  const FootFrame b = lattice_foot(g, 0, 0, 0, -0.5f * kPi);  // foot B faces -y, towards A
  const FootFrame home = lattice_foot(g, 0, -4, 0, 0.5f * kPi);
  FootFrame over;
  over.x = 0.0f;
  over.y = 3.0f * g.pitch_m;
  over.z = 2.0f * g.pitch_m;
  JointVector start;
  ASSERT_EQ(solve(g, home, b, false, JointVector(), &start), IkStatus::kOk);
  for (float turn : {kPi, -kPi}) {
    SCOPED_TRACE(turn);
    JointVector q = start;
    q.q[kYawB] = turn > 0.0f ? 1.5f : -1.5f;  // foot B re-indexed: room to turn this way
    FootFrame bb = b;
    bb.yaw = wrap_angle(b.yaw + q.q[kYawB]);
    FootFrame to = over;
    to.yaw = home.yaw + turn;
    MotionPlan plan;
    ASSERT_EQ(plan_swing_arc(g, p, bb, false, home, to, turn, q, &plan), IkStatus::kOk);
    EXPECT_GE(plan.count, 2 + 1 + 4 + 1);
    for (int i = 1; i < plan.count; ++i) {
      EXPECT_NEAR(plan.points[i].q[kYawA], start.q[kYawA], 1e-3f) << "waypoint " << i;
      EXPECT_LE(fabsf(plan.points[i].q[kYawB]), 2.8f) << "waypoint " << i;
      EXPECT_NEAR(fabsf(plan.points[i].q[kPitchA] + plan.points[i].q[kPitchMid] +
                        plan.points[i].q[kPitchB]),
                  kPi, 1e-3f);
    }
    EXPECT_NEAR(plan.points[plan.count - 1].q[kYawB], q.q[kYawB] - turn, 1e-3f);
  }
}

}  // namespace
}  // namespace master
}  // namespace milabot
