// The non-volatile configuration record and USB-serial provisioning.
#include <gtest/gtest.h>
#include <string.h>

#include "config_store.h"
#include "ram_storage.h"

namespace milabot {
namespace master {
namespace {

milabot_v1_Provision request() {
  milabot_v1_Provision p = milabot_v1_Provision_init_zero;
  strcpy(p.robot_id, "bot-3");
  strcpy(p.wifi_ssid, "lab-net");
  strcpy(p.wifi_password, "pa55word");
  p.key.size = 24;
  for (int i = 0; i < 24; ++i) p.key.bytes[i] = static_cast<uint8_t>(i * 7 + 1);
  p.joint_offsets_rad_count = 5;
  for (int j = 0; j < 5; ++j) p.joint_offsets_rad[j] = 0.01f * static_cast<float>(j + 1);
  return p;
}

TEST(Config, BlankStorageIsNeverTrusted) {
  hil::RamStorage storage(512);
  RobotConfig c;
  EXPECT_FALSE(load_config(storage, &c));
}

TEST(Config, ProvisionStoresAndReloads) {
  hil::RamStorage storage(512);
  RobotConfig live;
  StorageProvisioner prov(storage, live);
  const char* detail = "";
  ASSERT_TRUE(prov.provision(request(), &detail)) << detail;
  RobotConfig back;
  ASSERT_TRUE(load_config(storage, &back));
  EXPECT_STREQ(back.robot_id, "bot-3");
  EXPECT_STREQ(back.wifi_ssid, "lab-net");
  EXPECT_STREQ(back.wifi_password, "pa55word");
  EXPECT_EQ(back.key_len, 24);
  EXPECT_EQ(back.key[23], 23 * 7 + 1);
  EXPECT_FLOAT_EQ(back.calibration.offset_rad[4], 0.05f);
  EXPECT_EQ(live.key_len, 24);
}

TEST(Config, CorruptionAndBadRequestsAreRefused) {
  hil::RamStorage storage(512);
  RobotConfig live;
  StorageProvisioner prov(storage, live);
  const char* detail = "";
  ASSERT_TRUE(prov.provision(request(), &detail));
  storage.corrupt(40);
  RobotConfig back;
  EXPECT_FALSE(load_config(storage, &back));
  milabot_v1_Provision short_key = request();
  short_key.key.size = 8;
  EXPECT_FALSE(prov.provision(short_key, &detail));
  EXPECT_STREQ(detail, "key must be 16..32 bytes");
  milabot_v1_Provision no_ssid = request();
  no_ssid.wifi_ssid[0] = '\0';
  EXPECT_FALSE(prov.provision(no_ssid, &detail));
  milabot_v1_Provision three = request();
  three.joint_offsets_rad_count = 3;
  EXPECT_FALSE(prov.provision(three, &detail));
  storage.fail_writes(true);
  EXPECT_FALSE(prov.provision(request(), &detail));
  EXPECT_STREQ(detail, "storage write failed");
}

}  // namespace
}  // namespace master
}  // namespace milabot
