// Parameters of one joint module: mechanics, loop rate, gains, limits, protections. Every number
// the controller uses is here; the bus exposes the ones a master may tune (limits, gains,
// watchdog). Defaults are those of the MILAbot joint: GM3506 (11 pole pairs), 1:36 planetary then
// 1:4 spur (1:144), AS5047 on both shafts, 14 V supply.
#ifndef MILABOT_JOINT_PARAMS_H
#define MILABOT_JOINT_PARAMS_H

#include <stdint.h>

namespace milabot {
namespace joint {

struct JointParams {
  // Mechanics.
  float gear_ratio;        // motor turns per output turn (144)
  uint8_t pole_pairs;      // 11 (GM3506)
  int8_t output_direction; // +1: output encoder counts up when the joint angle increases
  int8_t motor_direction;  // +1: motor turns forward when the joint angle increases

  // Loop.
  uint16_t control_hz;     // output position loop rate (>= 500 Hz)
  float kp;                // output velocity per position error (1/s)
  float ki;                // output velocity per integrated error (1/s^2)
  float kd;                // output velocity per velocity error (dimensionless)
  float integral_limit;    // clamp of ki * integral (rad/s)
  float velocity_filter_hz;  // cut-off of the output velocity estimate

  // Motion limits (output shaft).
  float velocity_limit;    // rad/s
  float accel_limit;       // rad/s^2
  float position_min;      // rad, soft limit
  float position_max;      // rad, soft limit
  float limit_margin;      // rad: measured position beyond a soft limit by this much faults

  // Inner loop limits (motor side, passed to SimpleFOC).
  float voltage_limit;     // V (phase voltage, <= supply / 2)
  float current_limit;     // A
  float overcurrent_factor;  // a current above factor * current_limit for overcurrent_ms faults
  uint16_t overcurrent_ms;

  // Protections.
  float tracking_limit;    // rad: |reference - position| above this for tracking_ms faults
  uint16_t tracking_ms;
  float backlash;          // rad (output): free play between motor/ratio and output encoder
  float slip_limit;        // rad (output): drift of that play beyond backlash/2 faults (slip)
  uint16_t magnitude_min;  // AS5047 CORDIC magnitude window; outside it the encoder faults
  uint16_t magnitude_max;
  uint8_t encoder_error_reads;  // consecutive bad angle reads that make an encoder fault
  uint16_t diagnostics_hz;      // rate of encoder diagnostics and driver status reads
  float supply_min;        // V: a measured supply below this (and above 1 V) faults

  // Bus watchdog: silence longer than this in CLOSED_LOOP holds the joint (0: off).
  uint16_t watchdog_ms;
  // Output encoder count at the joint's zero (until a calibration sets one).
  uint16_t output_zero_raw;
};

// The MILAbot joint. Gains were tuned on the hil_mocks plant (tests/test_joint).
inline JointParams default_joint_params() {
  JointParams p{};
  p.gear_ratio = 144.0f;
  p.pole_pairs = 11;
  p.output_direction = 1;
  p.motor_direction = 1;
  p.control_hz = 1000;
  p.kp = 20.0f;
  p.ki = 40.0f;
  p.kd = 0.0f;
  p.integral_limit = 0.3f;
  p.velocity_filter_hz = 50.0f;
  p.velocity_limit = 0.6f;
  p.accel_limit = 3.0f;
  p.position_min = -2.8f;
  p.position_max = 2.8f;
  p.limit_margin = 0.1f;
  p.voltage_limit = 7.0f;
  p.current_limit = 1.2f;
  p.overcurrent_factor = 1.5f;
  p.overcurrent_ms = 50;
  p.tracking_limit = 0.15f;
  p.tracking_ms = 100;
  p.backlash = 0.02f;
  p.slip_limit = 0.08f;
  p.magnitude_min = 2000;
  p.magnitude_max = 12000;
  p.encoder_error_reads = 3;
  p.diagnostics_hz = 50;
  p.supply_min = 9.0f;
  p.watchdog_ms = 200;
  p.output_zero_raw = 0;
  return p;
}

}  // namespace joint
}  // namespace milabot

#endif  // MILABOT_JOINT_PARAMS_H
