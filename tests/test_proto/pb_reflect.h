// Reflection over nanopb-generated messages for the tests: field names (from the generated
// FIELDLIST macros), enum names (from the enum_to_string option), and a two-way comparison of a
// decoded nanopb struct against the protobuf JSON mapping of the same message.
#ifndef MILABOT_TESTS_PB_REFLECT_H
#define MILABOT_TESTS_PB_REFLECT_H

#include <pb.h>

#include <cstdint>
#include <string>
#include <vector>

#include "json_reader.h"

namespace milabot_test {

struct FieldInfo {
  uint32_t tag;
  std::string name;   // proto field name (snake_case)
  std::string ltype;  // nanopb's type token: UINT32, SINT32, FLOAT, UENUM, STRING, MESSAGE...
  bool oneof;         // a member of a oneof
};

struct MessageInfo {
  const pb_msgdesc_t* desc;
  std::string full_name;  // e.g. "milabot.v1.Envelope"
  size_t struct_size;
  size_t max_encoded_size;
  std::vector<FieldInfo> fields;
};

// Every message of milabot.proto; nullptr when unknown.
const MessageInfo* find_message(const std::string& full_name);
const MessageInfo* find_message(const pb_msgdesc_t* desc);

// Enum value of a JSON enum name (names are unique across milabot.proto's enums); false if none.
bool enum_value(const std::string& name, int32_t* value);

// lowerCamelCase JSON name of a proto field name, as protobuf's JSON mapping spells it.
std::string json_name(const std::string& field_name);

// Appends one line per difference between `json` and the nanopb struct `msg` of type `desc`:
// every JSON key must be a field with an equal value, and every field absent from the JSON must
// hold its default (proto3 JSON leaves defaults out).
void compare(const Json& json, const pb_msgdesc_t* desc, const void* msg, const std::string& path,
             std::vector<std::string>* diffs);

}  // namespace milabot_test

#endif  // MILABOT_TESTS_PB_REFLECT_H
