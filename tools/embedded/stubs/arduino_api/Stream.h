// Stub of the Arduino Print and Stream classes (the virtual byte interface TwoWire and Serial
// implement) as the three cores declare them: Adafruit SAMD 1.7.x cores/arduino/Print.h and
// Stream.h, megaTinyCore 2.6.x cores/megatinycore/api/Print.h and Stream.h, Arduino-ESP32 2.0.x
// cores/esp32/Print.h and Stream.h. Only the members the board layers and stand-ins use; the
// pure virtuals are upstream's. Not upstream code.
#ifndef MILABOT_STUB_ARDUINO_STREAM_H
#define MILABOT_STUB_ARDUINO_STREAM_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

class Print {
 public:
  virtual size_t write(uint8_t) = 0;
  size_t write(const char* str) {
    if (str == NULL) return 0;
    return write(reinterpret_cast<const uint8_t*>(str), strlen(str));
  }
  virtual size_t write(const uint8_t* buffer, size_t size);
  virtual void flush() {}
};

class Stream : public Print {
 public:
  virtual int available() = 0;
  virtual int read() = 0;
  virtual int peek() = 0;
};

#endif  // MILABOT_STUB_ARDUINO_STREAM_H
