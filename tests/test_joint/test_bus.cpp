// The joint's bus slave on the shared register engine: register access, bad frames, the bus
// watchdog, faults and calibration over the bus, and the ISR handoff.
#include <gtest/gtest.h>
#include <string.h>

#include "joint_rig.h"
#include "joint_slave.h"
#include "milabot/bus/bytes.h"
#include "milabot/bus/crc16.h"
#include "milabot/bus/frame.h"

using namespace milabot;
using bus::Op;
using bus::Status;
namespace reg = bus::reg;
using test::JointRig;

namespace {

const uint8_t kAddress = bus::kJointAddressBase + 2;

struct BusRig {
  explicit BusRig(hil::RamStorage& flash) : rig(flash), slave(kAddress, rig.core) {}

  void boot(bool calibrate = true) {
    rig.core.boot();
    if (calibrate) {
      ASSERT_EQ(rig.core.command(joint::Command::kCalibrate), joint::Result::kOk);
    }
    slave.begin(0xC0FFEEu, 0x0100, rig.clock.millis());
  }
  // One control period with the loop order of the board: tick, then the slave's poll.
  void step() {
    rig.step();
    slave.poll(rig.clock.millis());
  }
  void run(double s) {
    for (int i = 0; i < static_cast<int>(s * 1000); ++i) step();
  }
  uint8_t next() { seq = bus::next_seq(seq); return seq; }

  bus::Response send_raw(const uint8_t* frame, size_t n) {
    uint8_t out[bus::kMaxFrame];
    const size_t got = slave.registers().transact(frame, n, out, sizeof(out), rig.clock.millis());
    bus::Response r{};
    EXPECT_EQ(bus::decode_response(kAddress, out, got, &r), Status::kOk);
    slave.publish();
    return r;
  }
  bus::Response send(const bus::Request& req) {
    uint8_t frame[bus::kMaxFrame];
    const size_t n = bus::encode_request(kAddress, req, frame, sizeof(frame));
    EXPECT_GT(n, 0u);
    return send_raw(frame, n);
  }
  bus::Response read(uint8_t r, uint8_t len) {
    bus::Request q{};
    q.seq = next();
    q.op = Op::kRead;
    q.reg = r;
    q.len = len;
    return send(q);
  }
  bus::Response write(uint8_t r, const uint8_t* data, uint8_t len) {
    bus::Request q{};
    q.seq = next();
    q.op = Op::kWrite;
    q.reg = r;
    q.len = len;
    memcpy(q.payload, data, len);
    return send(q);
  }
  Status write_u8(uint8_t r, uint8_t v) { return write(r, &v, 1).status; }
  Status write_u16(uint8_t r, uint16_t v) {
    uint8_t b[2];
    bus::store_u16(b, v);
    return write(r, b, 2).status;
  }
  Status write_target(float rad, uint16_t ms) {
    uint8_t b[6];
    bus::store_u32(b, static_cast<uint32_t>(static_cast<int32_t>(rad * 1e4f)));
    bus::store_u16(b + 4, ms);
    return write(reg::kJointTargetPosition, b, 6).status;
  }

  JointRig rig;
  joint::JointSlave slave;
  uint8_t seq = 0;
};

int32_t i32_at(const bus::Response& r, uint8_t offset) {
  return static_cast<int32_t>(bus::load_u32(r.payload + offset));
}

}  // namespace

TEST(Bus, StateBlockReadsThePresentState) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  const bus::Response r = b.read(reg::kStatus, bus::kJointStateBlockLen);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_EQ(r.len, bus::kJointStateBlockLen);
  EXPECT_TRUE(r.payload[0] & bus::status_flag::kReset);
  EXPECT_TRUE(r.payload[0] & bus::status_flag::kCalibrated);
  EXPECT_EQ(r.payload[reg::kJointMode - reg::kStatus], static_cast<uint8_t>(bus::JointMode::kIdle));
  const int32_t pos = i32_at(r, reg::kJointPresentPosition - reg::kStatus);
  EXPECT_NEAR(pos * 1e-4, b.rig.core.position(), 1e-4);
  EXPECT_EQ(b.slave.registers().get_u8(reg::kModuleKind), static_cast<uint8_t>(bus::ModuleKind::kJoint));
  // Parameters are the core's, not the table's reset values.
  EXPECT_EQ(b.slave.registers().get_u16(reg::kJointVelocityLimit), 600);
}

