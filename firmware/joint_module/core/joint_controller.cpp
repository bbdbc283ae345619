#include "joint_controller.h"

#include <math.h>

namespace milabot {
namespace joint {
namespace {

const float kTwoPi = 6.28318530718f;
const float kCountToRad = kTwoPi / static_cast<float>(hal::kEncoderCounts);

// Signed difference of two 14-bit counts, in [-8192, 8191].
int32_t count_delta(uint16_t now, uint16_t before) {
  int32_t d = static_cast<int32_t>(now) - static_cast<int32_t>(before);
  if (d >= 8192) d -= 16384;
  if (d < -8192) d += 16384;
  return d;
}

float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
bool finite(float x) { return isfinite(x) != 0; }

const uint8_t kEncoderMagnetErrors =
    hal::kEncoderMagnetLow | hal::kEncoderMagnetHigh | hal::kEncoderCordicOverflow;

}  // namespace

const char* state_name(State state) {
  switch (state) {
    case State::kBoot: return "boot";
    case State::kIdle: return "idle";
    case State::kCalibrate: return "calibrate";
    case State::kClosedLoop: return "closed_loop";
    case State::kHold: return "hold";
    case State::kFault: return "fault";
  }
  return "unknown";
}

const char* result_name(Result result) {
  switch (result) {
    case Result::kOk: return "ok";
    case Result::kWrongState: return "not allowed in this state";
    case Result::kNotCalibrated: return "joint not calibrated";
    case Result::kFaulted: return "a fault is latched";
    case Result::kOutOfLimits: return "target outside the soft limits";
    case Result::kTooShort: return "duration shorter than the limits allow";
    case Result::kBadValue: return "value not finite or out of range";
    case Result::kStorageFailed: return "calibration could not be stored";
  }
  return "unknown";
}

JointController::JointController(const JointParams& params, hal::Encoder& output_encoder,
                                 hal::Encoder& motor_encoder, hal::MotorDriver& driver,
                                 hal::Clock& clock, hal::Storage& storage)
    : params_(params),
      out_enc_(output_encoder),
      mot_enc_(motor_encoder),
      driver_(driver),
      clock_(clock),
      storage_(storage) {}

void JointController::boot() {
  cal_load_ = load_calibration(storage_, params_.pole_pairs, cal_);
  calibrated_ = false;
  warnings_ = kWarnUncalibrated;
  if (cal_load_ == CalibrationLoad::kOk) {
    if ((cal_.flags & kCalMotorAligned) && driver_.apply_alignment(cal_.alignment)) {
      calibrated_ = true;
      warnings_ = kWarnCalibrationLoaded;
    }
    if (!(cal_.flags & kCalOutputZero)) cal_.output_zero_raw = params_.output_zero_raw;
  } else {
    cal_ = Calibration{};
    cal_.alignment.direction = 1;
    cal_.pole_pairs = params_.pole_pairs;
    cal_.output_zero_raw = params_.output_zero_raw;
  }
  driver_.disable();
  motor_enabled_ = false;
  driver_.set_limits(params_.voltage_limit, params_.current_limit,
                     1.5f * params_.velocity_limit * params_.gear_ratio);
  // Absolute output position: a few tries, an encoder that never answers is a fault.
  bool have_output = false;
  for (int i = 0; i < 4 && !have_output; ++i) have_output = read_output(position_);
  const hal::EncoderAngle m = mot_enc_.read_angle();
  mot_raw_ = m.raw;
  mot_counts_ = 0;
  resync_gear();
  profile_.reset(position_);
  reference_ = position_;
  ref_velocity_ = 0.0f;
  velocity_ = 0.0f;
  const uint32_t now = clock_.micros();
  last_tick_us_ = now;
  last_bus_us_ = now;
  move_start_us_ = now;
  state_ = State::kIdle;
  read_diagnostics();
  if (!have_output) latch(kFaultOutputEncoder);
  if (m.errors != hal::kEncoderOk) latch(kFaultMotorEncoder);
}

bool JointController::read_output(float& position) {
  const hal::EncoderAngle a = out_enc_.read_angle();
  if (a.errors != hal::kEncoderOk || a.raw >= hal::kEncoderCounts) {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnEncoderGlitch);
    if (out_bad_reads_ < 255) ++out_bad_reads_;
    if (out_bad_reads_ >= params_.encoder_error_reads) latch(kFaultOutputEncoder);
    return false;
  }
  out_bad_reads_ = 0;
  out_raw_ = a.raw;
  const int32_t d = count_delta(a.raw, cal_.output_zero_raw);
  position = static_cast<float>(params_.output_direction * d) * kCountToRad;
  return true;
}

bool JointController::read_motor() {
  const hal::EncoderAngle a = mot_enc_.read_angle();
  if (a.errors != hal::kEncoderOk || a.raw >= hal::kEncoderCounts) {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnEncoderGlitch);
    if (mot_bad_reads_ < 255) ++mot_bad_reads_;
    if (mot_bad_reads_ >= params_.encoder_error_reads) latch(kFaultMotorEncoder);
    return false;
  }
  mot_bad_reads_ = 0;
  mot_counts_ += count_delta(a.raw, mot_raw_);
  mot_raw_ = a.raw;
  return true;
}

