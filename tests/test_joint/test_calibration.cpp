// Calibration in flash: stored once, reused after a reset, never trusted when damaged.
#include <gtest/gtest.h>
#include <stdio.h>
#include <string.h>

#include "calibration.h"
#include "joint_rig.h"

using namespace milabot;
using joint::CalibrationLoad;
using joint::Command;
using joint::Result;
using joint::State;
using test::JointRig;

TEST(Calibration, FirstBootCalibratesThenResetReusesIt) {
  hil::RamStorage flash;
  {
    JointRig rig(flash);
    rig.core.boot();
    EXPECT_EQ(rig.core.calibration_load(), CalibrationLoad::kBlank);
    EXPECT_TRUE(rig.core.warnings() & joint::kWarnUncalibrated);
    EXPECT_EQ(rig.core.command(Command::kClosedLoop), Result::kNotCalibrated);
    ASSERT_EQ(rig.core.command(Command::kCalibrate), Result::kOk);
    EXPECT_EQ(rig.plant.align_calls(), 1u);
    EXPECT_EQ(rig.core.state(), State::kIdle);
    EXPECT_EQ(flash.writes(), 1u);
  }
  // Power cycle: new core and new motor driver, same flash.
  JointRig rig(flash);
  rig.core.boot();
  EXPECT_EQ(rig.core.calibration_load(), CalibrationLoad::kOk);
  EXPECT_TRUE(rig.core.warnings() & joint::kWarnCalibrationLoaded);
  ASSERT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
  EXPECT_EQ(rig.plant.align_calls(), 0u) << "a valid calibration is reused, not re-run";
  ASSERT_EQ(rig.core.move_to(0.5f, 0.0f), Result::kOk);
  rig.run(2.0);
  EXPECT_NEAR(rig.plant.output_angle(), 0.5, 0.005);
  EXPECT_EQ(rig.core.faults(), 0u);
}

TEST(Calibration, AbsolutePositionAtBootComesFromTheOutputEncoder) {
  hil::RamStorage flash;
  JointRig rig(flash, test::rig_params(), hil::gm3506_joint_plant(), -1.1);
  rig.core.boot();
  EXPECT_NEAR(rig.core.position(), -1.1, 0.001);
}

TEST(Calibration, DamagedRecordsAreNotTrusted) {
  struct Case {
    const char* what;
    void (*damage)(hil::RamStorage&);
    CalibrationLoad expect;
  };
  const Case cases[] = {
      {"flipped bit in the angle", [](hil::RamStorage& s) { s.corrupt(9, 0x01); },
       CalibrationLoad::kBadCrc},
      {"erased", [](hil::RamStorage& s) { s.erase(); }, CalibrationLoad::kBlank},
      {"other version", [](hil::RamStorage& s) { s.corrupt(4, 0x03); },
       CalibrationLoad::kBadVersion},
  };
  for (const Case& c : cases) {
    hil::RamStorage flash;
    {
      JointRig rig(flash);
      ASSERT_TRUE(rig.start());
    }
    c.damage(flash);
    JointRig rig(flash);
    rig.core.boot();
    EXPECT_EQ(rig.core.calibration_load(), c.expect) << c.what;
    EXPECT_EQ(rig.core.command(Command::kClosedLoop), Result::kNotCalibrated) << c.what;
  }
}

TEST(Calibration, TornWriteIsDetected) {
  hil::RamStorage flash;
  flash.tear_next_write(10);
  JointRig rig(flash);
  rig.core.boot();
  // The read-back check catches the torn write at once.
  EXPECT_NE(rig.core.command(Command::kCalibrate), Result::kOk);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultCalibration);
  JointRig again(flash);
  again.core.boot();
  EXPECT_EQ(again.core.calibration_load(), CalibrationLoad::kBadCrc);
  EXPECT_TRUE(again.core.warnings() & joint::kWarnUncalibrated);
}

TEST(Calibration, StorageFailureOrAlignmentFailureFaults) {
  {
    hil::RamStorage flash;
    flash.fail_writes(true);
    JointRig rig(flash);
    rig.core.boot();
    EXPECT_EQ(rig.core.command(Command::kCalibrate), Result::kStorageFailed);
    EXPECT_EQ(rig.core.state(), State::kFault);
    EXPECT_TRUE(rig.core.faults() & joint::kFaultCalibration);
  }
  {
    hil::RamStorage flash;
    JointRig rig(flash);
    rig.plant.fail_alignment(true);
    rig.core.boot();
    EXPECT_EQ(rig.core.command(Command::kCalibrate), Result::kFaulted);
    EXPECT_TRUE(rig.core.faults() & joint::kFaultCalibration);
    EXPECT_FALSE(rig.plant.enabled());
  }
  {
    hil::RamStorage flash;
    flash.fail_reads(true);
    JointRig rig(flash);
    rig.core.boot();
    EXPECT_EQ(rig.core.calibration_load(), CalibrationLoad::kReadFailed);
  }
}

