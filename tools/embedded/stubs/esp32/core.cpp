// Stand-in bodies of the Arduino-ESP32 stub (Arduino.h, HWCDC, Wire, WiFi, ESPmDNS,
// Preferences, esp_random) and the core's main(): setup() once, then loop() forever, as
// cores/esp32/main.cpp's loopTask does. Volatile registers at ESP32-C3 peripheral addresses
// (SYSTIMER, I2C0, USB Serial/JTAG, RNG, and stand-in words for the Wi-Fi/NVS drivers) stand in
// for the hardware and ESP-IDF. Not upstream code.
#include <ESPmDNS.h>
#include <Preferences.h>
#include <WiFi.h>
#include <Wire.h>
#include <esp_random.h>

#include "../standin.h"

using standin::reg32;
using standin::reg8;

namespace {
const uintptr_t kSystimer = 0x60023000;
const uintptr_t kI2c = 0x60013000;
const uintptr_t kUsb = 0x60043000;
const uintptr_t kRng = 0x600260B0;
const uintptr_t kWifi = 0x3FCDF000;  // stand-in words for the Wi-Fi / mDNS / NVS drivers
}  // namespace

unsigned long micros() { return reg32(kSystimer + 0x40); }
unsigned long millis() { return micros() / 1000u; }
void delay(uint32_t ms) { reg32(kSystimer + 0x48) = ms; }
void delayMicroseconds(uint32_t us) {
  const unsigned long start = micros();
  while (micros() - start < us) {
  }
}
void pinMode(uint8_t pin, uint8_t mode) { reg32(0x60004000 + 0x554 + 4u * pin) = mode; }
void digitalWrite(uint8_t pin, uint8_t val) {
  reg32(0x60004000 + (val ? 0x08u : 0x0Cu)) = 1u << (pin & 31u);
}
int digitalRead(uint8_t pin) { return (reg32(0x6000403C) >> (pin & 31u)) & 1u ? HIGH : LOW; }

unsigned int String::length(void) const { return static_cast<unsigned int>(strlen(buffer_)); }

// ---- HWCDC (USB Serial/JTAG) ------------------------------------------------------------------
HWCDC::HWCDC() {}
HWCDC Serial;  // ARDUINO_USB_MODE=1, ARDUINO_USB_CDC_ON_BOOT=1
void HWCDC::begin(unsigned long baud) { reg32(kUsb + 0x18) = static_cast<uint32_t>(baud); }
void HWCDC::end() { reg32(kUsb + 0x18) = 0; }
int HWCDC::available(void) { return static_cast<int>(reg32(kUsb + 0x20) & 0xFFu); }
int HWCDC::peek(void) { return available() ? reg8(kUsb + 0x24) : -1; }
int HWCDC::read(void) { return available() ? reg8(kUsb) : -1; }
size_t HWCDC::read(uint8_t* buffer, size_t size) {
  standin::get(kUsb, buffer, size);
  return size;
}
size_t HWCDC::write(uint8_t c) {
  reg8(kUsb) = c;
  return 1;
}
size_t HWCDC::write(const uint8_t* buffer, size_t size) {
  standin::put(kUsb, buffer, size);
  return size;
}
void HWCDC::flush(void) { reg32(kUsb + 0x04) = 1; }
HWCDC::operator bool() const { return (reg32(kUsb + 0x20) & 0x100u) != 0; }

