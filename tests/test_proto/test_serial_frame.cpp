// USB-serial framing (protocol/src/milabot/serial/frame.h) against the shared vectors in
// protocol/vectors/serial_frames.json, plus a randomised stream test under the sanitizers.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "json_reader.h"
#include "milabot/bus/crc16.h"
#include "milabot/serial/frame.h"

namespace milabot_test {
namespace {

using milabot::serial::Event;
using milabot::serial::FrameDecoder;

std::vector<uint8_t> from_hex(const std::string& hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return out;
}

std::string to_hex(const uint8_t* data, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    out += digits[data[i] >> 4];
    out += digits[data[i] & 15];
  }
  return out;
}

const Json& frames_doc() {
  static const Json doc = parse_json(read_file(vectors_dir() + "/serial_frames.json"));
  return doc;
}

std::vector<uint8_t> encode(const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out(milabot::serial::kMaxFrame);
  const size_t n = milabot::serial::encode_frame(payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

// Feeds a stream to a decoder and lists its events as the vectors spell them.
std::vector<std::pair<std::string, std::string>> feed_all(FrameDecoder* decoder, const std::vector<uint8_t>& stream) {
  std::vector<std::pair<std::string, std::string>> events;
  for (uint8_t byte : stream) {
    const Event e = decoder->feed(byte);
    if (e == Event::kNone) continue;
    events.emplace_back(milabot::serial::event_name(e),
                        e == Event::kFrame ? to_hex(decoder->payload(), decoder->payload_size()) : "");
  }
  return events;
}

TEST(SerialFrame, ConstantsMatchTheVectors) {
  const Json& doc = frames_doc();
  EXPECT_EQ(doc.at("max_payload").text, std::to_string(milabot::serial::kMaxPayload));
  EXPECT_EQ(doc.at("max_frame").text, std::to_string(milabot::serial::kMaxFrame));
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(milabot::bus::crc16_ccitt(check, sizeof(check)), 0x29B1);
  EXPECT_EQ(doc.at("crc").at("check_123456789").text, "0x29b1");
}

TEST(SerialFrame, EncodesEveryVectorPayloadToItsFrame) {
  for (const Json& v : frames_doc().at("frames").items) {
    SCOPED_TRACE(v.at("name").text);
    const std::vector<uint8_t> payload = from_hex(v.at("payload").text);
    const std::vector<uint8_t> frame = from_hex(v.at("frame").text);
    EXPECT_EQ(encode(payload), frame);
    // COBS alone round-trips, and the frame holds no 0x00 but its delimiter.
    std::vector<uint8_t> raw(frame.size());
    const long n = milabot::serial::cobs_decode(frame.data(), frame.size() - 1, raw.data(), raw.size());
    ASSERT_EQ(n, static_cast<long>(payload.size() + 2));
    EXPECT_TRUE(std::equal(payload.begin(), payload.end(), raw.begin()));
    for (size_t i = 0; i + 1 < frame.size(); ++i) ASSERT_NE(frame[i], 0) << "at " << i;
    EXPECT_LE(frame.size(), milabot::serial::cobs_max_encoded(payload.size() + 2) + 1);
  }
}

TEST(SerialFrame, StreamingDecoderYieldsEveryVectorPayload) {
  for (const Json& v : frames_doc().at("frames").items) {
    SCOPED_TRACE(v.at("name").text);
    milabot::serial::StaticFrameDecoder<> decoder;
    const auto events = feed_all(&decoder, from_hex(v.at("frame").text));
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].first, "frame");
    EXPECT_EQ(events[0].second, v.at("payload").text);
  }
}

TEST(SerialFrame, StreamVectorsGiveTheirEvents) {
  for (const Json& v : frames_doc().at("streams").items) {
    SCOPED_TRACE(v.at("name").text);
    const size_t max_payload = std::stoul(v.at("max_payload").text);
    std::vector<uint8_t> buffer(max_payload + milabot::serial::kCrcSize);
    FrameDecoder decoder(buffer.data(), buffer.size());
    std::vector<std::pair<std::string, std::string>> want;
    for (const Json& e : v.at("events").items) want.emplace_back(e.items.at(0).text, e.items.at(1).text);
    EXPECT_EQ(feed_all(&decoder, from_hex(v.at("stream").text)), want);
    const auto& s = decoder.stats();
    EXPECT_EQ(s.frames + s.crc_errors + s.overruns + s.malformed, want.size());
  }
}

TEST(SerialFrame, EncoderRefusesOversizeAndSmallBuffers) {
  std::vector<uint8_t> big(milabot::serial::kMaxPayload + 1, 7);
  std::vector<uint8_t> out(milabot::serial::kMaxFrame + 64);
  EXPECT_EQ(milabot::serial::encode_frame(big.data(), big.size(), out.data(), out.size()), 0u);
  const size_t max = milabot::serial::encode_frame(big.data(), big.size() - 1, out.data(), out.size());
  EXPECT_GT(max, 0u);
  EXPECT_LE(max, milabot::serial::kMaxFrame);
  const uint8_t small[] = {1, 2, 3};
  const std::vector<uint8_t> frame = encode({1, 2, 3});
  for (size_t cap = 0; cap < frame.size(); ++cap)
    EXPECT_EQ(milabot::serial::encode_frame(small, 3, out.data(), cap), 0u) << cap;
  EXPECT_EQ(milabot::serial::encode_frame(small, 3, out.data(), frame.size()), frame.size());
  uint8_t dec[4];
  EXPECT_EQ(milabot::serial::cobs_decode(frame.data(), frame.size() - 1, dec, sizeof(dec)), -1);  // 5 bytes
  const uint8_t with_zero[] = {0x03, 0x01, 0x00};
  EXPECT_EQ(milabot::serial::cobs_decode(with_zero, 3, dec, sizeof(dec)), -1);
  const uint8_t past_end[] = {0x05, 0x01};
  EXPECT_EQ(milabot::serial::cobs_decode(past_end, 2, dec, sizeof(dec)), -1);
}

TEST(SerialFrame, MaximumPayloadRoundTrips) {
  std::vector<uint8_t> payload(milabot::serial::kMaxPayload);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<uint8_t>(i % 251 == 0 ? 0 : i);
  milabot::serial::StaticFrameDecoder<> decoder;
  const auto events = feed_all(&decoder, encode(payload));
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].second, to_hex(payload.data(), payload.size()));
}

