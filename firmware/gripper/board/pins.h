// Gripper module board (ATtiny1624, 14 pins, megaTinyCore): every pin and per-module constant in
// one place. The core is pin-free; only firmware/gripper/board/ includes this.
#ifndef MILABOT_GRIPPER_BOARD_PINS_H
#define MILABOT_GRIPPER_BOARD_PINS_H

#include <Arduino.h>

// I2C target on the default TWI pins of the 14-pin tinyAVR 2-series: SDA = PB1, SCL = PB0 (the
// bus pull-ups sit on the master side).
#define MILABOT_PIN_SERVO PIN_PA5  // servo signal (megaTinyCore Servo, TCB0)
#define MILABOT_PIN_POT PIN_PA4    // potentiometer wiper on the servo output (ADC0 AIN4)

// The module's 7-bit bus address, which also decides its kind (docs/gripper-module.md):
//   0x20 foot A, 0x21 foot B, 0x28..0x2A carriers 0..2. Set per module at build time, e.g.
//   PLATFORMIO_BUILD_FLAGS="-D MILABOT_GRIPPER_ADDRESS=0x28" pio run -e gripper -t upload
#ifndef MILABOT_GRIPPER_ADDRESS
#define MILABOT_GRIPPER_ADDRESS 0x20
#endif

#define MILABOT_GRIPPER_FW_VERSION 0x0100  // major << 8 | minor

#endif  // MILABOT_GRIPPER_BOARD_PINS_H