float JointController::output_from_motor() const {
  const float shaft = static_cast<float>(cal_.alignment.direction) *
                      static_cast<float>(mot_counts_ - gear_base_counts_) * kCountToRad;
  return gear_base_out_ + static_cast<float>(params_.motor_direction) * shaft / params_.gear_ratio;
}

void JointController::resync_gear() {
  gear_base_out_ = position_;
  gear_base_counts_ = mot_counts_;
  gear_centre_ = 0.0f;
  gear_error_ = 0.0f;
}

void JointController::read_diagnostics() {
  const hal::EncoderDiagnostics od = out_enc_.read_diagnostics();
  const hal::EncoderDiagnostics md = mot_enc_.read_diagnostics();
  out_magnitude_ = od.magnitude;
  mot_magnitude_ = md.magnitude;
  uint32_t f = 0;
  if (od.errors & (kEncoderMagnetErrors | hal::kEncoderNoAnswer)) f |= kFaultOutputEncoder;
  if (md.errors & (kEncoderMagnetErrors | hal::kEncoderNoAnswer)) f |= kFaultMotorEncoder;
  if (od.magnitude < params_.magnitude_min || od.magnitude > params_.magnitude_max ||
      md.magnitude < params_.magnitude_min || md.magnitude > params_.magnitude_max) {
    f |= kFaultEncoderMagnitude;
  }
  if ((od.errors | md.errors) & ~(kEncoderMagnetErrors | hal::kEncoderNoAnswer)) {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnEncoderGlitch);
  }
  driver_status_ = driver_.status();
  driver_raw_ = driver_.raw_status();
  supply_ = driver_.supply_voltage();
  if (driver_status_ & (hal::kDriverFault | hal::kDriverSpiError | hal::kDriverNoAnswer |
                        hal::kDriverOverVoltage)) {
    f |= kFaultDriver;
  }
  if (driver_status_ & hal::kDriverOverCurrent) f |= kFaultOverCurrent;
  if (driver_status_ & hal::kDriverOverTemperature) f |= kFaultOverTemperature;
  if (driver_status_ & hal::kDriverUnderVoltage) f |= kFaultUnderVoltage;
  // A board that cannot measure the supply reports 0: only a real low reading faults.
  if (supply_ > 1.0f && supply_ < params_.supply_min) f |= kFaultUnderVoltage;
  if (driver_status_ & hal::kDriverTemperatureWarning) {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnTemperature);
  } else {
    warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnTemperature);
  }
  if (f) latch(f);
}

