// A minimal JSON reader for the shared test vectors (host-side tests only: std library allowed).
// Objects, arrays, strings (\" \\ \/ \n \t \uXXXX for ASCII), integers, true/false/null.
#ifndef MILABOT_TESTS_BUS_JSON_LITE_H
#define MILABOT_TESTS_BUS_JSON_LITE_H

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace json_lite {

struct Value {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = Kind::kNull;
  bool boolean = false;
  int64_t number = 0;
  std::string string;
  std::vector<Value> array;
  std::map<std::string, Value> object;

  const Value& operator[](const std::string& key) const {
    auto it = object.find(key);
    if (kind != Kind::kObject || it == object.end()) throw std::runtime_error("no key " + key);
    return it->second;
  }
  const Value& operator[](size_t i) const { return array.at(i); }
  bool has(const std::string& key) const { return object.count(key) != 0; }
  size_t size() const { return kind == Kind::kArray ? array.size() : object.size(); }
  int64_t i() const { return number; }
  const std::string& s() const { return string; }
};

class Parser {
 public:
  explicit Parser(const std::string& text) : t_(text) {}
  Value parse() {
    Value v = value();
    ws();
    if (p_ != t_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw std::runtime_error("json: " + what + " at offset " + std::to_string(p_));
  }
  void ws() {
    while (p_ < t_.size() && (t_[p_] == ' ' || t_[p_] == '\n' || t_[p_] == '\r' || t_[p_] == '\t'))
      ++p_;
  }
  bool eat(char c) {
    ws();
    if (p_ < t_.size() && t_[p_] == c) {
      ++p_;
      return true;
    }
    return false;
  }
  Value value() {
    ws();
    if (p_ >= t_.size()) fail("unexpected end");
    Value v;
    const char c = t_[p_];
    if (c == '{') {
      ++p_;
      v.kind = Value::Kind::kObject;
      if (eat('}')) return v;
      do {
        ws();
        std::string key = str();
        if (!eat(':')) fail("expected :");
        v.object[key] = value();
      } while (eat(','));
      if (!eat('}')) fail("expected }");
    } else if (c == '[') {
      ++p_;
      v.kind = Value::Kind::kArray;
      if (eat(']')) return v;
      do {
        v.array.push_back(value());
      } while (eat(','));
      if (!eat(']')) fail("expected ]");
    } else if (c == '"') {
      v.kind = Value::Kind::kString;
      v.string = str();
    } else if (t_.compare(p_, 4, "true") == 0) {
      p_ += 4;
      v.kind = Value::Kind::kBool;
      v.boolean = true;
    } else if (t_.compare(p_, 5, "false") == 0) {
      p_ += 5;
      v.kind = Value::Kind::kBool;
    } else if (t_.compare(p_, 4, "null") == 0) {
      p_ += 4;
    } else {
      size_t used = 0;
      v.kind = Value::Kind::kNumber;
      v.number = std::stoll(t_.substr(p_, 24), &used);
      if (used == 0) fail("bad number");
      p_ += used;
    }
    return v;
  }
  std::string str() {
    if (p_ >= t_.size() || t_[p_] != '"') fail("expected string");
    ++p_;
    std::string out;
    while (p_ < t_.size() && t_[p_] != '"') {
      char c = t_[p_++];
      if (c == '\\') {
        if (p_ >= t_.size()) fail("bad escape");
        const char e = t_[p_++];
        if (e == 'n') c = '\n';
        else if (e == 't') c = '\t';
        else if (e == 'u') {
          c = static_cast<char>(std::stoi(t_.substr(p_, 4), nullptr, 16));
          p_ += 4;
        } else c = e;
      }
      out.push_back(c);
    }
    if (p_ >= t_.size()) fail("unterminated string");
    ++p_;
    return out;
  }
  const std::string& t_;
  size_t p_ = 0;
};

inline Value load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  return Parser(text).parse();
}

inline std::vector<uint8_t> unhex(const std::string& hex) {
  if (hex.size() % 2 != 0) throw std::runtime_error("odd hex string");
  std::vector<uint8_t> out;
  for (size_t i = 0; i < hex.size(); i += 2) {
    out.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

inline std::string tohex(const uint8_t* data, size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    out.push_back(digits[data[i] >> 4]);
    out.push_back(digits[data[i] & 15]);
  }
  return out;
}

}  // namespace json_lite

#endif  // MILABOT_TESTS_BUS_JSON_LITE_H
