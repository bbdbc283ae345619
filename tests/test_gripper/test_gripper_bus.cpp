// The gripper as a bus slave: real frames (CRC, seq) through the shared engine into the core. The
// unlock rule, faults and clearing them, bad frames, the watchdog, calibration over the bus.
#include <gtest/gtest.h>

#include <initializer_list>

#include "gripper_rig.h"
#include "gripper_slave.h"
#include "milabot/bus/bytes.h"
#include "milabot/bus/frame.h"
#include "milabot/bus/registers.h"

namespace milabot {
namespace gripper_test {
namespace {

using bus::Status;
using gripper::Kind;
using gripper::State;
namespace reg = bus::reg;
namespace flag = bus::status_flag;

const uint8_t kFootA = 0x20;
const uint8_t kCarrier0 = 0x28;

struct BusRig : Rig {
  explicit BusRig(Kind kind, bool calibrated = true)
      : Rig(kind, calibrated),
        address(kind == Kind::kFoot ? kFootA : kCarrier0),
        slave(address, core) {}
  uint32_t now_ms() const { return clock.micros() / 1000u; }
  void boot(double pulse_us) {
    boot_at_us(pulse_us);
    slave.begin(0xC0FFEEu, 0x0100, now_ms());
  }
  void run(uint32_t ms) {
    for (uint32_t i = 0; i < ms; ++i) {
      step_ms();
      slave.poll(now_ms());
    }
  }
  // Sends raw bytes as one I2C write, lets the loop run, reads the response.
  bus::Response send_raw(const uint8_t* frame, size_t n) {
    slave.receive(frame, n);
    slave.poll(now_ms());
    uint8_t out[bus::kMaxFrame];
    const size_t got = slave.respond(out, sizeof out);
    bus::Response resp{};
    EXPECT_EQ(bus::decode_response(address, out, got, &resp), Status::kOk);
    return resp;
  }
  bus::Response send(const bus::Request& request) {
    uint8_t frame[bus::kMaxFrame];
    const size_t n = bus::encode_request(address, request, frame, sizeof frame);
    EXPECT_GT(n, 0u);
    return send_raw(frame, n);
  }
  bus::Response write(uint8_t first, std::initializer_list<uint8_t> bytes) {
    bus::Request req{};
    seq = bus::next_seq(seq);
    req.seq = seq;
    req.op = bus::Op::kWrite;
    req.reg = first;
    req.len = static_cast<uint8_t>(bytes.size());
    uint8_t i = 0;
    for (uint8_t b : bytes) req.payload[i++] = b;
    return send(req);
  }
  bus::Response read(uint8_t first, uint8_t len) {
    bus::Request req{};
    seq = bus::next_seq(seq);
    req.seq = seq;
    req.op = bus::Op::kRead;
    req.reg = first;
    req.len = len;
    return send(req);
  }
  uint16_t read_u16(uint8_t r) {
    const bus::Response resp = read(r, 2);
    EXPECT_EQ(resp.status, Status::kOk);
    return bus::load_u16(resp.payload);
  }
  uint8_t read_u8(uint8_t r) {
    const bus::Response resp = read(r, 1);
    EXPECT_EQ(resp.status, Status::kOk);
    return resp.payload[0];
  }

