// Stub of megaTinyCore 2.6.x libraries/EEPROM/src/EEPROM.h: EEPROMClass as upstream declares it
// for parts with 256 B of EEPROM or less (the ATtiny1624): the index type is uint8_t
// (INDEXDATATYPE), read/write/update take it, length() is static constexpr int16_t. Upstream's
// is header-only: reads are a load from the EEPROM's data-space mapping (as here), writes an
// inline NVMCTRL page erase-write (here eeprom_write_byte, a stand-in in core.cpp). Not upstream
// code.
#ifndef MILABOT_STUB_MEGATINYCORE_EEPROM_H
#define MILABOT_STUB_MEGATINYCORE_EEPROM_H

#include <Arduino.h>
#include <inttypes.h>

#define EEPROM_INDEX_MASK (EEPROM_SIZE - 1)
#if EEPROM_SIZE <= 256
#define INDEXDATATYPE uint8_t
#else
#define INDEXDATATYPE uint16_t
#endif

extern "C" void eeprom_write_byte(uint8_t* address, uint8_t value);

struct EEPROMClass {
  uint8_t read(const INDEXDATATYPE idx) {
    return *reinterpret_cast<volatile uint8_t*>(MAPPED_EEPROM_START + (idx & EEPROM_INDEX_MASK));
  }
  void write(INDEXDATATYPE idx, uint8_t val) {
    eeprom_write_byte(
        reinterpret_cast<uint8_t*>(MAPPED_EEPROM_START + (idx & EEPROM_INDEX_MASK)), val);
  }
  void update(INDEXDATATYPE idx, uint8_t val) {
    if (read(idx) != val) write(idx, val);
  }
  static constexpr int16_t length() { return EEPROM_SIZE; }
};

static EEPROMClass EEPROM;

#endif  // MILABOT_STUB_MEGATINYCORE_EEPROM_H