void JointController::latch(uint32_t faults) {
  if (faults_ == 0 && faults != 0) {
    uint8_t bit = 0;
    while (!(faults & (1u << bit))) ++bit;
    first_fault_code_ = static_cast<uint8_t>(bit + 1u);
  }
  faults_ |= faults;
  if (state_ == State::kBoot) return;
  if (!drive_allowed()) {
    driver_.disable();
    motor_enabled_ = false;
    motor_command_ = 0.0f;
  } else if (state_ != State::kFault && motor_enabled_) {
    hold_here();  // keep the joint where it is: a blocked joint must not keep pushing
  }
  if (state_ != State::kFault) enter(State::kFault);
}

void JointController::hold_here() {
  profile_.reset(position_);
  reference_ = position_;
  ref_velocity_ = 0.0f;
  integral_ = 0.0f;
  move_start_us_ = clock_.micros();
  tracking_active_ = false;
}

void JointController::enter(State next) {
  state_ = next;
  tracking_active_ = false;
}

void JointController::feed_watchdog() { last_bus_us_ = clock_.micros(); }

float JointController::tick() {
  const uint32_t now = clock_.micros();
  const float nominal = 1.0f / static_cast<float>(params_.control_hz);
  float dt = static_cast<float>(hal::elapsed_us(now, last_tick_us_)) * 1e-6f;
  if (!(dt > 0.0f) || dt > 20.0f * nominal) dt = nominal;  // first tick or a stall
  last_tick_us_ = now;
  ++ticks_;
  if (state_ == State::kBoot) return 0.0f;

  const int32_t counts_before = mot_counts_;
  const bool motor_ok = read_motor();
  float measured = position_;
  const bool output_ok = read_output(measured);
  const bool gear_valid = calibrated_ && motor_ok && mot_bad_reads_ == 0;

  // Output velocity from the motor encoder (144x finer than the output one).
  float v_raw;
  if (gear_valid) {
    const float shaft = static_cast<float>(cal_.alignment.direction) *
                        static_cast<float>(mot_counts_ - counts_before) * kCountToRad;
    v_raw = static_cast<float>(params_.motor_direction) * shaft / params_.gear_ratio / dt;
  } else {
    v_raw = output_ok ? (measured - position_) / dt : velocity_;
  }
  const float rc = 1.0f / (kTwoPi * params_.velocity_filter_hz);
  velocity_ += (dt / (dt + rc)) * (v_raw - velocity_);

  if (output_ok) {
    position_ = measured;
  } else if (gear_valid) {
    position_ = output_from_motor() - gear_centre_;  // ride through on the motor encoder
  }

  // Backlash band: (motor/ratio - output) may wander within +-backlash/2 of its centre; the
  // centre moving further than slip_limit means teeth skipped or the output shaft slipped.
  if (gear_valid && output_ok) {
    const float e = output_from_motor() - position_;
    const float half = 0.5f * params_.backlash;
    float c = gear_centre_;
    if (e > c + half) c = e - half;
    if (e < c - half) c = e + half;
    gear_centre_ = c;
    gear_error_ = c;
  }

  current_ = driver_.current_a();
  const uint32_t divider = params_.diagnostics_hz > 0 ? params_.control_hz / params_.diagnostics_hz
                                                       : 0u;
  if (divider > 0 && ++diag_divider_ >= divider) {
    diag_divider_ = 0;
    read_diagnostics();
  }
  check_protections(now);
  run_loop(dt);
  return motor_command_;
}

