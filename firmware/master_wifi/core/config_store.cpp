#include "config_store.h"

#include <string.h>

#include "milabot/bus/bytes.h"
#include "milabot/bus/crc16.h"

namespace milabot {
namespace master {

namespace {

void put(uint8_t*& p, const void* src, size_t n) {
  memcpy(p, src, n);
  p += n;
}
void get(const uint8_t*& p, void* dst, size_t n) {
  memcpy(dst, p, n);
  p += n;
}
bool terminated(const char* s, size_t cap) { return memchr(s, '\0', cap) != nullptr; }

}  // namespace

bool save_config(hal::Storage& storage, const RobotConfig& c) {
  uint8_t rec[kConfigRecordSize];
  uint8_t* p = rec;
  uint8_t magic[4];
  bus::store_u32(magic, kConfigMagic);
  put(p, magic, 4);
  *p++ = kConfigVersion;
  *p++ = c.key_len;
  put(p, c.robot_id, sizeof(c.robot_id));
  put(p, c.wifi_ssid, sizeof(c.wifi_ssid));
  put(p, c.wifi_password, sizeof(c.wifi_password));
  put(p, c.key, sizeof(c.key));
  for (int j = 0; j < kJointCount; ++j) {
    uint32_t bits;
    memcpy(&bits, &c.calibration.offset_rad[j], 4);
    uint8_t b[4];
    bus::store_u32(b, bits);
    put(p, b, 4);
  }
  const uint16_t crc = bus::crc16_ccitt(rec, static_cast<size_t>(p - rec));
  bus::store_u16(p, crc);
  if (storage.size() < kConfigRecordSize) return false;
  if (!storage.write(0, rec, sizeof(rec))) return false;
  RobotConfig check;
  return load_config(storage, &check) && memcmp(check.key, c.key, sizeof(c.key)) == 0;
}

bool load_config(hal::Storage& storage, RobotConfig* out) {
  uint8_t rec[kConfigRecordSize];
  if (storage.size() < kConfigRecordSize || !storage.read(0, rec, sizeof(rec))) return false;
  if (bus::load_u32(rec) != kConfigMagic || rec[4] != kConfigVersion) return false;
  const uint16_t crc = bus::crc16_ccitt(rec, kConfigRecordSize - 2);
  if (bus::load_u16(&rec[kConfigRecordSize - 2]) != crc) return false;
  RobotConfig c;
  const uint8_t* p = rec + 5;
  c.key_len = *p++;
  get(p, c.robot_id, sizeof(c.robot_id));
  get(p, c.wifi_ssid, sizeof(c.wifi_ssid));
  get(p, c.wifi_password, sizeof(c.wifi_password));
  get(p, c.key, sizeof(c.key));
  for (int j = 0; j < kJointCount; ++j) {
    const uint32_t bits = bus::load_u32(p);
    p += 4;
    memcpy(&c.calibration.offset_rad[j], &bits, 4);
  }
  if (c.key_len < kMinKeySize || c.key_len > kMaxKeySize || !terminated(c.robot_id, 33) ||
      !terminated(c.wifi_ssid, 34) || !terminated(c.wifi_password, 65)) {
    return false;
  }
  *out = c;
  return true;
}

bool config_from_provision(const milabot_v1_Provision& r, RobotConfig* out, const char** detail) {
  if (r.key.size < kMinKeySize || r.key.size > kMaxKeySize) {
    *detail = "key must be 16..32 bytes";
    return false;
  }
  if (r.robot_id[0] == '\0') {
    *detail = "robot_id is empty";
    return false;
  }
  if (r.wifi_ssid[0] == '\0') {
    *detail = "wifi_ssid is empty";
    return false;
  }
  if (r.joint_offsets_rad_count != 0 && r.joint_offsets_rad_count != kJointCount) {
    *detail = "joint_offsets_rad needs 0 or 5 values";
    return false;
  }
  for (pb_size_t j = 0; j < r.joint_offsets_rad_count; ++j) {
    const float v = r.joint_offsets_rad[j];
    if (!(v > -kPi && v < kPi)) {
      *detail = "joint offset outside (-pi, pi)";
      return false;
    }
  }
  RobotConfig c;
  strncpy(c.robot_id, r.robot_id, sizeof(c.robot_id) - 1);
  strncpy(c.wifi_ssid, r.wifi_ssid, sizeof(c.wifi_ssid) - 1);
  strncpy(c.wifi_password, r.wifi_password, sizeof(c.wifi_password) - 1);
  memcpy(c.key, r.key.bytes, r.key.size);
  c.key_len = static_cast<uint8_t>(r.key.size);
  for (pb_size_t j = 0; j < r.joint_offsets_rad_count; ++j) {
    c.calibration.offset_rad[j] = r.joint_offsets_rad[j];
  }
  *out = c;
  return true;
}

bool StorageProvisioner::provision(const milabot_v1_Provision& request, const char** detail) {
  RobotConfig c;
  if (!config_from_provision(request, &c, detail)) return false;
  if (!save_config(storage_, c)) {
    *detail = "storage write failed";
    return false;
  }
  live_ = c;
  ++provisions_;
  return true;
}

}  // namespace master
}  // namespace milabot
