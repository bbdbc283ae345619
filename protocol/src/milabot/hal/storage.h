// Non-volatile storage shared by every firmware core: the board layer implements it with flash
// (SAMD51), EEPROM (ATtiny1624) or NVS (ESP32-C3); hil_mocks with a RAM image that can persist
// across a simulated reset. Records are small fixed-size blobs; validity (magic, version, CRC) is
// the caller's business so that a blank or worn storage is never trusted.
#ifndef MILABOT_HAL_STORAGE_H
#define MILABOT_HAL_STORAGE_H

#include <stddef.h>
#include <stdint.h>

namespace milabot {
namespace hal {

class Storage {
 public:
  // Reads `len` bytes at `offset`; false if out of range or unreadable.
  virtual bool read(uint32_t offset, uint8_t* data, size_t len) = 0;
  // Writes `len` bytes at `offset`; false if out of range or the write failed.
  virtual bool write(uint32_t offset, const uint8_t* data, size_t len) = 0;
  virtual size_t size() const = 0;

 protected:
  ~Storage() = default;
};

}  // namespace hal
}  // namespace milabot

#endif  // MILABOT_HAL_STORAGE_H
