// The shared bus vectors (protocol/vectors/bus_vectors.json), checked byte for byte against the
// C++ implementation; the Python suite checks the same file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "json_lite.h"
#include "milabot/bus/crc16.h"
#include "milabot/bus/frame.h"
#include "milabot/bus/register_file.h"
#include "milabot/bus/registers.h"

using namespace milabot::bus;
using json_lite::tohex;
using json_lite::unhex;
using json_lite::Value;

namespace {

const Value& vectors() {
  static const Value v = [] {
    const char* root = std::getenv("MILABOT_SOURCE_DIR");
    const std::string base = root != nullptr ? root : ".";
    return json_lite::load(base + "/protocol/vectors/bus_vectors.json");
  }();
  return v;
}

std::string status_str(Status s) { return status_name(s); }

Op op_from(const std::string& name) {
  if (name == "READ") return Op::kRead;
  if (name == "WRITE") return Op::kWrite;
  return Op::kWriteRead;
}

std::string type_str(RegType t) {
  switch (t) {
    case RegType::kU8: return "u8";
    case RegType::kI8: return "i8";
    case RegType::kU16: return "u16";
    case RegType::kI16: return "i16";
    case RegType::kU32: return "u32";
    case RegType::kI32: return "i32";
  }
  return "?";
}

std::string access_str(Access a) {
  return a == Access::kR ? "R" : a == Access::kRW ? "RW" : "W";
}

// The test module: the foot unlock rule as the gripper core applies it.
class UnlockHooks : public RegisterHooks {
 public:
  explicit UnlockHooks(ModuleKind kind) : kind_(kind) {}
  Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) override {
    return check_gripper_unlock(kind_, reg, data, len);
  }
  void on_write(uint8_t, uint8_t) override {}

 private:
  ModuleKind kind_;
};

void check_table(const Value& expected, const RegisterInfo* table, size_t count) {
  ASSERT_EQ(expected.size(), count);
  for (size_t i = 0; i < count; ++i) {
    const Value& e = expected[i];
    SCOPED_TRACE(e["name"].s());
    EXPECT_EQ(e["addr"].i(), table[i].addr);
    EXPECT_EQ(e["name"].s(), table[i].name);
    EXPECT_EQ(e["unit"].s(), table[i].unit);
    EXPECT_EQ(e["type"].s(), type_str(table[i].type));
    EXPECT_EQ(e["access"].s(), access_str(table[i].access));
    EXPECT_EQ(e["min"].i(), table[i].min);
    EXPECT_EQ(e["max"].i(), table[i].max);
    EXPECT_EQ(e["reset"].i(), table[i].reset);
  }
}

}  // namespace

TEST(BusVectors, ProtocolVersion) { EXPECT_EQ(vectors()["protocol_version"].i(), kProtocolVersion); }

TEST(BusVectors, Crc) {
  const Value& crc = vectors()["crc"];
  ASSERT_GE(crc.size(), 1u);
  EXPECT_EQ(crc[0]["crc"].i(), 0x29B1);
  for (const Value& c : crc.array) {
    SCOPED_TRACE(c["name"].s());
    const auto data = unhex(c["hex"].s());
    EXPECT_EQ(crc16_ccitt(data.data(), data.size(), static_cast<uint16_t>(c["init"].i())),
              c["crc"].i());
  }
}

TEST(BusVectors, ValidFrames) {
  for (const Value& f : vectors()["frames"].array) {
    SCOPED_TRACE(f["name"].s());
    const auto bytes = unhex(f["hex"].s());
    const uint8_t address = static_cast<uint8_t>(f["address"].i());
    const Value& fields = f["fields"];
    uint8_t out[kMaxFrame];
    if (f["direction"].s() == "request") {
      Request r;
      ASSERT_EQ(decode_request(address, bytes.data(), bytes.size(), &r), Status::kOk);
      EXPECT_EQ(r.seq, fields["seq"].i());
      EXPECT_EQ(r.op, op_from(fields["op"].s()));
      EXPECT_EQ(r.reg, fields["reg"].i());
      EXPECT_EQ(r.len, fields["len"].i());
      if (fields.has("payload_hex")) {
        EXPECT_EQ(tohex(r.payload, r.len), fields["payload_hex"].s());
      }
      if (fields.has("read_reg")) {
        EXPECT_EQ(r.read_reg, fields["read_reg"].i());
        EXPECT_EQ(r.read_len, fields["read_len"].i());
      }
      const size_t n = encode_request(address, r, out, sizeof(out));
      EXPECT_EQ(tohex(out, n), f["hex"].s());
    } else {
      Response r;
      ASSERT_EQ(decode_response(address, bytes.data(), bytes.size(), &r), Status::kOk);
      EXPECT_EQ(r.seq, fields["seq"].i());
      EXPECT_EQ(status_str(r.status), fields["status"].s());
      EXPECT_EQ(r.reg, fields["reg"].i());
      EXPECT_EQ(r.len, fields["len"].i());
      EXPECT_EQ(tohex(r.payload, r.len), fields["payload_hex"].s());
      const size_t n = encode_response(address, r, out, sizeof(out));
      EXPECT_EQ(tohex(out, n), f["hex"].s());
      // Extra bytes after the frame (a read longer than an error frame) are ignored.
      std::vector<uint8_t> padded = bytes;
      padded.resize(kMaxFrame, 0xFF);
      Response again;
      EXPECT_EQ(decode_response(address, padded.data(), padded.size(), &again), Status::kOk);
    }
  }
}