  uint8_t address;
  gripper::GripperSlave slave;
  uint8_t seq = 0;
};

const uint8_t kOpen = static_cast<uint8_t>(bus::GripperCommand::kOpen);
const uint8_t kClose = static_cast<uint8_t>(bus::GripperCommand::kClose);
const uint8_t kHold = static_cast<uint8_t>(bus::GripperCommand::kHoldAngle);
const uint8_t kUnlockLo = bus::kUnlockMagic & 0xFF;
const uint8_t kUnlockHi = bus::kUnlockMagic >> 8;

uint8_t lo(uint16_t v) { return static_cast<uint8_t>(v & 0xFF); }
uint8_t hi(uint16_t v) { return static_cast<uint8_t>(v >> 8); }

TEST(GripperBus, StateBlockReportsTheMeasurement) {
  BusRig rig(Kind::kFoot);
  rig.boot(1900);
  rig.run(50);
  EXPECT_EQ(rig.read_u8(reg::kModuleKind), static_cast<uint8_t>(bus::ModuleKind::kFoot));
  const bus::Response resp = rig.read(reg::kStatus, bus::kGripperStateBlockLen);
  ASSERT_EQ(resp.status, Status::kOk);
  ASSERT_EQ(resp.len, bus::kGripperStateBlockLen);
  const uint8_t* p = resp.payload;
  EXPECT_TRUE(p[0] & flag::kReset);
  EXPECT_TRUE(p[0] & flag::kCalibrated);
  EXPECT_TRUE(p[0] & flag::kSettled);
  EXPECT_FALSE(p[0] & (flag::kMoving | flag::kFault | flag::kConfigDirty));
  EXPECT_EQ(p[1], 0);                                   // FAULT_CODE
  EXPECT_EQ(bus::load_u16(p + 2), 0);                   // FAULT_BITS
  EXPECT_EQ(p[4], static_cast<uint8_t>(State::kClosed));  // STATE
  EXPECT_NEAR(bus::load_u16(p + 5), 2594, 15);          // POSITION, counts
  EXPECT_NEAR(static_cast<int16_t>(bus::load_u16(p + 7)), 0, 15);  // per mille
  EXPECT_EQ(bus::load_u16(p + 9), 1900);                // SERVO_US
  EXPECT_EQ(rig.read_u16(reg::kGripperEndpointClosedUs), 1900);
  EXPECT_EQ(rig.read_u16(reg::kGripperSlewUsPerS), 800);
}

TEST(GripperBus, FootOpensOnlyWithTheUnlockInTheSameFrame) {
  BusRig rig(Kind::kFoot);
  rig.boot(1900);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kRejected);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kOpen, 0x5A, 0xA4}).status, Status::kRejected);
  // The unlock in an earlier frame does not count.
  EXPECT_EQ(rig.write(reg::kGripperUnlock, {kUnlockLo, kUnlockHi}).status, Status::kOk);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kRejected);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kHold, 0, 0, lo(1500), hi(1500)}).status,
            Status::kRejected);
  rig.run(2000);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kClosed));
  EXPECT_EQ(rig.model.pulse_us(), 1900);
  EXPECT_EQ(rig.read_u16(reg::kGripperUnlock), 0);  // W register reads 0

  ASSERT_EQ(rig.write(reg::kGripperCommand, {kOpen, kUnlockLo, kUnlockHi}).status, Status::kOk);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kOpening));
  EXPECT_TRUE(rig.read_u8(reg::kStatus) & flag::kMoving);
  rig.run(1200);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kOpen));
  // Closing never needs the unlock.
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kClose}).status, Status::kOk);
  rig.run(1200);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kClosed));
}

TEST(GripperBus, CarrierOpensAndHoldsWithoutUnlock) {
  BusRig rig(Kind::kCarrier);
  rig.boot(1200);
  EXPECT_EQ(rig.read_u8(reg::kModuleKind), static_cast<uint8_t>(bus::ModuleKind::kCarrier));
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kOk);
  rig.run(500);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kOpen));
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kHold, 0, 0, lo(1500), hi(1500)}).status,
            Status::kOk);
  rig.run(500);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kHeld));
  EXPECT_NEAR(static_cast<int16_t>(rig.read_u16(reg::kGripperPositionPermille)), 500, 25);
  EXPECT_EQ(rig.read_u8(reg::kGripperCommand), kHold);
}

TEST(GripperBus, JamLatchesUntilClearFaults) {
  BusRig rig(Kind::kCarrier);
  rig.boot(1200);
  rig.model.set_jammed(true);
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kOk);
  rig.run(1000);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kJammed));
  EXPECT_EQ(rig.read_u16(reg::kFaultBits), 1u << 0);
  EXPECT_EQ(rig.read_u8(reg::kFaultCode), 1);
  EXPECT_TRUE(rig.read_u8(reg::kStatus) & flag::kFault);
  rig.model.set_jammed(false);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kClose}).status, Status::kRejected);
  EXPECT_EQ(rig.write(reg::kClearFaults, {0x00, 0x00}).status, Status::kOutOfRange);
  rig.run(1000);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kJammed));
  ASSERT_EQ(rig.write(reg::kClearFaults, {0xEA, 0xC1}).status, Status::kOk);
  EXPECT_EQ(rig.read_u16(reg::kFaultBits), 0);
  EXPECT_EQ(rig.read_u8(reg::kFaultCode), 0);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kClosed));
  EXPECT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kOk);
}

