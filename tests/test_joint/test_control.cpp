// Closed-loop behaviour of the joint core on the plant model: step response, synchronised moves,
// motion and drive limits, holding against gravity.
#include <gtest/gtest.h>
#include <math.h>
#include <stdio.h>

#include "joint_rig.h"

using namespace milabot;
using joint::Command;
using joint::Result;
using joint::State;
using test::JointRig;

// Stated bounds (docs/joint-module.md "Performance"): a profiled 1 rad move settles to within
// 0.005 rad of the target no later than 0.25 s after its profile ends, overshooting < 0.005 rad.
const double kBand = 0.005;
const double kSettleAfterProfile = 0.25;
const double kMaxOvershoot = 0.005;

TEST(Control, LoopRateIsAtLeast500Hz) {
  hil::RamStorage flash;
  JointRig rig(flash);
  EXPECT_GE(rig.core.params().control_hz, 500);
  ASSERT_TRUE(rig.start());
  const uint32_t before = rig.core.ticks();
  rig.run(1.0);
  EXPECT_EQ(rig.core.ticks() - before, rig.core.params().control_hz);
}

TEST(Control, ProfiledStepSettlesWithinBounds) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.5);
  ASSERT_EQ(rig.core.move_to(1.0f, 0.0f), Result::kOk);
  const double profile = rig.core.telemetry().move_remaining_us * 1e-6;
  const test::StepFigures f = test::measure_move(rig, 1.0, profile, profile + 1.5, kBand);
  printf("[figure] profiled step 1.0 rad: profile %.3f s, settled %.3f s (%.3f s after), "
         "overshoot %.5f rad, final error %.5f rad\n",
         profile, f.settle_s, f.settle_s - profile, f.overshoot, f.final_error);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop) << rig.core.faults();
  EXPECT_LE(f.settle_s, profile + kSettleAfterProfile);
  EXPECT_LT(f.overshoot, kMaxOvershoot);
  EXPECT_LT(fabs(f.final_error), 0.002);
}

TEST(Control, SharpStepOfTheLoopItself) {
  // Acceleration limit raised 10x: the position loop and the inner loop see a near-step.
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  ASSERT_EQ(rig.core.set_motion_limits(0.6f, 30.0f), Result::kOk);
  rig.run(0.5);
  ASSERT_EQ(rig.core.move_to(-0.3f, 0.0f), Result::kOk);
  const double profile = rig.core.telemetry().move_remaining_us * 1e-6;
  const test::StepFigures f = test::measure_move(rig, -0.3, profile, profile + 1.5, kBand);
  printf("[figure] sharp step -0.3 rad (30 rad/s^2): profile %.3f s, settled %.3f s, "
         "overshoot %.5f rad\n", profile, f.settle_s, f.overshoot);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop) << rig.core.faults();
  EXPECT_LE(f.settle_s, profile + 0.4);
  EXPECT_LT(f.overshoot, 0.02);
}

TEST(Control, SynchronisedMovesArriveTogether) {
  // Three joints, different distances and loads, one duration: they must arrive together.
  hil::RamStorage f0, f1, f2;
  hil::MotorPlantParams heavy = hil::gm3506_joint_plant();
  heavy.gravity_torque = 4.0;
  hil::MotorPlantParams light = hil::gm3506_joint_plant();
  light.gravity_torque = 0.0;
  light.output_inertia = 0.005;
  JointRig a(f0, test::rig_params(), hil::gm3506_joint_plant(), 0.0, 1);
  JointRig b(f1, test::rig_params(), heavy, 0.4, 2);
  JointRig c(f2, test::rig_params(), light, -0.2, 3);
  JointRig* rigs[3] = {&a, &b, &c};
  const double targets[3] = {0.3, -0.6, 1.0};
  for (JointRig* r : rigs) {
    ASSERT_TRUE(r->start());
    r->run(0.3);
  }
  const float duration = 3.0f;
  double start[3];
  for (int i = 0; i < 3; ++i) {
    start[i] = rigs[i]->plant.output_angle();
    ASSERT_EQ(rigs[i]->core.move_to(static_cast<float>(targets[i]), duration), Result::kOk);
  }
  // Time at which each joint has covered 99% of its distance.
  double t99[3] = {-1, -1, -1};
  double progress_half[3] = {0, 0, 0};
  const int n = static_cast<int>((duration + 0.5) * 1000);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) {
      rigs[i]->core.feed_watchdog();
      rigs[i]->step();
      const double frac =
          (rigs[i]->plant.output_angle() - start[i]) / (targets[i] - start[i]);
      if (t99[i] < 0 && frac >= 0.99) t99[i] = (k + 1) * 1e-3;
      if (k + 1 == static_cast<int>(duration * 500)) progress_half[i] = frac;
    }
  }
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 3; ++i) {
    ASSERT_GT(t99[i], 0.0) << "joint " << i << " never arrived";
    lo = fmin(lo, t99[i]);
    hi = fmax(hi, t99[i]);
    EXPECT_NEAR(progress_half[i], 0.5, 0.05) << "joint " << i << " not on its shared schedule";
    EXPECT_NEAR(rigs[i]->plant.output_angle(), targets[i], kBand) << "joint " << i;
  }
  printf("[figure] synchronised move %.1f s: 99%% arrival spread %.1f ms (first %.3f s)\n",
         duration, (hi - lo) * 1e3, lo);
  EXPECT_LT(hi - lo, 0.05);
  EXPECT_GT(lo, duration - 0.3);
}

