#include "motor_plant.h"

#include <math.h>

namespace milabot {
namespace hil {
namespace {

const double kTwoPi = 6.283185307179586;
const uint16_t kBridgeOff = hal::kDriverFault | hal::kDriverOverCurrent |
                            hal::kDriverOverTemperature | hal::kDriverOverVoltage |
                            hal::kDriverUnderVoltage;

double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

// One velocity update of a body with Coulomb + viscous friction; friction never reverses motion
// and holds the body while the other torques stay below the break-away torque.
double friction_step(double w, double torque, double coulomb, double viscous, double inertia,
                     double h) {
  torque -= viscous * w;
  if (w == 0.0) {
    if (fabs(torque) <= coulomb) return 0.0;
    return h * (torque - coulomb * sgn(torque)) / inertia;
  }
  const double next = w + h * (torque - coulomb * sgn(w)) / inertia;
  if (next * w < 0.0) return 0.0;
  return next;
}

}  // namespace

MotorPlantParams gm3506_joint_plant() {
  MotorPlantParams p{};
  p.gear_ratio = 144.0;
  p.gear_sign = 1;
  p.pole_pairs = 11;
  p.rotor_inertia = 2.5e-5;
  p.output_inertia = 0.02;
  p.motor_coulomb = 0.002;
  p.motor_viscous = 2e-6;
  p.output_coulomb = 0.15;
  p.output_viscous = 0.05;
  p.backlash = 0.005;
  p.gear_stiffness = 1500.0;
  p.gear_damping = 2.0;
  p.gravity_torque = 2.0;
  p.gravity_phase = 0.0;
  p.kt = 0.05;
  p.phase_resistance = 5.6;
  p.supply_voltage = 14.0;
  p.foc_hz = 5000.0;
  p.vel_p = 0.06;
  p.vel_i = 2.0;
  p.vel_tf = 0.005;
  p.vel_ramp = 1000.0;
  p.true_zero_electric = 1.234;
  p.sensor_sign = 1;
  return p;
}

MotorPlant::MotorPlant(const MotorPlantParams& params) : p_(params) {}

void MotorPlant::set_output_angle(double rad) {
  theta_o_ = rad;
  theta_m_ = (rad - slip_) * p_.gear_ratio / p_.gear_sign;
  w_o_ = w_m_ = 0.0;
  have_prev_sensor_ = false;
  blocked_at_ = rad;
}

bool MotorPlant::bridge_on() const { return enabled_ && !(status_ & kBridgeOff); }

bool MotorPlant::enable() {
  ++enable_calls_;
  if (status_ & kBridgeOff) return false;
  if (!enabled_) {
    integral_ = 0.0;
    prev_error_ = 0.0;
    current_sp_ = 0.0;
    have_prev_sensor_ = false;
  }
  enabled_ = true;
  return true;
}

void MotorPlant::disable() {
  enabled_ = false;
  target_ = 0.0;
  current_sp_ = 0.0;
}

void MotorPlant::set_limits(float voltage_v, float current_a, float velocity_rad_s) {
  voltage_limit_ = clamp(voltage_v, 0.0, p_.supply_voltage);
  current_limit_ = current_a > 0.0f ? current_a : 0.0;
  velocity_limit_ = velocity_rad_s > 0.0f ? velocity_rad_s : 0.0;
}

void MotorPlant::set_velocity(float motor_rad_s) {
  target_ = clamp(motor_rad_s, -velocity_limit_, velocity_limit_);
}

uint16_t MotorPlant::status() { return static_cast<uint16_t>(status_ | persistent_status_); }

uint32_t MotorPlant::raw_status() const {
  // DRV8316 layout: IC_STAT (FAULT b0, OT b1... as SimpleFOCDrivers decodes it) | STAT1 << 8 |
  // STAT2 << 16; the model keeps its mapped bits in IC_STAT's place.
  return static_cast<uint32_t>(status_ | persistent_status_);
}

void MotorPlant::clear_faults() { status_ = persistent_status_; }

void MotorPlant::inject_status(uint16_t bits, bool persistent) {
  status_ = static_cast<uint16_t>(status_ | bits);
  if (persistent) persistent_status_ = static_cast<uint16_t>(persistent_status_ | bits);
}

bool MotorPlant::align(hal::MotorAlignment& out) {
  ++align_calls_;
  if (fail_align_ || !enabled_ || (status_ & kBridgeOff)) return false;
  // SimpleFOC's alignment finds the electrical zero to within a fraction of a degree.
  out.zero_electric_angle = static_cast<float>(fmod(p_.true_zero_electric + 0.01, kTwoPi));
  out.direction = static_cast<int8_t>(p_.sensor_sign);
  return apply_alignment(out);
}

bool MotorPlant::apply_alignment(const hal::MotorAlignment& alignment) {
  if (alignment.direction != 1 && alignment.direction != -1) return false;
  aligned_ = true;
  const double error = alignment.zero_electric_angle - p_.true_zero_electric;
  torque_factor_ = cos(error) * (alignment.direction == p_.sensor_sign ? 1.0 : -1.0);
  return true;
}

void MotorPlant::advance(double dt_s) {
  const double h = 1.0 / p_.foc_hz;
  carry_s_ += dt_s;
  while (carry_s_ >= h * 0.999999) {
    step(h);
    carry_s_ -= h;
  }
}

void MotorPlant::step(double h) {
  // Inner loop: what SimpleFOC's motor.move() computes from the 14-bit sensor.
  const double counts_per_rad = 16384.0 / kTwoPi;
  const double sensor = floor(theta_m_ * counts_per_rad + 0.5) / counts_per_rad;
  double v_meas = 0.0;
  if (have_prev_sensor_) v_meas = (sensor - prev_sensor_) / h;
  prev_sensor_ = sensor;
  have_prev_sensor_ = true;
  const double alpha = p_.vel_tf / (p_.vel_tf + h);
  vel_filtered_ = alpha * vel_filtered_ + (1.0 - alpha) * v_meas;

  double torque_motor = 0.0;
  if (bridge_on() && aligned_) {
    const double error = target_ - vel_filtered_;
    integral_ = clamp(integral_ + p_.vel_i * h * 0.5 * (error + prev_error_), -current_limit_,
                      current_limit_);
    prev_error_ = error;
    double sp = clamp(p_.vel_p * error + integral_, -current_limit_, current_limit_);
    if (p_.vel_ramp > 0.0) {
      sp = clamp(sp, current_sp_ - p_.vel_ramp * h, current_sp_ + p_.vel_ramp * h);
    }
    current_sp_ = sp;
    const double bemf = p_.kt * w_m_;
    u_q_ = clamp(sp * p_.phase_resistance + bemf, -voltage_limit_, voltage_limit_);
    i_q_ = (u_q_ * torque_factor_ - bemf) / p_.phase_resistance;
    torque_motor = p_.kt * i_q_;
  } else {
    u_q_ = 0.0;
    i_q_ = 0.0;
    current_sp_ = 0.0;
    integral_ = 0.0;
    prev_error_ = 0.0;
  }

  // Gear with backlash between the rotor (through the ratio) and the output.
  const double deflection = p_.gear_sign * theta_m_ / p_.gear_ratio + slip_ - theta_o_;
  const double half = 0.5 * p_.backlash;
  double tg = 0.0;
  if (deflection > half || deflection < -half) {
    const double rate = p_.gear_sign * w_m_ / p_.gear_ratio - w_o_;
    tg = p_.gear_stiffness * (deflection - sgn(deflection) * half) + p_.gear_damping * rate;
  }
  gear_torque_ = tg;

  const double reaction = p_.gear_sign * tg / p_.gear_ratio;
  w_m_ = friction_step(w_m_, torque_motor - reaction, p_.motor_coulomb, p_.motor_viscous,
                       p_.rotor_inertia, h);
  theta_m_ += w_m_ * h;

  if (blocked_) {
    w_o_ = 0.0;
    theta_o_ = blocked_at_;
  } else {
    const double load = -p_.gravity_torque * cos(theta_o_ + p_.gravity_phase) + external_;
    w_o_ = friction_step(w_o_, tg + load, p_.output_coulomb, p_.output_viscous, p_.output_inertia,
                         h);
    theta_o_ += w_o_ * h;
    blocked_at_ = theta_o_;
  }
}

}  // namespace hil
}  // namespace milabot
