// Stub of the Arduino core API the joint board layer uses, as declared by Adafruit's SAMD core
// (adafruit/ArduinoCore-samd 1.7.x, shipped by PlatformIO atmelsam@8.3.0 for
// adafruit_feather_m4): cores/arduino/Arduino.h, wiring_constants.h, wiring_digital.h,
// wiring_analog.h, delay.h and variants/feather_m4/variant.h (pins A0..A5). Declarations are
// written from those headers (names, types, defaults); bodies (core.cpp) are stand-ins on
// volatile registers. Not upstream code.
#ifndef MILABOT_STUB_SAMD_ARDUINO_H
#define MILABOT_STUB_SAMD_ARDUINO_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "samd51_nvmctrl.h"  // sam.h -> samd51j19a.h: the NVMCTRL peripheral

typedef bool boolean;
typedef uint8_t byte;
typedef uint16_t word;

// wiring_constants.h
#define LOW (0x0)
#define HIGH (0x1)
#define INPUT (0x0)
#define OUTPUT (0x1)
#define INPUT_PULLUP (0x2)
#define INPUT_PULLDOWN (0x3)

enum BitOrder { LSBFIRST = 0, MSBFIRST = 1 };

// cores/arduino/Arduino.h: interrupts() / noInterrupts() are CMSIS's __enable_irq/__disable_irq.
#define interrupts() __asm__ volatile("cpsie i" ::: "memory")
#define noInterrupts() __asm__ volatile("cpsid i" ::: "memory")

#ifdef __cplusplus
extern "C" {
#endif

// wiring_digital.h
void pinMode(uint32_t pin, uint32_t mode);
void digitalWrite(uint32_t pin, uint32_t value);
int digitalRead(uint32_t pin);

// wiring_analog.h
void analogReadResolution(int res);
void analogWriteResolution(int res);
uint32_t analogRead(uint32_t pin);
void analogWrite(uint32_t pin, uint32_t value);

// delay.h
unsigned long millis(void);
unsigned long micros(void);
void delay(unsigned long ms);
void delayMicroseconds(unsigned int us);

void yield(void);

#ifdef __cplusplus
}  // extern "C"

// The sketch's entry points (main.cpp calls them).
void setup(void);
void loop(void);
#endif

// variants/feather_m4/variant.h
#define PIN_A0 (14ul)
#define PIN_A1 (PIN_A0 + 1)
#define PIN_A2 (PIN_A0 + 2)
#define PIN_A3 (PIN_A0 + 3)
#define PIN_A4 (PIN_A0 + 4)
#define PIN_A5 (PIN_A0 + 5)
static const uint8_t A0 = PIN_A0;
static const uint8_t A1 = PIN_A1;
static const uint8_t A2 = PIN_A2;
static const uint8_t A3 = PIN_A3;
static const uint8_t A4 = PIN_A4;
static const uint8_t A5 = PIN_A5;
#define PIN_LED_13 (13u)
#define LED_BUILTIN PIN_LED_13

#endif  // MILABOT_STUB_SAMD_ARDUINO_H
