// The hil_mocks models the joint tests (and the software robot) stand on.
#include <gtest/gtest.h>
#include <math.h>

#include "as5047_model.h"
#include "motor_plant.h"
#include "ram_storage.h"
#include "sim_clock.h"

using namespace milabot;

TEST(As5047Model, FourteenBitsWithOffsetDirectionAndNoise) {
  hil::As5047Model enc(7);
  enc.set_noise(0.0);
  enc.set_angle(M_PI / 2);
  EXPECT_EQ(enc.read_angle().raw, 4096);
  enc.set_mounting(100, -1);
  EXPECT_EQ(enc.read_angle().raw, (16384 - 4096 + 100) % 16384);
  enc.set_angle(-0.001);  // wraps below zero
  enc.set_mounting(0, 1);
  EXPECT_EQ(enc.read_angle().raw, 16384 - 3);
  // Noise: mean on the true count, standard deviation as set.
  enc.set_noise(2.0);
  enc.set_angle(1.0);
  double sum = 0, sq = 0;
  const int n = 4000;
  const double ideal = 1.0 / (2 * M_PI) * 16384;
  for (int i = 0; i < n; ++i) {
    const hal::EncoderAngle a = enc.read_angle();
    ASSERT_EQ(a.errors, hal::kEncoderOk);
    sum += a.raw - ideal;
    sq += (a.raw - ideal) * (a.raw - ideal);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.2);
  EXPECT_NEAR(sqrt(sq / n), 2.0, 0.2);
}

TEST(As5047Model, ErrorFlagsMagnitudeAndDeadBus) {
  hil::As5047Model enc;
  enc.glitch_next(2, hal::kEncoderParity);
  EXPECT_EQ(enc.read_angle().errors, hal::kEncoderParity);
  EXPECT_EQ(enc.read_angle().errors, hal::kEncoderParity);
  EXPECT_EQ(enc.read_angle().errors, hal::kEncoderOk);
  // ERRFL is clear-on-read in the diagnostics.
  EXPECT_EQ(enc.read_diagnostics().errors, hal::kEncoderParity);
  EXPECT_EQ(enc.read_diagnostics().errors, hal::kEncoderOk);
  enc.set_magnet_errors(hal::kEncoderMagnetLow);
  enc.set_magnitude(300);
  EXPECT_NE(enc.read_angle().errors, hal::kEncoderOk);
  const hal::EncoderDiagnostics d = enc.read_diagnostics();
  EXPECT_TRUE(d.errors & hal::kEncoderMagnetLow);
  EXPECT_EQ(d.magnitude, 300);
  enc.set_dead(true);
  EXPECT_EQ(enc.read_angle().errors, hal::kEncoderNoAnswer);
  EXPECT_EQ(enc.read_diagnostics().errors, hal::kEncoderNoAnswer);
}

TEST(MotorPlant, VelocityLoopTracksAndGravitySagsWhenLimp) {
  hil::MotorPlant plant(hil::gm3506_joint_plant());
  hal::MotorAlignment a{};
  ASSERT_FALSE(plant.align(a)) << "alignment needs the bridge on";
  ASSERT_TRUE(plant.enable());
  ASSERT_TRUE(plant.align(a));
  plant.set_limits(7.0f, 1.2f, 300.0f);
  plant.set_velocity(50.0f);
  plant.advance(0.5);
  EXPECT_NEAR(plant.rotor_velocity(), 50.0, 2.0);
  EXPECT_NEAR(plant.output_velocity(), 50.0 / 144.0, 0.03);
  plant.set_velocity(0.0f);
  plant.advance(0.5);
  plant.disable();
  const double before = plant.output_angle();
  plant.advance(0.5);
  EXPECT_LT(plant.output_angle(), before - 0.01) << "gravity must pull a limp joint down";
}

TEST(MotorPlant, BacklashBlockingAndWrongAlignment) {
  hil::MotorPlantParams p = hil::gm3506_joint_plant();
  p.gravity_torque = 0.0;
  p.backlash = 0.02;
  hil::MotorPlant plant(p);
  ASSERT_TRUE(plant.enable());
  hal::MotorAlignment a{};
  ASSERT_TRUE(plant.align(a));
  plant.set_limits(7.0f, 1.2f, 300.0f);
  // Inside the play the rotor turns, the output does not.
  plant.set_velocity(5.0f);
  plant.advance(0.2);
  EXPECT_GT(plant.rotor_angle() / 144.0, 0.004);
  EXPECT_NEAR(plant.output_angle(), 0.0, 1e-6);
  plant.set_blocked(true);
  plant.set_velocity(100.0f);
  plant.advance(0.5);
  EXPECT_NEAR(plant.output_angle(), 0.0, 1e-9);
  EXPECT_LE(fabs(plant.current_q()), 1.2 + 1e-6);
  // A reversed direction turns the rotor the wrong way.
  hil::MotorPlant wrong(p);
  ASSERT_TRUE(wrong.enable());
  ASSERT_TRUE(wrong.apply_alignment(hal::MotorAlignment{static_cast<float>(p.true_zero_electric), -1}));
  wrong.set_limits(7.0f, 1.2f, 300.0f);
  wrong.set_velocity(20.0f);
  wrong.advance(0.05);
  EXPECT_LT(wrong.rotor_velocity(), 0.0);
}

TEST(MotorPlant, InjectedDriverFaultsSwitchTheBridgeOff) {
  hil::MotorPlant plant(hil::gm3506_joint_plant());
  plant.inject_status(hal::kDriverOverTemperature);
  EXPECT_FALSE(plant.enable());
  EXPECT_TRUE(plant.status() & hal::kDriverOverTemperature);
  plant.clear_faults();
  EXPECT_EQ(plant.status(), 0);
  EXPECT_TRUE(plant.enable());
}

TEST(SimClock, WrapsLikeMicrosButCountsOn) {
  hil::SimClock clock(0xFFFFFF00u);
  clock.advance_us(0x200);
  EXPECT_EQ(clock.micros(), 0x100u);
  EXPECT_EQ(clock.elapsed(), 0x200u);
  EXPECT_EQ(hal::elapsed_us(clock.micros(), 0xFFFFFF00u), 0x200u);
  clock.advance_s(0.5);
  EXPECT_NEAR(clock.seconds(), 0.5 + 512e-6, 1e-9);
}

TEST(RamStorage, PersistsFailsAndTears) {
  hil::RamStorage s(64);
  uint8_t in[4] = {1, 2, 3, 4}, out[4] = {0};
  EXPECT_TRUE(s.read(0, out, 4));
  EXPECT_EQ(out[0], 0xFF);  // erased like flash
  EXPECT_TRUE(s.write(10, in, 4));
  EXPECT_TRUE(s.read(10, out, 4));
  EXPECT_EQ(memcmp(in, out, 4), 0);
  EXPECT_FALSE(s.write(62, in, 4)) << "out of range";
  EXPECT_FALSE(s.read(70, out, 1));
  s.fail_writes(true);
  EXPECT_FALSE(s.write(0, in, 4));
  s.fail_writes(false);
  s.tear_next_write(2);
  EXPECT_TRUE(s.write(20, in, 4));
  EXPECT_TRUE(s.read(20, out, 4));
  EXPECT_EQ(out[1], 2);
  EXPECT_EQ(out[2], 0xFF);
}