void JointController::check_protections(uint32_t now) {
  const bool powered = motor_enabled_ &&
                       (state_ == State::kClosedLoop || state_ == State::kHold ||
                        state_ == State::kFault);
  uint32_t f = 0;
  if (powered) {
    const float tracking = fabsf(reference_ - position_);
    if (tracking > params_.tracking_limit) {
      if (!tracking_active_) {
        tracking_active_ = true;
        tracking_since_ = now;
      }
      if (hal::elapsed_us(now, tracking_since_) >= 1000u * params_.tracking_ms) {
        f |= kFaultTracking;
      }
    } else {
      tracking_active_ = false;
    }
    // A hold that makes things worse (commutation wrong, runaway) is worse than limp.
    if (state_ == State::kFault && tracking > 2.0f * params_.tracking_limit) {
      f |= kFaultTracking;
      if (motor_enabled_) {
        driver_.disable();
        motor_enabled_ = false;
        motor_command_ = 0.0f;
      }
    }
    if (position_ < params_.position_min - params_.limit_margin ||
        position_ > params_.position_max + params_.limit_margin) {
      f |= kFaultPositionLimit;
    }
    if (fabsf(current_) > params_.overcurrent_factor * params_.current_limit) {
      if (!overcurrent_active_) {
        overcurrent_active_ = true;
        overcurrent_since_ = now;
      }
      if (hal::elapsed_us(now, overcurrent_since_) >= 1000u * params_.overcurrent_ms) {
        f |= kFaultOverCurrent;
      }
    } else {
      overcurrent_active_ = false;
    }
  }
  if (calibrated_ && fabsf(gear_error_) > params_.slip_limit) f |= kFaultSlip;
  // Motor and output still parting after a slip fault: commutation is wrong (a stored
  // direction that does not match the motor) and every hold attempt drives it further.
  if ((faults_ & kFaultSlip) && fabsf(gear_error_) > 2.0f * params_.slip_limit &&
      motor_enabled_) {
    driver_.disable();
    motor_enabled_ = false;
    motor_command_ = 0.0f;
  }
  // Only a new fault changes anything (a latched one keeps holding as it is).
  if (f & ~faults_) latch(f);

  if (state_ == State::kClosedLoop && params_.watchdog_ms > 0 &&
      hal::elapsed_us(now, last_bus_us_) > 1000u * params_.watchdog_ms) {
    bus_timeout();
  }
}

void JointController::stop_and_hold(uint32_t now) {
  const ProfileSample s =
      profile_.sample(static_cast<float>(hal::elapsed_us(now, move_start_us_)) * 1e-6f);
  profile_.plan_stop(s.position, s.velocity, params_.accel_limit);
  move_start_us_ = now;
}

void JointController::bus_timeout() {
  if (state_ != State::kClosedLoop) return;
  // Silence: stop as fast as the acceleration limit allows and hold there. Never limp.
  stop_and_hold(clock_.micros());
  warnings_ = static_cast<uint16_t>(warnings_ | kWarnWatchdogHold);
  enter(State::kHold);
}

void JointController::run_loop(float dt) {
  const bool holding = motor_enabled_ &&
                       (state_ == State::kClosedLoop || state_ == State::kHold ||
                        (state_ == State::kFault && drive_allowed()));
  if (!holding) {
    motor_command_ = 0.0f;
    integral_ = 0.0f;
    warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnMoving);
    return;
  }
  const float t = static_cast<float>(hal::elapsed_us(clock_.micros(), move_start_us_)) * 1e-6f;
  const ProfileSample s = profile_.sample(t);
  reference_ = s.position;
  ref_velocity_ = s.velocity;
  if (t < profile_.duration()) {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnMoving);
  } else {
    warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnMoving);
  }
  const float e = reference_ - position_;
  integral_ = clampf(integral_ + params_.ki * e * dt, -params_.integral_limit,
                     params_.integral_limit);
  const float cap = 1.5f * params_.velocity_limit;
  const float v = clampf(ref_velocity_ + params_.kp * e + integral_ +
                             params_.kd * (ref_velocity_ - velocity_),
                         -cap, cap);
  motor_command_ = v * params_.gear_ratio * static_cast<float>(params_.motor_direction);
  driver_.set_velocity(motor_command_);
}