// The table's reset values document the defaults a user reads in docs/bus.md and the host's copy:
// for the parameter registers (limits, gains, bounds) they must be what a fresh module publishes.
TEST(Bus, ParameterResetValuesInTheTableAreTheCoreDefaults) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  const bus::RegisterFile& rf = b.slave.registers();
  int checked = 0;
  for (const bus::RegisterInfo& info : bus::kJointRegisters) {
    if (info.addr < reg::kJointVelocityLimit || info.addr > reg::kJointSlipBound) continue;
    int32_t published = 0;
    switch (info.type) {
      case bus::RegType::kU16: published = rf.get_u16(info.addr); break;
      case bus::RegType::kI32: published = rf.get_i32(info.addr); break;
      default: FAIL() << "unexpected type at 0x" << std::hex << int{info.addr};
    }
    EXPECT_EQ(published, info.reset) << "register 0x" << std::hex << int{info.addr};
    ++checked;
  }
  EXPECT_EQ(checked, 11);
}

TEST(Bus, ModeAndTargetMoveTheJoint) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  ASSERT_EQ(b.write_u8(reg::kJointMode, static_cast<uint8_t>(bus::JointMode::kClosedLoop)), Status::kOk);
  EXPECT_EQ(b.rig.core.state(), joint::State::kClosedLoop);
  ASSERT_EQ(b.write_target(0.5f, 2000), Status::kOk);
  EXPECT_TRUE(b.slave.registers().status_flags() & bus::status_flag::kMoving);
  for (int i = 0; i < 25; ++i) {
    b.run(0.1);
    b.read(reg::kStatus, 1);  // the master keeps polling: the watchdog stays fed
  }
  EXPECT_NEAR(b.rig.plant.output_angle(), 0.5, 0.005);
  const bus::Response r = b.read(reg::kStatus, bus::kJointStateBlockLen);
  EXPECT_TRUE(r.payload[0] & bus::status_flag::kSettled);
  EXPECT_NEAR(i32_at(r, reg::kJointPresentPosition - reg::kStatus) * 1e-4, 0.5, 0.005);
}

