#include "milabot/bus/bus_master.h"

#include <string.h>

#include "milabot/bus/bytes.h"

#if MILABOT_BUS_MASTER

namespace milabot {
namespace bus {

namespace {

enum : uint8_t { kNeedWrite = 0, kNeedRead = 1, kDone = 2 };

Status check_request(const Request& r) {
  switch (r.op) {
    case Op::kRead:
      return (r.len >= 1 && r.len <= kMaxPayload) ? Status::kOk : Status::kBadArgument;
    case Op::kWrite:
      return (r.len >= 1 && r.len <= kMaxPayload) ? Status::kOk : Status::kBadArgument;
    case Op::kWriteRead:
      return (r.len >= 1 && r.len <= kMaxWriteReadPayload && r.read_len >= 1 &&
              r.read_len <= kMaxPayload)
                 ? Status::kOk
                 : Status::kBadArgument;
  }
  return Status::kBadArgument;
}

size_t expected_response(const Request& r) {
  switch (r.op) {
    case Op::kRead: return response_size(r.len);
    case Op::kWriteRead: return response_size(r.read_len);
    case Op::kWrite: break;
  }
  return kMinFrame;
}

}  // namespace

BusMaster::BusMaster(I2cPort& port, MasterConfig config) : port_(port), config_(config) {
  if (config_.attempts == 0) config_.attempts = 1;
  if (config_.reads == 0) config_.reads = 1;
  memset(&stats_, 0, sizeof(stats_));
  memset(next_seq_, 0, sizeof(next_seq_));
}

void BusMaster::reset_stats() { memset(&stats_, 0, sizeof(stats_)); }

void BusMaster::resync(uint8_t address) { next_seq_[address & 0x7F] = kResyncSeq; }

Status BusMaster::run(Transfer* transfers, size_t count) {
  // A module holds one request at a time: with a repeated address, run in order one by one.
  bool distinct = true;
  for (size_t i = 0; i < count && distinct; ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (transfers[i].address == transfers[j].address) {
        distinct = false;
        break;
      }
    }
  }
  if (distinct) return run_batch(transfers, count);
  Status first = Status::kOk;
  for (size_t i = 0; i < count; ++i) {
    const Status st = run_batch(&transfers[i], 1);
    if (first == Status::kOk) first = st;
  }
  return first;
}

Status BusMaster::run_batch(Transfer* transfers, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    Transfer& t = transfers[i];
    t.writes = 0;
    t.reads = 0;
    t.phase = kNeedWrite;
    t.result = check_request(t.request);
    memset(&t.response, 0, sizeof(t.response));
    if (t.result != Status::kOk) {
      t.phase = kDone;
      ++stats_.transfers;
      ++stats_.failures;
      continue;
    }
    t.address = static_cast<uint8_t>(t.address & 0x7F);
    t.request.seq = next_seq_[t.address];
  }
  for (;;) {
    bool pending = false;
    for (size_t i = 0; i < count; ++i) {
      if (transfers[i].phase == kNeedWrite) write_step(transfers[i]);
    }
    bool busy = false;
    for (size_t i = 0; i < count; ++i) {
      if (transfers[i].phase == kNeedRead) busy = read_step(transfers[i]) || busy;
      if (transfers[i].phase != kDone) pending = true;
    }
    if (!pending) break;
    if (busy) port_.pause_us(config_.busy_pause_us);
  }
  for (size_t i = 0; i < count; ++i) {
    if (transfers[i].result != Status::kOk) return transfers[i].result;
  }
  return Status::kOk;
}

void BusMaster::write_step(Transfer& t) {
  if (t.writes >= config_.attempts) {
    finish(t, t.result);
    return;
  }
  uint8_t frame[kMaxFrame];
  const size_t n = encode_request(t.address, t.request, frame, sizeof(frame));
  if (t.writes > 0) ++stats_.rewrites;
  ++t.writes;
  t.reads = 0;
  if (n == 0) {
    finish(t, Status::kBadArgument);
    return;
  }
  if (!port_.write(t.address, frame, n)) {
    ++stats_.nacks;
    t.result = Status::kNack;
    if (t.writes >= config_.attempts) finish(t, Status::kNack);
    return;
  }
  t.phase = kNeedRead;
}

