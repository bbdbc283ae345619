// Request and response frames of the MILAbot I2C bus (docs/bus.md, "Frames").
//
// A transaction is one I2C write of a REQUEST frame, then one I2C read of the RESPONSE frame:
//
//   request  READ        seq | op=1 | reg | len                                  | crc16 LE
//            WRITE       seq | op=2 | reg | len | payload[len]                   | crc16 LE
//            WRITE_READ  seq | op=3 | reg | len | payload[len] | rreg | rlen     | crc16 LE
//   response             seq | status | reg | len | payload[len]                 | crc16 LE
//
// READ: len = bytes wanted from reg onwards. WRITE: payload applies to reg onwards, atomically.
// WRITE_READ: the write (reg, len, payload) applies atomically, then rlen bytes from rreg are read
// back in the same transaction (joint targets in, joint state out). A response to a READ or
// WRITE_READ carries the bytes read (reg/len = the read block); a response to a WRITE echoes reg
// with len 0; an error response echoes the request's seq and reg with len 0.
//
// The CRC (crc16.h) covers the 7-bit module address, then every frame byte before the CRC.
// Frames are at most 32 bytes (megaTinyCore's Wire buffer), so a payload is at most 26 bytes
// (24 for WRITE_READ).
#ifndef MILABOT_BUS_FRAME_H
#define MILABOT_BUS_FRAME_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/config.h"
#include "milabot/bus/status.h"

namespace milabot {
namespace bus {

constexpr uint8_t kProtocolVersion = 1;
constexpr size_t kMaxFrame = 32;       // bytes, CRC included
constexpr size_t kHeaderSize = 4;      // seq, op/status, reg, len
constexpr size_t kCrcSize = 2;
constexpr size_t kMinFrame = kHeaderSize + kCrcSize;                // 6
constexpr size_t kMaxPayload = kMaxFrame - kMinFrame;               // 26
constexpr size_t kMaxWriteReadPayload = kMaxPayload - 2;            // 24
constexpr uint8_t kResyncSeq = 0;

enum class Op : uint8_t {
  kRead = 1,
  kWrite = 2,
  kWriteRead = 3,
};

inline bool is_valid_op(uint8_t op) { return op >= 1 && op <= 3; }

// The sequence number after `seq`: 1..255, wrapping to 1 (0 is reserved for resync).
inline uint8_t next_seq(uint8_t seq) { return seq == 255 ? 1 : static_cast<uint8_t>(seq + 1); }

struct Request {
  uint8_t seq;
  Op op;
  uint8_t reg;
  uint8_t len;                    // READ: bytes wanted; WRITE/WRITE_READ: payload bytes
  uint8_t payload[kMaxPayload];   // WRITE, WRITE_READ only
  uint8_t read_reg;               // WRITE_READ only
  uint8_t read_len;               // WRITE_READ only
};

struct Response {
  uint8_t seq;
  Status status;
  uint8_t reg;
  uint8_t len;
  uint8_t payload[kMaxPayload];
};

// Bytes a request frame occupies on the wire (6, 6 + len or 8 + len).
size_t request_size(const Request& request);
inline size_t response_size(uint8_t len) { return kMinFrame + len; }

// Appends the CRC of address + frame[0, body) at frame[body]; returns body + 2.
size_t seal_frame(uint8_t address, uint8_t* frame, size_t body);


// Decodes a received request of exactly `n` bytes (an I2C write has a definite length). Checks,
// in this order: n == 0 or n < 6 -> SHORT_FRAME; n > 32 -> BAD_LENGTH; CRC -> BAD_CRC;
// op -> BAD_OP; n disagrees with op and len -> BAD_LENGTH. On failure `out->seq` and `out->reg`
// still hold bytes 0 and 2 when they were received (else 0) so the error response can echo them.
Status decode_request(uint8_t address, const uint8_t* in, size_t n, Request* out);

#if MILABOT_BUS_MASTER
// Master and host side (not compiled for the ATtiny, see config.h; the slave engine builds its
// responses in place with seal_frame).
// Encodes into `out` (capacity `max`); returns the frame size, or 0 when the frame cannot be
// built (unknown op, payload too long, `out` too small).
size_t encode_request(uint8_t address, const Request& request, uint8_t* out, size_t max);
size_t encode_response(uint8_t address, const Response& response, uint8_t* out, size_t max);

// Decodes a response read from the bus; `n` may exceed the frame (bytes after it are ignored:
// the master reads the size it expects, an error frame is shorter). n < 6 or n < 6 + len ->
// SHORT_FRAME; len > 26 -> BAD_LENGTH; CRC -> BAD_CRC; status byte above 10 -> BAD_OP.
// Returns OK when the frame is intact; the module's verdict is then `out->status`.
Status decode_response(uint8_t address, const uint8_t* in, size_t n, Response* out);
#endif  // MILABOT_BUS_MASTER

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_FRAME_H
