// The gripper module's core: one state machine for a foot (FeeTech servo holding the robot to the
// lattice) and a carrier (MG90S servo closing a petal around a block). The kind is fixed at
// construction (the board derives it from the bus address). Portable C++14: no Arduino, no heap,
// no floating point.
//
// The potentiometer on the servo output is read by the 12-bit ADC once per 10 ms tick and low-pass
// filtered; a target is "reached" when the filtered reading is within `tolerance` counts of the
// reading calibrated for it (interpolated between the endpoints for a hold). The servo setpoint
// moves toward its target at the calibrated slew rate (microseconds of pulse per second).
//
// Reported state (State), derived ONLY from the measured position and the current goal:
//
//   UNKNOWN   the potentiometer reading is implausible (open or shorted wiring; latches
//             kFaultPotRange), or an uncalibrated module has just booted: nothing is measured,
//             so nothing else is claimed.
//   OPENING   moving toward open (goal open, or a hold target on the open side of the
//             measurement), not yet within the band.
//   CLOSING   the same toward closed.
//   OPEN      measured within the band of the open endpoint.
//   CLOSED    measured within the band of the closed endpoint.
//   HELD      measured within the band of a hold target between the endpoints (also the state
//             at boot when found part-way: it holds where it is). Uncalibrated, HELD means "the
//             setpoint arrived and the potentiometer has stayed within the tolerance for 100 ms"
//             and OPENING/CLOSING the direction the potentiometer moves, since there are
//             no trusted endpoint readings to compare with; OPEN and CLOSED are never reported and
//             there is no jam detection until a calibration is loaded or written.
//   JAMMED    the setpoint reached its target but the measurement did not enter the band within
//             jam_timeout_ms. Latches kFaultJammed; the servo is retargeted to the measured
//             position (no stall current, never limp).
//
// Transitions:
//   boot                   -> calibrated: OPEN / CLOSED / HELD from the first measurement,
//                             holding there (found at an endpoint, the goal is that endpoint);
//                             uncalibrated or potentiometer implausible: drives to the nominal
//                             closed pulse (a foot keeps the robot, a carrier its block)
//   open/close/hold_us     -> OPENING / CLOSING, or straight to the measured end state
//   OPENING/CLOSING        -> OPEN / CLOSED / HELD when the measurement enters the band
//                          -> JAMMED when the setpoint has arrived and the band is not entered
//                             within jam_timeout_ms
//   OPEN/CLOSED/HELD       -> OPENING / CLOSING when the measurement leaves twice the band
//                             (pushed off, slipping); the jam timer restarts
//   any                    -> UNKNOWN on an implausible potentiometer reading
//   JAMMED/UNKNOWN         -> only clear_faults() leaves them (then as at boot, from the
//                             measurement)
//
// Safety rules enforced here, whatever the bus master asks:
//   - A foot moves away from closed (open, hold, new endpoints) only when the caller passes the
//     unlock; the bus slave sets it only for the unlock value in the same frame.
//   - Nothing here depends on the bus: silence leaves the goal, the setpoint and the pulses as they
//     are, so a gripped foot stays gripped and a loaded carrier keeps its block.
//   - kFaultJammed and kFaultPotRange refuse every motion command until cleared on purpose;
//     kFaultStorage and kFaultCalibration are reported (latched) but do not stop motion.
#ifndef MILABOT_GRIPPER_GRIPPER_H
#define MILABOT_GRIPPER_GRIPPER_H

#include <stdint.h>

#include "calibration.h"
#include "gripper_hal.h"
#include "milabot/hal/clock.h"
#include "milabot/hal/storage.h"

