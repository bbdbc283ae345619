// Stub of libraries/SPI/SPI.h of Adafruit's SAMD core 1.7.x: SPISettings (clock, bit order,
// mode) and SPIClass with the transaction API SimpleFOCDrivers' AS5047 and DRV8316 code calls.
// Mode values are the SAMD core's (SPI_MODE1 = 0x00). Bodies (core.cpp) are stand-ins. Not
// upstream code.
#ifndef MILABOT_STUB_SAMD_SPI_H
#define MILABOT_STUB_SAMD_SPI_H

#include "Arduino.h"

#define SPI_MODE0 0x02
#define SPI_MODE1 0x00
#define SPI_MODE2 0x03
#define SPI_MODE3 0x01

class SPISettings {
 public:
  SPISettings(uint32_t clock, BitOrder bitOrder, uint8_t dataMode)
      : clockFreq(clock), bitOrder(bitOrder), dataMode(dataMode) {}
  SPISettings() : SPISettings(4000000, MSBFIRST, SPI_MODE0) {}

 private:
  friend class SPIClass;
  uint32_t clockFreq;
  BitOrder bitOrder;
  uint8_t dataMode;
};

class SPIClass {
 public:
  explicit SPIClass(uintptr_t sercom) : sercom_(sercom) {}
  uint8_t transfer(uint8_t data);
  uint16_t transfer16(uint16_t data);
  void transfer(void* buf, size_t count);
  void beginTransaction(SPISettings settings);
  void endTransaction(void);
  void begin();
  void end();

 private:
  uintptr_t sercom_;  // stands in for SERCOM*
};

extern SPIClass SPI;

#endif  // MILABOT_STUB_SAMD_SPI_H
