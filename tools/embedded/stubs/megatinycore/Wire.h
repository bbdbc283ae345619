// Stub of megaTinyCore 2.6.x libraries/Wire/src/Wire.h (MX682X's TwoWire: master and target on
// TWI0): the overloads of begin() (a target address as uint8_t or int), the target callbacks
// and the Stream byte interface, with upstream's signatures. onSlaveIRQ() is what the TWI
// interrupt calls; it calls the onReceive/onRequest callbacks as upstream's does. Bodies
// (core.cpp) are stand-ins. Not upstream code.
#ifndef MILABOT_STUB_MEGATINYCORE_WIRE_H
#define MILABOT_STUB_MEGATINYCORE_WIRE_H

#include <Arduino.h>

#include <Stream.h>

#define WIRE_HAS_END 1

class TwoWire : public Stream {
 public:
  explicit TwoWire(uintptr_t twi_module) : module_(twi_module) {}
  bool pins(uint8_t sda_pin, uint8_t scl_pin);
  bool swap(uint8_t state = 1);
  uint8_t setClock(uint32_t);

  void begin();
  void begin(uint8_t address, bool receive_broadcast, uint8_t second_address);
  void begin(uint8_t address, bool receive_broadcast) { begin(address, receive_broadcast, 0); }
  void begin(uint8_t address) { begin(address, 0, 0); }
  void begin(int address) { begin((uint8_t)address, 0, 0); }
  void end();

  void beginTransmission(uint8_t address);
  void beginTransmission(int address) { beginTransmission((uint8_t)address); }
  uint8_t endTransmission(bool);
  uint8_t endTransmission(void) { return endTransmission(true); }
  uint8_t requestFrom(uint8_t address, uint8_t quantity, uint8_t sendStop = 0x01);

  virtual size_t write(uint8_t);
  virtual size_t write(const uint8_t*, size_t);
  virtual int available(void);
  virtual int read(void);
  virtual int peek(void);
  virtual void flush(void);

  void onReceive(void (*)(int));
  void onRequest(void (*)(void));

  inline size_t write(unsigned long n) { return write((uint8_t)n); }
  inline size_t write(long n) { return write((uint8_t)n); }
  inline size_t write(unsigned int n) { return write((uint8_t)n); }
  inline size_t write(int n) { return write((uint8_t)n); }
  using Print::write;

  static void onSlaveIRQ(uintptr_t module);  // is called by the TWI interrupt routines

 private:
  uintptr_t module_;  // stands in for TWI_t* (upstream keeps its twiData buffers here)
  void (*user_onRequest)(void) = nullptr;
  void (*user_onReceive)(int) = nullptr;
};

extern TwoWire Wire;

#endif  // MILABOT_STUB_MEGATINYCORE_WIRE_H
