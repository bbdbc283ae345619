#include "milabot/bus/crc16.h"

namespace milabot {
namespace bus {

uint16_t crc16_ccitt(const uint8_t* data, size_t n, uint16_t init) {
  uint16_t crc = init;
  for (size_t i = 0; i < n; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
    for (uint8_t bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

uint16_t frame_crc(uint8_t address, const uint8_t* frame, size_t n) {
  return crc16_ccitt(frame, n, crc16_ccitt(&address, 1));
}

}  // namespace bus
}  // namespace milabot
