// Endpoint calibration: the EEPROM record (magic, version, CRC, limits), store and reuse across a
// reboot, torn and failed writes, and a full calibration of a module whose potentiometer is
// mounted off nominal.
#include <gtest/gtest.h>

#include "gripper_rig.h"
#include "milabot/bus/crc16.h"

namespace milabot {
namespace gripper_test {
namespace {

using gripper::Calibration;
using gripper::Kind;
using gripper::Result;
using gripper::State;

Calibration sample_calibration() {
  Calibration cal;
  cal.open_us = 2100;
  cal.closed_us = 1010;
  cal.pot_open = 3000;
  cal.pot_closed = 900;
  cal.tolerance = 33;
  cal.slew_us_per_s = 1234;
  cal.jam_timeout_ms = 777;
  return cal;
}

TEST(GripperRecord, LayoutIsLittleEndianWithTrailingCrc) {
  uint8_t record[gripper::kRecordSize];
  gripper::encode_record(sample_calibration(), record);
  const uint8_t expected_head[] = {'M', 'G', 1,  0x34, 0x08, 0xF2, 0x03, 0xB8, 0x0B,
                                   0x84, 0x03, 33, 0,    0xD2, 0x04, 0x09, 0x03};
  ASSERT_EQ(sizeof expected_head, gripper::kRecordSize - 2);
  EXPECT_EQ(memcmp(record, expected_head, sizeof expected_head), 0);
  const uint16_t crc = bus::crc16_ccitt(record, gripper::kRecordSize - 2);
  EXPECT_EQ(record[17], crc & 0xFF);
  EXPECT_EQ(record[18], crc >> 8);
}

TEST(GripperRecord, RoundTripsEveryField) {
  uint8_t record[gripper::kRecordSize];
  gripper::encode_record(sample_calibration(), record);
  Calibration back{};
  ASSERT_TRUE(gripper::decode_record(record, &back));
  EXPECT_EQ(back.open_us, 2100);
  EXPECT_EQ(back.closed_us, 1010);
  EXPECT_EQ(back.pot_open, 3000);
  EXPECT_EQ(back.pot_closed, 900);
  EXPECT_EQ(back.tolerance, 33);
  EXPECT_EQ(back.slew_us_per_s, 1234);
  EXPECT_EQ(back.jam_timeout_ms, 777);
}

TEST(GripperRecord, AnySingleBitFlipIsRejected) {
  uint8_t record[gripper::kRecordSize];
  gripper::encode_record(gripper::default_calibration(Kind::kFoot), record);
  for (size_t byte = 0; byte < gripper::kRecordSize; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      uint8_t bad[gripper::kRecordSize];
      memcpy(bad, record, sizeof bad);
      bad[byte] = static_cast<uint8_t>(bad[byte] ^ (1u << bit));
      Calibration out = sample_calibration();
      EXPECT_FALSE(gripper::decode_record(bad, &out)) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(out.open_us, 2100);  // untouched on failure
    }
  }
}

TEST(GripperRecord, BlankAndOutOfLimitRecordsAreRejected) {
  uint8_t blank[gripper::kRecordSize];
  memset(blank, 0xFF, sizeof blank);
  Calibration out{};
  EXPECT_FALSE(gripper::decode_record(blank, &out));
  memset(blank, 0x00, sizeof blank);
  EXPECT_FALSE(gripper::decode_record(blank, &out));

  // A correct CRC over values outside the limits is still refused.
  struct Case {
    const char* what;
    void (*spoil)(Calibration*);
  };
  const Case cases[] = {
      {"open_us low", [](Calibration* c) { c->open_us = 499; }},
      {"closed_us high", [](Calibration* c) { c->closed_us = 2501; }},
      {"endpoints too close", [](Calibration* c) { c->open_us = 1109; c->closed_us = 1010; }},
      {"pot beyond 12 bits", [](Calibration* c) { c->pot_open = 4096; }},
      {"pot span too small", [](Calibration* c) { c->pot_open = 939; c->tolerance = 5; }},
      {"bands overlap", [](Calibration* c) { c->pot_open = 1200; c->tolerance = 150; }},
      {"tolerance zero", [](Calibration* c) { c->tolerance = 0; }},
      {"tolerance wide", [](Calibration* c) { c->tolerance = 1001; }},
      {"slew huge", [](Calibration* c) { c->slew_us_per_s = 60001; }},
      {"jam timeout short", [](Calibration* c) { c->jam_timeout_ms = 49; }},
      {"jam timeout long", [](Calibration* c) { c->jam_timeout_ms = 10001; }},
  };
  for (const Case& c : cases) {
    Calibration bad = sample_calibration();
    c.spoil(&bad);
    EXPECT_FALSE(gripper::calibration_valid(bad)) << c.what;
    uint8_t record[gripper::kRecordSize];
    gripper::encode_record(bad, record);
    EXPECT_FALSE(gripper::decode_record(record, &out)) << c.what;
  }
  EXPECT_TRUE(gripper::calibration_valid(sample_calibration()));
  EXPECT_TRUE(gripper::calibration_valid(gripper::default_calibration(Kind::kFoot)));
  EXPECT_TRUE(gripper::calibration_valid(gripper::default_calibration(Kind::kCarrier)));
}

TEST(GripperCalibration, StoredCalibrationIsReusedAfterReboot) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  Calibration cal = rig.core.calibration();
  cal.slew_us_per_s = 3000;
  cal.jam_timeout_ms = 250;
  ASSERT_EQ(rig.core.set_calibration(cal, false, false), Result::kOk);
  EXPECT_TRUE(rig.core.config_dirty());  // in use, not yet stored
  ASSERT_EQ(rig.core.save_calibration(), Result::kOk);
  EXPECT_FALSE(rig.core.config_dirty());

