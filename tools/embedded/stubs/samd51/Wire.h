// Stub of libraries/Wire/Wire.h of Adafruit's SAMD core 1.7.x (TwoWire on a SERCOM, as master
// or target): the members the joint board layer uses, with upstream's names, types and
// defaults. Bodies (core.cpp) are stand-ins; TwoWire::onService() is what the SERCOM interrupt
// calls, and it calls the onReceive/onRequest callbacks as upstream's does. Not upstream code.
#ifndef MILABOT_STUB_SAMD_WIRE_H
#define MILABOT_STUB_SAMD_WIRE_H

#include "Arduino.h"
#include <Stream.h>

#define BUFFER_LENGTH 32

class TwoWire : public Stream {
 public:
  explicit TwoWire(uintptr_t sercom) : sercom_(sercom) {}
  void begin();
  void begin(uint8_t address, bool enableGeneralCall = false);
  void end();
  void setClock(uint32_t);

  void beginTransmission(uint8_t);
  uint8_t endTransmission(bool stopBit);
  uint8_t endTransmission(void);

  uint8_t requestFrom(uint8_t address, size_t quantity, bool stopBit);
  uint8_t requestFrom(uint8_t address, size_t quantity);

  size_t write(uint8_t data) override;
  size_t write(const uint8_t* data, size_t quantity) override;

  int available(void) override;
  int read(void) override;
  int peek(void) override;
  void flush(void) override;
  void onReceive(void (*)(int));
  void onRequest(void (*)(void));

  inline size_t write(unsigned long n) { return write(static_cast<uint8_t>(n)); }
  inline size_t write(long n) { return write(static_cast<uint8_t>(n)); }
  inline size_t write(unsigned int n) { return write(static_cast<uint8_t>(n)); }
  inline size_t write(int n) { return write(static_cast<uint8_t>(n)); }
  using Print::write;

  void onService(void);

 private:
  uintptr_t sercom_;  // stands in for SERCOM* (upstream keeps the ring buffers here too)
  void (*onRequestCallback)(void) = nullptr;
  void (*onReceiveCallback)(int) = nullptr;
};

extern TwoWire Wire;

#endif  // MILABOT_STUB_SAMD_WIRE_H