namespace milabot {
namespace gripper {

// Values equal to bus::GripperState (checked in gripper_slave.cpp).
enum class State : uint8_t {
  kUnknown = 0,
  kOpening = 1,
  kOpen = 2,
  kClosing = 3,
  kClosed = 4,
  kHeld = 5,
  kJammed = 6,
};

enum class Goal : uint8_t { kHold = 0, kOpen = 1, kClose = 2 };

// Latched faults, bit i = bus::GripperFault i; cleared only by clear_faults().
const uint8_t kFaultJammed = 1u << 0;
const uint8_t kFaultPotRange = 1u << 1;
const uint8_t kFaultStorage = 1u << 2;      // a calibration save did not verify
const uint8_t kFaultCalibration = 1u << 3;  // no valid calibration (EEPROM blank or corrupt)
const uint8_t kBlockingFaults = kFaultJammed | kFaultPotRange;

// Outcome of a command; anything but kOk leaves the gripper exactly as it was.
enum class Result : uint8_t {
  kOk = 0,
  kLocked = 1,         // a foot was asked to move off closed without the unlock
  kFaulted = 2,        // a blocking fault is latched: clear it first
  kBadValue = 3,       // argument out of range / calibration inconsistent
  kStorageFailed = 4,  // EEPROM write did not verify
};

// Potentiometer readings outside this window mean broken wiring, not a position.
const uint16_t kPotPlausibleMin = 32;
const uint16_t kPotPlausibleMax = 4063;
const uint32_t kTickUs = 10000;  // control period
const uint16_t kTickMs = 10;

class Gripper {
 public:
  constexpr Gripper(Kind kind, const hal::Clock& clock, ServoOutput& servo, PositionSensor& pot,
                    hal::Storage& storage)
      : kind_(kind), clock_(clock), servo_(servo), pot_(pot), storage_(storage), cal_() {}
  // (constexpr: a global Gripper is constant-initialized, no start-up code; cal_ set by begin())

  // Loads the calibration (or the nominal one of the kind), measures and holds.
  void begin();
  // Runs the 10 ms control ticks that are due; call it as often as possible.
  void update();

  Result open(bool unlocked);
  Result close();
  // Holds at a pulse width (kServoMinUs..kServoMaxUs).
  Result hold_us(uint16_t pulse_us, bool unlocked);
  Result clear_faults();
  // Applies a new calibration at once (the goal is re-aimed at the new endpoints). A foot needs
  // the unlock when the endpoints or potentiometer readings change. `pot_measured`: the caller
  // measured the potentiometer readings, so the module is calibrated from now on.
  Result set_calibration(const Calibration& cal, bool unlocked, bool pot_measured);
  // Stores the calibration in use in EEPROM (clears config_dirty).
  Result save_calibration();

  // The checks of the commands above, without acting (for the bus slave's validation).
  Result check_motion(bool away_from_closed, bool unlocked) const;
  Result check_calibration(const Calibration& cal, bool unlocked) const;

  Kind kind() const { return kind_; }
  State state() const { return state_; }
  Goal goal() const { return goal_; }
  uint8_t faults() const { return faults_; }
  bool calibrated() const { return calibrated_; }
  bool config_dirty() const { return config_dirty_; }
  // At the commanded target (measured) / on the way to it.
  bool settled() const {
    return state_ == State::kOpen || state_ == State::kClosed || state_ == State::kHeld;
  }
  bool moving() const { return state_ == State::kOpening || state_ == State::kClosing; }
  const Calibration& calibration() const { return cal_; }
  int16_t position_pm() const;  // 0 closed .. 1000 open (from the filtered reading)
  uint16_t pot_filtered() const { return static_cast<uint16_t>((pot_q4_ + 8u) >> 4); }
  uint16_t pot_raw() const { return pot_raw_; }
  uint16_t servo_us() const { return setpoint_us_; }
  uint16_t target_us() const { return target_us_; }

 private:
  void tick();
  void measure(uint16_t raw);
  void start_motion(Goal goal, uint16_t target_us);
  void jump_to(Goal goal, uint16_t pulse_us);
  void hold_here();
  State classify_reached() const;
  State moving_state() const;
  uint16_t pot_for_us(uint16_t pulse_us) const;
  uint16_t us_for_pot(uint16_t pot) const;

  const Kind kind_;
  const hal::Clock& clock_;
  ServoOutput& servo_;
  PositionSensor& pot_;
  hal::Storage& storage_;
  Calibration cal_;
  uint32_t last_tick_us_ = 0;
  uint16_t setpoint_us_ = 0;   // servo setpoint (slewed toward target_us_)
  uint16_t target_us_ = 0;
  uint16_t pot_target_ = 0;    // reading expected at the target
  uint16_t pot_q4_ = 0;        // filtered potentiometer, counts x16
  uint16_t pot_raw_ = 0;
  uint16_t settle_ticks_ = 0;  // ticks since the setpoint arrived without the band being reached
  uint8_t setpoint_frac_ = 0;  // hundredths of a microsecond of the setpoint
  State state_ = State::kUnknown;
  Goal goal_ = Goal::kClose;
  uint8_t faults_ = 0;
  bool calibrated_ = false;
  bool config_dirty_ = false;
  bool reached_ = false;
};

}  // namespace gripper
}  // namespace milabot

#endif  // MILABOT_GRIPPER_GRIPPER_H
