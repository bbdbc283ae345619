// The gripper core against the servo-and-potentiometer model: timing, jams, what is reported and
// when, the unlock rule, bus silence, faults.
#include <gtest/gtest.h>
#include <math.h>

#include "gripper_rig.h"

namespace milabot {
namespace gripper_test {
namespace {

using gripper::Goal;
using gripper::Kind;
using gripper::Result;
using gripper::State;

// Every OPEN / CLOSED the core reports must be true of the jaw's real position at that moment.
void expect_state_matches_jaw(const Rig& rig) {
  const gripper::Calibration& cal = rig.core.calibration();
  const double band = 2.0 * cal.tolerance + 12.0;  // hysteresis band + filtered noise
  if (rig.core.state() == State::kOpen) {
    EXPECT_NEAR(rig.true_counts(), cal.pot_open, band);
  }
  if (rig.core.state() == State::kClosed) {
    EXPECT_NEAR(rig.true_counts(), cal.pot_closed, band);
  }
}

TEST(GripperBoot, FoundClosedKeepsClosing) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  EXPECT_TRUE(rig.core.calibrated());
  EXPECT_EQ(rig.core.faults(), 0);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  EXPECT_EQ(rig.core.goal(), Goal::kClose);  // full grip force, not "wherever it was"
  EXPECT_EQ(rig.model.pulse_us(), 1900);
  rig.run_ms(2000);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  EXPECT_NEAR(rig.model.angle_deg(), rig.model.angle_for_us(1900), 0.5);
}

TEST(GripperBoot, FoundPartWayHoldsWhereItIs) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1500);
  EXPECT_EQ(rig.core.state(), State::kHeld);
  EXPECT_EQ(rig.core.goal(), Goal::kHold);
  EXPECT_NEAR(rig.model.pulse_us(), 1500, 12);  // no jump: the noise of one reading at most
  rig.run_ms(2000);
  EXPECT_EQ(rig.core.state(), State::kHeld);
  EXPECT_NEAR(rig.core.position_pm(), 500, 20);
  EXPECT_NEAR(rig.model.angle_deg(), 0.0, 1.5);
}

TEST(GripperBoot, ImplausiblePotentiometerMeansUnknownAndClosed) {
  for (uint16_t stuck : {uint16_t{0}, uint16_t{4095}}) {
    Rig rig(Kind::kFoot);
    rig.model.set_pot_stuck(stuck);
    rig.boot_at_us(1500);
    EXPECT_EQ(rig.core.state(), State::kUnknown);
    EXPECT_TRUE(rig.core.faults() & gripper::kFaultPotRange);
    EXPECT_EQ(rig.model.pulse_us(), 1900);  // closed: the foot keeps the robot, never limp
    EXPECT_EQ(rig.core.open(true), Result::kFaulted);
    rig.run_ms(1000);
    EXPECT_EQ(rig.core.state(), State::kUnknown);
  }
}

TEST(GripperMotion, FootOpensAndClosesAtTheSlewRate) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  ASSERT_EQ(rig.core.open(true), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kOpening);
  uint32_t t = 0;
  for (; t < 3000 && rig.core.state() != State::kOpen; ++t) {
    ASSERT_EQ(rig.core.state(), State::kOpening);
    EXPECT_TRUE(rig.core.moving());
    rig.step_ms();
    expect_state_matches_jaw(rig);
  }
  // 800 us of stroke at 800 us/s is 1 s; the band is entered a little before the end.
  EXPECT_GT(t, 850u);
  EXPECT_LT(t, 1150u);
  EXPECT_EQ(rig.core.state(), State::kOpen);
  EXPECT_TRUE(rig.core.settled());
  EXPECT_EQ(rig.model.pulse_us(), 1100);

  ASSERT_EQ(rig.core.close(), Result::kOk);
  for (t = 0; t < 3000 && rig.core.state() != State::kClosed; ++t) {
    ASSERT_EQ(rig.core.state(), State::kClosing);
    rig.step_ms();
    expect_state_matches_jaw(rig);
  }
  EXPECT_GT(t, 850u);
  EXPECT_LT(t, 1150u);
  for (int i = 0; i < 2000; ++i) {
    rig.step_ms();
    ASSERT_EQ(rig.core.state(), State::kClosed);
    expect_state_matches_jaw(rig);
  }
  EXPECT_EQ(rig.core.faults(), 0);
}