Result JointController::run_calibration() {
  enter(State::kCalibrate);
  if (!driver_.enable()) {
    latch(kFaultDriver);
    return Result::kFaulted;
  }
  hal::MotorAlignment alignment{};
  const bool aligned = driver_.align(alignment);
  driver_.disable();
  motor_enabled_ = false;
  if (!aligned) {
    latch(kFaultCalibration);
    return Result::kFaulted;
  }
  cal_.alignment = alignment;
  cal_.pole_pairs = params_.pole_pairs;
  cal_.flags = static_cast<uint8_t>(cal_.flags | kCalMotorAligned);
  if (!save_calibration(storage_, cal_)) {
    latch(kFaultCalibration);
    return Result::kStorageFailed;
  }
  calibrated_ = true;
  warnings_ = static_cast<uint16_t>((warnings_ & ~(kWarnUncalibrated | kWarnCalibrationLoaded)));
  // The motor moved during alignment: restart the unwrapped motor count and the gear band.
  const hal::EncoderAngle m = mot_enc_.read_angle();
  if (m.errors == hal::kEncoderOk) mot_raw_ = m.raw;
  read_output(position_);
  resync_gear();
  enter(State::kIdle);
  return Result::kOk;
}

Result JointController::check_command(Command command) const {
  switch (command) {
    case Command::kIdle:
      if (state_ == State::kFault) return Result::kFaulted;
      if (state_ == State::kBoot || state_ == State::kCalibrate) return Result::kWrongState;
      return Result::kOk;
    case Command::kClosedLoop:
    case Command::kHold:
      if (state_ == State::kFault) return Result::kFaulted;
      if (state_ != State::kIdle && state_ != State::kClosedLoop && state_ != State::kHold) {
        return Result::kWrongState;
      }
      return calibrated_ ? Result::kOk : Result::kNotCalibrated;
    case Command::kCalibrate:
      if (state_ == State::kFault) return Result::kFaulted;
      return state_ == State::kIdle ? Result::kOk : Result::kWrongState;
    case Command::kClearFaults:
      return Result::kOk;
    case Command::kSetZero:
      return state_ == State::kIdle ? Result::kOk : Result::kWrongState;
  }
  return Result::kBadValue;
}

Result JointController::check_move(float position, float duration_s) const {
  if (state_ == State::kFault) return Result::kFaulted;
  if (state_ != State::kClosedLoop) return Result::kWrongState;
  if (!finite(position) || !finite(duration_s) || duration_s < 0.0f) return Result::kBadValue;
  if (position < params_.position_min || position > params_.position_max) {
    return Result::kOutOfLimits;
  }
  if (duration_s > 0.0f) {
    const ProfileSample s = profile_.sample(
        static_cast<float>(hal::elapsed_us(clock_.micros(), move_start_us_)) * 1e-6f);
    const float t_min = TrapezoidProfile::min_duration(s.position, s.velocity, position,
                                                       params_.velocity_limit,
                                                       params_.accel_limit);
    if (duration_s < t_min * (1.0f - 1e-5f) - 1e-5f) return Result::kTooShort;
  }
  return Result::kOk;
}

Result JointController::set_calibration(const Calibration& cal, bool valid) {
  if (state_ != State::kIdle) return Result::kWrongState;
  if (cal.output_zero_raw >= hal::kEncoderCounts) return Result::kBadValue;
  if (valid) {
    const float a = cal.alignment.zero_electric_angle;
    if (!finite(a) || a < 0.0f || a >= kTwoPi ||
        (cal.alignment.direction != 1 && cal.alignment.direction != -1)) {
      return Result::kBadValue;
    }
    if (!driver_.apply_alignment(cal.alignment)) return Result::kBadValue;
  }
  cal_ = cal;
  cal_.pole_pairs = params_.pole_pairs;
  cal_.flags = static_cast<uint8_t>(kCalOutputZero | (valid ? kCalMotorAligned : 0));
  if (!valid) cal_.alignment = hal::MotorAlignment{0.0f, 1};
  calibrated_ = valid;
  if (valid) {
    warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnUncalibrated);
  } else {
    warnings_ = static_cast<uint16_t>(warnings_ | kWarnUncalibrated);
  }
  warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnCalibrationLoaded);
  read_output(position_);
  resync_gear();
  profile_.reset(position_);
  reference_ = position_;
  return Result::kOk;
}