TEST(Bus, BadRequestsAreAnsweredWithErrorsAndCounted) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot(/*calibrate=*/false);
  // Uncalibrated: closed loop refused.
  EXPECT_EQ(b.write_u8(reg::kJointMode, 1), Status::kRejected);
  ASSERT_EQ(b.rig.core.command(joint::Command::kCalibrate), joint::Result::kOk);
  EXPECT_EQ(b.write_u8(reg::kJointMode, 5), Status::kOutOfRange);  // FAULT is read-only
  EXPECT_EQ(b.write_target(0.5f, 0), Status::kRejected);          // not in CLOSED_LOOP
  ASSERT_EQ(b.write_u8(reg::kJointMode, 1), Status::kOk);
  EXPECT_EQ(b.write_target(2.9f, 0), Status::kOutOfRange);    // beyond the soft limit
  EXPECT_EQ(b.write_target(2.0f, 500), Status::kRejected);    // too short for the limits
  EXPECT_EQ(b.write_u16(reg::kJointVelocityLimit, 0), Status::kOutOfRange);
  EXPECT_EQ(b.write_u16(reg::kJointTrackingErrorBound, 20000), Status::kOutOfRange);
  EXPECT_EQ(b.write_u16(reg::kJointPresentCurrent, 1), Status::kReadOnly);
  EXPECT_EQ(b.write_u16(reg::kJointCalOutputOffset, 10), Status::kRejected);  // not in IDLE
  const uint16_t errors_before = b.slave.registers().bus_errors();
  // Corrupted frame: CRC fails, nothing executes.
  bus::Request q{};
  q.seq = b.next();
  q.op = Op::kWrite;
  q.reg = reg::kJointMode;
  q.len = 1;
  q.payload[0] = 0;  // would switch the motor off
  uint8_t frame[bus::kMaxFrame];
  const size_t n = bus::encode_request(kAddress, q, frame, sizeof(frame));
  frame[4] ^= 0x02;
  EXPECT_EQ(b.send_raw(frame, n).status, Status::kBadCrc);
  EXPECT_EQ(b.rig.core.state(), joint::State::kClosedLoop);
  // Short frame.
  EXPECT_EQ(b.send_raw(frame, 3).status, Status::kShortFrame);
  // Frame for another joint (CRC covers the address).
  const size_t m = bus::encode_request(kAddress + 1, q, frame, sizeof(frame));
  EXPECT_EQ(b.send_raw(frame, m).status, Status::kBadCrc);
  EXPECT_EQ(b.rig.core.state(), joint::State::kClosedLoop);
  EXPECT_EQ(b.slave.registers().bus_errors(), errors_before + 3);
  EXPECT_EQ(b.slave.registers().get_u8(reg::kLastError), static_cast<uint8_t>(Status::kBadCrc));
  // The retry of a good write with the same seq is not executed twice.
  q.payload[0] = 2;  // HOLD
  const bus::Response first = b.send(q);
  EXPECT_EQ(first.status, Status::kOk);
  ASSERT_EQ(b.rig.core.command(joint::Command::kClosedLoop), joint::Result::kOk);
  EXPECT_EQ(b.send(q).status, Status::kOk);  // replayed
  EXPECT_EQ(b.rig.core.state(), joint::State::kClosedLoop);
}

TEST(Bus, SilenceHoldsTheJointAndIsReported) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  ASSERT_EQ(b.write_u8(reg::kJointMode, 1), Status::kOk);
  ASSERT_EQ(b.write_target(1.0f, 0), Status::kOk);
  b.run(0.8);  // no frames: the 200 ms watchdog expires mid-move
  EXPECT_EQ(b.rig.core.state(), joint::State::kHold);
  EXPECT_TRUE(b.rig.plant.enabled());
  const bus::Response r = b.read(reg::kStatus, bus::kJointStateBlockLen);
  EXPECT_TRUE(r.payload[0] & bus::status_flag::kWatchdogExpired);
  EXPECT_EQ(r.payload[reg::kJointMode - reg::kStatus], static_cast<uint8_t>(bus::JointMode::kHold));
  const double held = b.rig.plant.output_angle();
  EXPECT_LT(held, 0.6);
  for (int i = 0; i < 10; ++i) {
    b.run(0.1);
    b.read(reg::kStatus, 1);
  }
  EXPECT_NEAR(b.rig.plant.output_angle(), held, 0.003);
  EXPECT_EQ(b.write_u8(reg::kStatus, bus::status_flag::kWatchdogExpired), Status::kOk);
  EXPECT_FALSE(b.slave.registers().status_flags() & bus::status_flag::kWatchdogExpired);
  EXPECT_EQ(b.write_u8(reg::kJointMode, 1), Status::kOk);  // resume on purpose
}

