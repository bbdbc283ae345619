// Protections of the joint core: blocked joint, watchdog hold, latching and clearing, driver,
// encoder, slip, soft-limit and supply faults.
#include <gtest/gtest.h>
#include <math.h>
#include <stdio.h>

#include "joint_rig.h"

using namespace milabot;
using joint::Command;
using joint::Result;
using joint::State;
using test::JointRig;

namespace {
// Runs until `pred` or `seconds`; returns the time taken (or -1).
template <typename Pred>
double run_until(JointRig& rig, double seconds, Pred pred, bool feed = true) {
  const int n = static_cast<int>(seconds * 1000);
  for (int i = 0; i < n; ++i) {
    if (feed) rig.core.feed_watchdog();
    rig.step();
    if (pred()) return (i + 1) * 1e-3;
  }
  return -1.0;
}
}  // namespace

TEST(Protection, BlockedJointLatchesTrackingFaultAndHoldsThenRealigns) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.3);
  ASSERT_EQ(rig.core.move_to(1.0f, 0.0f), Result::kOk);
  rig.run(0.6);
  rig.plant.set_blocked(true);  // a block in the way
  const double blocked_at = rig.plant.output_angle();
  const double t = run_until(rig, 2.0, [&] { return rig.core.state() == State::kFault; });
  ASSERT_GT(t, 0.0) << "a blocked joint must be reported";
  printf("[figure] blocked joint reported %.0f ms after the block\n", t * 1e3);
  EXPECT_LT(t, 0.6);
  EXPECT_EQ(rig.core.faults(), static_cast<uint32_t>(joint::kFaultTracking));
  EXPECT_EQ(rig.core.first_fault_code(), 6);  // bus FAULT_CODE = TRACKING_ERROR bit 5 + 1
  // It holds where it is (never limp) and does not keep pushing.
  rig.plant.set_blocked(false);
  rig.run(1.0);
  EXPECT_TRUE(rig.plant.enabled());
  EXPECT_NEAR(rig.plant.output_angle(), blocked_at, 0.01);
  EXPECT_LT(fabs(rig.plant.current_q()), 0.6);
  // Latched: moves refused until cleared on purpose.
  EXPECT_EQ(rig.core.move_to(0.0f, 0.0f), Result::kFaulted);
  EXPECT_EQ(rig.core.command(Command::kClosedLoop), Result::kFaulted);
  EXPECT_EQ(rig.core.state(), State::kFault);
  // Clear -> HOLD at the present position, then realign: back to the start of the step.
  ASSERT_EQ(rig.core.command(Command::kClearFaults), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kHold);
  EXPECT_EQ(rig.core.faults(), 0u);
  ASSERT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
  ASSERT_EQ(rig.core.move_to(0.0f, 0.0f), Result::kOk);
  rig.run(3.0);
  EXPECT_NEAR(rig.plant.output_angle(), 0.0, 0.005);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop);
}

TEST(Protection, WatchdogHoldsPresentPositionNeverLimp) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.3);
  ASSERT_EQ(rig.core.move_to(1.2f, 0.0f), Result::kOk);
  rig.run(1.0);  // moving at full speed
  const uint32_t timeout_us = 1000u * rig.core.params().watchdog_ms;
  const uint32_t silent_from = rig.clock.micros();
  const double t = run_until(rig, 1.0, [&] { return rig.core.state() == State::kHold; },
                             /*feed=*/false);
  ASSERT_GT(t, 0.0);
  EXPECT_GE(rig.clock.micros() - silent_from, timeout_us);
  EXPECT_LE(rig.clock.micros() - silent_from, timeout_us + 2000u);
  EXPECT_TRUE(rig.core.warnings() & joint::kWarnWatchdogHold);
  EXPECT_EQ(rig.core.faults(), 0u);
  const double at_expiry = rig.plant.output_angle();
  rig.run(2.0, /*feed=*/false);
  // It stopped within the acceleration-limited distance (v^2 / 2a = 0.06 rad) and holds there.
  EXPECT_TRUE(rig.plant.enabled());
  EXPECT_LT(rig.plant.output_angle() - at_expiry, 0.08);
  EXPECT_LT(fabs(rig.plant.output_velocity()), 0.01);
  const double held = rig.plant.output_angle();
  rig.run(2.0, /*feed=*/false);
  EXPECT_NEAR(rig.plant.output_angle(), held, 0.003);
  EXPECT_LT(held, 1.1) << "must not carry on to the old target";
  // The master comes back: HOLD refuses moves until closed loop is asked for again.
  EXPECT_EQ(rig.core.move_to(0.0f, 0.0f), Result::kWrongState);
  ASSERT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
  EXPECT_FALSE(rig.core.warnings() & joint::kWarnWatchdogHold);
  EXPECT_EQ(rig.core.move_to(0.0f, 0.0f), Result::kOk);
}

