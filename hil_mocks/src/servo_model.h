// A hobby servo with a potentiometer on its output, as the gripper module sees it: a pulse width
// in, ADC counts out. The servo's own loop turns the output toward the angle the pulse asks for at
// its no-load speed, slowed by the load torque and stopped when the load reaches the stall
// torque; a jam switch or an obstacle angle stops the output (a block in the way, a jaw caught on
// the lattice); the potentiometer adds deterministic ADC noise and can be broken (stuck reading).
//
// The model knows nothing about the gripper core: tests and the software robot adapt it to the
// core's ServoOutput / PositionSensor interfaces in a few lines.
#ifndef MILABOT_HIL_SERVO_MODEL_H
#define MILABOT_HIL_SERVO_MODEL_H

#include <stdint.h>

namespace milabot {
namespace hil {

struct ServoParams {
  const char* name;
  double deg_per_us;          // output angle per microsecond of pulse, 0 deg at 1500 us
  double no_load_dps;         // no-load speed, degrees per second
  double stall_torque_nm;     // load at which the servo stops moving
  double deadband_us;         // pulse changes smaller than this do not move the servo
  double pot_counts_per_deg;  // potentiometer + 12-bit ADC gain
  double pot_zero_counts;     // ADC counts at 0 deg
  double pot_noise_counts;    // uniform noise amplitude, +/- counts
};

// FeeTech standard-size servo of a foot (holds the robot: high torque, slower).
ServoParams feetech_foot_params();
// MG90S micro servo of a carrier petal (light and fast, little torque).
ServoParams mg90s_carrier_params();

class ServoModel {
 public:
  explicit ServoModel(const ServoParams& params, uint32_t noise_seed = 0x1234567u);

  // Input: the pulse width the servo receives from now on (clipped to 500..2500 us).
  void write_us(uint16_t pulse_us);
  // Output: one 12-bit ADC conversion of the potentiometer (0..4095).
  uint16_t read_pot();
  // Advances the mechanics by dt seconds.
  void advance(double dt_s);

  // Loads and faults.
  void set_load_torque(double nm) { load_nm_ = nm < 0 ? -nm : nm; }
  void set_jammed(bool jammed) { jammed_ = jammed; }          // output cannot move at all
  // An obstacle at an angle: the output cannot cross it from the side it is on now.
  void set_obstacle(double angle_deg) {
    obstacle_ = angle_deg;
    obstacle_above_ = angle_deg >= angle_;
    has_obstacle_ = true;
  }
  void clear_obstacle() { has_obstacle_ = false; }
  void set_pot_stuck(uint16_t counts) { pot_stuck_ = counts; pot_broken_ = true; }
  void clear_pot_fault() { pot_broken_ = false; }
  void set_angle(double deg) { angle_ = deg; }               // initial condition / hand-moved

  double angle_deg() const { return angle_; }
  double commanded_deg() const;
  uint16_t pulse_us() const { return pulse_us_; }
  bool has_pulse() const { return has_pulse_; }
  uint32_t writes() const { return writes_; }
  const ServoParams& params() const { return params_; }
  // The angle a pulse width asks for, and the noiseless ADC counts at an angle.
  double angle_for_us(double pulse_us) const;
  double pot_counts_at(double angle_deg) const;

 private:
  double noise();

  ServoParams params_;
  uint32_t rng_;
  double angle_ = 0.0;
  double load_nm_ = 0.0;
  double obstacle_ = 0.0;
  uint16_t pulse_us_ = 1500;
  uint16_t pot_stuck_ = 0;
  uint32_t writes_ = 0;
  bool has_pulse_ = false;
  bool jammed_ = false;
  bool has_obstacle_ = false;
  bool obstacle_above_ = false;
  bool pot_broken_ = false;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_SERVO_MODEL_H
