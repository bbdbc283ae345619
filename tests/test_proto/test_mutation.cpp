// Randomised robustness of the robot's decoder (run under ASan/UBSan in the test build): every
// truncation, and many random mutations, of every shared vector are either refused by nanopb or
// decoded into a message that re-encodes within its static size; never a crash or an overflow.
#include <gtest/gtest.h>

#include <random>

#include "vectors.h"

namespace milabot_test {
namespace {

// Decodes `data`; when nanopb accepts it, the result must re-encode, stay within the message's
// maximum size, and be a fixed point (decode(encode(x)) encodes to the same bytes).
bool check_one(const MessageInfo& info, const std::vector<uint8_t>& data, uint64_t* buffer) {
  if (!decode(info, data.data(), data.size(), buffer, nullptr)) return false;
  std::vector<uint8_t> once;
  EXPECT_TRUE(encode(info, buffer, &once));
  EXPECT_LE(once.size(), info.max_encoded_size);
  EXPECT_TRUE(decode(info, once.data(), once.size(), buffer, nullptr));
  std::vector<uint8_t> twice;
  EXPECT_TRUE(encode(info, buffer, &twice));
  EXPECT_EQ(once, twice);
  return true;
}

TEST(ProtoMutation, EveryTruncationIsHandled) {
  for (const Vector& v : step_vectors()) {
    if (!v.accept || v.binary.empty()) continue;
    SCOPED_TRACE(v.name);
    auto buffer = message_buffer(*v.info);
    size_t refused = 0;
    for (size_t n = 0; n < v.binary.size(); ++n) {
      std::vector<uint8_t> cut(v.binary.begin(), v.binary.begin() + static_cast<long>(n));
      if (!check_one(*v.info, cut, buffer.get())) ++refused;
    }
    // A cut between two top-level fields is a valid shorter message (protobuf has no length or
    // checksum: the transport frame's CRC catches those); a cut inside a field is refused.
    if (v.binary.size() > 8) {
      EXPECT_GT(refused, 0u);
    }
  }
}

TEST(ProtoMutation, RandomMutationsNeverBreakTheDecoder) {
  std::mt19937 engine(20261214u);
  auto rng = [&engine]() { return static_cast<uint32_t>(engine()); };
  size_t tried = 0;
  size_t refused = 0;
  for (const Vector& v : step_vectors()) {
    SCOPED_TRACE(v.name);
    auto buffer = message_buffer(*v.info);
    for (int round = 0; round < 1500; ++round) {
      std::vector<uint8_t> data = v.binary;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        const uint32_t op = rng() % 6;
        const size_t at = data.empty() ? 0 : rng() % data.size();
        if (op == 0 && !data.empty()) {
          data[at] = static_cast<uint8_t>(data[at] ^ (1u << (rng() % 8)));  // bit flip
        } else if (op == 1 && !data.empty()) {
          data[at] = static_cast<uint8_t>(rng());  // random byte
        } else if (op == 2) {
          data.insert(data.begin() + static_cast<long>(at), static_cast<uint8_t>(rng()));
        } else if (op == 3 && !data.empty()) {
          data.erase(data.begin() + static_cast<long>(at));
        } else if (op == 4 && !data.empty()) {
          data[at] = static_cast<uint8_t>(0x80 | rng());  // long varints and huge lengths
        } else {
          const size_t extra = rng() % 64;  // oversize: append random bytes
          for (size_t k = 0; k < extra; ++k) data.push_back(static_cast<uint8_t>(rng()));
        }
      }
      ++tried;
      if (!check_one(*v.info, data, buffer.get())) ++refused;
    }
  }
  EXPECT_GT(tried, 10000u);
  EXPECT_GT(refused, tried / 10);  // most random damage is detected by the decoder itself
}

TEST(ProtoMutation, OversizedLengthsAreRefused) {
  // A length-delimited field longer than the rest of the buffer, and a string over its max_size.
  const MessageInfo* env = find_message("milabot.v1.Envelope");
  ASSERT_NE(env, nullptr);
  auto buffer = message_buffer(*env);
  const std::vector<uint8_t> huge_len = {0x08, 0x01, 0x52, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F, 0x0A};
  EXPECT_FALSE(decode(*env, huge_len.data(), huge_len.size(), buffer.get(), nullptr));
  std::vector<uint8_t> long_id = {0x52, 0x22, 0x0A, 0x20};  // hello { robot_id: 32 bytes }
  for (int i = 0; i < 32; ++i) long_id.push_back('r');
  std::string error;
  EXPECT_FALSE(decode(*env, long_id.data(), long_id.size(), buffer.get(), &error));
  EXPECT_NE(error.find("overflow"), std::string::npos) << error;
}

}  // namespace
}  // namespace milabot_test
