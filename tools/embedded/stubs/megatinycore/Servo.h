// Stub of megaTinyCore 2.6.x libraries/Servo/src/Servo.h (Spence Konde's megaAVR/tinyAVR Servo on
// a type-B timer): the Servo class with upstream's members and signatures (attach(byte pin),
// writeMicroseconds(unsigned int), attached() non-const) and pulse-width constants. Bodies
// (core.cpp) are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_MEGATINYCORE_SERVO_H
#define MILABOT_STUB_MEGATINYCORE_SERVO_H

#include <Arduino.h>
#include <inttypes.h>

#define Servo_VERSION 2
#define MIN_PULSE_WIDTH 544
#define MAX_PULSE_WIDTH 2400
#define DEFAULT_PULSE_WIDTH 1500
#define REFRESH_INTERVAL 20000UL
#define SERVOS_PER_TIMER 12
#define INVALID_SERVO 255
#define MAX_SERVOS (1 * SERVOS_PER_TIMER)

class Servo {
 public:
  Servo();
  uint8_t attach(byte pin);
  uint8_t attach(byte pin, int min, int max);
  void detach();
  void write(unsigned int value);
  void writeMicroseconds(unsigned int value);
  int read();
  unsigned int readMicroseconds();
  bool attached();

 private:
  uint8_t servoIndex;
  int8_t min;
  int8_t max;
};

#endif  // MILABOT_STUB_MEGATINYCORE_SERVO_H