// ---- Wire (I2C0) ------------------------------------------------------------------------------
TwoWire Wire(0);
TwoWire Wire1(1);
TwoWire::~TwoWire() { end(); }
bool TwoWire::setPins(int sda, int scl) {
  reg32(kI2c + 0x70) = static_cast<uint32_t>(sda) | (static_cast<uint32_t>(scl) << 8);
  return true;
}
bool TwoWire::begin(int sda, int scl, uint32_t frequency) {
  setPins(sda, scl);
  return setClock(frequency ? frequency : 100000u);
}
bool TwoWire::begin(uint8_t slaveAddr, int sda, int scl, uint32_t frequency) {
  reg32(kI2c + 0x10) = slaveAddr;
  return begin(sda, scl, frequency);
}
bool TwoWire::end() {
  reg32(kI2c + 0x04) = 0;
  return true;
}
size_t TwoWire::setBufferSize(size_t bSize) { return bSize; }
void TwoWire::setTimeOut(uint16_t timeOutMillis) { timeout_ms_ = timeOutMillis; }
uint16_t TwoWire::getTimeOut() { return timeout_ms_; }
bool TwoWire::setClock(uint32_t hz) {
  reg32(kI2c + 0x00) = hz;
  return true;
}
uint32_t TwoWire::getClock() { return reg32(kI2c + 0x00); }
void TwoWire::beginTransmission(uint16_t address) { reg32(kI2c + 0x58) = address; }
void TwoWire::beginTransmission(uint8_t address) { beginTransmission(static_cast<uint16_t>(address)); }
void TwoWire::beginTransmission(int address) { beginTransmission(static_cast<uint16_t>(address)); }
uint8_t TwoWire::endTransmission(bool sendStop) {
  reg32(kI2c + 0x04) = (sendStop ? 3u : 1u) | (static_cast<uint32_t>(timeout_ms_) << 8) | num;
  return static_cast<uint8_t>(reg32(kI2c + 0x08) & 0x7u);
}
uint8_t TwoWire::endTransmission(void) { return endTransmission(true); }
size_t TwoWire::requestFrom(uint16_t address, size_t size, bool sendStop) {
  reg32(kI2c + 0x58) = address | 0x100u;
  reg32(kI2c + 0x04) = static_cast<uint32_t>(size << 8) | (sendStop ? 3u : 1u);
  return reg32(kI2c + 0x08) >> 8;
}
uint8_t TwoWire::requestFrom(uint16_t address, uint8_t size, bool sendStop) {
  return static_cast<uint8_t>(requestFrom(address, static_cast<size_t>(size), sendStop));
}
uint8_t TwoWire::requestFrom(uint16_t address, uint8_t size, uint8_t sendStop) {
  return requestFrom(address, size, static_cast<bool>(sendStop));
}
size_t TwoWire::requestFrom(uint8_t address, size_t len, bool stopBit) {
  return requestFrom(static_cast<uint16_t>(address), len, stopBit);
}
uint8_t TwoWire::requestFrom(uint16_t address, uint8_t size) {
  return requestFrom(address, size, true);
}
uint8_t TwoWire::requestFrom(uint8_t address, uint8_t size, uint8_t sendStop) {
  return requestFrom(static_cast<uint16_t>(address), size, sendStop);
}
uint8_t TwoWire::requestFrom(uint8_t address, uint8_t size) {
  return requestFrom(static_cast<uint16_t>(address), size, true);
}
uint8_t TwoWire::requestFrom(int address, int size, int sendStop) {
  return requestFrom(static_cast<uint16_t>(address), static_cast<uint8_t>(size),
                     static_cast<bool>(sendStop));
}
uint8_t TwoWire::requestFrom(int address, int size) { return requestFrom(address, size, 1); }
size_t TwoWire::write(uint8_t data) {
  reg8(kI2c + 0x1C) = data;
  return 1;
}
size_t TwoWire::write(const uint8_t* data, size_t quantity) {
  standin::put(kI2c + 0x1C, data, quantity);
  return quantity;
}
int TwoWire::available(void) { return static_cast<int>(reg32(kI2c + 0x08) >> 8); }
int TwoWire::read(void) { return available() ? reg8(kI2c + 0x1C) : -1; }
int TwoWire::peek(void) { return available() ? reg8(kI2c + 0x1D) : -1; }
void TwoWire::flush(void) { reg32(kI2c + 0x18) = 1; }
void TwoWire::onReceive(void (*)(int)) {}
void TwoWire::onRequest(void (*)(void)) {}

// ---- WiFi ---------------------------------------------------------------------------------------
WiFiClass WiFi;
WiFiGenericClass::WiFiGenericClass() {}
bool WiFiGenericClass::mode(wifi_mode_t m) {
  reg32(kWifi) = static_cast<uint32_t>(m);
  return true;
}
wifi_mode_t WiFiGenericClass::getMode() { return static_cast<wifi_mode_t>(reg32(kWifi) & 3u); }
wl_status_t WiFiSTAClass::begin(const char* ssid, const char* passphrase, int32_t channel,
                                const uint8_t* bssid, bool connect) {
  reg32(kWifi + 0x04) = reinterpret_cast<uintptr_t>(ssid);
  reg32(kWifi + 0x08) = reinterpret_cast<uintptr_t>(passphrase);
  reg32(kWifi + 0x0C) = static_cast<uint32_t>(channel);
  reg32(kWifi + 0x10) = reinterpret_cast<uintptr_t>(bssid);
  reg32(kWifi + 0x14) = connect ? 1u : 0u;
  return status();
}
wl_status_t WiFiSTAClass::begin(const String& ssid, const String& passphrase, int32_t channel,
                                const uint8_t* bssid, bool connect) {
  return begin(ssid.c_str(), passphrase.c_str(), channel, bssid, connect);
}
wl_status_t WiFiSTAClass::begin(char* ssid, char* passphrase, int32_t channel, const uint8_t* bssid,
                                bool connect) {
  return begin(static_cast<const char*>(ssid), static_cast<const char*>(passphrase), channel,
               bssid, connect);
}
wl_status_t WiFiSTAClass::begin() { return begin(static_cast<const char*>(NULL)); }
bool WiFiSTAClass::reconnect() {
  reg32(kWifi + 0x14) = 1;
  return true;
}
bool WiFiSTAClass::disconnect(bool wifioff, bool eraseap) {
  reg32(kWifi + 0x18) = (wifioff ? 1u : 0u) | (eraseap ? 2u : 0u);
  return true;
}
bool WiFiSTAClass::isConnected() { return status() == WL_CONNECTED; }
bool WiFiSTAClass::setAutoReconnect(bool autoReconnect) {
  reg32(kWifi + 0x1C) = autoReconnect ? 1u : 0u;
  return true;
}
bool WiFiSTAClass::getAutoReconnect() { return reg32(kWifi + 0x1C) != 0; }
const char* WiFiSTAClass::getHostname() {
  return reinterpret_cast<const char*>(static_cast<uintptr_t>(reg32(kWifi + 0x20)));
}
bool WiFiSTAClass::setHostname(const char* hostname) {
  reg32(kWifi + 0x20) = reinterpret_cast<uintptr_t>(hostname);
  return hostname != NULL;
}
wl_status_t WiFiSTAClass::status() { return static_cast<wl_status_t>(reg32(kWifi + 0x24) & 0xFFu); }

