// USB-serial framing of host messages (docs/host-protocol.md, "USB serial framing").
//
// A frame carries one payload (an encoded milabot.v1.Envelope) as
//     COBS( payload | crc16 ) 0x00
// where crc16 is CRC-16/CCITT-FALSE (bus/crc16.h) of the payload, little-endian, and COBS
// (consistent overhead byte stuffing) removes every 0x00 so that the single 0x00 after it marks
// the frame's end. The frame's length is where the delimiter falls; it is bounded by kMaxFrame.
// A sender may send extra 0x00 bytes at any time (empty frames are skipped), which lets it flush a
// receiver that joined mid-frame.
//
// FrameDecoder takes bytes one at a time (from a UART interrupt or a poll loop), decodes COBS on
// the fly into a caller-provided buffer and reports, at each delimiter, either one verified
// payload or why the frame was dropped:
//     kNone      byte taken, no frame ended (or an empty frame ended)
//     kFrame     payload() / payload_size() hold a payload whose CRC matched
//     kCrcError  the frame decoded but its CRC did not match
//     kOverrun   the frame was longer than the buffer; bytes were dropped up to the delimiter
//     kMalformed not a COBS frame (a code byte pointed past the delimiter) or shorter than a CRC
// Decoder states: kCode (next byte is a COBS code byte), kData (inside a code block),
// kDiscard (overrun: dropping bytes until 0x00). Every state goes back to kCode on 0x00.
//
// C++14, no heap, no standard library: the same code runs in the master and the native tests.
#ifndef MILABOT_SERIAL_FRAME_H
#define MILABOT_SERIAL_FRAME_H

#include <stddef.h>
#include <stdint.h>

namespace milabot {
namespace serial {

constexpr size_t kCrcSize = 2;
// Largest payload of a frame. An encoded Envelope is at most 3327 bytes (nanopb's
// milabot_v1_Envelope_size with milabot.options); the rest is room for the schema to grow.
constexpr size_t kMaxPayload = 4096;
constexpr uint8_t kDelimiter = 0x00;

// Worst-case COBS size of `n` bytes: one code byte per 254 data bytes, and at least one.
constexpr size_t cobs_max_encoded(size_t n) { return n + n / 254u + 1u; }

// Largest frame on the wire, delimiter included (4116 bytes).
constexpr size_t kMaxFrame = cobs_max_encoded(kMaxPayload + kCrcSize) + 1u;

// COBS-encodes `n` bytes into `out` (no delimiter). Returns the encoded size, or 0 when `cap` is
// too small (check cap >= cobs_max_encoded(n) to be sure).
size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

// Decodes `n` COBS bytes (no delimiter) into `out`. Returns the decoded size, or -1 when the input
// holds a 0x00, a code byte points past its end, or `cap` is too small.
long cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap);

// Writes the frame of `payload` (delimiter included) into `out`. Returns its size, or 0 when the
// payload is longer than kMaxPayload or `cap` is too small (cap >= kMaxFrame always suffices).
size_t encode_frame(const uint8_t* payload, size_t n, uint8_t* out, size_t cap);

enum class Event : uint8_t {
  kNone = 0,
  kFrame = 1,
  kCrcError = 2,
  kOverrun = 3,
  kMalformed = 4,
};

const char* event_name(Event event);

struct DecoderStats {
  uint32_t frames;
  uint32_t crc_errors;
  uint32_t overruns;
  uint32_t malformed;
};

class FrameDecoder {
 public:
  // `buffer` holds the decoded payload and its CRC: `capacity` = largest payload + kCrcSize.
  FrameDecoder(uint8_t* buffer, size_t capacity);

  Event feed(uint8_t byte);

  // The payload of the last kFrame event, valid until the next feed().
  const uint8_t* payload() const { return buffer_; }
  size_t payload_size() const { return payload_size_; }
  const DecoderStats& stats() const { return stats_; }

  // Drops any partial frame (the stats are kept).
  void reset();

 private:
  enum class State : uint8_t { kCode, kData, kDiscard };

  Event end_of_frame();
  bool append(uint8_t byte);

  uint8_t* buffer_;
  size_t capacity_;
  size_t length_ = 0;        // decoded bytes of the frame in progress
  size_t payload_size_ = 0;  // size of the last complete payload
  State state_ = State::kCode;
  uint8_t code_ = 0;         // code byte of the current block
  uint8_t remaining_ = 0;    // data bytes left in the current block
  bool pending_zero_ = false;  // the previous block implied a 0x00 if more data follows
  bool started_ = false;     // at least one byte of this frame was seen
  DecoderStats stats_ = {0, 0, 0, 0};
};

// A FrameDecoder with its own buffer for payloads of up to `MaxPayload` bytes.
template <size_t MaxPayload = kMaxPayload>
class StaticFrameDecoder : public FrameDecoder {
 public:
  StaticFrameDecoder() : FrameDecoder(storage_, sizeof(storage_)) {}

 private:
  uint8_t storage_[MaxPayload + kCrcSize];
};

}  // namespace serial
}  // namespace milabot

#endif  // MILABOT_SERIAL_FRAME_H