TEST(SerialFrame, RandomNoiseBetweenFramesNeverLosesALaterFrame) {
  // Noise, truncated frames and bit flips, each followed by a flush byte and a good frame: the
  // good frame always comes out intact, and nothing bad ever comes out as a frame.
  std::mt19937 engine(4115u);
  auto rng = [&engine]() { return static_cast<uint32_t>(engine()); };
  milabot::serial::StaticFrameDecoder<600> decoder;
  size_t good = 0;
  for (int round = 0; round < 3000; ++round) {
    std::vector<uint8_t> payload(rng() % 700);
    for (auto& b : payload) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0 : rng());
    std::vector<uint8_t> bad = encode(payload);
    const uint32_t op = rng() % 3;
    if (op == 0 && bad.size() > 2) bad.resize(1 + rng() % (bad.size() - 1));   // truncated
    if (op == 1 && bad.size() > 1) bad[rng() % (bad.size() - 1)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    if (op == 2) for (auto& b : bad) b = static_cast<uint8_t>(rng());            // noise
    bad.push_back(0x00);  // the sender's flush
    for (uint8_t b : bad) {
      const Event e = decoder.feed(b);
      if (e == Event::kFrame && op != 2) {
        // Only an untouched frame may decode: a flip that survives the CRC would be a bug here
        // (CRC-16 detects every error of up to 3 bits in these lengths).
        EXPECT_EQ(to_hex(decoder.payload(), decoder.payload_size()), to_hex(payload.data(), payload.size()));
      }
    }
    std::vector<uint8_t> ok(1 + rng() % 64);
    for (auto& b : ok) b = static_cast<uint8_t>(rng());
    const auto events = feed_all(&decoder, encode(ok));
    ASSERT_EQ(events.size(), 1u) << "round " << round;
    ASSERT_EQ(events[0].first, "frame");
    ASSERT_EQ(events[0].second, to_hex(ok.data(), ok.size()));
    ++good;
  }
  EXPECT_EQ(good, 3000u);
  EXPECT_GE(decoder.stats().frames, 3000u);
}

}  // namespace
}  // namespace milabot_test
