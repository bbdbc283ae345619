// Stub of the Arduino core API the gripper board layer uses, as declared by megaTinyCore 2.6.x
// (SpenceKonde/megaTinyCore, shipped by PlatformIO atmelmegaavr@1.9.0): cores/megatinycore/
// Arduino.h and wiring functions (pinMode/digitalRead as uint8_t pins, analogRead returning int,
// analogReadResolution returning bool on the 2-series), and variants/txy4/pins_arduino.h (the
// 14-pin parts' PIN_Pxn numbers). The ATtiny1624 registers it uses come from tinyavr2_io.h
// (Debian's avr-libc 2.0 has no io header for this part). Bodies (core.cpp) are stand-ins on
// volatile registers. Not upstream code.
#ifndef MILABOT_STUB_MEGATINYCORE_ARDUINO_H
#define MILABOT_STUB_MEGATINYCORE_ARDUINO_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tinyavr2_io.h"

typedef bool boolean;
typedef uint8_t byte;
typedef uint16_t word;

#define LOW 0x0
#define HIGH 0x1
#define INPUT 0x0
#define OUTPUT 0x1
#define INPUT_PULLUP 0x2
#define NOT_A_PIN 255

#define interrupts() __asm__ __volatile__("sei" ::: "memory")
#define noInterrupts() __asm__ __volatile__("cli" ::: "memory")
#define clockCyclesPerMicrosecond() ((uint16_t)(F_CPU / 1000000L))

#ifdef __cplusplus
extern "C" {
#endif

void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
int8_t digitalRead(uint8_t pin);
int analogRead(uint8_t pin);
bool analogReadResolution(uint8_t res);
unsigned long millis(void);
unsigned long micros(void);
void delay(unsigned long ms);
void delayMicroseconds(unsigned int us);
void init(void);

#ifdef __cplusplus
}  // extern "C"

void setup(void);
void loop(void);
#endif

// variants/txy4/pins_arduino.h: Arduino pin numbers of the 14-pin tinyAVR parts.
#define PIN_PA4 (0)
#define PIN_PA5 (1)
#define PIN_PA6 (2)
#define PIN_PA7 (3)
#define PIN_PB3 (4)
#define PIN_PB2 (5)
#define PIN_PB1 (6)
#define PIN_PB0 (7)
#define PIN_PA1 (8)
#define PIN_PA2 (9)
#define PIN_PA3 (10)
#define PIN_PA0 (11)
#define NUM_DIGITAL_PINS 12

#endif  // MILABOT_STUB_MEGATINYCORE_ARDUINO_H
