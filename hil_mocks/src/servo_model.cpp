#include "servo_model.h"

#include <math.h>

namespace milabot {
namespace hil {

ServoParams feetech_foot_params() {
  ServoParams p;
  p.name = "FeeTech foot";
  p.deg_per_us = 0.09;        // 1000 us of pulse = 90 degrees
  p.no_load_dps = 375.0;      // 0.16 s / 60 deg at 6 V
  p.stall_torque_nm = 2.0;    // about 20 kg cm
  p.deadband_us = 3.0;
  p.pot_counts_per_deg = 4095.0 / 270.0;  // a 270 degree pot across the 12-bit ADC range
  p.pot_zero_counts = 2048.0;
  p.pot_noise_counts = 8.0;
  return p;
}

ServoParams mg90s_carrier_params() {
  ServoParams p;
  p.name = "MG90S carrier";
  p.deg_per_us = 0.09;
  p.no_load_dps = 600.0;      // 0.1 s / 60 deg at 4.8 V
  p.stall_torque_nm = 0.18;   // 1.8 kg cm
  p.deadband_us = 5.0;
  p.pot_counts_per_deg = 4095.0 / 270.0;
  p.pot_zero_counts = 2048.0;
  p.pot_noise_counts = 10.0;
  return p;
}

ServoModel::ServoModel(const ServoParams& params, uint32_t noise_seed)
    : params_(params), rng_(noise_seed != 0 ? noise_seed : 1u) {}

void ServoModel::write_us(uint16_t pulse_us) {
  if (pulse_us < 500) pulse_us = 500;
  if (pulse_us > 2500) pulse_us = 2500;
  pulse_us_ = pulse_us;
  has_pulse_ = true;
  ++writes_;
}

double ServoModel::angle_for_us(double pulse_us) const {
  return (pulse_us - 1500.0) * params_.deg_per_us;
}

double ServoModel::commanded_deg() const { return angle_for_us(pulse_us_); }

double ServoModel::pot_counts_at(double angle_deg) const {
  return params_.pot_zero_counts + angle_deg * params_.pot_counts_per_deg;
}

void ServoModel::advance(double dt_s) {
  if (!has_pulse_ || jammed_ || dt_s <= 0.0) return;  // no pulses: no drive (limp, stays put)
  const double error = commanded_deg() - angle_;
  if (fabs(error) <= params_.deadband_us * params_.deg_per_us) return;
  const double headroom = 1.0 - load_nm_ / params_.stall_torque_nm;
  if (headroom <= 0.0) return;  // stalled under the load
  const double step = params_.no_load_dps * headroom * dt_s;
  double next = fabs(error) <= step ? commanded_deg() : angle_ + (error > 0 ? step : -step);
  if (has_obstacle_) {
    if (obstacle_above_ && next > obstacle_) next = obstacle_;
    if (!obstacle_above_ && next < obstacle_) next = obstacle_;
  }
  angle_ = next;
}

double ServoModel::noise() {
  // xorshift32: deterministic across runs and platforms.
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 17;
  rng_ ^= rng_ << 5;
  const double unit = static_cast<double>(rng_) / 4294967295.0;  // 0..1
  return (unit * 2.0 - 1.0) * params_.pot_noise_counts;
}

uint16_t ServoModel::read_pot() {
  if (pot_broken_) return pot_stuck_;
  double counts = floor(pot_counts_at(angle_) + noise() + 0.5);
  if (counts < 0.0) counts = 0.0;
  if (counts > 4095.0) counts = 4095.0;
  return static_cast<uint16_t>(counts);
}

}  // namespace hil
}  // namespace milabot