TEST(Calibration, RecordForAnotherMotorIsRejected) {
  joint::Calibration cal{};
  cal.alignment = hal::MotorAlignment{1.0f, 1};
  cal.output_zero_raw = 1234;
  cal.pole_pairs = 7;
  cal.flags = joint::kCalMotorAligned;
  uint8_t bytes[joint::kCalibrationBytes];
  joint::encode_calibration(cal, bytes);
  joint::Calibration out{};
  EXPECT_EQ(joint::decode_calibration(bytes, 11, out), CalibrationLoad::kMismatch);
  ASSERT_EQ(joint::decode_calibration(bytes, 7, out), CalibrationLoad::kOk);
  EXPECT_EQ(out.output_zero_raw, 1234);
  EXPECT_FLOAT_EQ(out.alignment.zero_electric_angle, 1.0f);
  // Layout: magic "MBLJ" little-endian at 0, version 1, size 20.
  EXPECT_EQ(bytes[0], 0x4D);
  EXPECT_EQ(bytes[3], 0x4A);
  EXPECT_EQ(bytes[4], 1);
  EXPECT_EQ(bytes[6], 20);
  EXPECT_STRNE(joint::calibration_load_name(CalibrationLoad::kBadCrc), "unknown");
}

TEST(Calibration, WrongStoredDirectionIsCaughtNotObeyed) {
  // A record with a valid CRC but the wrong sensor direction (motor rebuilt the other way round):
  // the joint must fault (tracking or slip), never run away silently.
  hil::RamStorage flash;
  joint::Calibration cal{};
  cal.alignment = hal::MotorAlignment{1.244f, -1};
  cal.output_zero_raw = test::kOutputZero;
  cal.pole_pairs = 11;
  cal.flags = joint::kCalMotorAligned | joint::kCalOutputZero;
  ASSERT_TRUE(joint::save_calibration(flash, cal));
  hil::MotorPlantParams level = hil::gm3506_joint_plant();
  level.gravity_torque = 0.0;  // so that where it ends is the controller's doing
  JointRig rig(flash, test::rig_params(), level);
  rig.core.boot();
  ASSERT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
  ASSERT_EQ(rig.core.move_to(0.3f, 0.0f), Result::kOk);
  double t_fault = -1.0, t_off = -1.0;
  for (int i = 0; i < 1500; ++i) {
    rig.core.feed_watchdog();
    rig.step();
    if (t_fault < 0 && rig.core.state() == State::kFault) t_fault = i * 1e-3;
    if (t_off < 0 && !rig.plant.enabled()) t_off = i * 1e-3;
  }
  printf("[figure] wrong stored direction: fault after %.0f ms, bridge off after %.0f ms\n",
         t_fault * 1e3, t_off * 1e3);
  EXPECT_EQ(rig.core.state(), State::kFault);
  EXPECT_TRUE(rig.core.faults() & joint::kFaultSlip);
  ASSERT_GE(t_fault, 0.0);
  EXPECT_LT(t_fault, 0.2);
  ASSERT_GE(t_off, 0.0) << "a hold that runs away must stop driving";
  EXPECT_LT(t_off, 0.3);
}

TEST(Calibration, SetZeroIsStoredAndSurvivesReset) {
  hil::RamStorage flash;
  {
    JointRig rig(flash, test::rig_params(), hil::gm3506_joint_plant(), 0.7);
    rig.core.boot();
    ASSERT_EQ(rig.core.command(Command::kCalibrate), Result::kOk);
    ASSERT_EQ(rig.core.command(Command::kSetZero), Result::kOk);
    EXPECT_NEAR(rig.core.position(), 0.0, 0.001);
  }
  JointRig rig(flash, test::rig_params(), hil::gm3506_joint_plant(), 0.9);
  rig.core.boot();
  EXPECT_NEAR(rig.core.position(), 0.2, 0.002);
  EXPECT_EQ(rig.core.command(Command::kClosedLoop), Result::kOk);
}
