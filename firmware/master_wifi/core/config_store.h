// The robot's non-volatile configuration (docs/master.md, "Configuration record"): Wi-Fi
// credentials, the pre-shared key, the robot id and the per-robot joint calibration, written by
// USB-serial provisioning and read at boot. One fixed-size record at offset 0 of hal::Storage
// (NVS blob on the ESP32-C3, RAM in tests), validated by magic, version, lengths and CRC-16 so a
// blank or corrupted storage is never trusted (the robot then refuses every authentication).
#ifndef MILABOT_MASTER_CONFIG_STORE_H
#define MILABOT_MASTER_CONFIG_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "kinematics.h"
#include "milabot.pb.h"
#include "milabot/hal/storage.h"
#include "session.h"

namespace milabot {
namespace master {

constexpr uint32_t kConfigMagic = 0x3142'4C4Du;  // "MLB1" little-endian
constexpr uint8_t kConfigVersion = 1;
constexpr size_t kMinKeySize = 16;
constexpr size_t kMaxKeySize = 32;
// magic 4, version 1, key_len 1, robot_id 33, ssid 34, password 65, key 32, offsets 20, crc 2.
constexpr size_t kConfigRecordSize = 4 + 1 + 1 + 33 + 34 + 65 + 32 + 20 + 2;

struct RobotConfig {
  char robot_id[33] = {};
  char wifi_ssid[34] = {};
  char wifi_password[65] = {};
  uint8_t key[kMaxKeySize] = {};
  uint8_t key_len = 0;
  Calibration calibration;
};

// False when the storage is blank, corrupted, of another version or unreadable.
bool load_config(hal::Storage& storage, RobotConfig* out);
bool save_config(hal::Storage& storage, const RobotConfig& config);
// Checks a Provision request and turns it into a record; false with a reason.
bool config_from_provision(const milabot_v1_Provision& request, RobotConfig* out,
                           const char** detail);

// The USB serial session's ProvisionSink: validates, stores, reads back, then updates `live`.
class StorageProvisioner final : public ProvisionSink {
 public:
  StorageProvisioner(hal::Storage& storage, RobotConfig& live) : storage_(storage), live_(live) {}
  bool provision(const milabot_v1_Provision& request, const char** detail) override;
  uint32_t provisions() const { return provisions_; }

 private:
  hal::Storage& storage_;
  RobotConfig& live_;
  uint32_t provisions_ = 0;
};

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_CONFIG_STORE_H
