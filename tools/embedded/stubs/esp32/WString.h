// Stub of Arduino-ESP32 2.0.x cores/esp32/WString.h: only what library signatures need (a String
// made from a C string, c_str(), length()). Upstream's String owns a heap copy; this one keeps
// the pointer (the stand-ins use no heap). Not upstream code.
#ifndef MILABOT_STUB_ESP32_WSTRING_H
#define MILABOT_STUB_ESP32_WSTRING_H

#include <stddef.h>

class String {
 public:
  String(const char* cstr = "") : buffer_(cstr ? cstr : "") {}
  const char* c_str() const { return buffer_; }
  unsigned int length(void) const;

 private:
  const char* buffer_;
};

#endif  // MILABOT_STUB_ESP32_WSTRING_H
