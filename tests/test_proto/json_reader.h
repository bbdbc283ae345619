// A small JSON reader for the tests only (the robot never parses JSON): enough of RFC 8259 to read
// the shared vectors. Numbers keep their text so that floats compare exactly after strtof.
#ifndef MILABOT_TESTS_JSON_READER_H
#define MILABOT_TESTS_JSON_READER_H

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace milabot_test {

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  std::string text;  // the number's text, or the decoded string
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;  // in file order

  const Json* find(const std::string& key) const {
    for (const auto& m : members)
      if (m.first == key) return &m.second;
    return nullptr;
  }
  const Json& at(const std::string& key) const {
    const Json* j = find(key);
    if (j == nullptr) throw std::runtime_error("JSON key '" + key + "' missing");
    return *j;
  }
  bool is(Type t) const { return type == t; }
};

// Throws std::runtime_error naming the offset of the first problem.
Json parse_json(const std::string& text);

// Standard or URL-safe base64, padding optional; throws on a bad character.
std::vector<uint8_t> base64_decode(const std::string& text);

// The whole file as bytes; throws when it cannot be read.
std::string read_file(const std::string& path);

// $MILABOT_SOURCE_DIR/protocol/vectors (CTest sets it), else found from this file's path.
std::string vectors_dir();

}  // namespace milabot_test

#endif  // MILABOT_TESTS_JSON_READER_H