TEST(GripperMotion, CarrierIsFasterAndNeedsNoUnlock) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  const uint32_t open_ms = rig.run_until(State::kOpen, 2000);
  EXPECT_GT(open_ms, 320u);  // 600 us at 1500 us/s = 0.4 s
  EXPECT_LT(open_ms, 480u);
  ASSERT_EQ(rig.core.close(), Result::kOk);
  EXPECT_LT(rig.run_until(State::kClosed, 2000), 480u);
}

TEST(GripperMotion, NoSlewLimitMovesAtServoSpeed) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  gripper::Calibration cal = rig.core.calibration();
  cal.slew_us_per_s = 0;
  ASSERT_EQ(rig.core.set_calibration(cal, false, false), Result::kOk);
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  rig.run_ms(10);
  EXPECT_EQ(rig.model.pulse_us(), 1800);  // the setpoint jumped
  // 54 deg at 600 deg/s = 90 ms, plus the potentiometer filter's lag.
  const uint32_t t = rig.run_until(State::kOpen, 1000);
  EXPECT_GT(t, 80u);
  EXPECT_LT(t, 200u);
}

TEST(GripperMotion, HoldAtAngle) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  ASSERT_EQ(rig.core.hold_us(1350, false), Result::kOk);  // a quarter open
  EXPECT_EQ(rig.core.state(), State::kOpening);
  EXPECT_LT(rig.run_until(State::kHeld, 1000), 200u);
  rig.run_ms(500);
  EXPECT_EQ(rig.core.state(), State::kHeld);
  EXPECT_NEAR(rig.core.position_pm(), 250, 25);
  EXPECT_EQ(rig.core.hold_us(499, false), Result::kBadValue);
  EXPECT_EQ(rig.core.hold_us(2501, false), Result::kBadValue);
  EXPECT_EQ(rig.core.target_us(), 1350);
  // Holding at the closed endpoint is measured as closed; back to part-way is CLOSING->OPENING.
  ASSERT_EQ(rig.core.hold_us(1200, false), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kClosing);
  EXPECT_LT(rig.run_until(State::kClosed, 1000), 200u);
}

TEST(GripperMotion, HeavyLoadIsSlowerButArrives) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  rig.model.set_load_torque(1.7);  // servo speed 56 deg/s, below the 72 deg/s slew
  ASSERT_EQ(rig.core.open(true), Result::kOk);
  const uint32_t t = rig.run_until(State::kOpen, 3000);
  EXPECT_GT(t, 1150u);
  EXPECT_LT(t, 1600u);
  EXPECT_EQ(rig.core.faults(), 0);
}

TEST(GripperUnlock, FootRefusesEverythingButCloseWithoutTheUnlock) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  EXPECT_EQ(rig.core.open(false), Result::kLocked);
  EXPECT_EQ(rig.core.hold_us(1500, false), Result::kLocked);
  EXPECT_EQ(rig.core.hold_us(1900, false), Result::kLocked);  // any hold may be off closed
  gripper::Calibration cal = rig.core.calibration();
  cal.closed_us = 1700;  // would loosen the grip
  EXPECT_EQ(rig.core.set_calibration(cal, false, false), Result::kLocked);
  cal = rig.core.calibration();
  cal.pot_closed = 2400;
  EXPECT_EQ(rig.core.set_calibration(cal, false, true), Result::kLocked);
  rig.run_ms(2000);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  EXPECT_EQ(rig.model.pulse_us(), 1900);
  EXPECT_EQ(rig.core.calibration().closed_us, 1900);
  // Tuning that cannot move the jaw needs no unlock; closing never does.
  cal = rig.core.calibration();
  cal.jam_timeout_ms = 900;
  cal.slew_us_per_s = 500;
  EXPECT_EQ(rig.core.set_calibration(cal, false, false), Result::kOk);
  EXPECT_EQ(rig.core.close(), Result::kOk);
  // With the unlock it opens.
  EXPECT_EQ(rig.core.open(true), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kOpening);
}

