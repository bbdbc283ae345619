// USB-serial framing: COBS over payload | CRC-16 (see frame.h).
#include "milabot/serial/frame.h"

#include "milabot/bus/crc16.h"

namespace milabot {
namespace serial {

namespace {

// COBS encoder writing into a bounded buffer. A block that reaches 254 data bytes is closed
// without an implied zero, and a new block is opened only when more bytes follow, so a frame
// never ends in a spare 0x01 code byte.
class CobsWriter {
 public:
  CobsWriter(uint8_t* out, size_t cap) : out_(out), cap_(cap), ok_(cap > 0) {}

  void put(uint8_t byte, bool more) {
    if (byte == 0) {
      close_block();
      return;
    }
    if (!reserve()) return;
    out_[next_++] = byte;
    if (++code_ == 0xFF && more) close_block();
  }

  // The encoded size, or 0 when the buffer was too small.
  size_t finish() {
    if (!ok_) return 0;
    out_[code_at_] = code_;
    return next_;
  }

 private:
  bool reserve() {
    if (next_ >= cap_) ok_ = false;
    return ok_;
  }
  void close_block() {
    if (!reserve()) return;
    out_[code_at_] = code_;
    code_at_ = next_++;
    code_ = 1;
  }

  uint8_t* out_;
  size_t cap_;
  bool ok_;
  size_t code_at_ = 0;  // where the current block's code byte goes
  size_t next_ = 1;
  uint8_t code_ = 1;
};

}  // namespace

size_t cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap) {
  CobsWriter writer(out, cap);
  for (size_t i = 0; i < n; ++i) writer.put(in[i], i + 1 < n);
  return writer.finish();
}

long cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap) {
  size_t i = 0;
  size_t o = 0;
  while (i < n) {
    const uint8_t code = in[i++];
    if (code == 0) return -1;
    const size_t block = static_cast<size_t>(code - 1u);
    if (block > n - i) return -1;
    for (size_t k = 0; k < block; ++k) {
      if (in[i] == 0 || o >= cap) return -1;
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < n) {
      if (o >= cap) return -1;
      out[o++] = 0;
    }
  }
  return static_cast<long>(o);
}

size_t encode_frame(const uint8_t* payload, size_t n, uint8_t* out, size_t cap) {
  if (n > kMaxPayload || cap < 2u) return 0;
  const uint16_t crc = bus::crc16_ccitt(payload, n);
  CobsWriter writer(out, cap - 1u);  // keep room for the delimiter
  for (size_t i = 0; i < n; ++i) writer.put(payload[i], true);
  writer.put(static_cast<uint8_t>(crc & 0xFFu), true);
  writer.put(static_cast<uint8_t>(crc >> 8), false);
  const size_t size = writer.finish();
  if (size == 0) return 0;
  out[size] = kDelimiter;
  return size + 1u;
}

const char* event_name(Event event) {
  switch (event) {
    case Event::kNone: return "none";
    case Event::kFrame: return "frame";
    case Event::kCrcError: return "crc_error";
    case Event::kOverrun: return "overrun";
    case Event::kMalformed: return "malformed";
  }
  return "unknown";
}

FrameDecoder::FrameDecoder(uint8_t* buffer, size_t capacity) : buffer_(buffer), capacity_(capacity) {}

void FrameDecoder::reset() {
  length_ = 0;
  state_ = State::kCode;
  code_ = 0;
  remaining_ = 0;
  pending_zero_ = false;
  started_ = false;
}

bool FrameDecoder::append(uint8_t byte) {
  if (length_ >= capacity_) return false;
  buffer_[length_++] = byte;
  return true;
}

Event FrameDecoder::feed(uint8_t byte) {
  payload_size_ = 0;
  if (byte == kDelimiter) return end_of_frame();
  started_ = true;
  switch (state_) {
    case State::kDiscard:
      return Event::kNone;
    case State::kCode:
      // A block shorter than 254 bytes implied a 0x00, which is real only if data follows.
      if (pending_zero_ && !append(0)) break;
      code_ = byte;
      remaining_ = static_cast<uint8_t>(byte - 1u);
      pending_zero_ = remaining_ == 0;  // code 0x01: an empty block, a zero if more follows
      state_ = remaining_ == 0 ? State::kCode : State::kData;
      return Event::kNone;
    case State::kData:
      if (!append(byte)) break;
      if (--remaining_ == 0) {
        pending_zero_ = code_ != 0xFF;
        state_ = State::kCode;
      }
      return Event::kNone;
  }
  state_ = State::kDiscard;  // the buffer is full: drop the rest of this frame
  return Event::kNone;
}

Event FrameDecoder::end_of_frame() {
  const State state = state_;
  const bool started = started_;
  const size_t length = length_;
  reset();
  if (!started) return Event::kNone;  // an empty frame: a flush, not an error
  if (state == State::kDiscard) {
    ++stats_.overruns;
    return Event::kOverrun;
  }
  if (state == State::kData || length < kCrcSize) {
    ++stats_.malformed;
    return Event::kMalformed;
  }
  const size_t n = length - kCrcSize;
  const uint16_t sent = static_cast<uint16_t>(buffer_[n] | (buffer_[n + 1] << 8));
  if (bus::crc16_ccitt(buffer_, n) != sent) {
    ++stats_.crc_errors;
    return Event::kCrcError;
  }
  ++stats_.frames;
  payload_size_ = n;
  return Event::kFrame;
}

}  // namespace serial
}  // namespace milabot
