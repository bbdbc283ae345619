// The gripper's two pieces of hardware, behind the narrowest interfaces the core needs. The board
// layer implements them with megaTinyCore's Servo and analogRead; hil_mocks/src/servo_model.h
// models both (a hobby servo with a potentiometer on its output) for the native tests.
#ifndef MILABOT_GRIPPER_HAL_H
#define MILABOT_GRIPPER_HAL_H

#include <stdint.h>

namespace milabot {
namespace gripper {

// A hobby servo driven by a 50 Hz pulse. The core writes a pulse width whenever it changes and
// never stops the pulses: a servo without pulses goes limp, which a foot must never do.
class ServoOutput {
 public:
  virtual void write_us(uint16_t pulse_us) = 0;

 protected:
  ~ServoOutput() = default;
};

// The potentiometer on the servo output, read by the ADC: 10-bit counts (0..1023).
class PositionSensor {
 public:
  virtual uint16_t read_raw() = 0;

 protected:
  ~PositionSensor() = default;
};

}  // namespace gripper
}  // namespace milabot

#endif  // MILABOT_GRIPPER_HAL_H