TEST(GripperWatchdog, SilenceKeepsAClosedFootClosedAndAnOpenCarrierOpen) {
  Rig foot(Kind::kFoot);
  foot.boot_at_us(1900);
  const uint32_t writes = foot.model.writes();
  for (int i = 0; i < 30000; ++i) {  // 30 s with no command at all
    foot.step_ms();
    ASSERT_EQ(foot.core.state(), State::kClosed);
  }
  EXPECT_GT(foot.model.writes(), writes + 2900);  // pulses keep being commanded: never limp
  EXPECT_EQ(foot.model.pulse_us(), 1900);
  EXPECT_EQ(foot.core.faults(), 0);

  Rig carrier(Kind::kCarrier);
  carrier.boot_at_us(1200);
  ASSERT_EQ(carrier.core.open(false), Result::kOk);
  carrier.run_ms(30000);
  EXPECT_EQ(carrier.core.state(), State::kOpen);
  EXPECT_EQ(carrier.model.pulse_us(), 1800);
}

TEST(GripperWatchdog, SilenceMidMotionFinishesTheCommandedMotion) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1100);
  ASSERT_EQ(rig.core.state(), State::kOpen);
  ASSERT_EQ(rig.core.close(), Result::kOk);
  rig.run_ms(400);  // the master goes quiet half-way
  EXPECT_EQ(rig.core.state(), State::kClosing);
  EXPECT_LT(rig.run_until(State::kClosed, 2000), 800u);
  rig.run_ms(10000);
  EXPECT_EQ(rig.core.state(), State::kClosed);
}

TEST(GripperWatchdog, NoFlickerFromAdcNoise) {
  for (Kind kind : {Kind::kFoot, Kind::kCarrier}) {
    Rig rig(kind);
    rig.boot_at_us(gripper::default_calibration(kind).open_us);
    for (int i = 0; i < 10000; ++i) {
      rig.step_ms();
      ASSERT_EQ(rig.core.state(), State::kOpen);
    }
    EXPECT_EQ(rig.core.faults(), 0);
  }
}

TEST(GripperJam, StuckJawIsJammedNeverOpen) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  rig.model.set_jammed(true);
  ASSERT_EQ(rig.core.open(true), Result::kOk);
  uint32_t t = 0;
  for (; t < 4000 && rig.core.state() != State::kJammed; ++t) {
    ASSERT_EQ(rig.core.state(), State::kOpening);
    rig.step_ms();
  }
  // The setpoint arrives after 1 s, then 600 ms of jam timeout.
  EXPECT_NEAR(static_cast<double>(t), 1600.0, 30.0);
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultJammed);
  // It stops pushing: the servo is retargeted at where the jaw is (closed).
  EXPECT_NEAR(rig.model.pulse_us(), 1900, 15);
  // Latched: commands refused, still jammed long after the cause is gone.
  rig.model.set_jammed(false);
  EXPECT_EQ(rig.core.close(), Result::kFaulted);
  EXPECT_EQ(rig.core.open(true), Result::kFaulted);
  EXPECT_EQ(rig.core.hold_us(1500, true), Result::kFaulted);
  rig.run_ms(5000);
  EXPECT_EQ(rig.core.state(), State::kJammed);
  // Cleared on purpose: it reports what it measures and takes commands again.
  ASSERT_EQ(rig.core.clear_faults(), Result::kOk);
  EXPECT_EQ(rig.core.faults(), 0);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  ASSERT_EQ(rig.core.open(true), Result::kOk);
  EXPECT_LT(rig.run_until(State::kOpen, 2000), 1150u);
}

TEST(GripperJam, ObstacleHalfWayHoldsThere) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  rig.model.set_obstacle(rig.angle_at(0.5));  // a block in the petal's way
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  const uint32_t t = rig.run_until(State::kJammed, 3000);
  EXPECT_NEAR(static_cast<double>(t), 800.0, 30.0);  // 400 ms ramp + 400 ms timeout
  EXPECT_NEAR(rig.model.pulse_us(), 1500, 15);       // retargeted at the obstacle
  ASSERT_EQ(rig.core.clear_faults(), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kHeld);
  rig.run_ms(1000);
  EXPECT_EQ(rig.core.state(), State::kHeld);
  ASSERT_EQ(rig.core.close(), Result::kOk);
  EXPECT_LT(rig.run_until(State::kClosed, 1000), 300u);
}

