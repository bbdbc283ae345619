// The joint module's control core: a small state machine around an output-shaft position loop.
//
// States and transitions (nothing else moves the state; docs/joint-module.md has the diagram):
//
//   BOOT        -> IDLE         boot(): calibration loaded from flash (reused when valid) or not
//   IDLE        -> CALIBRATE    command kCalibrate (the rotor moves a little)
//   IDLE        -> CLOSED_LOOP  command kClosedLoop (needs a valid calibration, no latched fault)
//   IDLE        -> HOLD         command kHold (same conditions)
//   CALIBRATE   -> IDLE         alignment done and stored in flash
//   CALIBRATE   -> FAULT        alignment failed (kFaultCalibration)
//   CLOSED_LOOP -> HOLD         command kHold, or the bus watchdog expired (kWarnWatchdogHold)
//   HOLD        -> CLOSED_LOOP  command kClosedLoop
//   CLOSED_LOOP,HOLD -> IDLE    command kIdle (the only way the motor goes limp on purpose)
//   any but BOOT -> FAULT       a protection tripped; the fault bits latch
//   FAULT       -> HOLD         command kClearFaults when the cause is gone and the motor can hold
//   FAULT       -> IDLE         command kClearFaults when the joint was never holding
//
// Loop (tick(), at params.control_hz, >= 500 Hz): read both encoders, unwrap the motor encoder,
// estimate output velocity, check protections, advance the trapezoidal profile, and command the
// inner (SimpleFOC) velocity loop: v_motor = ratio * dir * (v_ff + kp*e + ki*integral(e)).
// In FAULT the joint keeps holding its position when the driver and the motor encoder still
// work (tracking, limit, slip, output encoder faults); it is disabled only when it cannot hold.
// Every method runs in the main context; the bus ISR talks to it through JointSlave's mailbox.
#ifndef MILABOT_JOINT_CONTROLLER_H
#define MILABOT_JOINT_CONTROLLER_H

#include <stdint.h>

#include "calibration.h"
#include "milabot/bus/registers.h"
#include "joint_params.h"
#include "milabot/hal/clock.h"
#include "milabot/hal/encoder.h"
#include "milabot/hal/motor_driver.h"
#include "milabot/hal/storage.h"
#include "profile.h"

