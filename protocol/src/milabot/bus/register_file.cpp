#include "milabot/bus/register_file.h"

#include <string.h>

#include "milabot/bus/bytes.h"

// Orders plain buffer accesses against the mailbox flag (single-core MCUs: a compiler barrier).
#define MILABOT_BUS_BARRIER() __asm__ __volatile__("" ::: "memory")

namespace milabot {
namespace bus {

namespace {

constexpr uint8_t kOverlongFrame = 0xFF;  // rx_len_ marker: more than kMaxFrame bytes arrived

// Little-endian targets only (config.h): the low bytes of the value are the register bytes.
void write_value(uint8_t* p, RegType type, int32_t value) { memcpy(p, &value, type_size(type)); }

}  // namespace

RegisterFile::RegisterFile(uint8_t address, ModuleKind kind, const RegisterInfo* table,
                           size_t count, uint8_t* storage, size_t storage_size,
                           RegisterHooks* hooks)
    : address_(address),
      kind_(kind),
      table_(table),
      count_(0),
      regs_(storage),
      space_(0),
      hooks_(hooks),
      rx_len_(0),
      mailbox_(kMailboxEmpty),
      overruns_(0),
      tx_len_(0),
      send_error_(true),
      last_seq_(0),
      last_crc_(0),
      has_last_(false),
      last_rx_ms_(0),
      watchdog_latched_(false) {
  // A table that does not fit its storage (a wiring mistake in the module) answers nothing but
  // UNKNOWN_REGISTER instead of writing past the buffer.
  if (table != nullptr && count > 0 && count < 256 && storage != nullptr &&
      register_space(table, count) <= storage_size) {
    count_ = static_cast<uint8_t>(count);
    space_ = register_space(table, count);
  }
}

void RegisterFile::begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms) {
  if (space_ > 0) memset(regs_, 0, space_);
  for (uint8_t i = 0; i < count_; ++i) {
    write_value(regs_ + table_[i].addr, table_[i].type, table_[i].reset);
  }
  if (space_ >= kCommonRegisterBytes) {
    regs_[reg::kModuleKind] = static_cast<uint8_t>(kind_);
    regs_[reg::kProtocolVersion] = kProtocolVersion;
    store_u16(regs_ + reg::kFwVersion, fw_version);
    store_u32(regs_ + reg::kUid, uid);
    regs_[reg::kBusAddress] = address_;
    regs_[reg::kStatus] = status_flag::kReset;
  }
  last_seq_ = 0;
  last_crc_ = 0;
  has_last_ = false;
  tx_len_ = 0;
  overruns_ = 0;
  rx_len_ = 0;
  build_error(0, 0, Status::kShortFrame);
  MILABOT_BUS_BARRIER();
  mailbox_ = kMailboxEmpty;
  last_rx_ms_ = now_ms;
  watchdog_latched_ = false;
}

// ---- ISR side ---------------------------------------------------------------------------------

void RegisterFile::receive(const uint8_t* data, size_t n) {
  if (n == 0) return;  // address probe
  if (mailbox_ != kMailboxEmpty) {
    if (overruns_ != 0xFFFFu) overruns_ = static_cast<uint16_t>(overruns_ + 1u);
    return;
  }
  const size_t copy = n > kMaxFrame ? kMaxFrame : n;
  memcpy(rx_, data, copy);
  rx_len_ = n > kMaxFrame ? kOverlongFrame : static_cast<uint8_t>(n);
  MILABOT_BUS_BARRIER();
  mailbox_ = kMailboxFull;
}

size_t RegisterFile::respond(uint8_t* out, size_t max) {
  if (mailbox_ != kMailboxEmpty) {
    // Not executed yet: BUSY, echoing what is pending.
    if (max < kMinFrame) return 0;
    out[0] = rx_[0];
    out[1] = static_cast<uint8_t>(Status::kBusy);
    out[2] = rx_len_ >= 3 ? rx_[2] : 0;
    out[3] = 0;
    return seal_frame(address_, out, kHeaderSize);
  }
  MILABOT_BUS_BARRIER();
  const uint8_t* src = send_error_ ? err_ : tx_;
  const size_t n = send_error_ ? kMinFrame : tx_len_;
  if (n > max) return 0;
  memcpy(out, src, n);
  return n;
}

// ---- loop side --------------------------------------------------------------------------------

bool RegisterFile::service(uint32_t now_ms) {
  if (mailbox_ != kMailboxFull) return false;
  MILABOT_BUS_BARRIER();
  execute(now_ms);
  MILABOT_BUS_BARRIER();
  mailbox_ = kMailboxEmpty;
  return true;
}

#if MILABOT_BUS_MASTER
size_t RegisterFile::transact(const uint8_t* request, size_t n, uint8_t* response, size_t max,
                              uint32_t now_ms) {
  receive(request, n);
  service(now_ms);
  return respond(response, max);
}
#endif

bool RegisterFile::watchdog_expired(uint32_t now_ms) {
  const uint16_t timeout = get_u16(reg::kWatchdogTimeoutMs);
  if (timeout == 0) return false;
  const bool expired = static_cast<uint32_t>(now_ms - last_rx_ms_) > timeout;
  if (expired && !watchdog_latched_) update_status_flags(status_flag::kWatchdogExpired, 0);
  watchdog_latched_ = expired;
  return expired;
}

void RegisterFile::execute(uint32_t now_ms) {
  const size_t n = rx_len_ == kOverlongFrame ? kMaxFrame + 1 : rx_len_;
  Request req;
  Status st = decode_request(address_, rx_, n, &req);
  if (st != Status::kOk) {
    // A frame whose CRC passed is ours even if malformed: it feeds the watchdog.
    if (st == Status::kBadOp || (st == Status::kBadLength && n <= kMaxFrame)) last_rx_ms_ = now_ms;
    build_error(req.seq, req.reg, st);
    count_error(st);
    return;
  }
  last_rx_ms_ = now_ms;
  const uint16_t crc = load_u16(rx_ + n - kCrcSize);

  if (has_last_ && req.seq == last_seq_ && crc == last_crc_) {
    send_error_ = false;  // retry: replay the stored response, execute nothing
    return;
  }
  if (req.seq != kResyncSeq && req.seq != next_seq(last_seq_)) {
    build_error(req.seq, req.reg, Status::kBadSequence);
    count_error(Status::kBadSequence);
    return;
  }

  const bool writes = req.op != Op::kRead;
  const uint8_t read_reg = req.op == Op::kRead ? req.reg : req.read_reg;
  const uint8_t read_len = req.op == Op::kRead ? req.len : req.read_len;
  const bool reads = req.op != Op::kWrite;

  if (reads) st = check_block(read_reg, read_len, false, nullptr);
  if (st == Status::kOk && writes) st = check_block(req.reg, req.len, true, req.payload);
  if (st == Status::kOk && writes && hooks_ != nullptr) {
    st = hooks_->validate_write(req.reg, req.payload, req.len);
    if (st == Status::kBusy) {
      // The module cannot take it now: not executed, seq not consumed; the master re-reads, then
      // writes the same request again.
      build_error(req.seq, req.reg, st);
      return;
    }
  }

  last_seq_ = req.seq;
  last_crc_ = crc;
  has_last_ = true;
  if (st != Status::kOk) {
    build_response(req.seq, st, req.reg, 0);
    count_error(st);
    return;
  }
  if (writes) {
    apply_write(req.reg, req.payload, req.len);
    if (hooks_ != nullptr) hooks_->on_write(req.reg, req.len);
    clear_write_only(req.reg, req.len);
  }
  if (reads) {
    build_response(req.seq, Status::kOk, read_reg, read_len);
  } else {
    build_response(req.seq, Status::kOk, req.reg, 0);
  }
}

const RegisterInfo* RegisterFile::find(uint8_t reg) const {
  for (uint8_t i = 0; i < count_; ++i) {
    if (table_[i].addr == reg) return &table_[i];
  }
  return nullptr;
}

Status RegisterFile::check_block(uint8_t reg, uint8_t len, bool write, const uint8_t* data) const {
  uint8_t i = 0;
  while (i < count_ && table_[i].addr != reg) ++i;
  if (i == count_) {
    // Not a register start: inside one (misaligned) or outside the map.
    for (uint8_t j = 0; j < count_; ++j) {
      if (reg > table_[j].addr && reg < table_[j].addr + type_size(table_[j].type)) {
        return Status::kBadLength;
      }
    }
    return Status::kUnknownRegister;
  }
  bool read_only = false;
  bool out_of_range = false;
  unsigned offset = 0;
  while (offset < len) {
    if (i == count_ || table_[i].addr != reg + offset) return Status::kBadLength;
    const RegisterInfo& info = table_[i];
    const uint8_t size = type_size(info.type);
    if (offset + size > len) return Status::kBadLength;
    if (write) {
      if (info.access == Access::kR) {
        read_only = true;
      } else if (check_value(info, data + offset) != Status::kOk) {
        out_of_range = true;
      }
    }
    offset += size;
    ++i;
  }
  if (read_only) return Status::kReadOnly;
  if (out_of_range) return Status::kOutOfRange;
  return Status::kOk;
}

Status RegisterFile::check_value(const RegisterInfo& info, const uint8_t* bytes) const {
  int32_t value = 0;
  switch (info.type) {
    case RegType::kU8: value = bytes[0]; break;
    case RegType::kI8: value = static_cast<int8_t>(bytes[0]); break;
    case RegType::kU16: value = load_u16(bytes); break;
    case RegType::kI16: value = static_cast<int16_t>(load_u16(bytes)); break;
    case RegType::kU32: {
      const uint32_t raw = load_u32(bytes);
      if (raw > 0x7FFFFFFFu) return Status::kOutOfRange;  // no u32 register allows that much
      value = static_cast<int32_t>(raw);
      break;
    }
    case RegType::kI32: value = static_cast<int32_t>(load_u32(bytes)); break;
  }
  return (value < info.min || value > info.max) ? Status::kOutOfRange : Status::kOk;
}

void RegisterFile::apply_write(uint8_t reg, const uint8_t* data, uint8_t len) {
  const uint8_t old_status = get_u8(reg::kStatus);
  memcpy(regs_ + reg, data, len);
  if (reg <= reg::kStatus && reg::kStatus < reg + len) {
    // STATUS is write-1-to-clear.
    regs_[reg::kStatus] = static_cast<uint8_t>(old_status & ~data[reg::kStatus - reg]);
  }
}

void RegisterFile::clear_write_only(uint8_t reg, uint8_t len) {
  for (uint8_t i = 0; i < count_; ++i) {
    const RegisterInfo& info = table_[i];
    if (info.access == Access::kW && info.addr >= reg && info.addr < reg + len) {
      memset(regs_ + info.addr, 0, type_size(info.type));
    }
  }
}

void RegisterFile::build_error(uint8_t seq, uint8_t reg, Status status) {
  err_[0] = seq;
  err_[1] = static_cast<uint8_t>(status);
  err_[2] = reg;
  err_[3] = 0;
  seal_frame(address_, err_, kHeaderSize);
  send_error_ = true;
}

void RegisterFile::build_response(uint8_t seq, Status status, uint8_t reg, uint8_t len) {
  tx_[0] = seq;
  tx_[1] = static_cast<uint8_t>(status);
  tx_[2] = reg;
  tx_[3] = len;
  if (len > 0) memcpy(tx_ + kHeaderSize, regs_ + reg, len);
  tx_len_ = static_cast<uint8_t>(seal_frame(address_, tx_, kHeaderSize + len));
  send_error_ = false;
}

void RegisterFile::count_error(Status status) {
  const uint16_t errors = get_u16(reg::kBusErrors);
  if (errors != 0xFFFFu) set_u16(reg::kBusErrors, static_cast<uint16_t>(errors + 1u));
  set_u8(reg::kLastError, static_cast<uint8_t>(status));
}

void RegisterFile::update_status_flags(uint8_t set, uint8_t clear) {
  const uint8_t old = get_u8(reg::kStatus);
  set_u8(reg::kStatus, static_cast<uint8_t>((old & ~clear) | set));
}

void RegisterFile::publish_faults(uint16_t bits, uint8_t first_fault_code) {
  set_u16(reg::kFaultBits, bits);
  set_u8(reg::kFaultCode, bits != 0 ? first_fault_code : 0);
  if (bits != 0) {
    update_status_flags(status_flag::kFault, 0);
  } else {
    update_status_flags(0, status_flag::kFault);
  }
}

}  // namespace bus
}  // namespace milabot
