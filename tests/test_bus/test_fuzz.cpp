// Randomised decoder and engine fuzz: tens of thousands of random and mutated frames. Under
// ASan/UBSan nothing may crash or read out of bounds, every answer is a defined wire status, and
// whatever decodes re-encodes to the same bytes.
#include <gtest/gtest.h>

#include <random>

#include "bus_test_util.h"

using namespace bus_test;

namespace {

std::vector<uint8_t> valid_frame(std::mt19937& rng, uint8_t address) {
  Request r{};
  r.seq = static_cast<uint8_t>(rng());
  r.op = static_cast<Op>(1 + rng() % 3);
  r.reg = static_cast<uint8_t>(rng() % 0x58);
  r.len = static_cast<uint8_t>(1 + rng() % (r.op == Op::kWriteRead ? 24 : 26));
  for (auto& b : r.payload) b = static_cast<uint8_t>(rng());
  r.read_reg = static_cast<uint8_t>(rng() % 0x58);
  r.read_len = static_cast<uint8_t>(1 + rng() % 26);
  std::vector<uint8_t> out(kMaxFrame);
  out.resize(encode_request(address, r, out.data(), out.size()));
  return out;
}

}  // namespace

TEST(BusFuzz, DecodersAndEngineNeverMisbehave) {
  std::mt19937 rng(20240611);
  constexpr uint8_t kAddr[] = {0x10, 0x20, 0x29};
  Module joint(0x10), foot(0x20), carrier(0x29);
  Module* modules[] = {&joint, &foot, &carrier};
  int decoded_ok = 0;
  for (int i = 0; i < 60000; ++i) {
    const int which = static_cast<int>(rng() % 3);
    const uint8_t address = kAddr[which];
    std::vector<uint8_t> frame;
    switch (rng() % 4) {
      case 0: {  // pure noise of any length up to 40
        frame.resize(rng() % 41);
        for (auto& b : frame) b = static_cast<uint8_t>(rng());
        break;
      }
      case 1: {  // a valid frame with one to three flipped bits
        frame = valid_frame(rng, address);
        for (int k = 0, flips = 1 + static_cast<int>(rng() % 3); k < flips; ++k) {
          frame[rng() % frame.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
        }
        break;
      }
      case 2: {  // a valid frame truncated or extended
        frame = valid_frame(rng, address);
        if (rng() % 2) {
          frame.resize(rng() % frame.size());
        } else {
          frame.push_back(static_cast<uint8_t>(rng()));
        }
        break;
      }
      default:
        frame = valid_frame(rng, address);  // well-formed, random registers and values
        break;
    }
    Request req;
    const Status st = decode_request(address, frame.data(), frame.size(), &req);
    ASSERT_TRUE(is_wire_status(static_cast<uint8_t>(st)));
    if (st == Status::kOk) {
      ++decoded_ok;
      uint8_t again[kMaxFrame];
      const size_t n = encode_request(address, req, again, sizeof(again));
      ASSERT_EQ(std::vector<uint8_t>(again, again + n), frame);
    }
    Response resp;
    const Status rs = decode_response(address, frame.data(), frame.size(), &resp);
    ASSERT_TRUE(is_wire_status(static_cast<uint8_t>(rs)));
    if (rs == Status::kOk) {
      ASSERT_LE(resp.len, kMaxPayload);
    }

    // The engine answers every non-empty frame with a well-formed response.
    Module& m = *modules[which];
    uint8_t out[kMaxFrame];
    const size_t n = m.file.transact(frame.data(), frame.size(), out, sizeof(out), 0);
    ASSERT_GE(n, kMinFrame);
    Response r;
    ASSERT_EQ(decode_response(address, out, n, &r), Status::kOk);
    ASSERT_NE(r.status, Status::kBusy);
    if (!frame.empty()) {
      ASSERT_EQ(r.seq, frame[0]) << "the answer echoes the frame's seq byte";
    }
  }
  EXPECT_GT(decoded_ok, 10000);
  // The engines survived: they still answer a clean resync.
  for (Module* m : modules) {
    const Response r = m->send(read_frame(m->file.address(), 0, reg::kModuleKind, 1));
    EXPECT_EQ(r.status, Status::kOk);
  }
}
