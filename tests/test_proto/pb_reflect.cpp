#include "pb_reflect.h"

#include <pb_common.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "milabot.pb.h"

namespace milabot_test {
namespace {

std::string short_name(const char* token) {
  // Oneof members appear as "(oneof,member,oneof.member)" in the FIELDLIST.
  std::string t(token);
  if (!t.empty() && t[0] == '(') {
    const size_t a = t.find(',');
    const size_t b = t.find(',', a + 1);
    return t.substr(a + 1, b - a - 1);
  }
  return t;
}

#define MILABOT_FIELD_INFO(a, atype, htype, ltype, name, tag) {tag, short_name(#name), #ltype, #name[0] == '('},
#define MILABOT_MESSAGE(M)                                                        \
  MessageInfo{&milabot_v1_##M##_msg, "milabot.v1." #M, sizeof(milabot_v1_##M), \
              milabot_v1_##M##_size, {milabot_v1_##M##_FIELDLIST(MILABOT_FIELD_INFO, 0)}}

const std::vector<MessageInfo>& messages() {
  static const std::vector<MessageInfo> all = {
      MILABOT_MESSAGE(Vec3i),      MILABOT_MESSAGE(Pose),       MILABOT_MESSAGE(Move),
      MILABOT_MESSAGE(Grip),       MILABOT_MESSAGE(Release),    MILABOT_MESSAGE(Pick),
      MILABOT_MESSAGE(Place),      MILABOT_MESSAGE(Stomp),      MILABOT_MESSAGE(WaitSync),
      MILABOT_MESSAGE(Home),       MILABOT_MESSAGE(Step),       MILABOT_MESSAGE(StepProgram),
      MILABOT_MESSAGE(ModuleInfo), MILABOT_MESSAGE(Hello),      MILABOT_MESSAGE(AuthResponse),
      MILABOT_MESSAGE(AuthResult), MILABOT_MESSAGE(Job),        MILABOT_MESSAGE(StepEvent),
      MILABOT_MESSAGE(JointState), MILABOT_MESSAGE(Telemetry),  MILABOT_MESSAGE(Command),
      MILABOT_MESSAGE(Status),     MILABOT_MESSAGE(Error),      MILABOT_MESSAGE(Provision),
      MILABOT_MESSAGE(ProvisionResult), MILABOT_MESSAGE(Envelope),
  };
  return all;
}

#define MILABOT_ENUM(E)                                                                   \
  for (int v = static_cast<int>(_milabot_v1_##E##_MIN); v <= static_cast<int>(_milabot_v1_##E##_MAX); ++v) { \
    const char* n = milabot_v1_##E##_name(static_cast<milabot_v1_##E>(v));               \
    if (std::strcmp(n, "unknown") != 0) names[n] = v;                                     \
  }

const std::map<std::string, int32_t>& enum_names() {
  static const std::map<std::string, int32_t> all = [] {
    std::map<std::string, int32_t> names;
    MILABOT_ENUM(ProtocolVersion)
    MILABOT_ENUM(Heading)
    MILABOT_ENUM(Foot)
    MILABOT_ENUM(MoveKind)
    MILABOT_ENUM(ModuleKind)
    MILABOT_ENUM(StepEventKind)
    MILABOT_ENUM(FailReason)
    MILABOT_ENUM(GripperState)
    MILABOT_ENUM(RobotMode)
    MILABOT_ENUM(CommandKind)
    MILABOT_ENUM(ErrorCode)
    return names;
  }();
  return all;
}

const FieldInfo* field_info(const MessageInfo& m, uint32_t tag) {
  for (const auto& f : m.fields)
    if (f.tag == tag) return &f;
  return nullptr;
}

bool is_default(const pb_field_iter_t& it) {
  const auto* p = static_cast<const uint8_t*>(it.pData);
  if (PB_LTYPE(it.type) == PB_LTYPE_BYTES) return static_cast<const pb_bytes_array_t*>(it.pData)->size == 0;
  if (PB_LTYPE(it.type) == PB_LTYPE_STRING) return p[0] == 0;
  for (size_t i = 0; i < it.data_size; ++i)
    if (p[i] != 0) return false;
  return true;  // zero numbers, false, zero-filled fixed-length bytes
}

int64_t read_signed(const void* p, size_t size) {
  if (size == 8) { int64_t v; std::memcpy(&v, p, 8); return v; }
  if (size == 4) { int32_t v; std::memcpy(&v, p, 4); return v; }
  if (size == 2) { int16_t v; std::memcpy(&v, p, 2); return v; }
  int8_t v; std::memcpy(&v, p, 1); return v;
}

uint64_t read_unsigned(const void* p, size_t size) {
  if (size == 8) { uint64_t v; std::memcpy(&v, p, 8); return v; }
  if (size == 4) { uint32_t v; std::memcpy(&v, p, 4); return v; }
  if (size == 2) { uint16_t v; std::memcpy(&v, p, 2); return v; }
  uint8_t v; std::memcpy(&v, p, 1); return v;
}

void compare_value(const Json& j, const pb_field_iter_t& it, const FieldInfo& info, const void* data,
                   const std::string& path, std::vector<std::string>* diffs) {
  auto diff = [&](const std::string& what) { diffs->push_back(path + ": " + what); };
  const pb_type_t lt = PB_LTYPE(it.type);
  if (PB_LTYPE_IS_SUBMSG(lt)) {
    if (!j.is(Json::Type::kObject)) return diff("expected an object");
    return compare(j, it.submsg_desc, data, path, diffs);
  }
  if (lt == PB_LTYPE_BOOL) {
    if (!j.is(Json::Type::kBool)) return diff("expected true/false");
    if (*static_cast<const bool*>(data) != j.boolean) diff("bool differs");
    return;
  }
  if (lt == PB_LTYPE_STRING) {
    if (!j.is(Json::Type::kString)) return diff("expected a string");
    const std::string got(static_cast<const char*>(data));
    if (got != j.text) diff("string '" + got + "' != '" + j.text + "'");
    return;
  }
  if (lt == PB_LTYPE_BYTES || lt == PB_LTYPE_FIXED_LENGTH_BYTES) {
    if (!j.is(Json::Type::kString)) return diff("expected base64 bytes");
    const std::vector<uint8_t> want = base64_decode(j.text);
    const uint8_t* got;
    size_t n;
    if (lt == PB_LTYPE_BYTES) {
      const auto* arr = static_cast<const pb_bytes_array_t*>(data);
      got = arr->bytes;
      n = arr->size;
    } else {
      got = static_cast<const uint8_t*>(data);
      n = it.data_size;
    }
    if (n != want.size() || std::memcmp(got, want.data(), n) != 0) diff("bytes differ");
    return;
  }
  if (info.ltype == "FLOAT" || info.ltype == "DOUBLE") {
    if (!j.is(Json::Type::kNumber)) return diff("expected a number");
    if (info.ltype == "FLOAT") {
      float got;
      std::memcpy(&got, data, sizeof(got));
      const float want = std::strtof(j.text.c_str(), nullptr);
      if (std::memcmp(&got, &want, sizeof(got)) != 0) diff("float " + std::to_string(got) + " != " + j.text);
    } else {
      double got;
      std::memcpy(&got, data, sizeof(got));
      if (got != std::strtod(j.text.c_str(), nullptr)) diff("double differs from " + j.text);
    }
    return;
  }
  // Integers and enums. Enums are names in JSON; 64-bit integers are strings.
  if (info.ltype == "ENUM" || info.ltype == "UENUM") {
    int32_t want;
    if (j.is(Json::Type::kString)) {
      if (!enum_value(j.text, &want)) return diff("unknown enum name " + j.text);
    } else if (j.is(Json::Type::kNumber)) {
      want = static_cast<int32_t>(std::strtol(j.text.c_str(), nullptr, 10));
    } else {
      return diff("expected an enum name");
    }
    if (read_signed(data, it.data_size) != want) diff("enum differs from " + j.text);
    return;
  }
  if (!j.is(Json::Type::kNumber) && !j.is(Json::Type::kString)) return diff("expected an integer");
  const bool is_signed = info.ltype == "INT32" || info.ltype == "SINT32" || info.ltype == "SFIXED32" ||
                         info.ltype == "INT64" || info.ltype == "SINT64" || info.ltype == "SFIXED64";
  if (is_signed) {
    if (read_signed(data, it.data_size) != std::strtoll(j.text.c_str(), nullptr, 10))
      diff("integer " + std::to_string(read_signed(data, it.data_size)) + " != " + j.text);
  } else {
    if (read_unsigned(data, it.data_size) != std::strtoull(j.text.c_str(), nullptr, 10))
      diff("integer " + std::to_string(read_unsigned(data, it.data_size)) + " != " + j.text);
  }
}

}  // namespace

const MessageInfo* find_message(const std::string& full_name) {
  for (const auto& m : messages())
    if (m.full_name == full_name) return &m;
  return nullptr;
}

const MessageInfo* find_message(const pb_msgdesc_t* desc) {
  for (const auto& m : messages())
    if (m.desc == desc) return &m;
  return nullptr;
}

bool enum_value(const std::string& name, int32_t* value) {
  const auto& names = enum_names();
  const auto found = names.find(name);
  if (found == names.end()) return false;
  *value = found->second;
  return true;
}

std::string json_name(const std::string& field_name) {
  std::string out;
  bool upper = false;
  for (char c : field_name) {
    if (c == '_') { upper = true; continue; }
    out += upper ? static_cast<char>(c - 'a' + 'A') : c;
    upper = false;
  }
  return out;
}

void compare(const Json& json, const pb_msgdesc_t* desc, const void* msg, const std::string& path,
             std::vector<std::string>* diffs) {
  const MessageInfo* info = find_message(desc);
  if (info == nullptr) {
    diffs->push_back(path + ": message type missing from the test's table (tests/test_proto/pb_reflect.cpp)");
    return;
  }
  std::vector<std::string> seen;
  pb_field_iter_t it;
  if (pb_field_iter_begin_const(&it, desc, msg)) {
    do {
      const FieldInfo* f = field_info(*info, it.tag);
      if (f == nullptr) {
        diffs->push_back(path + ": field " + std::to_string(it.tag) + " has no name");
        continue;
      }
      const std::string key = json_name(f->name);
      const std::string here = path + "." + key;
      const Json* j = json.find(key);
      if (j != nullptr) seen.push_back(key);
      const pb_type_t ht = PB_HTYPE(it.type);
      if (ht == PB_HTYPE_REPEATED) {
        const pb_size_t count = *static_cast<const pb_size_t*>(it.pSize);
        if (j == nullptr) {
          if (count != 0) diffs->push_back(here + ": " + std::to_string(count) + " items, none in JSON");
          continue;
        }
        if (!j->is(Json::Type::kArray) || j->items.size() != count) {
          diffs->push_back(here + ": " + std::to_string(count) + " items, JSON has " +
                           std::to_string(j->items.size()));
          continue;
        }
        for (size_t i = 0; i < count; ++i) {
          const void* item = static_cast<const uint8_t*>(it.pData) + i * it.data_size;
          compare_value(j->items[i], it, *f, item, here + "[" + std::to_string(i) + "]", diffs);
        }
      } else if (ht == PB_HTYPE_ONEOF) {
        const bool active = *static_cast<const pb_size_t*>(it.pSize) == it.tag;
        if (j == nullptr) {
          if (active) diffs->push_back(here + ": oneof member set, absent from JSON");
        } else if (!active) {
          diffs->push_back(here + ": in JSON, but the oneof holds another member");
        } else {
          compare_value(*j, it, *f, it.pData, here, diffs);
        }
      } else if (ht == PB_HTYPE_OPTIONAL && it.pSize != nullptr && it.pSize != it.pData) {
        const bool has = *static_cast<const bool*>(it.pSize);
        if (has != (j != nullptr)) {
          diffs->push_back(here + (has ? ": present, absent from JSON" : ": absent, present in JSON"));
        } else if (has) {
          compare_value(*j, it, *f, it.pData, here, diffs);
        }
      } else if (j == nullptr) {
        if (!is_default(it)) diffs->push_back(here + ": not the default, absent from JSON");
      } else {
        compare_value(*j, it, *f, it.pData, here, diffs);
      }
    } while (pb_field_iter_next(&it));
  }
  for (const auto& m : json.members) {
    bool known = false;
    for (const auto& s : seen) known = known || s == m.first;
    if (!known) diffs->push_back(path + "." + m.first + ": in JSON, not a field of " + info->full_name);
  }
}

}  // namespace milabot_test