namespace milabot {
namespace joint {

enum class State : uint8_t {
  kBoot = 0,
  kIdle = 1,
  kCalibrate = 2,
  kClosedLoop = 3,
  kHold = 4,
  kFault = 5,
};

// Latched fault bits (cleared only by kClearFaults). They ARE the bus FAULT_BITS of a joint
// (bus::JointFault indexes, docs/bus.md), so the slave publishes them unchanged.
enum Fault : uint32_t {
  kFaultNone = 0,
  kFaultDriver = 1u << 0,            // DRV8316 FAULT / OCP / SPI / over-voltage
  kFaultOverTemperature = 1u << 1,   // DRV8316 thermal shutdown
  kFaultMotorEncoder = 1u << 2,      // motor AS5047: unreadable or error flags
  kFaultOutputEncoder = 1u << 3,     // output AS5047: unreadable or error flags
  kFaultEncoderMagnitude = 1u << 4,  // a magnet's CORDIC magnitude outside its window
  kFaultTracking = 1u << 5,          // |reference - position| > tracking_limit: blocked joint
  kFaultSlip = 1u << 6,              // motor/ratio and output disagree beyond the backlash
  kFaultPositionLimit = 1u << 7,     // measured position beyond a soft limit + margin
  kFaultOverCurrent = 1u << 8,       // current above overcurrent_factor * current_limit
  kFaultUnderVoltage = 1u << 9,      // supply below supply_min or DRV8316 under-voltage
  kFaultCalibration = 1u << 10,      // alignment failed or could not be stored
};

// Faults that leave the joint unable to hold (the bridge or commutation is gone).
static const uint32_t kFaultsThatDisable = kFaultDriver | kFaultOverTemperature |
                                           kFaultMotorEncoder | kFaultOverCurrent |
                                           kFaultUnderVoltage | kFaultCalibration;

// The core's fault bits are the bus's (compile-time check of the shared enum).
static_assert(kFaultDriver == 1u << static_cast<uint8_t>(bus::JointFault::kDriverFault), "");
static_assert(kFaultOverTemperature == 1u << static_cast<uint8_t>(bus::JointFault::kOverTemperature), "");
static_assert(kFaultMotorEncoder == 1u << static_cast<uint8_t>(bus::JointFault::kEncoderMotor), "");
static_assert(kFaultOutputEncoder == 1u << static_cast<uint8_t>(bus::JointFault::kEncoderOutput), "");
static_assert(kFaultEncoderMagnitude == 1u << static_cast<uint8_t>(bus::JointFault::kEncoderMagnitude), "");
static_assert(kFaultTracking == 1u << static_cast<uint8_t>(bus::JointFault::kTrackingError), "");
static_assert(kFaultSlip == 1u << static_cast<uint8_t>(bus::JointFault::kSlip), "");
static_assert(kFaultPositionLimit == 1u << static_cast<uint8_t>(bus::JointFault::kSoftLimit), "");
static_assert(kFaultOverCurrent == 1u << static_cast<uint8_t>(bus::JointFault::kOverCurrent), "");
static_assert(kFaultUnderVoltage == 1u << static_cast<uint8_t>(bus::JointFault::kUnderVoltage), "");
static_assert(kFaultCalibration == 1u << static_cast<uint8_t>(bus::JointFault::kCalibrationInvalid), "");

// Status bits (not faults): reported, set and cleared by the controller itself.
enum Warning : uint16_t {
  kWarnNone = 0,
  kWarnUncalibrated = 1u << 0,      // no valid calibration: closed loop refused
  kWarnWatchdogHold = 1u << 1,      // holding because the bus went silent (until a mode command)
  kWarnTemperature = 1u << 2,       // DRV8316 over-temperature warning
  kWarnEncoderGlitch = 1u << 3,     // a bad encoder read was skipped (since the last status read)
  kWarnMoving = 1u << 4,            // a profile is running
  kWarnCalibrationLoaded = 1u << 5, // the calibration in use came from flash
};

enum class Command : uint8_t {
  kIdle = 0,
  kClosedLoop = 1,
  kHold = 2,
  kCalibrate = 3,
  kClearFaults = 4,
  kSetZero = 5,  // the present output position becomes 0 (stored with the calibration)
};

enum class Result : uint8_t {
  kOk = 0,
  kWrongState = 1,       // not allowed in the present state
  kNotCalibrated = 2,
  kFaulted = 3,          // a fault is latched
  kOutOfLimits = 4,      // target outside the soft limits
  kTooShort = 5,         // duration shorter than the velocity/acceleration limits allow
  kBadValue = 6,         // not finite, or a limit/gain out of its range
  kStorageFailed = 7,
};

const char* state_name(State state);
const char* result_name(Result result);

struct Telemetry {
  State state;
  uint32_t faults;
  uint16_t warnings;
  float position;        // output, rad
  float velocity;        // output, rad/s
  float reference;       // profile position now, rad
  float target;          // final target of the move, rad
  float current;         // q current, A
  float gear_error;      // motor/ratio - output beyond the backlash band centre, rad
  uint16_t output_magnitude;
  uint16_t motor_magnitude;
  uint16_t driver_status;
  uint32_t driver_raw;
  float supply_voltage;
  uint32_t move_remaining_us;
};

class JointController {
 public:
  JointController(const JointParams& params, hal::Encoder& output_encoder,
                  hal::Encoder& motor_encoder, hal::MotorDriver& driver, hal::Clock& clock,
                  hal::Storage& storage);

  // BOOT -> IDLE: loads the calibration, reads the absolute output position.
  void boot();
  // One control period; call at params().control_hz. Returns the motor velocity it commanded.
  float tick();

  Result command(Command command);
  // Moves to `position` (rad). duration_s <= 0: as fast as the limits allow; otherwise arrive in
  // exactly duration_s (for moves synchronised across joints). Only in CLOSED_LOOP.
  Result move_to(float position, float duration_s);
  // Every valid bus frame feeds the watchdog (the core's own timer, params.watchdog_ms)...
  void feed_watchdog();
  // ...or the bus slave's timer says the master is silent: CLOSED_LOOP -> HOLD (stop at the
  // acceleration limit, hold there, kWarnWatchdogHold). Anything else is left as it is.
  void bus_timeout();
  // What command() / move_to() would answer, without doing anything (the bus validates first).
  Result check_command(Command command) const;
  Result check_move(float position, float duration_s) const;
  // Calibration values written by hand (only in IDLE); `valid` applies the alignment.
  Result set_calibration(const Calibration& cal, bool valid);
  Result save_calibration_now();
  const Calibration& calibration() const { return cal_; }
  bool calibrated() const { return calibrated_; }
  // Lowest fault bit of the first fault latched since the last clear, +1 (0: none).
  uint8_t first_fault_code() const { return first_fault_code_; }

