// Stub of the Arduino core API the master board layer uses, as declared by Arduino-ESP32 2.0.x
// (espressif/arduino-esp32, shipped by PlatformIO espressif32@6.9.0): cores/esp32/Arduino.h,
// esp32-hal-misc/gpio (millis/micros as unsigned long, delayMicroseconds(uint32_t)), WString.h
// (String, used by library signatures) and HWCDC.h (Serial on the ESP32-C3's USB CDC with
// ARDUINO_USB_MODE=1 and ARDUINO_USB_CDC_ON_BOOT=1). Bodies (core.cpp) are stand-ins on
// volatile registers; no heap (String keeps the pointer it was given). Not upstream code.
#ifndef MILABOT_STUB_ESP32_ARDUINO_H
#define MILABOT_STUB_ESP32_ARDUINO_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <Stream.h>
#include "WString.h"

typedef bool boolean;
typedef uint8_t byte;
typedef uint16_t word;

#define LOW 0x0
#define HIGH 0x1
#define INPUT 0x01
#define OUTPUT 0x03
#define INPUT_PULLUP 0x05

unsigned long micros();
unsigned long millis();
void delay(uint32_t);
void delayMicroseconds(uint32_t us);
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
int digitalRead(uint8_t pin);

void setup(void);
void loop(void);

// HWCDC.h: the USB Serial/JTAG port.
class HWCDC : public Stream {
 public:
  HWCDC();
  void begin(unsigned long baud = 0);
  void end();
  int available(void) override;
  int peek(void) override;
  int read(void) override;
  size_t read(uint8_t* buffer, size_t size);
  size_t write(uint8_t) override;
  size_t write(const uint8_t* buffer, size_t size) override;
  void flush(void) override;
  operator bool() const;
};

#if ARDUINO_USB_MODE
#if ARDUINO_USB_CDC_ON_BOOT  // Serial is the USB CDC port
extern HWCDC Serial;
#else
extern HWCDC USBSerial;
#endif
#endif

#endif  // MILABOT_STUB_ESP32_ARDUINO_H
