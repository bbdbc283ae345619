// Trapezoidal profile: limits respected, exact durations, continuity, bad input refused.
#include <gtest/gtest.h>
#include <math.h>

#include "profile.h"

using milabot::joint::PlanResult;
using milabot::joint::ProfileSample;
using milabot::joint::TrapezoidProfile;

namespace {

// Samples the profile finely; checks velocity/acceleration limits and position continuity.
void check_limits(const TrapezoidProfile& p, float v_max, float a_max) {
  const float dt = 1e-4f;
  ProfileSample prev = p.sample(0.0f);
  for (float t = dt; t < p.duration() + 0.01f; t += dt) {
    const ProfileSample s = p.sample(t);
    EXPECT_LE(fabsf(s.velocity), v_max * 1.001f + 1e-4f) << "t=" << t;
    EXPECT_LE(fabsf(s.accel), a_max * 1.001f) << "t=" << t;
    EXPECT_NEAR(s.position, prev.position, v_max * dt * 1.01f + 1e-5f) << "jump at t=" << t;
    EXPECT_NEAR(s.velocity, prev.velocity, a_max * dt * 1.01f + 1e-4f) << "t=" << t;
    prev = s;
  }
}

}  // namespace

TEST(Profile, FastestMoveIsTrapezoidWithCruise) {
  TrapezoidProfile p;
  ASSERT_EQ(p.plan(0.0f, 0.0f, 2.0f, 1.0f, 4.0f, 0.0f), PlanResult::kOk);
  // 0.25 s up, 1.75 s cruise, 0.25 s down.
  EXPECT_NEAR(p.duration(), 2.25f, 1e-4f);
  EXPECT_NEAR(p.sample(1.0f).velocity, 1.0f, 1e-5f);
  EXPECT_NEAR(p.sample(p.duration()).position, 2.0f, 1e-5f);
  EXPECT_EQ(p.sample(10.0f).position, 2.0f);
  check_limits(p, 1.0f, 4.0f);
}

TEST(Profile, ShortMoveIsTriangle) {
  TrapezoidProfile p;
  ASSERT_EQ(p.plan(1.0f, 0.0f, 0.9f, 1.0f, 4.0f, 0.0f), PlanResult::kOk);
  EXPECT_NEAR(p.duration(), 2.0f * sqrtf(0.1f / 4.0f), 1e-4f);
  EXPECT_LT(fabsf(p.sample(p.duration() * 0.5f).velocity), 1.0f);
  EXPECT_NEAR(p.sample(p.duration()).position, 0.9f, 1e-5f);
  check_limits(p, 1.0f, 4.0f);
}

TEST(Profile, GivenDurationIsMetExactly) {
  for (float d : {0.05f, 0.5f, -1.3f, 2.0f}) {
    for (float T : {3.0f, 5.0f}) {
      TrapezoidProfile p;
      ASSERT_EQ(p.plan(0.2f, 0.0f, 0.2f + d, 1.0f, 4.0f, T), PlanResult::kOk) << d << " " << T;
      EXPECT_NEAR(p.duration(), T, 1e-3f) << d << " " << T;
      EXPECT_NEAR(p.sample(T).position, 0.2f + d, 1e-4f);
      check_limits(p, 1.0f, 4.0f);
    }
  }
}

TEST(Profile, DurationTooShortIsRefusedAndOldPlanKept) {
  TrapezoidProfile p;
  ASSERT_EQ(p.plan(0.0f, 0.0f, 1.0f, 1.0f, 4.0f, 0.0f), PlanResult::kOk);
  const float before = p.duration();
  EXPECT_EQ(p.plan(0.0f, 0.0f, 3.0f, 1.0f, 4.0f, 1.0f), PlanResult::kTooShort);
  EXPECT_EQ(p.duration(), before);
  EXPECT_EQ(p.target(), 1.0f);
  EXPECT_NEAR(TrapezoidProfile::min_duration(0.0f, 0.0f, 3.0f, 1.0f, 4.0f), 3.25f, 1e-4f);
}

TEST(Profile, ReplanWhileMovingIsContinuous) {
  TrapezoidProfile p;
  ASSERT_EQ(p.plan(0.0f, 0.0f, 2.0f, 1.0f, 4.0f, 0.0f), PlanResult::kOk);
  const ProfileSample mid = p.sample(1.0f);
  // Reverse: decelerate, go back past the start.
  TrapezoidProfile q;
  ASSERT_EQ(q.plan(mid.position, mid.velocity, -0.5f, 1.0f, 4.0f, 0.0f), PlanResult::kOk);
  EXPECT_NEAR(q.sample(0.0f).position, mid.position, 1e-6f);
  EXPECT_NEAR(q.sample(0.0f).velocity, mid.velocity, 1e-6f);
  EXPECT_NEAR(q.sample(q.duration()).position, -0.5f, 1e-4f);
  check_limits(q, 1.0f, 4.0f);
  // Same direction, synchronised: arrive in exactly 4 s.
  TrapezoidProfile r;
  ASSERT_EQ(r.plan(mid.position, mid.velocity, 3.0f, 1.0f, 4.0f, 4.0f), PlanResult::kOk);
  EXPECT_NEAR(r.duration(), 4.0f, 1e-3f);
  EXPECT_NEAR(r.sample(4.0f).position, 3.0f, 1e-4f);
  check_limits(r, 1.0f, 4.0f);
}

TEST(Profile, StopDeceleratesAtTheLimit) {
  TrapezoidProfile p;
  p.plan_stop(1.0f, -0.8f, 4.0f);
  EXPECT_NEAR(p.duration(), 0.2f, 1e-6f);
  EXPECT_NEAR(p.target(), 1.0f - 0.08f, 1e-6f);
  EXPECT_NEAR(p.sample(1.0f).position, p.target(), 1e-6f);
  EXPECT_EQ(p.sample(1.0f).velocity, 0.0f);
}

TEST(Profile, BadInputIsRefused) {
  TrapezoidProfile p;
  EXPECT_EQ(p.plan(0.0f, 0.0f, 1.0f, 0.0f, 4.0f, 0.0f), PlanResult::kBadLimits);
  EXPECT_EQ(p.plan(0.0f, 0.0f, 1.0f, 1.0f, -4.0f, 0.0f), PlanResult::kBadLimits);
  EXPECT_EQ(p.plan(0.0f, 0.0f, NAN, 1.0f, 4.0f, 0.0f), PlanResult::kBadInput);
  EXPECT_EQ(p.plan(0.0f, INFINITY, 1.0f, 1.0f, 4.0f, 0.0f), PlanResult::kBadInput);
  EXPECT_EQ(p.plan(0.0f, 0.0f, 1.0f, 1.0f, 4.0f, NAN), PlanResult::kBadInput);
}
