// Stub of Arduino-ESP32 2.0.x libraries/Wire/src/Wire.h (TwoWire on the ESP-IDF I2C driver):
// upstream's overload set, which decides what a call like begin(8, 9, 400000) or
// requestFrom(uint8_t, size_t, bool) resolves to: begin(int sda, int scl, uint32_t frequency = 0)
// and begin(uint8_t slaveAddr, int sda, int scl, uint32_t frequency) (the ESP32-C3 has an I2C
// target), beginTransmission(uint16_t/uint8_t/int), endTransmission(bool)/(void), the nine
// requestFrom overloads, setTimeOut(uint16_t ms). Bodies (core.cpp) are stand-ins. Not upstream
// code.
#ifndef MILABOT_STUB_ESP32_WIRE_H
#define MILABOT_STUB_ESP32_WIRE_H

#include "Arduino.h"
#include <Stream.h>

#define SOC_I2C_SUPPORT_SLAVE 1

class TwoWire : public Stream {
 public:
  TwoWire(uint8_t bus_num) : num(bus_num) {}
  ~TwoWire();

  bool setPins(int sda, int scl);
  bool begin(int sda, int scl, uint32_t frequency = 0);
  bool begin(uint8_t slaveAddr, int sda, int scl, uint32_t frequency);
  inline bool begin() { return begin(-1, -1, static_cast<uint32_t>(0)); }
  inline bool begin(uint8_t addr) { return begin(addr, -1, -1, 0); }
  inline bool begin(int addr) { return begin(static_cast<uint8_t>(addr), -1, -1, 0); }
  bool end();

  size_t setBufferSize(size_t bSize);
  void setTimeOut(uint16_t timeOutMillis);  // default timeout of i2c transactions is 50ms
  uint16_t getTimeOut();
  bool setClock(uint32_t);
  uint32_t getClock();

  void beginTransmission(uint16_t address);
  void beginTransmission(uint8_t address);
  void beginTransmission(int address);
  uint8_t endTransmission(bool sendStop);
  uint8_t endTransmission(void);

  size_t requestFrom(uint16_t address, size_t size, bool sendStop);
  uint8_t requestFrom(uint16_t address, uint8_t size, bool sendStop);
  uint8_t requestFrom(uint16_t address, uint8_t size, uint8_t sendStop);
  size_t requestFrom(uint8_t address, size_t len, bool stopBit);
  uint8_t requestFrom(uint16_t address, uint8_t size);
  uint8_t requestFrom(uint8_t address, uint8_t size, uint8_t sendStop);
  uint8_t requestFrom(uint8_t address, uint8_t size);
  uint8_t requestFrom(int address, int size, int sendStop);
  uint8_t requestFrom(int address, int size);

  size_t write(uint8_t) override;
  size_t write(const uint8_t*, size_t) override;
  int available(void) override;
  int read(void) override;
  int peek(void) override;
  void flush(void) override;

  inline size_t write(const char* s) { return write((uint8_t*)s, strlen(s)); }
  inline size_t write(unsigned long n) { return write((uint8_t)n); }
  inline size_t write(long n) { return write((uint8_t)n); }
  inline size_t write(unsigned int n) { return write((uint8_t)n); }
  inline size_t write(int n) { return write((uint8_t)n); }

  void onReceive(void (*)(int));
  void onRequest(void (*)(void));

 private:
  uint8_t num;
  uint16_t timeout_ms_ = 50;
};

extern TwoWire Wire;
extern TwoWire Wire1;

#endif  // MILABOT_STUB_ESP32_WIRE_H