Result JointController::save_calibration_now() {
  return save_calibration(storage_, cal_) ? Result::kOk : Result::kStorageFailed;
}

Result JointController::command(Command command) {
  switch (command) {
    case Command::kIdle:
      if (state_ == State::kFault) return Result::kFaulted;
      if (state_ == State::kBoot || state_ == State::kCalibrate) return Result::kWrongState;
      driver_.set_velocity(0.0f);
      driver_.disable();
      motor_enabled_ = false;
      motor_command_ = 0.0f;
      warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnWatchdogHold);
      enter(State::kIdle);
      return Result::kOk;

    case Command::kClosedLoop:
    case Command::kHold: {
      if (state_ == State::kFault) return Result::kFaulted;
      if (state_ != State::kIdle && state_ != State::kClosedLoop && state_ != State::kHold) {
        return Result::kWrongState;
      }
      if (!calibrated_) return Result::kNotCalibrated;
      if (state_ == State::kIdle) {
        if (!driver_.enable()) {
          latch(kFaultDriver);
          return Result::kFaulted;
        }
        motor_enabled_ = true;
        hold_here();
        resync_gear();
      } else if (command == Command::kHold && state_ == State::kClosedLoop) {
        stop_and_hold(clock_.micros());
      }
      warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnWatchdogHold);
      feed_watchdog();
      enter(command == Command::kHold ? State::kHold : State::kClosedLoop);
      return Result::kOk;
    }

    case Command::kCalibrate:
      if (state_ == State::kFault) return Result::kFaulted;
      if (state_ != State::kIdle) return Result::kWrongState;
      return run_calibration();

    case Command::kClearFaults: {
      if (state_ != State::kFault) return Result::kOk;
      const bool could_hold = motor_enabled_ && calibrated_;
      faults_ = 0;
      first_fault_code_ = 0;
      out_bad_reads_ = mot_bad_reads_ = 0;
      overcurrent_active_ = false;
      driver_.clear_faults();
      warnings_ = static_cast<uint16_t>(warnings_ & ~kWarnEncoderGlitch);
      resync_gear();
      if (could_hold) {
        hold_here();
        feed_watchdog();
        enter(State::kHold);
      } else {
        driver_.disable();
        motor_enabled_ = false;
        enter(State::kIdle);
      }
      return Result::kOk;
    }

    case Command::kSetZero: {
      if (state_ != State::kIdle) return Result::kWrongState;
      float p = 0.0f;
      if (!read_output(p)) return Result::kFaulted;
      cal_.output_zero_raw = out_raw_;
      cal_.flags = static_cast<uint8_t>(cal_.flags | kCalOutputZero);
      cal_.pole_pairs = params_.pole_pairs;
      if (!(cal_.flags & kCalMotorAligned)) cal_.alignment = hal::MotorAlignment{0.0f, 1};
      if (!save_calibration(storage_, cal_)) return Result::kStorageFailed;
      read_output(position_);
      resync_gear();
      profile_.reset(position_);
      reference_ = position_;
      return Result::kOk;
    }
  }
  return Result::kBadValue;
}

Result JointController::move_to(float position, float duration_s) {
  if (state_ == State::kFault) return Result::kFaulted;
  if (state_ != State::kClosedLoop) return Result::kWrongState;
  if (!finite(position) || !finite(duration_s) || duration_s < 0.0f) return Result::kBadValue;
  if (position < params_.position_min || position > params_.position_max) {
    return Result::kOutOfLimits;
  }
  const uint32_t now = clock_.micros();
  const ProfileSample s =
      profile_.sample(static_cast<float>(hal::elapsed_us(now, move_start_us_)) * 1e-6f);
  TrapezoidProfile next;
  const PlanResult r = next.plan(s.position, s.velocity, position, params_.velocity_limit,
                                 params_.accel_limit, duration_s);
  if (r == PlanResult::kTooShort) return Result::kTooShort;
  if (r != PlanResult::kOk) return Result::kBadValue;
  profile_ = next;
  move_start_us_ = now;
  if (profile_.duration() > 0.0f) warnings_ = static_cast<uint16_t>(warnings_ | kWarnMoving);
  return Result::kOk;
}