TEST(GripperBus, BadFramesAreAnsweredAndChangeNothing) {
  BusRig rig(Kind::kFoot);
  rig.boot(1900);
  // A valid unlocked open, spoilt in transit: bad CRC, wrong module, truncated.
  bus::Request req{};
  req.seq = 1;
  req.op = bus::Op::kWrite;
  req.reg = reg::kGripperCommand;
  req.len = 3;
  req.payload[0] = kOpen;
  req.payload[1] = kUnlockLo;
  req.payload[2] = kUnlockHi;
  uint8_t frame[bus::kMaxFrame];
  const size_t n = bus::encode_request(rig.address, req, frame, sizeof frame);
  uint8_t bad[bus::kMaxFrame];
  memcpy(bad, frame, n);
  bad[4] ^= 0x01;
  EXPECT_EQ(rig.send_raw(bad, n).status, Status::kBadCrc);
  uint8_t other[bus::kMaxFrame];
  const size_t m = bus::encode_request(0x21, req, other, sizeof other);  // foot B's frame
  EXPECT_EQ(rig.send_raw(other, m).status, Status::kBadCrc);
  EXPECT_EQ(rig.send_raw(frame, 4).status, Status::kShortFrame);
  rig.run(1500);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  EXPECT_EQ(rig.model.pulse_us(), 1900);
  rig.seq = 0;
  EXPECT_EQ(rig.read_u16(reg::kBusErrors), 3);
  EXPECT_EQ(rig.read_u8(reg::kLastError), static_cast<uint8_t>(Status::kShortFrame));

  // Register-level errors.
  EXPECT_EQ(rig.write(reg::kGripperState, {2}).status, Status::kReadOnly);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {0}).status, Status::kOutOfRange);
  EXPECT_EQ(rig.write(reg::kGripperCommand, {4}).status, Status::kOutOfRange);
  EXPECT_EQ(rig.write(reg::kGripperCommand,
                      {kHold, kUnlockLo, kUnlockHi, lo(3000), hi(3000)}).status,
            Status::kOutOfRange);
  EXPECT_EQ(rig.write(reg::kGripperUnlock + 1, {0}).status, Status::kBadLength);
  EXPECT_EQ(rig.read(0x30, 1).status, Status::kUnknownRegister);
  rig.run(1500);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  EXPECT_EQ(rig.model.pulse_us(), 1900);
}

TEST(GripperBus, RetryReplaysWithoutExecutingTwice) {
  BusRig rig(Kind::kCarrier);
  rig.boot(1200);
  bus::Request req{};
  req.seq = 1;
  req.op = bus::Op::kWrite;
  req.reg = reg::kGripperCommand;
  req.len = 1;
  req.payload[0] = kOpen;
  ASSERT_EQ(rig.send(req).status, Status::kOk);
  rig.run(600);
  ASSERT_EQ(rig.core.state(), State::kOpen);
  ASSERT_EQ(rig.core.close(), gripper::Result::kOk);  // something else closed it meanwhile
  rig.run(600);
  ASSERT_EQ(rig.core.state(), State::kClosed);
  // The master did not see the first response and sends the same frame again: replayed only.
  const bus::Response again = rig.send(req);
  EXPECT_EQ(again.status, Status::kOk);
  EXPECT_EQ(again.seq, 1);
  rig.run(600);
  EXPECT_EQ(rig.core.state(), State::kClosed);
  req.seq = 5;  // neither last nor last + 1
  EXPECT_EQ(rig.send(req).status, Status::kBadSequence);
  rig.run(600);
  EXPECT_EQ(rig.core.state(), State::kClosed);
}

TEST(GripperBus, SilenceSetsTheWatchdogFlagAndNothingElse) {
  BusRig foot(Kind::kFoot);
  foot.boot(1900);
  ASSERT_EQ(foot.write(reg::kStatus, {flag::kReset}).status, Status::kOk);
  foot.run(10000);  // 10 s without a frame; WATCHDOG_TIMEOUT_MS is 200
  EXPECT_TRUE(foot.slave.registers().status_flags() & flag::kWatchdogExpired);
  EXPECT_EQ(foot.core.state(), State::kClosed);
  EXPECT_EQ(foot.core.goal(), gripper::Goal::kClose);
  EXPECT_EQ(foot.model.pulse_us(), 1900);
  EXPECT_EQ(foot.core.faults(), 0);

  BusRig carrier(Kind::kCarrier);
  carrier.boot(1200);
  ASSERT_EQ(carrier.write(reg::kGripperCommand, {kOpen}).status, Status::kOk);
  carrier.run(10000);
  EXPECT_EQ(carrier.core.state(), State::kOpen);  // a loaded carrier never drops on silence
  EXPECT_TRUE(carrier.read_u8(reg::kStatus) & flag::kWatchdogExpired);
}

