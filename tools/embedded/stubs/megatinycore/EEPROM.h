// Stub of megaTinyCore 2.6.x libraries/EEPROM/src/EEPROM.h: EEPROMClass (read/write/update by
// int index, length() as uint16_t) and the EEPROM object. Upstream's is header-only (inline
// around avr-libc's eeprom_read_byte/eeprom_write_byte): here reads are the EEPROM's data-space
// mapping (a plain load, as on the part) and writes go through eeprom_write_byte (core.cpp,
// a stand-in). Not upstream code.
#ifndef MILABOT_STUB_MEGATINYCORE_EEPROM_H
#define MILABOT_STUB_MEGATINYCORE_EEPROM_H

#include <Arduino.h>
#include <inttypes.h>

extern "C" void eeprom_write_byte(uint8_t* address, uint8_t value);

struct EEPROMClass {
  uint8_t read(int idx) {
    return *reinterpret_cast<volatile uint8_t*>(MAPPED_EEPROM_START + (unsigned)idx);
  }
  void write(int idx, uint8_t val) {
    eeprom_write_byte(reinterpret_cast<uint8_t*>(MAPPED_EEPROM_START + (unsigned)idx), val);
  }
  void update(int idx, uint8_t val) {
    if (read(idx) != val) write(idx, val);
  }
  uint16_t length() { return E2END + 1; }
};

static EEPROMClass EEPROM;

#endif  // MILABOT_STUB_MEGATINYCORE_EEPROM_H
