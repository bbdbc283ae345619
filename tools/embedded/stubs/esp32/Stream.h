// Stub of Arduino-ESP32 2.0.x cores/esp32/Print.h and Stream.h (the byte interface HWCDC and
// TwoWire implement). Declarations only. Not upstream code.
#ifndef MILABOT_STUB_ESP32_STREAM_H
#define MILABOT_STUB_ESP32_STREAM_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

class Print {
 public:
  virtual ~Print() {}
  virtual size_t write(uint8_t) = 0;
  size_t write(const char* str) {
    if (str == NULL) return 0;
    return write(reinterpret_cast<const uint8_t*>(str), strlen(str));
  }
  virtual size_t write(const uint8_t* buffer, size_t size);
  virtual int availableForWrite() { return 0; }
  virtual void flush() {}
};

class Stream : public Print {
 public:
  virtual int available() = 0;
  virtual int read() = 0;
  virtual int peek() = 0;
};

#endif  // MILABOT_STUB_ESP32_STREAM_H
