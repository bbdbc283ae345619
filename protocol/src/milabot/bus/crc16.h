// CRC-16/CCITT-FALSE of the MILAbot I2C bus (docs/bus.md, "CRC").
// Parameters: width 16, poly 0x1021, init 0xFFFF, no input/output reflection, xorout 0x0000;
// check value of the ASCII string "123456789" is 0x29B1. Bitwise (no table): 2 KB-RAM friendly.
// A frame's CRC covers the 7-bit module address byte first, then every frame byte before the CRC,
// so a frame taken by the wrong module fails its CRC.
#ifndef MILABOT_BUS_CRC16_H
#define MILABOT_BUS_CRC16_H

#include <stddef.h>
#include <stdint.h>

namespace milabot {
namespace bus {

constexpr uint16_t kCrcInit = 0xFFFFu;

// CRC of `n` bytes, continuing from `init` (pass a previous result to chain buffers).
uint16_t crc16_ccitt(const uint8_t* data, size_t n, uint16_t init = kCrcInit);

// CRC of one frame as the bus computes it: address byte, then `n` frame bytes.
uint16_t frame_crc(uint8_t address, const uint8_t* frame, size_t n);

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_CRC16_H
