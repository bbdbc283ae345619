// hal::Storage on the SAMD51's internal flash: one reserved 8 KB erase block at the end of the
// application area, of which the first 512-byte page holds the records. A write reads the page,
// changes it in RAM, erases the block and programs the page back (a few ms, main loop only: the
// core saves calibration only in IDLE or CALIBRATE, never while holding a load).
#ifndef MILABOT_JOINT_BOARD_SAMD51_FLASH_H
#define MILABOT_JOINT_BOARD_SAMD51_FLASH_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/hal/storage.h"

class Samd51FlashStorage final : public milabot::hal::Storage {
 public:
  static const size_t kPageBytes = 512;
  bool read(uint32_t offset, uint8_t* data, size_t len) override;
  bool write(uint32_t offset, const uint8_t* data, size_t len) override;
  size_t size() const override { return kPageBytes; }
};

#endif  // MILABOT_JOINT_BOARD_SAMD51_FLASH_H
