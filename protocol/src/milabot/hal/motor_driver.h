// A BLDC motor with its FOC inner loop and its gate driver, seen from a joint core: the core asks
// for a motor-shaft velocity, the inner loop (SimpleFOC's velocity PID and loopFOC() on the board,
// a plant model in hil_mocks) makes it within the voltage and current limits. The gate driver's
// status (DRV8316 IC_STAT / STAT1 / STAT2 over SPI) is mapped onto DriverStatus bits.
#ifndef MILABOT_HAL_MOTOR_DRIVER_H
#define MILABOT_HAL_MOTOR_DRIVER_H

#include <stdint.h>

namespace milabot {
namespace hal {

enum DriverStatus : uint16_t {
  kDriverOk = 0,
  kDriverFault = 1u << 0,               // IC_STAT.FAULT / nFAULT pin: outputs are off
  kDriverOverCurrent = 1u << 1,         // IC_STAT.OCP (any phase)
  kDriverOverTemperature = 1u << 2,     // STAT1.OTS: thermal shutdown
  kDriverTemperatureWarning = 1u << 3,  // STAT1.OTW: warning only, the driver still runs
  kDriverOverVoltage = 1u << 4,         // IC_STAT.OVP
  kDriverUnderVoltage = 1u << 5,        // charge pump or buck under-voltage (STAT2)
  kDriverSpiError = 1u << 6,            // IC_STAT.SPI_FLT / STAT2 parity, clock, address
  kDriverNoAnswer = 1u << 7,            // the driver did not answer its status read
};

// Electrical alignment of the motor encoder to the rotor (SimpleFOC's zero_electric_angle and
// sensor_direction), found by a calibration run and stored in flash.
struct MotorAlignment {
  float zero_electric_angle;  // rad, 0 .. 2*pi
  int8_t direction;           // +1 or -1 (sensor counts up when the rotor turns forward)
};

class MotorDriver {
 public:
  // Powers the bridge (driver enabled, inner loop running). False if the driver refuses.
  virtual bool enable() = 0;
  // Floats the phases (motor limp). Only for IDLE and unrecoverable faults.
  virtual void disable() = 0;
  // Limits the inner loop obeys: phase voltage (V), q current (A), motor-shaft velocity (rad/s).
  virtual void set_limits(float voltage_v, float current_a, float velocity_rad_s) = 0;
  // Target of the inner velocity loop, motor shaft, rad/s.
  virtual void set_velocity(float motor_rad_s) = 0;
  // Present q current (A), measured or estimated from the applied voltage.
  virtual float current_a() const = 0;
  // Gate-driver status bits (DriverStatus); slow (SPI), the core asks for it at a low rate.
  virtual uint16_t status() = 0;
  // The driver's raw status registers as last read by status() (DRV8316: IC_STAT | STAT1 << 8 |
  // STAT2 << 16), for diagnostics.
  virtual uint32_t raw_status() const = 0;
  // Motor supply voltage (V), measured by the board (0 when it cannot measure it).
  virtual float supply_voltage() const = 0;
  // Clears the driver's latched fault bits (the core does it only when told to clear faults).
  virtual void clear_faults() = 0;
  // Runs the sensor alignment (the rotor moves a few electrical degrees, about 1 s on the board).
  virtual bool align(MotorAlignment& out) = 0;
  // Uses a stored alignment instead of running one.
  virtual bool apply_alignment(const MotorAlignment& alignment) = 0;

 protected:
  ~MotorDriver() = default;
};

}  // namespace hal
}  // namespace milabot

#endif  // MILABOT_HAL_MOTOR_DRIVER_H
