// Motor-gearbox plant of a MILAbot joint, with the inner loop SimpleFOC runs on the board, seen
// through hal::MotorDriver (so the joint core cannot tell it from BLDCMotor + DRV8316Driver3PWM).
//
// Mechanics (two masses, semi-implicit Euler at the FOC rate):
//   rotor   J_m dw_m/dt = kt * i_q - reaction/ratio - coulomb_m * sgn - viscous_m * w_m
//   output  J_o dw_o/dt = gear torque - gravity * cos(theta_o + phase) + external
//                         - coulomb_o * sgn - viscous_o * w_o
//   gear    torque = k * (gear_sign * theta_m / ratio - theta_o -+ backlash/2) + c * rate,
//           zero inside the backlash band; Coulomb friction sticks below its break-away torque.
//   blocked switch: the output is held where it is (a block in the way, the lattice).
// Inner loop (SimpleFOC velocity mode, voltage control with phase_resistance set): measured shaft
// velocity from the 14-bit sensor, low-pass Tf, PI (Tustin) to a current set-point clamped to
// current_limit, Uq = i*R + ke*w clamped to voltage_limit; i_q = (Uq*cos(alignment error) -
// ke*w)/R. A wrong sensor direction reverses the torque, no alignment gives no torque.
// The DRV8316 status bits can be injected; FAULT, OCP, OTS, UV, OV switch the bridge off.
#ifndef MILABOT_HIL_MOTOR_PLANT_H
#define MILABOT_HIL_MOTOR_PLANT_H

#include <stdint.h>

#include "milabot/hal/motor_driver.h"

namespace milabot {
namespace hil {

struct MotorPlantParams {
  double gear_ratio;          // 144
  int gear_sign;              // output turns +gear_sign when the rotor turns +
  int pole_pairs;             // 11
  double rotor_inertia;       // kg m^2 (rotor + first gear stage)
  double output_inertia;      // kg m^2 (output shaft + link carried)
  double motor_coulomb;       // N m
  double motor_viscous;       // N m s/rad
  double output_coulomb;      // N m
  double output_viscous;      // N m s/rad
  double backlash;            // rad at the output (full play)
  double gear_stiffness;      // N m/rad at the output
  double gear_damping;        // N m s/rad at the output
  double gravity_torque;      // N m at the output, peak of the cos() load
  double gravity_phase;       // rad
  double kt;                  // N m/A (= ke in V s/rad)
  double phase_resistance;    // ohm
  double supply_voltage;      // V
  double foc_hz;              // loopFOC()/move() rate of the inner loop (and physics step)
  double vel_p;               // A per rad/s
  double vel_i;               // A per rad
  double vel_tf;              // s, velocity low-pass
  double vel_ramp;            // A/s, output ramp of the PID (0: none)
  double true_zero_electric;  // rad: the rotor's real electrical zero
  int sensor_sign;            // motor sensor counts + when the rotor turns +
};

// GM3506 gimbal motor, 1:144 gearbox, a pitch joint carrying a robot link (approximate figures).
MotorPlantParams gm3506_joint_plant();

class MotorPlant final : public hal::MotorDriver {
 public:
  explicit MotorPlant(const MotorPlantParams& params);

  // Advances the plant by dt seconds (in steps of 1/foc_hz; leftover time carries over).
  void advance(double dt_s);

  // hal::MotorDriver
  bool enable() override;
  void disable() override;
  void set_limits(float voltage_v, float current_a, float velocity_rad_s) override;
  void set_velocity(float motor_rad_s) override;
  float current_a() const override { return static_cast<float>(current_sp_); }
  uint16_t status() override;
  uint32_t raw_status() const override;
  float supply_voltage() const override { return static_cast<float>(p_.supply_voltage); }
  void clear_faults() override;
  bool align(hal::MotorAlignment& out) override;
  bool apply_alignment(const hal::MotorAlignment& alignment) override;

  // State for encoders (attach As5047Model to these) and for checks.
  const double* rotor_angle_ptr() const { return &theta_m_; }
  const double* output_angle_ptr() const { return &theta_o_; }
  double rotor_angle() const { return theta_m_; }
  double output_angle() const { return theta_o_; }
  double rotor_velocity() const { return w_m_; }
  double output_velocity() const { return w_o_; }
  double current_q() const { return i_q_; }
  double voltage_q() const { return u_q_; }
  double gear_torque() const { return gear_torque_; }
  double velocity_target() const { return target_; }
  bool enabled() const { return enabled_; }
  const MotorPlantParams& params() const { return p_; }

  // Scenario switches.
  void set_output_angle(double rad);   // place the joint (at rest, gear centred)
  void set_blocked(bool blocked) { blocked_ = blocked; }
  void set_gravity_torque(double nm) { p_.gravity_torque = nm; }
  void set_external_torque(double nm) { external_ = nm; }
  void set_supply_voltage(double v) { p_.supply_voltage = v; }
  // Driver status bits that appear (and latch until clear_faults() unless `persistent`).
  void inject_status(uint16_t bits, bool persistent = false);
  void fail_alignment(bool fail) { fail_align_ = fail; }
  // Makes the output slip by `rad` relative to the rotor (teeth skipped, set screw loose).
  void slip_output(double rad) {
    theta_o_ += rad;
    slip_ += rad;
    blocked_at_ = theta_o_;
  }
  uint32_t align_calls() const { return align_calls_; }
  uint32_t enable_calls() const { return enable_calls_; }

 private:
  void step(double h);
  bool bridge_on() const;

  MotorPlantParams p_;
  double theta_m_ = 0.0, w_m_ = 0.0, theta_o_ = 0.0, w_o_ = 0.0;
  double gear_torque_ = 0.0, i_q_ = 0.0, u_q_ = 0.0;
  double carry_s_ = 0.0;
  // Inner loop.
  bool enabled_ = false;
  double target_ = 0.0;
  double voltage_limit_ = 7.0, current_limit_ = 1.2, velocity_limit_ = 300.0;
  double vel_filtered_ = 0.0, prev_sensor_ = 0.0, integral_ = 0.0, prev_error_ = 0.0;
  double current_sp_ = 0.0;
  bool have_prev_sensor_ = false;
  // Commutation.
  bool aligned_ = false;
  double torque_factor_ = 0.0;  // cos(alignment error), sign of the direction match
  // Faults and scenario.
  uint16_t status_ = 0, persistent_status_ = 0;
  bool blocked_ = false, fail_align_ = false;
  double blocked_at_ = 0.0;
  double external_ = 0.0;
  double slip_ = 0.0;  // accumulated slip: output ahead of rotor/ratio by this much
  uint32_t align_calls_ = 0, enable_calls_ = 0;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_MOTOR_PLANT_H