bool BusMaster::read_step(Transfer& t) {
  uint8_t frame[kMaxFrame];
  const size_t want = expected_response(t.request);
  if (t.reads > 0) ++stats_.rereads;
  ++t.reads;
  const size_t got = port_.read(t.address, frame, want);
  const bool last_read = t.reads >= config_.reads;
  Response r;
  const Status decoded = got == 0 ? Status::kShortFrame : decode_response(t.address, frame, got, &r);
  if (got == 0) ++stats_.nacks;
  if (decoded != Status::kOk) {
    ++stats_.bad_responses;
    t.result = Status::kBadResponse;
    // A damaged frame whose first byte is not our seq is most likely a stale answer (longer than
    // the one expected, so short here): reading it again would not help, writing again does.
    if (last_read || (got >= 1 && frame[0] != t.request.seq)) t.phase = kNeedWrite;
    return false;
  }
  if (r.seq != t.request.seq) {
    ++stats_.bad_responses;  // an answer to another request: ours never arrived
    t.result = Status::kBadResponse;
    t.phase = kNeedWrite;
    return false;
  }
  switch (r.status) {
    case Status::kBusy:
      ++stats_.busy;
      t.result = Status::kTimeout;
      if (last_read) {
        t.phase = kNeedWrite;
        return false;
      }
      return true;
    case Status::kBadCrc:
    case Status::kShortFrame:
      t.result = r.status;  // the request was damaged on the way: send it again
      t.phase = kNeedWrite;
      return false;
    case Status::kBadSequence:
      ++stats_.resyncs;
      t.result = r.status;
      t.request.seq = kResyncSeq;  // not executed: the same request as a resync
      t.phase = kNeedWrite;
      return false;
    default:
      break;
  }
  t.response = r;
  finish(t, r.status);
  return false;
}

void BusMaster::finish(Transfer& t, Status result) {
  t.result = result;
  t.phase = kDone;
  next_seq_[t.address] = next_seq(t.request.seq);
  ++stats_.transfers;
  if (static_cast<uint8_t>(result) >= 0x80) ++stats_.failures;
}

// ---- single transfers -------------------------------------------------------------------------

Status BusMaster::read(uint8_t address, uint8_t reg, uint8_t len, uint8_t* out) {
  Transfer t;
  memset(&t, 0, sizeof(t));
  t.address = address;
  t.request.op = Op::kRead;
  t.request.reg = reg;
  t.request.len = len;
  const Status st = run(&t, 1);
  if (st == Status::kOk) memcpy(out, t.response.payload, t.response.len);
  return st;
}

Status BusMaster::write(uint8_t address, uint8_t reg, const uint8_t* data, uint8_t len) {
  if (len > kMaxPayload) return Status::kBadArgument;
  Transfer t;
  memset(&t, 0, sizeof(t));
  t.address = address;
  t.request.op = Op::kWrite;
  t.request.reg = reg;
  t.request.len = len;
  memcpy(t.request.payload, data, len);
  return run(&t, 1);
}

Status BusMaster::write_read(uint8_t address, uint8_t reg, const uint8_t* data, uint8_t len,
                             uint8_t read_reg, uint8_t read_len, uint8_t* out) {
  if (len > kMaxWriteReadPayload) return Status::kBadArgument;
  Transfer t;
  memset(&t, 0, sizeof(t));
  t.address = address;
  t.request.op = Op::kWriteRead;
  t.request.reg = reg;
  t.request.len = len;
  memcpy(t.request.payload, data, len);
  t.request.read_reg = read_reg;
  t.request.read_len = read_len;
  const Status st = run(&t, 1);
  if (st == Status::kOk) memcpy(out, t.response.payload, t.response.len);
  return st;
}

Status BusMaster::read_u8(uint8_t address, uint8_t reg, uint8_t* value) {
  return read(address, reg, 1, value);
}
Status BusMaster::read_u16(uint8_t address, uint8_t reg, uint16_t* value) {
  uint8_t b[2];
  const Status st = read(address, reg, 2, b);
  if (st == Status::kOk) *value = load_u16(b);
  return st;
}
Status BusMaster::read_i16(uint8_t address, uint8_t reg, int16_t* value) {
  uint16_t raw = 0;
  const Status st = read_u16(address, reg, &raw);
  if (st == Status::kOk) *value = static_cast<int16_t>(raw);
  return st;
}
Status BusMaster::read_u32(uint8_t address, uint8_t reg, uint32_t* value) {
  uint8_t b[4];
  const Status st = read(address, reg, 4, b);
  if (st == Status::kOk) *value = load_u32(b);
  return st;
}
Status BusMaster::read_i32(uint8_t address, uint8_t reg, int32_t* value) {
  uint32_t raw = 0;
  const Status st = read_u32(address, reg, &raw);
  if (st == Status::kOk) *value = static_cast<int32_t>(raw);
  return st;
}
Status BusMaster::write_u8(uint8_t address, uint8_t reg, uint8_t value) {
  return write(address, reg, &value, 1);
}
Status BusMaster::write_u16(uint8_t address, uint8_t reg, uint16_t value) {
  uint8_t b[2];
  store_u16(b, value);
  return write(address, reg, b, 2);
}
Status BusMaster::write_i16(uint8_t address, uint8_t reg, int16_t value) {
  return write_u16(address, reg, static_cast<uint16_t>(value));
}
Status BusMaster::write_u32(uint8_t address, uint8_t reg, uint32_t value) {
  uint8_t b[4];
  store_u32(b, value);
  return write(address, reg, b, 4);
}
Status BusMaster::write_i32(uint8_t address, uint8_t reg, int32_t value) {
  return write_u32(address, reg, static_cast<uint32_t>(value));
}

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_MASTER
