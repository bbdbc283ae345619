#include "gripper.h"

#include <string.h>

namespace milabot {
namespace gripper {
namespace {

const uint32_t kMaxLateUs = 4 * kTickUs;  // later than this, skip the missed ticks

uint16_t diff16(uint16_t a, uint16_t b) {
  return a > b ? static_cast<uint16_t>(a - b) : static_cast<uint16_t>(b - a);
}

bool pot_plausible(uint16_t raw) { return raw >= kPotPlausibleMin && raw <= kPotPlausibleMax; }

// a0 + (a1 - a0) * (x - x0) / (x1 - x0) clamped to [lo, hi] (x1 != x0: the calibration guarantees
// it). 16-bit arguments (they travel in registers), one out-of-line copy of the 32-bit product.
__attribute__((noinline)) int16_t lerp(int16_t x, int16_t x0, int16_t x1, int16_t a0, int16_t a1,
                                       int16_t lo, int16_t hi) {
  const int32_t v = a0 + static_cast<int32_t>(a1 - a0) * (x - x0) / (x1 - x0);
  return static_cast<int16_t>(v < lo ? lo : (v > hi ? hi : v));
}

int16_t s16(uint16_t v) { return static_cast<int16_t>(v); }

}  // namespace

void Gripper::begin() {
  calibrated_ = load_calibration(storage_, &cal_);
  if (!calibrated_) cal_ = default_calibration(kind_);
  faults_ = calibrated_ ? 0 : kFaultCalibration;
  config_dirty_ = false;
  last_tick_us_ = clock_.micros();
  goal_ = Goal::kClose;
  target_us_ = cal_.closed_us;
  clear_faults();
  if (!calibrated_ || (faults_ & kFaultPotRange)) {
    // Position unknown or untrusted: drive to closed, where a foot holds the robot and a carrier
    // keeps its block, rather than leaving the servo without pulses.
    jump_to(Goal::kClose, cal_.closed_us);
    state_ = State::kUnknown;
  }
}

void Gripper::update() {
  // One tick per call (the loop calls far more often than every 10 ms); after a long stall the
  // missed ticks are skipped rather than run in a burst.
  const uint32_t now = clock_.micros();
  const uint32_t late = hal::elapsed_us(now, last_tick_us_);
  if (late < kTickUs) return;
  last_tick_us_ = late > kMaxLateUs ? now : last_tick_us_ + kTickUs;
  tick();
}

void Gripper::tick() {
  measure(pot_.read_raw());

  // Slew: slew_us_per_s us/s for 10 ms is slew_us_per_s hundredths of a microsecond.
  if (setpoint_us_ != target_us_) {
    uint16_t step = 0xFFFFu;
    if (cal_.slew_us_per_s != 0) {
      const uint16_t hundredths = static_cast<uint16_t>(setpoint_frac_ + cal_.slew_us_per_s);
      step = static_cast<uint16_t>(hundredths / 100u);
      setpoint_frac_ = static_cast<uint8_t>(hundredths % 100u);
    }
    if (step >= diff16(setpoint_us_, target_us_)) {
      setpoint_us_ = target_us_;
    } else if (setpoint_us_ < target_us_) {
      setpoint_us_ = static_cast<uint16_t>(setpoint_us_ + step);
    } else {
      setpoint_us_ = static_cast<uint16_t>(setpoint_us_ - step);
    }
  }
  servo_.write_us(setpoint_us_);

  if ((faults_ & kBlockingFaults) || !calibrated_) return;
  const uint16_t error = diff16(pot_filtered(), pot_target_);
  if (reached_) {
    if (error > 2u * cal_.tolerance) {
      reached_ = false;
      settle_ticks_ = 0;
      state_ = moving_state();
    } else {
      state_ = classify_reached();
    }
    return;
  }
  if (error <= cal_.tolerance) {
    reached_ = true;
    state_ = classify_reached();
    return;
  }
  state_ = moving_state();
  if (setpoint_us_ != target_us_) return;
  ++settle_ticks_;
  if (static_cast<uint32_t>(settle_ticks_) * kTickMs > cal_.jam_timeout_ms) {
    faults_ |= kFaultJammed;
    // Stop pushing against whatever blocks the jaw, but keep holding (never limp).
    jump_to(goal_, us_for_pot(pot_filtered()));
    state_ = State::kJammed;
  }
}

void Gripper::measure(uint16_t raw) {
  pot_raw_ = raw;
  if (!pot_plausible(raw)) {
    faults_ |= kFaultPotRange;
    state_ = State::kUnknown;
    return;
  }
  // First-order low-pass, time constant about 4 ticks: ADC noise of a few counts averages out.
  const uint16_t sample = static_cast<uint16_t>(raw << 4);
  if (sample > pot_q4_) {
    pot_q4_ = static_cast<uint16_t>(pot_q4_ + ((sample - pot_q4_) >> 2));
  } else {
    pot_q4_ = static_cast<uint16_t>(pot_q4_ - ((pot_q4_ - sample) >> 2));
  }
}

void Gripper::start_motion(Goal goal, uint16_t target_us) {
  goal_ = goal;
  target_us_ = target_us;
  settle_ticks_ = 0;
  if (!calibrated_) {
    state_ = State::kUnknown;  // no trusted endpoint readings: nothing to compare with
    return;
  }
  pot_target_ = goal == Goal::kOpen    ? cal_.pot_open
                : goal == Goal::kClose ? cal_.pot_closed
                                       : pot_for_us(target_us);
  reached_ = diff16(pot_filtered(), pot_target_) <= cal_.tolerance;
  state_ = reached_ ? classify_reached() : moving_state();
}

void Gripper::jump_to(Goal goal, uint16_t pulse_us) {
  setpoint_us_ = pulse_us;
  setpoint_frac_ = 0;
  servo_.write_us(pulse_us);
  start_motion(goal, pulse_us);
}

void Gripper::hold_here() {
  // Found at an endpoint: keep commanding that endpoint (a foot keeps its full grip force);
  // found part-way: hold exactly where it is, so nothing moves.
  const uint16_t pot = pot_filtered();
  Goal goal = Goal::kHold;
  uint16_t here = us_for_pot(pot);
  if (diff16(pot, cal_.pot_closed) <= cal_.tolerance) {
    goal = Goal::kClose;
    here = cal_.closed_us;
  } else if (diff16(pot, cal_.pot_open) <= cal_.tolerance) {
    goal = Goal::kOpen;
    here = cal_.open_us;
  }
  jump_to(goal, here);
}

State Gripper::classify_reached() const {
  // Called only while the measurement is within the (hysteresis) band of the goal's reading.
  if (goal_ == Goal::kClose) return State::kClosed;
  if (goal_ == Goal::kOpen) return State::kOpen;
  const uint16_t pot = pot_filtered();
  if (diff16(pot, cal_.pot_closed) <= cal_.tolerance) return State::kClosed;
  if (diff16(pot, cal_.pot_open) <= cal_.tolerance) return State::kOpen;
  return State::kHeld;
}

State Gripper::moving_state() const {
  // Toward open when the target reading lies on the open side of the present one.
  const bool target_above = pot_target_ > pot_filtered();
  return target_above == (cal_.pot_open > cal_.pot_closed) ? State::kOpening : State::kClosing;
}

uint16_t Gripper::pot_for_us(uint16_t pulse_us) const {
  return static_cast<uint16_t>(lerp(s16(pulse_us), s16(cal_.closed_us), s16(cal_.open_us),
                                    s16(cal_.pot_closed), s16(cal_.pot_open), 0, s16(kPotMax)));
}

uint16_t Gripper::us_for_pot(uint16_t pot) const {
  return static_cast<uint16_t>(lerp(s16(pot), s16(cal_.pot_closed), s16(cal_.pot_open),
                                    s16(cal_.closed_us), s16(cal_.open_us), s16(kServoMinUs),
                                    s16(kServoMaxUs)));
}

int16_t Gripper::position_pm() const {
  return lerp(s16(pot_filtered()), s16(cal_.pot_closed), s16(cal_.pot_open), 0, 1000, -9999,
              9999);
}

Result Gripper::check_motion(bool away_from_closed, bool unlocked) const {
  if (faults_ & kBlockingFaults) return Result::kFaulted;
  if (away_from_closed && kind_ == Kind::kFoot && !unlocked) return Result::kLocked;
  return Result::kOk;
}

Result Gripper::open(bool unlocked) {
  const Result r = check_motion(true, unlocked);
  if (r == Result::kOk) start_motion(Goal::kOpen, cal_.open_us);
  return r;
}

Result Gripper::close() {
  const Result r = check_motion(false, false);
  if (r == Result::kOk) start_motion(Goal::kClose, cal_.closed_us);
  return r;
}

Result Gripper::hold_us(uint16_t pulse_us, bool unlocked) {
  if (pulse_us < kServoMinUs || pulse_us > kServoMaxUs) return Result::kBadValue;
  const Result r = check_motion(true, unlocked);
  if (r == Result::kOk) start_motion(Goal::kHold, pulse_us);
  return r;
}

Result Gripper::clear_faults() {
  const uint16_t raw = pot_.read_raw();
  pot_raw_ = raw;
  if (!pot_plausible(raw)) {
    faults_ |= kFaultPotRange;
    return Result::kFaulted;
  }
  if (faults_ & kFaultPotRange) pot_q4_ = 0;  // the old filter state is stale
  if (pot_q4_ == 0) pot_q4_ = static_cast<uint16_t>(raw << 4);
  faults_ = calibrated_ ? 0 : kFaultCalibration;
  if (calibrated_) {
    hold_here();
  } else {
    start_motion(goal_, target_us_);
  }
  return Result::kOk;
}

Result Gripper::check_calibration(const Calibration& cal, bool unlocked) const {
  if (!calibration_valid(cal)) return Result::kBadValue;
  // Where a foot's "closed" is decides how hard it holds the robot: moving it needs the unlock.
  // (The first four fields are the endpoints: open_us, closed_us, pot_open, pot_closed.)
  const bool moves_endpoints = memcmp(&cal, &cal_, 4 * sizeof(uint16_t)) != 0;
  if (moves_endpoints && kind_ == Kind::kFoot && !unlocked) return Result::kLocked;
  return Result::kOk;
}

Result Gripper::set_calibration(const Calibration& cal, bool unlocked, bool pot_measured) {
  const Result r = check_calibration(cal, unlocked);
  if (r != Result::kOk) return r;
  cal_ = cal;
  config_dirty_ = true;
  if (pot_measured) calibrated_ = true;
  if (faults_ & kBlockingFaults) return Result::kOk;  // stays faulted, holding, until cleared
  const uint16_t target = goal_ == Goal::kOpen    ? cal_.open_us
                          : goal_ == Goal::kClose ? cal_.closed_us
                                                  : target_us_;
  start_motion(goal_, target);
  return Result::kOk;
}

Result Gripper::save_calibration() {
  if (!gripper::save_calibration(storage_, cal_)) {
    faults_ |= kFaultStorage;
    return Result::kStorageFailed;
  }
  config_dirty_ = false;
  return Result::kOk;
}

}  // namespace gripper
}  // namespace milabot
