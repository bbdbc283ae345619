// The shared step/Envelope vectors (protocol/vectors/steps/vectors.json) as the tests use them.
#ifndef MILABOT_TESTS_VECTORS_H
#define MILABOT_TESTS_VECTORS_H

#include <pb.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "json_reader.h"
#include "pb_reflect.h"

namespace milabot_test {

struct Vector {
  std::string name;
  std::string type;
  bool accept;  // nanopb must decode it (false: over a static limit, must refuse it)
  std::vector<uint8_t> binary;
  Json json;
  const MessageInfo* info;
};

// Every vector of the index, with its files read; throws if one is missing or unreadable.
const std::vector<Vector>& step_vectors();

// A zeroed buffer big enough for a struct of `info`'s type (8-byte aligned).
std::unique_ptr<uint64_t[]> message_buffer(const MessageInfo& info);

// pb_decode of `data` into `msg` (zeroed first); false and `error` set when nanopb refuses it.
bool decode(const MessageInfo& info, const uint8_t* data, size_t n, void* msg, std::string* error);

// pb_encode of `msg`; false when nanopb cannot encode it.
bool encode(const MessageInfo& info, const void* msg, std::vector<uint8_t>* out);

}  // namespace milabot_test

#endif  // MILABOT_TESTS_VECTORS_H