  // Power cycle: a new core on the same EEPROM.
  gripper::Gripper again(Kind::kCarrier, rig.clock, rig.servo, rig.pot, rig.storage);
  again.begin();
  EXPECT_TRUE(again.calibrated());
  EXPECT_EQ(again.calibration().slew_us_per_s, 3000);
  EXPECT_EQ(again.calibration().jam_timeout_ms, 250);
  EXPECT_EQ(again.state(), State::kClosed);
}

TEST(GripperCalibration, CorruptEepromIsNotTrusted) {
  Rig rig(Kind::kCarrier);
  rig.storage.corrupt(gripper::kRecordOffset + 9, 0x10);
  rig.boot_at_us(1800);
  EXPECT_FALSE(rig.core.calibrated());
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultCalibration);
  rig.run_ms(2000);
  EXPECT_EQ(rig.core.state(), State::kUnknown);  // not claimed open though it is
}

TEST(GripperCalibration, FailedOrTornSaveIsReportedAndLatched) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  rig.storage.fail_writes(true);
  EXPECT_EQ(rig.core.save_calibration(), Result::kStorageFailed);
  EXPECT_TRUE(rig.core.faults() & gripper::kFaultStorage);
  EXPECT_EQ(rig.core.open(false), Result::kOk);  // a failed save does not stop the gripper
  EXPECT_LT(rig.run_until(State::kOpen, 1000), 500u);
  rig.storage.fail_writes(false);

  // Power lost mid-write: the write "succeeds" but the read-back does not verify, and the record
  // (new head, old tail) fails its CRC at the next boot.
  Calibration cal = rig.core.calibration();
  cal.open_us = 1850;
  cal.jam_timeout_ms = 333;
  ASSERT_EQ(rig.core.set_calibration(cal, false, false), Result::kOk);
  rig.storage.tear_next_write(10);
  EXPECT_EQ(rig.core.save_calibration(), Result::kStorageFailed);
  EXPECT_TRUE(rig.core.config_dirty());
  gripper::Gripper again(Kind::kCarrier, rig.clock, rig.servo, rig.pot, rig.storage);
  again.begin();
  EXPECT_FALSE(again.calibrated());  // the torn record fails its CRC: not trusted

  EXPECT_EQ(rig.core.clear_faults(), Result::kOk);
  EXPECT_EQ(rig.core.faults(), 0);
  EXPECT_EQ(rig.core.save_calibration(), Result::kOk);
}

TEST(GripperCalibration, InconsistentCalibrationIsRefusedAndNothingChanges) {
  Rig rig(Kind::kCarrier);
  rig.boot_at_us(1200);
  Calibration cal = rig.core.calibration();
  cal.pot_open = cal.pot_closed;
  EXPECT_EQ(rig.core.set_calibration(cal, true, true), Result::kBadValue);
  EXPECT_EQ(rig.core.calibration().pot_open, 2458);
  EXPECT_FALSE(rig.core.config_dirty());
}

// A foot whose potentiometer sits 150 counts off nominal and turns the other way, with a blank
// EEPROM: measure the readings at the endpoints with raw holds, write them, save, reboot.
TEST(GripperCalibration, CalibratingAnOffNominalFoot) {
  Rig rig(Kind::kFoot, /*calibrated=*/false);
  hil::ServoParams params = hil::feetech_foot_params();
  params.pot_zero_counts = 2200.0;
  params.pot_counts_per_deg = -params.pot_counts_per_deg;
  rig.model = hil::ServoModel(params);
  rig.boot_at_us(1500);
  EXPECT_EQ(rig.model.pulse_us(), 1900);  // blank EEPROM: nominal closed

  ASSERT_EQ(rig.core.hold_us(1100, true), Result::kOk);
  rig.run_ms(1500);
  const uint16_t pot_open = rig.core.pot_filtered();
  ASSERT_EQ(rig.core.hold_us(1900, true), Result::kOk);
  rig.run_ms(1500);
  const uint16_t pot_closed = rig.core.pot_filtered();
  EXPECT_NEAR(pot_open, 2200 + 36 * 4095.0 / 270.0, 12);
  EXPECT_NEAR(pot_closed, 2200 - 36 * 4095.0 / 270.0, 12);

  Calibration cal = rig.core.calibration();
  cal.pot_open = pot_open;
  cal.pot_closed = pot_closed;
  EXPECT_EQ(rig.core.set_calibration(cal, false, true), Result::kLocked);  // a foot
  ASSERT_EQ(rig.core.set_calibration(cal, true, true), Result::kOk);
  EXPECT_TRUE(rig.core.calibrated());
  EXPECT_EQ(rig.core.state(), State::kClosed);  // the hold at 1900 is now measured as closed
  ASSERT_EQ(rig.core.save_calibration(), Result::kOk);

  gripper::Gripper again(Kind::kFoot, rig.clock, rig.servo, rig.pot, rig.storage);
  again.begin();
  EXPECT_TRUE(again.calibrated());
  EXPECT_EQ(again.faults(), 0);
  EXPECT_EQ(again.state(), State::kClosed);
  ASSERT_EQ(again.open(true), Result::kOk);
  uint32_t t = 0;
  for (; t < 2000 && again.state() != State::kOpen; ++t) {
    rig.clock.advance_us(1000);
    rig.model.advance(0.001);
    again.update();
  }
  EXPECT_LT(t, 1150u);
}

}  // namespace
}  // namespace gripper_test
}  // namespace milabot