TEST(GripperJam, LoadBeyondStallJams) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  rig.model.set_load_torque(0.25);  // more than the MG90S's 0.18 N m
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  EXPECT_NEAR(static_cast<double>(rig.run_until(State::kJammed, 3000)), 800.0, 30.0);
  EXPECT_EQ(rig.core.position_pm() < 50, true);
}

TEST(GripperJam, ForcedOffClosedIsClosingThenJammed) {
  Rig rig(Kind::kFoot);
  rig.boot_at_us(1900);
  rig.run_ms(100);
  // The jaw is pried a third open and held there: no longer closed, whatever was commanded.
  rig.model.set_angle(rig.angle_at(0.33));
  rig.model.set_jammed(true);
  EXPECT_LT(rig.run_until(State::kClosing, 200), 60u);
  for (int i = 0; i < 550; ++i) {
    rig.step_ms();
    ASSERT_EQ(rig.core.state(), State::kClosing);
  }
  EXPECT_LT(rig.run_until(State::kJammed, 200), 100u);
}

TEST(GripperFaults, PotentiometerLostWhileRunning) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1800);
  rig.run_ms(100);
  rig.model.set_pot_stuck(4095);
  rig.run_ms(20);
  EXPECT_EQ(rig.core.state(), State::kUnknown);
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultPotRange);
  EXPECT_EQ(rig.model.pulse_us(), 1800);  // keeps holding the last setpoint
  EXPECT_EQ(rig.core.close(), Result::kFaulted);
  EXPECT_EQ(rig.core.clear_faults(), Result::kFaulted);  // still broken: stays latched
  rig.model.clear_pot_fault();
  rig.run_ms(1000);
  EXPECT_EQ(rig.core.state(), State::kUnknown);  // latched until cleared on purpose
  ASSERT_EQ(rig.core.clear_faults(), Result::kOk);
  EXPECT_EQ(rig.core.state(), State::kOpen);
}

TEST(GripperUncalibrated, ClaimsNothingAndNeverJams) {
  Rig rig(Kind::kCarrier, /*calibrated=*/false);
  rig.boot_at_us(1500);
  EXPECT_FALSE(rig.core.calibrated());
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultCalibration);
  EXPECT_EQ(rig.model.pulse_us(), 1200);  // drives to the nominal closed pulse
  ASSERT_EQ(rig.core.open(false), Result::kOk);  // a calibration fault does not stop motion
  rig.model.set_jammed(true);
  for (int i = 0; i < 3000; ++i) {
    rig.step_ms();
    ASSERT_EQ(rig.core.state(), State::kUnknown);  // no trusted readings: nothing claimed
  }
  EXPECT_EQ(rig.core.faults(), gripper::kFaultCalibration);  // and no jam
  EXPECT_EQ(rig.model.pulse_us(), 1800);
  EXPECT_EQ(rig.core.clear_faults(), Result::kOk);
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultCalibration);  // still true: stays
}

TEST(GripperClock, SurvivesTheMicrosWrap) {
  Rig rig(Kind::kCarrier);
  rig.clock.advance_us(0xFFFFFFFFu - 150000u);
  rig.boot_at_us(1200);
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  const uint32_t t = rig.run_until(State::kOpen, 2000);
  EXPECT_GT(t, 320u);
  EXPECT_LT(t, 480u);
}

TEST(GripperClock, LongStallSkipsTicksInsteadOfBursting) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  ASSERT_EQ(rig.core.open(false), Result::kOk);
  rig.clock.advance_us(5000000);  // the loop was blocked for 5 s
  rig.core.update();
  EXPECT_LE(rig.core.servo_us(), 1260);  // at most 4 ticks of slew happened
  EXPECT_EQ(rig.core.state(), State::kOpening);
}

}  // namespace
}  // namespace gripper_test
}  // namespace milabot
