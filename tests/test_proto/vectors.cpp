#include "vectors.h"

#include <pb_decode.h>
#include <pb_encode.h>

#include <cstring>
#include <stdexcept>

namespace milabot_test {

const std::vector<Vector>& step_vectors() {
  static const std::vector<Vector> all = [] {
    const std::string dir = vectors_dir() + "/steps/";
    const Json index = parse_json(read_file(dir + "vectors.json"));
    if (index.at("format").text != "milabot-vectors" || index.at("version").text != "1")
      throw std::runtime_error("vectors.json is not milabot-vectors version 1");
    std::vector<Vector> out;
    for (const Json& entry : index.at("vectors").items) {
      Vector v;
      v.name = entry.at("name").text;
      v.type = entry.at("type").text;
      v.accept = entry.at("nanopb").text == "accept";
      const std::string bin = read_file(dir + entry.at("bin").text);
      v.binary.assign(bin.begin(), bin.end());
      v.json = parse_json(read_file(dir + entry.at("json").text));
      v.info = find_message(v.type);
      if (v.info == nullptr) throw std::runtime_error(v.name + ": unknown message type " + v.type);
      out.push_back(std::move(v));
    }
    return out;
  }();
  return all;
}

std::unique_ptr<uint64_t[]> message_buffer(const MessageInfo& info) {
  const size_t words = (info.struct_size + 7) / 8;
  std::unique_ptr<uint64_t[]> buf(new uint64_t[words]);
  std::memset(buf.get(), 0, words * 8);
  return buf;
}

bool decode(const MessageInfo& info, const uint8_t* data, size_t n, void* msg, std::string* error) {
  std::memset(msg, 0, info.struct_size);
  pb_istream_t in = pb_istream_from_buffer(data, n);
  if (pb_decode(&in, info.desc, msg)) return true;
  if (error != nullptr) *error = PB_GET_ERROR(&in);
  return false;
}

bool encode(const MessageInfo& info, const void* msg, std::vector<uint8_t>* out) {
  size_t size = 0;
  if (!pb_get_encoded_size(&size, info.desc, msg)) return false;
  out->assign(size, 0);
  pb_ostream_t os = pb_ostream_from_buffer(out->data(), out->size());
  if (!pb_encode(&os, info.desc, msg)) return false;
  out->resize(os.bytes_written);
  return true;
}

}  // namespace milabot_test