TEST(BusVectors, InvalidFrames) {
  for (const Value& f : vectors()["invalid_frames"].array) {
    SCOPED_TRACE(f["direction"].s() + ": " + f["name"].s());
    const auto bytes = unhex(f["hex"].s());
    const uint8_t address = static_cast<uint8_t>(f["address"].i());
    Status got;
    if (f["direction"].s() == "request") {
      Request r;
      got = decode_request(address, bytes.data(), bytes.size(), &r);
    } else {
      Response r;
      got = decode_response(address, bytes.data(), bytes.size(), &r);
    }
    EXPECT_EQ(status_str(got), f["status"].s());
  }
}

TEST(BusVectors, Sessions) {
  for (const Value& s : vectors()["sessions"].array) {
    SCOPED_TRACE(s["name"].s());
    const uint8_t address = static_cast<uint8_t>(s["address"].i());
    const ModuleKind kind = kind_for_address(address);
    size_t count = 0;
    const RegisterInfo* table = registers_for_kind(kind, &count);
    uint8_t storage[kJointRegisterBytes];
    UnlockHooks hooks(kind);
    RegisterFile file(address, kind, table, count, storage, sizeof(storage), &hooks);
    file.begin(static_cast<uint32_t>(s["uid"].i()), static_cast<uint16_t>(s["fw_version"].i()), 0);
    for (const Value& step : s["steps"].array) {
      SCOPED_TRACE(step["note"].s());
      if (step.has("receive_hex")) {
        const auto in = unhex(step["receive_hex"].s());
        file.receive(in.data(), in.size());
      }
      if (step["service"].boolean) file.service(0);
      uint8_t out[kMaxFrame];
      const size_t n = file.respond(out, sizeof(out));
      EXPECT_EQ(tohex(out, n), step["response_hex"].s());
      ASSERT_GE(n, kMinFrame);
      EXPECT_EQ(status_str(static_cast<Status>(out[1])), step["status"].s());
    }
  }
}

TEST(BusVectors, RegisterMaps) {
  const Value& maps = vectors()["register_maps"];
  check_table(maps["common"], kCommonRegisters, table_size(kCommonRegisters));
  check_table(maps["joint"], kJointRegisters, table_size(kJointRegisters));
  check_table(maps["gripper"], kGripperRegisters, table_size(kGripperRegisters));
}

TEST(BusVectors, StatusCodesAndAddresses) {
  for (const auto& kv : vectors()["status_codes"].object) {
    EXPECT_EQ(status_str(static_cast<Status>(kv.second.i())), kv.first);
  }
  const Value& a = vectors()["addresses"];
  for (const Value& x : a["joint"].array) {
    EXPECT_EQ(kind_for_address(static_cast<uint8_t>(x.i())), ModuleKind::kJoint);
  }
  for (const Value& x : a["foot"].array) {
    EXPECT_EQ(kind_for_address(static_cast<uint8_t>(x.i())), ModuleKind::kFoot);
  }
  for (const Value& x : a["carrier"].array) {
    EXPECT_EQ(kind_for_address(static_cast<uint8_t>(x.i())), ModuleKind::kCarrier);
  }
  EXPECT_EQ(kind_for_address(0x15), ModuleKind::kUnknown);
  EXPECT_EQ(a["joint"].size() + a["foot"].size() + a["carrier"].size(), kModuleCount);
}