TEST(Bus, FaultsArePublishedAndClearedWithTheMagic) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  ASSERT_EQ(b.write_u8(reg::kJointMode, 1), Status::kOk);
  b.rig.plant.slip_output(0.12);
  b.run(0.05);
  bus::Response r = b.read(reg::kStatus, 4);
  EXPECT_TRUE(r.payload[0] & bus::status_flag::kFault);
  EXPECT_EQ(r.payload[1], bus::fault_code(static_cast<uint8_t>(bus::JointFault::kSlip)));
  EXPECT_TRUE(bus::load_u16(r.payload + 2) & bus::fault_mask(static_cast<uint8_t>(bus::JointFault::kSlip)));
  EXPECT_EQ(b.slave.registers().get_u8(reg::kJointMode), static_cast<uint8_t>(bus::JointMode::kFault));
  EXPECT_EQ(b.write_u16(reg::kClearFaults, 0x1234), Status::kOutOfRange);
  EXPECT_EQ(b.write_u16(reg::kClearFaults, bus::kClearFaultsMagic), Status::kOk);
  b.run(0.01);
  r = b.read(reg::kStatus, 4);
  EXPECT_FALSE(r.payload[0] & bus::status_flag::kFault);
  EXPECT_EQ(r.payload[1], 0);
  EXPECT_EQ(b.rig.core.state(), joint::State::kHold);
}

TEST(Bus, LimitsGainsAndCalibrationOverTheBus) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  uint8_t lim[4];
  bus::store_u16(lim, 300);
  bus::store_u16(lim + 2, 1500);
  ASSERT_EQ(b.write(reg::kJointVelocityLimit, lim, 4).status, Status::kOk);
  EXPECT_FLOAT_EQ(b.rig.core.params().velocity_limit, 0.3f);
  EXPECT_FLOAT_EQ(b.rig.core.params().accel_limit, 1.5f);
  uint8_t soft[8];
  bus::store_u32(soft, static_cast<uint32_t>(-10000));
  bus::store_u32(soft + 4, static_cast<uint32_t>(-20000));  // min > max
  EXPECT_EQ(b.write(reg::kJointPositionMin, soft, 8).status, Status::kOutOfRange);
  EXPECT_FLOAT_EQ(b.rig.core.params().position_min, -2.8f) << "nothing applied";
  // Calibration: move the zero by hand, save, reset, reused.
  const uint16_t offset = b.slave.registers().get_u16(reg::kJointCalOutputOffset);
  ASSERT_EQ(b.write_u16(reg::kJointCalOutputOffset, static_cast<uint16_t>(offset + 100)), Status::kOk);
  EXPECT_TRUE(b.slave.registers().status_flags() & bus::status_flag::kConfigDirty);
  ASSERT_EQ(b.write_u16(reg::kJointCalibrationSave, bus::kCalibrationSaveMagic), Status::kOk);
  EXPECT_FALSE(b.slave.registers().status_flags() & bus::status_flag::kConfigDirty);
  BusRig again(flash);
  again.boot(/*calibrate=*/false);
  EXPECT_EQ(again.slave.registers().get_u16(reg::kJointCalOutputOffset), offset + 100);
  EXPECT_EQ(again.slave.registers().get_u8(reg::kJointCalValid), 1);
  EXPECT_EQ(again.rig.plant.align_calls(), 0u);
}

TEST(Bus, IsrHandoffAnswersBusyUntilTheLoopRan) {
  hil::RamStorage flash;
  BusRig b(flash);
  b.boot();
  bus::Request q{};
  q.seq = b.next();
  q.op = Op::kWrite;
  q.reg = reg::kJointMode;
  q.len = 1;
  q.payload[0] = 1;
  uint8_t frame[bus::kMaxFrame];
  const size_t n = bus::encode_request(kAddress, q, frame, sizeof(frame));
  b.slave.on_receive(frame, n);  // Wire.onReceive (ISR)
  uint8_t out[bus::kMaxFrame];
  size_t got = b.slave.on_request(out, sizeof(out));  // Wire.onRequest before the loop ran
  bus::Response r{};
  ASSERT_EQ(bus::decode_response(kAddress, out, got, &r), Status::kOk);
  EXPECT_EQ(r.status, Status::kBusy);
  EXPECT_EQ(b.rig.core.state(), joint::State::kIdle) << "the ISR must not touch the core";
  b.step();  // the loop services the mailbox
  got = b.slave.on_request(out, sizeof(out));
  ASSERT_EQ(bus::decode_response(kAddress, out, got, &r), Status::kOk);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(b.rig.core.state(), joint::State::kClosedLoop);
}