// ---- ESPmDNS ------------------------------------------------------------------------------------
MDNSResponder MDNS;
MDNSResponder::MDNSResponder() {}
MDNSResponder::~MDNSResponder() { end(); }
bool MDNSResponder::begin(const char* hostName) {
  reg32(kWifi + 0x30) = reinterpret_cast<uintptr_t>(hostName);
  return hostName != NULL;
}
void MDNSResponder::end() { reg32(kWifi + 0x30) = 0; }
bool MDNSResponder::addService(char* service, char* proto, uint16_t port) {
  reg32(kWifi + 0x34) = reinterpret_cast<uintptr_t>(service);
  reg32(kWifi + 0x38) = reinterpret_cast<uintptr_t>(proto);
  reg32(kWifi + 0x3C) = port;
  return true;
}

// ---- Preferences (NVS) --------------------------------------------------------------------------
Preferences::Preferences() : _handle(0), _started(false), _readOnly(false) {}
Preferences::~Preferences() { end(); }
bool Preferences::begin(const char* name, bool readOnly, const char* partition_label) {
  reg32(kWifi + 0x40) = reinterpret_cast<uintptr_t>(name);
  reg32(kWifi + 0x44) = reinterpret_cast<uintptr_t>(partition_label);
  _readOnly = readOnly;
  _handle = reg32(kWifi + 0x48);
  _started = _handle != 0;
  return _started;
}
void Preferences::end() {
  if (_started) reg32(kWifi + 0x4C) = _handle;
  _started = false;
}
bool Preferences::clear() { return _started && !_readOnly; }
bool Preferences::remove(const char* key) { return _started && key != NULL; }
bool Preferences::isKey(const char* key) { return getBytesLength(key) > 0; }
size_t Preferences::putBytes(const char* key, const void* value, size_t len) {
  if (!_started || _readOnly || key == NULL || value == NULL) return 0;
  reg32(kWifi + 0x50) = reinterpret_cast<uintptr_t>(key);
  standin::put(kWifi + 0x54, value, len);
  return len;
}
size_t Preferences::getBytesLength(const char* key) {
  if (!_started || key == NULL) return 0;
  reg32(kWifi + 0x50) = reinterpret_cast<uintptr_t>(key);
  return reg32(kWifi + 0x58);
}
size_t Preferences::getBytes(const char* key, void* buf, size_t maxLen) {
  const size_t len = getBytesLength(key);
  if (len == 0 || buf == NULL || len > maxLen) return 0;
  standin::get(kWifi + 0x54, buf, len);
  return len;
}
size_t Preferences::freeEntries() { return reg32(kWifi + 0x5C); }

// ---- esp_random ---------------------------------------------------------------------------------
extern "C" uint32_t esp_random(void) { return reg32(kRng); }
extern "C" void esp_fill_random(void* buf, size_t len) {
  uint8_t* p = static_cast<uint8_t*>(buf);
  for (size_t i = 0; i < len; ++i) p[i] = static_cast<uint8_t>(esp_random());
}

// ---- C++ runtime pieces ESP-IDF provides (there is no libstdc++ in this RISC-V toolchain) -----
// Deleting destructors of classes with virtual destructors reference operator delete; nothing
// here deletes (no heap), so it frees nothing.
void operator delete(void* p) noexcept { reg32(kWifi + 0x60) = reinterpret_cast<uintptr_t>(p); }
void operator delete(void* p, size_t) noexcept { operator delete(p); }
extern "C" void __cxa_pure_virtual(void) {
  for (;;) {
  }
}
extern "C" {
void* __dso_handle = nullptr;
}

// ---- cores/esp32/main.cpp (loopTask) --------------------------------------------------------
int main(void) {
  setup();
  for (;;) loop();
}
