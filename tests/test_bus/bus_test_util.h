// Helpers shared by the bus tests: build request frames and run them through a module.
#ifndef MILABOT_TESTS_BUS_TEST_UTIL_H
#define MILABOT_TESTS_BUS_TEST_UTIL_H

#include <cstring>
#include <vector>

#include "milabot/bus/frame.h"
#include "milabot/bus/register_file.h"
#include "milabot/bus/registers.h"

namespace bus_test {

using namespace milabot::bus;

inline std::vector<uint8_t> read_frame(uint8_t address, uint8_t seq, uint8_t reg, uint8_t len) {
  Request r{};
  r.seq = seq;
  r.op = Op::kRead;
  r.reg = reg;
  r.len = len;
  std::vector<uint8_t> out(kMaxFrame);
  out.resize(encode_request(address, r, out.data(), out.size()));
  return out;
}

inline std::vector<uint8_t> write_frame(uint8_t address, uint8_t seq, uint8_t reg,
                                        std::vector<uint8_t> data) {
  Request r{};
  r.seq = seq;
  r.op = Op::kWrite;
  r.reg = reg;
  r.len = static_cast<uint8_t>(data.size());
  std::memcpy(r.payload, data.data(), data.size());
  std::vector<uint8_t> out(kMaxFrame);
  out.resize(encode_request(address, r, out.data(), out.size()));
  return out;
}

inline std::vector<uint8_t> le16(uint16_t v) {
  return {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8)};
}
inline std::vector<uint8_t> le32(int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  return {static_cast<uint8_t>(u), static_cast<uint8_t>(u >> 8), static_cast<uint8_t>(u >> 16),
          static_cast<uint8_t>(u >> 24)};
}

// A module with its own storage; `hooks` optional.
struct Module {
  Module(uint8_t address, RegisterHooks* hooks = nullptr)
      : kind(kind_for_address(address)),
        count(table_count(kind)),
        file(address, kind, table(kind), count, storage, sizeof(storage), hooks) {
    file.begin(0x12345678u, 0x0100, 0);
  }
  static const RegisterInfo* table(ModuleKind k) {
    size_t n = 0;
    return registers_for_kind(k, &n);
  }
  static size_t table_count(ModuleKind k) {
    size_t n = 0;
    registers_for_kind(k, &n);
    return n;
  }

  Response send(const std::vector<uint8_t>& frame, uint32_t now_ms = 0) {
    uint8_t out[kMaxFrame];
    const size_t n = file.transact(frame.data(), frame.size(), out, sizeof(out), now_ms);
    Response r{};
    last_decode = decode_response(file.address(), out, n, &r);
    return r;
  }

  ModuleKind kind;
  size_t count;
  uint8_t storage[kJointRegisterBytes] = {};
  RegisterFile file;
  Status last_decode = Status::kOk;
};

}  // namespace bus_test

#endif  // MILABOT_TESTS_BUS_TEST_UTIL_H
