// One simulated joint module for the tests: plant + two AS5047 models + clock + flash, and the
// real joint core on top. run() advances everything one control period at a time.
#ifndef MILABOT_TEST_JOINT_RIG_H
#define MILABOT_TEST_JOINT_RIG_H

#include <math.h>

#include "as5047_model.h"
#include "joint_controller.h"
#include "motor_plant.h"
#include "ram_storage.h"
#include "sim_clock.h"

namespace milabot {
namespace test {

// Output encoder mounting offset on the rig: the joint's zero reads this count.
const uint16_t kOutputZero = 3000;

inline joint::JointParams rig_params() {
  joint::JointParams p = joint::default_joint_params();
  p.output_zero_raw = kOutputZero;
  return p;
}

struct JointRig {
  explicit JointRig(hil::RamStorage& flash, const joint::JointParams& params = rig_params(),
                    const hil::MotorPlantParams& plant_params = hil::gm3506_joint_plant(),
                    double start_angle = 0.0, uint32_t seed = 1)
      : storage(flash),
        plant(plant_params),
        output_encoder(0x1000u + seed),
        motor_encoder(0x2000u + seed),
        core(params, output_encoder, motor_encoder, plant, clock, storage) {
    plant.set_output_angle(start_angle);
    output_encoder.attach(plant.output_angle_ptr());
    output_encoder.set_mounting(kOutputZero, 1);
    motor_encoder.attach(plant.rotor_angle_ptr());
    motor_encoder.set_mounting(777, plant_params.sensor_sign);
    clock.advance_us(1000);
  }

  uint32_t period_us() const { return 1000000u / core.params().control_hz; }

  // One control period: the plant runs its inner loop for the period, then the core ticks.
  void step() {
    const uint32_t us = period_us();
    plant.advance(us * 1e-6);
    clock.advance_us(us);
    core.tick();
  }
  void run(double seconds, bool feed = true) {
    const int n = static_cast<int>(seconds * core.params().control_hz + 0.5);
    for (int i = 0; i < n; ++i) {
      if (feed) core.feed_watchdog();
      step();
    }
  }
  // Boots, calibrates if needed, enters closed loop; false if any step failed.
  bool start() {
    core.boot();
    if (core.warnings() & joint::kWarnUncalibrated) {
      if (core.command(joint::Command::kCalibrate) != joint::Result::kOk) return false;
    }
    return core.command(joint::Command::kClosedLoop) == joint::Result::kOk;
  }

  hil::SimClock clock;
  hil::RamStorage& storage;
  hil::MotorPlant plant;
  hil::As5047Model output_encoder;
  hil::As5047Model motor_encoder;
  joint::JointController core;
};

// Step-response figures of a move, measured on the plant's true output angle.
struct StepFigures {
  double settle_s;      // from the move command until |error| stays below the band
  double overshoot;     // rad beyond the target, in the direction of the move
  double final_error;   // rad, at the end of the run
};

inline StepFigures measure_move(JointRig& rig, double target, double duration, double run_s,
                                double band) {
  const double start = rig.plant.output_angle();
  const double dir = target > start ? 1.0 : -1.0;
  StepFigures f{-1.0, 0.0, 0.0};
  const int n = static_cast<int>(run_s * rig.core.params().control_hz);
  double last_outside = 0.0;
  for (int i = 0; i < n; ++i) {
    rig.core.feed_watchdog();
    rig.step();
    const double t = (i + 1) / static_cast<double>(rig.core.params().control_hz);
    const double err = rig.plant.output_angle() - target;
    if (dir * err > f.overshoot) f.overshoot = dir * err;
    if (fabs(err) > band) last_outside = t;
  }
  (void)duration;
  f.settle_s = last_outside;
  f.final_error = rig.plant.output_angle() - target;
  return f;
}

}  // namespace test
}  // namespace milabot

#endif  // MILABOT_TEST_JOINT_RIG_H