  // Tunables (the bus writes them). Rejected when out of range; motion limits apply to the next
  // move, inner-loop limits at once.
  Result set_motion_limits(float velocity, float accel);
  Result set_soft_limits(float position_min, float position_max);
  Result set_gains(float kp, float ki, float kd);
  Result set_drive_limits(float voltage, float current);
  Result set_tracking_limit(float rad);
  Result set_slip_limit(float rad);
  Result set_watchdog_ms(uint16_t ms);
  // The ranges the setters accept (pure: the bus validates a whole frame before applying it).
  static bool valid_motion_limits(float velocity, float accel);
  static bool valid_soft_limits(float position_min, float position_max);
  static bool valid_gains(float kp, float ki, float kd);
  static bool valid_drive_limits(float voltage, float current);
  static bool valid_bound(float rad);  // tracking and slip bounds

  State state() const { return state_; }
  uint32_t faults() const { return faults_; }
  uint16_t warnings() const { return warnings_; }
  const JointParams& params() const { return params_; }
  Telemetry telemetry() const;
  CalibrationLoad calibration_load() const { return cal_load_; }
  float position() const { return position_; }
  uint32_t ticks() const { return ticks_; }

 private:
  void enter(State next);
  void latch(uint32_t faults);
  bool read_output(float& position);
  bool read_motor();
  void read_diagnostics();
  void check_protections(uint32_t now);
  void hold_here();
  void stop_and_hold(uint32_t now);
  void run_loop(float dt);
  bool drive_allowed() const { return (faults_ & kFaultsThatDisable) == 0; }
  float output_from_motor() const;
  void resync_gear();
  Result run_calibration();

  JointParams params_;
  hal::Encoder& out_enc_;
  hal::Encoder& mot_enc_;
  hal::MotorDriver& driver_;
  hal::Clock& clock_;
  hal::Storage& storage_;

  State state_ = State::kBoot;
  uint32_t faults_ = 0;
  uint8_t first_fault_code_ = 0;
  uint16_t warnings_ = kWarnUncalibrated;
  Calibration cal_{};
  CalibrationLoad cal_load_ = CalibrationLoad::kBlank;
  bool calibrated_ = false;
  bool motor_enabled_ = false;

  // Measurements.
  float position_ = 0.0f;
  float velocity_ = 0.0f;
  float current_ = 0.0f;
  uint16_t out_raw_ = 0;
  uint16_t mot_raw_ = 0;
  int32_t mot_counts_ = 0;       // unwrapped motor encoder counts since boot
  uint8_t out_bad_reads_ = 0;
  uint8_t mot_bad_reads_ = 0;
  uint16_t out_magnitude_ = 0;
  uint16_t mot_magnitude_ = 0;
  uint16_t driver_status_ = 0;
  uint32_t driver_raw_ = 0;
  float supply_ = 0.0f;

  // Motor-output consistency (backlash / slip).
  float gear_base_out_ = 0.0f;
  int32_t gear_base_counts_ = 0;
  float gear_centre_ = 0.0f;     // centre of the backlash band of (motor/ratio - output)
  float gear_error_ = 0.0f;

  // Loop.
  TrapezoidProfile profile_;
  uint32_t move_start_us_ = 0;
  float reference_ = 0.0f;
  float ref_velocity_ = 0.0f;
  float integral_ = 0.0f;
  float motor_command_ = 0.0f;
  uint32_t last_tick_us_ = 0;
  uint32_t ticks_ = 0;
  uint32_t diag_divider_ = 0;

  // Protection timers (microsecond stamps when the condition started).
  uint32_t tracking_since_ = 0;
  uint32_t overcurrent_since_ = 0;
  bool tracking_active_ = false;
  bool overcurrent_active_ = false;
  uint32_t last_bus_us_ = 0;
};

}  // namespace joint
}  // namespace milabot

#endif  // MILABOT_JOINT_CONTROLLER_H
