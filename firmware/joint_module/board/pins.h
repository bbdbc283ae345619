// Every pin of the MILAbot joint module (Adafruit Feather M4 Express, SAMD51J19) in one place.
// The board layer uses nothing else; change the wiring here only.
//
//   SPI (SCK/MOSI/MISO, the Feather's SPI header) is shared by three devices, each with its own
//   chip select and SPI settings (DRV8316: mode 1, 1 MHz; AS5047: mode 1, 8 MHz). All SPI traffic
//   runs in the main loop (loopFOC, the control tick, the driver status read), never in an
//   interrupt, so transactions cannot interleave.
//   I2C (SDA/SCL) is the module bus to the master; the module is an I2C target.
#ifndef MILABOT_JOINT_BOARD_PINS_H
#define MILABOT_JOINT_BOARD_PINS_H

#include <Arduino.h>

namespace pins {

// DRV8316 three-phase driver: 3-PWM inputs on TCC1 (one timer, so the phases stay in step),
// SPI chip select, DRVOFF (high = outputs off), nFAULT (open drain, low = fault).
constexpr int kPwmA = 9;           // PA19
constexpr int kPwmB = 10;          // PA20
constexpr int kPwmC = 11;          // PA21
constexpr int kDriverCs = 12;      // PA22
constexpr int kDriverOff = 6;      // PA18
constexpr int kDriverFault = A4;   // PA04, input with pull-up

// AS5047 encoders on the shared SPI bus.
constexpr int kMotorEncoderCs = A2;   // motor shaft (commutation, slip check)
constexpr int kOutputEncoderCs = A3;  // output shaft (absolute joint position)

// Motor supply sense: VM through a 100k/10k divider into A5 (12-bit ADC, 3.3 V reference).
constexpr int kSupplySense = A5;
constexpr float kSupplyDivider = 11.0f;

// Bus address straps (pulled up; a strap to GND is a 0): joint index 0..4 -> 0x10 + index.
constexpr int kAddressStrap0 = A0;
constexpr int kAddressStrap1 = A1;
constexpr int kAddressStrap2 = 5;

// Status LED (the Feather's red LED on D13).
constexpr int kLed = 13;

}  // namespace pins

#endif  // MILABOT_JOINT_BOARD_PINS_H