bool JointController::valid_motion_limits(float velocity, float accel) {
  return finite(velocity) && finite(accel) && velocity > 0.0f && velocity <= 20.0f &&
         accel > 0.0f && accel <= 500.0f;
}

bool JointController::valid_soft_limits(float position_min, float position_max) {
  // The output encoder is absolute over one turn only: limits stay inside (-pi, pi).
  return finite(position_min) && finite(position_max) && position_min < position_max &&
         position_min >= -3.1f && position_max <= 3.1f;
}

bool JointController::valid_gains(float kp, float ki, float kd) {
  return finite(kp) && finite(ki) && finite(kd) && kp >= 0.0f && kp <= 500.0f && ki >= 0.0f &&
         ki <= 5000.0f && kd >= 0.0f && kd <= 10.0f;
}

bool JointController::valid_drive_limits(float voltage, float current) {
  return finite(voltage) && finite(current) && voltage > 0.0f && voltage <= 14.0f &&
         current > 0.0f && current <= 5.0f;
}

bool JointController::valid_bound(float rad) { return finite(rad) && rad > 0.0f && rad <= 1.0f; }

Result JointController::set_motion_limits(float velocity, float accel) {
  if (!valid_motion_limits(velocity, accel)) return Result::kBadValue;
  params_.velocity_limit = velocity;
  params_.accel_limit = accel;
  driver_.set_limits(params_.voltage_limit, params_.current_limit,
                     1.5f * velocity * params_.gear_ratio);
  return Result::kOk;
}

Result JointController::set_soft_limits(float position_min, float position_max) {
  if (!valid_soft_limits(position_min, position_max)) return Result::kBadValue;
  params_.position_min = position_min;
  params_.position_max = position_max;
  return Result::kOk;
}

Result JointController::set_gains(float kp, float ki, float kd) {
  if (!valid_gains(kp, ki, kd)) return Result::kBadValue;
  params_.kp = kp;
  params_.ki = ki;
  params_.kd = kd;
  return Result::kOk;
}

Result JointController::set_drive_limits(float voltage, float current) {
  if (!valid_drive_limits(voltage, current)) return Result::kBadValue;
  params_.voltage_limit = voltage;
  params_.current_limit = current;
  driver_.set_limits(voltage, current, 1.5f * params_.velocity_limit * params_.gear_ratio);
  return Result::kOk;
}

Result JointController::set_tracking_limit(float rad) {
  if (!valid_bound(rad)) return Result::kBadValue;
  params_.tracking_limit = rad;
  return Result::kOk;
}

Result JointController::set_slip_limit(float rad) {
  if (!valid_bound(rad)) return Result::kBadValue;
  params_.slip_limit = rad;
  return Result::kOk;
}

Result JointController::set_watchdog_ms(uint16_t ms) {
  if (ms > 60000u) return Result::kBadValue;
  params_.watchdog_ms = ms;
  return Result::kOk;
}

Telemetry JointController::telemetry() const {
  Telemetry t{};
  t.state = state_;
  t.faults = faults_;
  t.warnings = warnings_;
  t.position = position_;
  t.velocity = velocity_;
  t.reference = reference_;
  t.target = profile_.target();
  t.current = current_;
  t.gear_error = gear_error_;
  t.output_magnitude = out_magnitude_;
  t.motor_magnitude = mot_magnitude_;
  t.driver_status = driver_status_;
  t.driver_raw = driver_raw_;
  t.supply_voltage = supply_;
  const float elapsed =
      static_cast<float>(hal::elapsed_us(clock_.micros(), move_start_us_)) * 1e-6f;
  const float remaining = profile_.duration() - elapsed;
  t.move_remaining_us = remaining > 0.0f ? static_cast<uint32_t>(remaining * 1e6f) : 0u;
  return t;
}

}  // namespace joint
}  // namespace milabot