TEST(Protection, DriverOverTemperatureDisablesLatchesAndClears) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.2);
  rig.plant.inject_status(hal::kDriverTemperatureWarning);
  rig.run(0.1);
  EXPECT_TRUE(rig.core.warnings() & joint::kWarnTemperature);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop);
  rig.plant.inject_status(hal::kDriverOverTemperature | hal::kDriverFault);
  rig.run(0.1);
  EXPECT_EQ(rig.core.state(), State::kFault);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultOverTemperature);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultDriver);
  EXPECT_FALSE(rig.plant.enabled()) << "a driver in shutdown cannot hold";
  rig.run(0.5);
  EXPECT_EQ(rig.core.state(), State::kFault) << "faults latch";
  ASSERT_EQ(rig.core.command(Command::kClearFaults), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kIdle);
  rig.run(0.1);
  EXPECT_EQ(rig.core.faults(), 0u);
  EXPECT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
}

TEST(Protection, PersistentFaultRelatchesAfterClear) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.plant.inject_status(hal::kDriverOverCurrent, /*persistent=*/true);
  rig.run(0.1);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultOverCurrent);
  rig.core.command(Command::kClearFaults);
  rig.run(0.1);
  EXPECT_EQ(rig.core.state(), State::kFault);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultOverCurrent);
}

TEST(Protection, EncoderGlitchesRideThroughPersistentErrorsFault) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.2);
  rig.output_encoder.glitch_next(2);
  rig.run(0.1);
  EXPECT_EQ(rig.core.faults(), 0u);
  EXPECT_TRUE(rig.core.warnings() & joint::kWarnEncoderGlitch);
  rig.output_encoder.glitch_next(5);
  rig.run(0.1);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultOutputEncoder);
  // The output encoder is gone but the motor encoder is fine: it keeps holding on that.
  const double at = rig.plant.output_angle();
  rig.run(1.0);
  EXPECT_TRUE(rig.plant.enabled());
  EXPECT_NEAR(rig.plant.output_angle(), at, 0.01);
}

TEST(Protection, MagnetFaultsAndMagnitudeWindow) {
  {
    hil::RamStorage flash;
    JointRig rig(flash);
    ASSERT_TRUE(rig.start());
    rig.output_encoder.set_magnet_errors(hal::kEncoderMagnetLow);
    rig.run(0.1);
    EXPECT_TRUE(rig.core.faults() & joint::kFaultOutputEncoder);
  }
  {
    hil::RamStorage flash;
    JointRig rig(flash);
    ASSERT_TRUE(rig.start());
    rig.motor_encoder.set_magnitude(900);  // magnet drifting away
    rig.run(0.1);
    EXPECT_TRUE(rig.core.faults() & joint::kFaultEncoderMagnitude);
    EXPECT_EQ(rig.core.telemetry().motor_magnitude, 900);
  }
  {
    hil::RamStorage flash;
    JointRig rig(flash);
    ASSERT_TRUE(rig.start());
    rig.motor_encoder.set_dead(true);  // no commutation possible: the bridge goes off
    rig.run(0.1);
    EXPECT_TRUE(rig.core.faults() & joint::kFaultMotorEncoder);
    EXPECT_FALSE(rig.plant.enabled());
  }
}

TEST(Protection, SlipBetweenMotorAndOutputFaults) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.3);
  EXPECT_LT(fabs(rig.core.telemetry().gear_error), 0.01);
  rig.plant.slip_output(0.12);  // teeth skipped
  rig.run(0.05);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultSlip);
}

TEST(Protection, MeasuredPositionBeyondSoftLimitFaults) {
  hil::RamStorage flash;
  JointRig rig(flash, test::rig_params(), hil::gm3506_joint_plant(), 0.8);
  ASSERT_TRUE(rig.start());
  rig.run(0.1);
  ASSERT_EQ(rig.core.set_soft_limits(-0.5f, 0.5f), Result::kOk);
  rig.run(0.01);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultPositionLimit);
  EXPECT_TRUE(rig.plant.enabled());  // holds where it is
}

TEST(Protection, LowSupplyFaults) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.plant.set_supply_voltage(7.5);
  rig.run(0.1);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultUnderVoltage);
  EXPECT_NEAR(rig.core.telemetry().supply_voltage, 7.5f, 1e-3f);
}
