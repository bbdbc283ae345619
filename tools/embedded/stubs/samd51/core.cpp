// Stand-in bodies of the SAMD core stub (Arduino.h, Wire.h, SPI.h, Stream.h) and the core's
// main(): setup() once, then loop() forever with the SERCOM (I2C target) interrupt's work, as
// cores/arduino/main.cpp and the Wire interrupt handler do. Volatile registers at the real
// peripherals' base addresses (PORT, ADC0, SERCOM) stand in for the hardware. Not upstream code.
#include "Arduino.h"
#include "SPI.h"
#include "Wire.h"
#include "../standin.h"

using standin::reg32;
using standin::reg8;

namespace {
const uintptr_t kPort = 0x41008000;    // PORT group A
const uintptr_t kAdc = 0x43001C00;     // ADC0
const uintptr_t kTimer = 0xE000E018;   // SysTick current value (the millis/micros counter)
const uintptr_t kSpi = 0x41014000;     // SERCOM1 (SPI)
const uintptr_t kWire = 0x41012000;    // SERCOM2 (I2C)
}  // namespace

extern "C" {
void pinMode(uint32_t pin, uint32_t mode) { reg32(kPort + 0x40 + 4 * (pin & 31u)) = mode; }
void digitalWrite(uint32_t pin, uint32_t value) {
  reg32(kPort + (value ? 0x18u : 0x14u)) = 1u << (pin & 31u);
}
int digitalRead(uint32_t pin) { return (reg32(kPort + 0x20) >> (pin & 31u)) & 1u ? HIGH : LOW; }
void analogReadResolution(int res) { reg32(kAdc + 0x04) = static_cast<uint32_t>(res); }
void analogWriteResolution(int res) { reg32(kAdc + 0x08) = static_cast<uint32_t>(res); }
uint32_t analogRead(uint32_t pin) {
  reg32(kAdc + 0x0C) = pin;
  return reg32(kAdc + 0x40) & 0xFFFu;
}
void analogWrite(uint32_t pin, uint32_t value) { reg32(kAdc + 0x10 + 4 * (pin & 7u)) = value; }
unsigned long millis(void) { return reg32(kTimer) / 1000u; }
unsigned long micros(void) { return reg32(kTimer); }
void delay(unsigned long ms) {
  const unsigned long start = millis();
  while (millis() - start < ms) {
  }
}
void delayMicroseconds(unsigned int us) {
  const unsigned long start = micros();
  while (micros() - start < us) {
  }
}
void yield(void) {}
}  // extern "C"

// ---- SPI ----------------------------------------------------------------------------------
SPIClass SPI(kSpi);

uint8_t SPIClass::transfer(uint8_t data) {
  reg8(sercom_ + 0x28) = data;
  return reg8(sercom_ + 0x28);
}
uint16_t SPIClass::transfer16(uint16_t data) {
  const uint16_t hi = transfer(static_cast<uint8_t>(data >> 8));
  return static_cast<uint16_t>((hi << 8) | transfer(static_cast<uint8_t>(data & 0xFFu)));
}
void SPIClass::transfer(void* buf, size_t count) {
  uint8_t* p = static_cast<uint8_t*>(buf);
  for (size_t i = 0; i < count; ++i) p[i] = transfer(p[i]);
}
void SPIClass::beginTransaction(SPISettings settings) {
  reg32(sercom_ + 0x0C) = settings.clockFreq;
  reg32(sercom_ + 0x00) = static_cast<uint32_t>(settings.dataMode) |
                          (static_cast<uint32_t>(settings.bitOrder) << 8);
}
void SPIClass::endTransaction(void) { reg32(sercom_ + 0x00) = 0; }
void SPIClass::begin() { reg32(sercom_ + 0x00) = 2; }
void SPIClass::end() { reg32(sercom_ + 0x00) = 0; }

// ---- Wire ---------------------------------------------------------------------------------
TwoWire Wire(kWire);

void TwoWire::begin() { reg32(sercom_) = 0x14; }
void TwoWire::begin(uint8_t address, bool enableGeneralCall) {
  reg32(sercom_ + 0x24) = static_cast<uint32_t>(address << 1) | (enableGeneralCall ? 1u : 0u);
  reg32(sercom_) = 0x10;
}
void TwoWire::end() { reg32(sercom_) = 0; }
void TwoWire::setClock(uint32_t hz) { reg32(sercom_ + 0x0C) = hz; }
void TwoWire::beginTransmission(uint8_t address) { reg8(sercom_ + 0x24) = address; }
uint8_t TwoWire::endTransmission(bool stopBit) {
  reg8(sercom_ + 0x04) = stopBit ? 3 : 0;
  return reg8(sercom_ + 0x1A);
}
uint8_t TwoWire::endTransmission(void) { return endTransmission(true); }
uint8_t TwoWire::requestFrom(uint8_t address, size_t quantity, bool stopBit) {
  reg8(sercom_ + 0x24) = static_cast<uint8_t>((address << 1) | 1);
  reg32(sercom_ + 0x08) = static_cast<uint32_t>(quantity) | (stopBit ? 0x100u : 0u);
  return reg8(sercom_ + 0x1A);
}
uint8_t TwoWire::requestFrom(uint8_t address, size_t quantity) {
  return requestFrom(address, quantity, true);
}
size_t TwoWire::write(uint8_t data) {
  reg8(sercom_ + 0x28) = data;
  return 1;
}
size_t TwoWire::write(const uint8_t* data, size_t quantity) {
  standin::put(sercom_ + 0x28, data, quantity);
  return quantity;
}
int TwoWire::available(void) { return reg8(sercom_ + 0x1A) & 0x3Fu; }
int TwoWire::read(void) { return available() ? reg8(sercom_ + 0x28) : -1; }
int TwoWire::peek(void) { return available() ? reg8(sercom_ + 0x29) : -1; }
void TwoWire::flush(void) {}
void TwoWire::onReceive(void (*function)(int)) { onReceiveCallback = function; }
void TwoWire::onRequest(void (*function)(void)) { onRequestCallback = function; }

// The SERCOM interrupt: a stop after bytes from the master (receive), or an address match with
// the read bit (request).
void TwoWire::onService(void) {
  const uint8_t flags = reg8(sercom_ + 0x18);
  if ((flags & 1u) && onReceiveCallback) onReceiveCallback(available());
  if ((flags & 2u) && onRequestCallback) onRequestCallback();
}

// ---- C++ runtime pieces the core provides (cores/arduino/new.cpp, abi.cpp) ------------------
// Deleting destructors of the libraries' classes reference operator delete; nothing here
// deletes (no heap), so it frees nothing.
void operator delete(void* p) noexcept { reg32(kTimer + 8) = reinterpret_cast<uintptr_t>(p); }
void operator delete(void* p, size_t) noexcept { operator delete(p); }
// Global objects with destructors register them against __dso_handle (crtbegin.o's, which the
// check's -nostartfiles link leaves out).
extern "C" {
void* __dso_handle = nullptr;
}
extern "C" void __cxa_pure_virtual(void) {
  for (;;) {
  }
}

// ---- cores/arduino/main.cpp -----------------------------------------------------------------
int main(void) {
  setup();
  for (;;) {
    loop();
    yield();
    if (reg8(kWire + 0x16) & 0x83u) Wire.onService();  // SERCOM2 interrupt pending
  }
}
