#include "milabot/bus/frame.h"

#include <string.h>

#include "milabot/bus/bytes.h"
#include "milabot/bus/crc16.h"

namespace milabot {
namespace bus {

size_t request_size(const Request& request) {
  switch (request.op) {
    case Op::kRead: return kMinFrame;
    case Op::kWrite: return kMinFrame + request.len;
    case Op::kWriteRead: return kMinFrame + 2u + request.len;
  }
  return 0;
}

size_t seal_frame(uint8_t address, uint8_t* frame, size_t body) {
  store_u16(frame + body, frame_crc(address, frame, body));
  return body + kCrcSize;
}

Status decode_request(uint8_t address, const uint8_t* in, size_t n, Request* out) {
  out->seq = n >= 1 ? in[0] : 0;
  out->op = static_cast<Op>(n >= 2 ? in[1] : 0);
  out->reg = n >= 3 ? in[2] : 0;
  out->len = n >= 4 ? in[3] : 0;
  out->read_reg = 0;
  out->read_len = 0;
  if (n < kMinFrame) return Status::kShortFrame;
  if (n > kMaxFrame) return Status::kBadLength;
  if (load_u16(in + n - kCrcSize) != frame_crc(address, in, n - kCrcSize)) return Status::kBadCrc;
  if (!is_valid_op(in[1])) return Status::kBadOp;
  const uint8_t len = in[3];
  if (len == 0) return Status::kBadLength;
  switch (out->op) {
    case Op::kRead:
      if (n != kMinFrame || len > kMaxPayload) return Status::kBadLength;
      break;
    case Op::kWrite:
      if (n != kMinFrame + len) return Status::kBadLength;
      memcpy(out->payload, in + kHeaderSize, len);
      break;
    case Op::kWriteRead:
      if (n != kMinFrame + 2u + len) return Status::kBadLength;
      memcpy(out->payload, in + kHeaderSize, len);
      out->read_reg = in[kHeaderSize + len];
      out->read_len = in[kHeaderSize + len + 1];
      if (out->read_len == 0 || out->read_len > kMaxPayload) return Status::kBadLength;
      break;
  }
  return Status::kOk;
}

#if MILABOT_BUS_MASTER
size_t encode_response(uint8_t address, const Response& response, uint8_t* out, size_t max) {
  if (response.len > kMaxPayload) return 0;
  const size_t size = response_size(response.len);
  if (size > max) return 0;
  out[0] = response.seq;
  out[1] = static_cast<uint8_t>(response.status);
  out[2] = response.reg;
  out[3] = response.len;
  memcpy(out + kHeaderSize, response.payload, response.len);
  return seal_frame(address, out, kHeaderSize + response.len);
}

size_t encode_request(uint8_t address, const Request& request, uint8_t* out, size_t max) {
  if (!is_valid_op(static_cast<uint8_t>(request.op))) return 0;
  const bool has_payload = request.op != Op::kRead;
  const size_t limit = request.op == Op::kWriteRead ? kMaxWriteReadPayload : kMaxPayload;
  if (has_payload && request.len > limit) return 0;
  const size_t size = request_size(request);
  if (size > max || size > kMaxFrame) return 0;
  out[0] = request.seq;
  out[1] = static_cast<uint8_t>(request.op);
  out[2] = request.reg;
  out[3] = request.len;
  size_t n = kHeaderSize;
  if (has_payload) {
    memcpy(out + n, request.payload, request.len);
    n += request.len;
  }
  if (request.op == Op::kWriteRead) {
    out[n++] = request.read_reg;
    out[n++] = request.read_len;
  }
  return seal_frame(address, out, n);
}

Status decode_response(uint8_t address, const uint8_t* in, size_t n, Response* out) {
  out->seq = n >= 1 ? in[0] : 0;
  out->status = Status::kShortFrame;
  out->reg = n >= 3 ? in[2] : 0;
  out->len = 0;
  if (n < kMinFrame) return Status::kShortFrame;
  const uint8_t len = in[3];
  if (len > kMaxPayload) return Status::kBadLength;
  if (n < kMinFrame + len) return Status::kShortFrame;
  const size_t body = kHeaderSize + len;
  if (load_u16(in + body) != frame_crc(address, in, body)) return Status::kBadCrc;
  if (!is_wire_status(in[1])) return Status::kBadOp;
  out->status = static_cast<Status>(in[1]);
  out->len = len;
  memcpy(out->payload, in + kHeaderSize, len);
  return Status::kOk;
}

#endif  // MILABOT_BUS_MASTER

}  // namespace bus
}  // namespace milabot