TEST(GripperBus, CalibrationWritesFollowTheUnlockRuleAndPersist) {
  BusRig rig(Kind::kFoot);
  rig.boot(1900);
  // Endpoints of a foot: unlock needed, in the same frame (UNLOCK .. JAM_TIMEOUT_MS).
  EXPECT_EQ(rig.write(reg::kGripperEndpointOpenUs, {lo(1150), hi(1150)}).status,
            Status::kRejected);
  // Tuning needs no unlock, and is checked as a whole.
  EXPECT_EQ(rig.write(reg::kGripperSlewUsPerS, {lo(600), hi(600)}).status, Status::kOk);
  EXPECT_TRUE(rig.read_u8(reg::kStatus) & flag::kConfigDirty);
  EXPECT_EQ(rig.write(reg::kGripperPotTolerance, {lo(600), hi(600)}).status,
            Status::kOutOfRange);  // the open and closed bands would overlap
  const bus::Response unlocked = rig.write(
      reg::kGripperUnlock,
      {kUnlockLo, kUnlockHi, lo(1500), hi(1500), lo(1150), hi(1150), lo(1900), hi(1900),
       lo(1502 + 38), hi(1502 + 38), lo(2594), hi(2594), lo(40), hi(40), lo(600), hi(600),
       lo(700), hi(700)});
  ASSERT_EQ(unlocked.status, Status::kOk);
  EXPECT_EQ(rig.core.calibration().open_us, 1150);
  EXPECT_EQ(rig.core.calibration().jam_timeout_ms, 700);
  ASSERT_EQ(rig.write(reg::kGripperCalibrationSave, {0xFE, 0x5A}).status, Status::kOk);
  EXPECT_FALSE(rig.read_u8(reg::kStatus) & flag::kConfigDirty);

  // Reboot on the same EEPROM: the registers come back from the record.
  gripper::Gripper core2(Kind::kFoot, rig.clock, rig.servo, rig.pot, rig.storage);
  gripper::GripperSlave slave2(kFootA, core2);
  core2.begin();
  slave2.begin(1, 1, rig.now_ms());
  EXPECT_EQ(slave2.registers().get_u16(reg::kGripperEndpointOpenUs), 1150);
  EXPECT_EQ(slave2.registers().get_u16(reg::kGripperSlewUsPerS), 600);
  EXPECT_EQ(slave2.registers().get_u16(reg::kGripperJamTimeoutMs), 700);
  EXPECT_TRUE(slave2.registers().status_flags() & flag::kCalibrated);
}

TEST(GripperBus, UncalibratedCarrierIsCalibratedOverTheBus) {
  BusRig rig(Kind::kCarrier, /*calibrated=*/false);
  rig.boot(1200);
  rig.run(500);
  EXPECT_EQ(rig.read_u16(reg::kFaultBits), 1u << 3);  // CALIBRATION_INVALID
  EXPECT_FALSE(rig.read_u8(reg::kStatus) & flag::kCalibrated);
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kHold, 0, 0, lo(1800), hi(1800)}).status,
            Status::kOk);
  rig.run(800);
  ASSERT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kUnknown));
  const uint16_t pot_open = rig.read_u16(reg::kGripperPosition);
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kHold, 0, 0, lo(1200), hi(1200)}).status,
            Status::kOk);
  rig.run(800);
  const uint16_t pot_closed = rig.read_u16(reg::kGripperPosition);
  ASSERT_EQ(rig.write(reg::kGripperPotOpen, {lo(pot_open), hi(pot_open), lo(pot_closed),
                                             hi(pot_closed)}).status,
            Status::kOk);
  EXPECT_TRUE(rig.read_u8(reg::kStatus) & flag::kCalibrated);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kClosed));
  ASSERT_EQ(rig.write(reg::kGripperCalibrationSave, {0xFE, 0x5A}).status, Status::kOk);
  ASSERT_EQ(rig.write(reg::kClearFaults, {0xEA, 0xC1}).status, Status::kOk);
  EXPECT_EQ(rig.read_u16(reg::kFaultBits), 0);
  ASSERT_EQ(rig.write(reg::kGripperCommand, {kOpen}).status, Status::kOk);
  rig.run(600);
  EXPECT_EQ(rig.read_u8(reg::kGripperState), static_cast<uint8_t>(State::kOpen));
}

}  // namespace
}  // namespace gripper_test
}  // namespace milabot
