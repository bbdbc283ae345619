// Stub of SimpleFOC 2.3.4 src/common/base_classes/FOCDriver.h. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_FOCDRIVER_H
#define MILABOT_STUB_SIMPLEFOC_FOCDRIVER_H

#include "Arduino.h"

enum PhaseState : uint8_t {
  PHASE_OFF = 0,  // both sides of the phase are off
  PHASE_ON = 1,   // both sides of the phase are driven with PWM
  PHASE_HI = 2,   // only the high side of the phase is driven with PWM (6-PWM mode only)
  PHASE_LO = 3,   // only the low side of the phase is driven with PWM (6-PWM mode only)
};

enum DriverType { UnknownDriver = 0, BLDC = 1, Stepper = 2 };

class FOCDriver {
 public:
  virtual int init() = 0;
  virtual void enable() = 0;
  virtual void disable() = 0;

  long pwm_frequency;          //!< pwm frequency value in hertz
  float voltage_power_supply;  //!< power supply voltage
  float voltage_limit;         //!< limiting voltage set to the motor

  bool initialized = false;         //!< true if driver was successfully initialized
  void* params = 0;                 //!< pointer to hardware specific parameters of driver
  bool enable_active_high = true;   //!< enable pin should be set to high to enable the driver

  virtual DriverType type() = 0;
};

#endif  // MILABOT_STUB_SIMPLEFOC_FOCDRIVER_H