TEST(Control, VelocityAndAccelerationLimitsHold) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  ASSERT_EQ(rig.core.set_motion_limits(0.4f, 2.0f), Result::kOk);
  rig.run(0.3);
  ASSERT_EQ(rig.core.move_to(-1.5f, 0.0f), Result::kOk);
  double peak = 0.0;
  for (int i = 0; i < 6000; ++i) {
    rig.core.feed_watchdog();
    rig.step();
    peak = fmax(peak, fabs(rig.plant.output_velocity()));
  }
  EXPECT_LT(peak, 0.4 * 1.1);
  EXPECT_GT(peak, 0.4 * 0.9);
  EXPECT_NEAR(rig.plant.output_angle(), -1.5, kBand);
}

TEST(Control, CommandsOutsideLimitsOrStateAreRefused) {
  hil::RamStorage flash;
  JointRig rig(flash);
  rig.core.boot();
  EXPECT_EQ(rig.core.move_to(0.5f, 0.0f), Result::kWrongState);  // IDLE
  ASSERT_TRUE(rig.start());
  EXPECT_EQ(rig.core.move_to(3.0f, 0.0f), Result::kOutOfLimits);
  EXPECT_EQ(rig.core.move_to(-2.9f, 0.0f), Result::kOutOfLimits);
  EXPECT_EQ(rig.core.move_to(NAN, 0.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.move_to(0.5f, -1.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.move_to(2.0f, 0.5f), Result::kTooShort);  // 2 rad at 0.6 rad/s in 0.5 s
  EXPECT_EQ(rig.core.check_move(2.0f, 0.5f), Result::kTooShort);
  EXPECT_EQ(rig.core.set_motion_limits(0.0f, 1.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.set_soft_limits(1.0f, -1.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.set_soft_limits(-3.2f, 1.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.set_drive_limits(20.0f, 1.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.set_gains(-1.0f, 0.0f, 0.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.set_tracking_limit(0.0f), Result::kBadValue);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop);
  EXPECT_EQ(rig.core.faults(), 0u);
}

TEST(Control, CurrentLimitReachesTheInnerLoop) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  ASSERT_EQ(rig.core.set_drive_limits(6.0f, 0.5f), Result::kOk);
  ASSERT_EQ(rig.core.set_tracking_limit(1.0f), Result::kOk);
  rig.plant.set_blocked(true);
  ASSERT_EQ(rig.core.move_to(0.5f, 0.0f), Result::kOk);
  double peak = 0.0;
  for (int i = 0; i < 500; ++i) {
    rig.core.feed_watchdog();
    rig.step();
    peak = fmax(peak, fabs(rig.plant.current_q()));
  }
  EXPECT_LE(peak, 0.5 * 1.1) << "the blocked motor must not draw more than the limit";
  EXPECT_GT(peak, 0.3);
}

TEST(Control, HoldsAgainstGravity) {
  hil::RamStorage flash;
  hil::MotorPlantParams heavy = hil::gm3506_joint_plant();
  heavy.gravity_torque = 6.0;
  JointRig rig(flash, test::rig_params(), heavy, 0.2);
  ASSERT_TRUE(rig.start());
  rig.run(0.5);
  const double start = rig.plant.output_angle();
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    rig.core.feed_watchdog();
    rig.step();
    worst = fmax(worst, fabs(rig.plant.output_angle() - start));
  }
  EXPECT_LT(worst, 0.004);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop);
}
