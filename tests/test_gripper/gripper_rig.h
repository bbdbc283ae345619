// Test rig of the gripper suites: the core on hil_mocks' simulated clock and RAM EEPROM, driving
// the servo-and-potentiometer model through two small adapters.
#ifndef MILABOT_TESTS_GRIPPER_RIG_H
#define MILABOT_TESTS_GRIPPER_RIG_H

#include <stdint.h>
#include <string.h>

#include <gtest/gtest.h>

#include "gripper.h"
#include "ram_storage.h"
#include "servo_model.h"
#include "sim_clock.h"

namespace milabot {
namespace gripper_test {

class ModelServo : public gripper::ServoOutput {
 public:
  explicit ModelServo(hil::ServoModel& model) : model_(model) {}
  void write_us(uint16_t pulse_us) override { model_.write_us(pulse_us); }

 private:
  hil::ServoModel& model_;
};

class ModelPot : public gripper::PositionSensor {
 public:
  explicit ModelPot(hil::ServoModel& model) : model_(model) {}
  uint16_t read_raw() override { return model_.read_pot(); }

 private:
  hil::ServoModel& model_;
};

inline hil::ServoParams params_for(gripper::Kind kind) {
  return kind == gripper::Kind::kFoot ? hil::feetech_foot_params() : hil::mg90s_carrier_params();
}

// Writes a calibration record into the EEPROM image, as a calibrated module would have it.
inline void store_record(hil::RamStorage& storage, const gripper::Calibration& cal) {
  uint8_t record[gripper::kRecordSize];
  gripper::encode_record(cal, record);
  ASSERT_TRUE(storage.write(gripper::kRecordOffset, record, sizeof record));
}

// One module: servo model + core, stepped together 1 ms at a time. By default the EEPROM holds
// the nominal calibration of the kind (which matches the model's nominal servo and pot).
struct Rig {
  explicit Rig(gripper::Kind kind, bool calibrated = true)
      : model(params_for(kind)), servo(model), pot(model), core(kind, clock, servo, pot, storage) {
    if (calibrated) store_record(storage, gripper::default_calibration(kind));
  }
  // Places the jaw at the angle a pulse width would put it, then boots the core.
  void boot_at_us(double pulse_us) {
    model.set_angle(model.angle_for_us(pulse_us));
    core.begin();
  }
  void step_ms() {
    clock.advance_us(1000);
    model.advance(0.001);
    core.update();
  }
  void run_ms(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) step_ms();
  }
  // Runs until the core reports `state`; returns the milliseconds it took (or limit + 1).
  uint32_t run_until(gripper::State state, uint32_t limit_ms) {
    for (uint32_t t = 0; t <= limit_ms; ++t) {
      if (core.state() == state) return t;
      step_ms();
    }
    return limit_ms + 1;
  }
  // The jaw angle at a fraction of the calibrated travel (0 closed, 1 open).
  double angle_at(double fraction) const {
    const gripper::Calibration& c = core.calibration();
    return model.angle_for_us(c.closed_us + (c.open_us - c.closed_us) * fraction);
  }
  // Noiseless potentiometer counts of the jaw's true angle.
  double true_counts() const { return model.pot_counts_at(model.angle_deg()); }

  hil::SimClock clock;
  hil::RamStorage storage;
  hil::ServoModel model;
  ModelServo servo;
  ModelPot pot;
  gripper::Gripper core;
};

}  // namespace gripper_test
}  // namespace milabot

#endif  // MILABOT_TESTS_GRIPPER_RIG_H
