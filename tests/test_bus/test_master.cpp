// BusMaster over a fake I2C port wired to real slave engines, with injected faults: NACKs,
// damaged requests and responses, lost requests, slow modules (BUSY), module reboots.
#include <gtest/gtest.h>

#include <map>
#include <memory>

#include "bus_test_util.h"
#include "milabot/bus/bus_master.h"
#include "milabot/bus/bytes.h"

using namespace bus_test;

namespace {

class FakeBus : public I2cPort {
 public:
  Module& add(uint8_t address) {
    modules_[address] = std::make_unique<Module>(address);
    return *modules_[address];
  }
  Module& module(uint8_t address) { return *modules_.at(address); }

  bool write(uint8_t address, const uint8_t* data, size_t n) override {
    ++writes;
    auto it = modules_.find(address);
    if (it == modules_.end()) return false;
    if (nack_writes > 0) {
      --nack_writes;
      return false;
    }
    std::vector<uint8_t> frame(data, data + n);
    if (corrupt_requests > 0) {
      --corrupt_requests;
      frame[frame.size() / 2] ^= 0x5A;
    }
    if (lose_requests > 0) {  // acked, but the module never saw it (e.g. its ISR was late)
      --lose_requests;
      return true;
    }
    it->second->file.receive(frame.data(), frame.size());
    if (service_delay_reads == 0) it->second->file.service(now_ms);
    return true;
  }

  size_t read(uint8_t address, uint8_t* data, size_t n) override {
    ++reads;
    auto it = modules_.find(address);
    if (it == modules_.end()) return 0;
    if (service_delay_reads > 0) {
      --service_delay_reads;
    } else {
      it->second->file.service(now_ms);
    }
    uint8_t frame[kMaxFrame];
    const size_t got = it->second->file.respond(frame, sizeof(frame));
    // The slave sends its frame; bytes the master clocks beyond it read as 0xFF (bus idle).
    for (size_t i = 0; i < n; ++i) data[i] = i < got ? frame[i] : 0xFF;
    if (corrupt_responses > 0) {
      --corrupt_responses;
      data[n > 4 ? 4 : 0] ^= 0x01;
    }
    return n;
  }

  void pause_us(uint32_t us) override { paused_us += us; }

  int nack_writes = 0, corrupt_requests = 0, lose_requests = 0, corrupt_responses = 0;
  int service_delay_reads = 0;
  int writes = 0, reads = 0;
  uint32_t paused_us = 0;
  uint32_t now_ms = 0;

 private:
  std::map<uint8_t, std::unique_ptr<Module>> modules_;
};

constexpr uint8_t kJ0 = 0x10;

}  // namespace

TEST(BusMaster, FirstContactResyncsThenCounts) {
  FakeBus bus;
  bus.add(kJ0);
  BusMaster master(bus);
  EXPECT_EQ(master.next_seq_for(kJ0), 0);
  uint8_t kind = 0;
  ASSERT_EQ(master.read_u8(kJ0, reg::kModuleKind, &kind), Status::kOk);
  EXPECT_EQ(kind, static_cast<uint8_t>(ModuleKind::kJoint));
  EXPECT_EQ(master.next_seq_for(kJ0), 1);
  uint32_t uid = 0;
  ASSERT_EQ(master.read_u32(kJ0, reg::kUid, &uid), Status::kOk);
  EXPECT_EQ(uid, 0x12345678u);
  EXPECT_EQ(bus.writes, 2);
  EXPECT_EQ(bus.reads, 2);
}

TEST(BusMaster, TypedWritesReachTheModule) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  EXPECT_EQ(master.write_i32(kJ0, reg::kJointTargetPosition, -15000), Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), -15000);
  EXPECT_EQ(master.write_u16(kJ0, reg::kJointMoveDurationMs, 1200), Status::kOk);
  EXPECT_EQ(master.write_u8(kJ0, reg::kJointMode, 1), Status::kOk);
  EXPECT_EQ(master.write_i16(kJ0, reg::kJointKp, 5), Status::kOk);
  EXPECT_EQ(master.write_u32(kJ0, reg::kUid, 5), Status::kReadOnly);
  int16_t kp = 0;
  EXPECT_EQ(master.read_i16(kJ0, reg::kJointKp, &kp), Status::kOk);
  EXPECT_EQ(kp, 5);
  uint16_t d = 0;
  EXPECT_EQ(master.read_u16(kJ0, reg::kJointMoveDurationMs, &d), Status::kOk);
  EXPECT_EQ(d, 1200);
  int32_t t = 0;
  EXPECT_EQ(master.read_i32(kJ0, reg::kJointTargetPosition, &t), Status::kOk);
  EXPECT_EQ(t, -15000);
  EXPECT_EQ(master.write_u16(kJ0, reg::kJointMoveDurationMs, 60001), Status::kOutOfRange);
  EXPECT_EQ(master.stats().failures, 0u) << "module verdicts are not master failures";
}

TEST(BusMaster, WriteReadTargetsInStateOut) {
  FakeBus bus;
  Module& m = bus.add(0x13);
  m.file.set_i32(reg::kJointPresentPosition, 1234);
  BusMaster master(bus);
  std::vector<uint8_t> targets = le32(5000);
  const auto dur = le16(800);
  targets.insert(targets.end(), dur.begin(), dur.end());
  uint8_t state[kJointStateBlockLen];
  ASSERT_EQ(master.write_read(0x13, reg::kJointTargetPosition, targets.data(),
                              kJointTargetBlockLen, reg::kStatus, kJointStateBlockLen, state),
            Status::kOk);
  EXPECT_EQ(static_cast<int32_t>(load_u32(state + (reg::kJointPresentPosition - reg::kStatus))),
            1234);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 5000);
  EXPECT_EQ(m.file.get_u16(reg::kJointMoveDurationMs), 800);
}

TEST(BusMaster, NackRetriedThenGivesUp) {
  FakeBus bus;
  bus.add(kJ0);
  BusMaster master(bus);
  bus.nack_writes = 2;
  uint8_t v = 0;
  EXPECT_EQ(master.read_u8(kJ0, reg::kProtocolVersion, &v), Status::kOk);
  EXPECT_EQ(v, 1);
  EXPECT_EQ(master.stats().nacks, 2u);
  EXPECT_EQ(master.stats().rewrites, 2u);
  bus.nack_writes = 100;
  EXPECT_EQ(master.read_u8(kJ0, reg::kProtocolVersion, &v), Status::kNack);
  EXPECT_EQ(master.stats().failures, 1u);
  EXPECT_EQ(master.read_u8(0x55, reg::kProtocolVersion, &v), Status::kNack) << "absent module";
}

TEST(BusMaster, DamagedRequestIsSentAgainAndExecutedOnce) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  bus.corrupt_requests = 1;
  EXPECT_EQ(master.write_i32(kJ0, reg::kJointTargetPosition, 77), Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 77);
  EXPECT_EQ(m.file.bus_errors(), 1);  // the BAD_CRC the module answered
}

TEST(BusMaster, DamagedResponseIsReReadNotReExecuted) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  uint8_t v = 0;
  ASSERT_EQ(master.read_u8(kJ0, 0, &v), Status::kOk);  // resync first
  bus.corrupt_responses = 1;
  int16_t before = 0;
  EXPECT_EQ(master.read_i16(kJ0, reg::kBusErrors, &before), Status::kOk);
  EXPECT_EQ(master.stats().bad_responses, 1u);
  EXPECT_EQ(master.stats().rereads, 1u);
  EXPECT_EQ(m.file.bus_errors(), 0);
  // All reads of a write damaged: the request is written again and the module replays it.
  bus.corrupt_responses = 4;
  EXPECT_EQ(master.write_i32(kJ0, reg::kJointTargetPosition, 9), Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 9);
  EXPECT_GE(master.stats().rewrites, 1u);
}

TEST(BusMaster, LostRequestDetectedBySeqMismatch) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  uint8_t v = 0;
  ASSERT_EQ(master.read_u8(kJ0, 0, &v), Status::kOk);
  bus.lose_requests = 1;  // the module still holds the previous answer (seq 0)
  EXPECT_EQ(master.write_i32(kJ0, reg::kJointTargetPosition, -3), Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), -3);
  EXPECT_EQ(master.stats().bad_responses, 1u);
}

TEST(BusMaster, BusyModuleIsPolled) {
  FakeBus bus;
  bus.add(kJ0);
  BusMaster master(bus);
  bus.service_delay_reads = 2;  // two reads see BUSY, the third finds the answer
  uint8_t v = 0;
  EXPECT_EQ(master.read_u8(kJ0, reg::kProtocolVersion, &v), Status::kOk);
  EXPECT_EQ(master.stats().busy, 2u);
  EXPECT_EQ(bus.paused_us, 2u * kDefaultMasterConfig.busy_pause_us);
  EXPECT_EQ(bus.writes, 1);
}

TEST(BusMaster, StuckBusyTimesOut) {
  FakeBus bus;
  bus.add(kJ0);
  BusMaster master(bus, MasterConfig{2, 3, 10});
  bus.service_delay_reads = 1000;
  uint8_t v = 0;
  EXPECT_EQ(master.read_u8(kJ0, reg::kProtocolVersion, &v), Status::kTimeout);
  EXPECT_EQ(bus.writes, 2);
  EXPECT_EQ(bus.reads, 6);
}

TEST(BusMaster, RebootedModuleIsResynced) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  uint8_t v = 0;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(master.read_u8(kJ0, 0, &v), Status::kOk);
  m.file.begin(0x12345678u, 0x0100, 0);  // the module reboots: expects 0 or 1
  EXPECT_EQ(master.write_i32(kJ0, reg::kJointTargetPosition, 11), Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 11);
  EXPECT_EQ(master.stats().resyncs, 1u);
  EXPECT_EQ(master.next_seq_for(kJ0), 1);
  uint8_t status = 0;
  ASSERT_EQ(master.read_u8(kJ0, reg::kStatus, &status), Status::kOk);
  EXPECT_TRUE(status & status_flag::kReset) << "the master sees the reboot";
}

TEST(BusMaster, ScatterGatherFullRobotRefresh) {
  FakeBus bus;
  Transfer t[kModuleCount] = {};
  size_t n = 0;
  for (uint8_t i = 0; i < kJointCount; ++i) {
    const uint8_t a = static_cast<uint8_t>(kJointAddressBase + i);
    bus.add(a).file.set_i32(reg::kJointPresentPosition, 100 * i);
    Transfer& x = t[n++];
    x.address = a;
    x.request.op = Op::kWriteRead;
    x.request.reg = reg::kJointTargetPosition;
    x.request.len = kJointTargetBlockLen;
    store_u32(x.request.payload, static_cast<uint32_t>(1000 * i));
    store_u16(x.request.payload + 4, 500);
    x.request.read_reg = reg::kStatus;
    x.request.read_len = kJointStateBlockLen;
  }
  for (uint8_t a : {uint8_t{0x20}, uint8_t{0x21}, uint8_t{0x28}, uint8_t{0x29}, uint8_t{0x2A}}) {
    bus.add(a);
    Transfer& x = t[n++];
    x.address = a;
    x.request.op = Op::kRead;
    x.request.reg = reg::kStatus;
    x.request.len = kGripperStateBlockLen;
  }
  BusMaster master(bus);
  bus.service_delay_reads = 0;
  ASSERT_EQ(master.run(t, n), Status::kOk);
  EXPECT_EQ(bus.writes, 10);
  EXPECT_EQ(bus.reads, 10);
  for (uint8_t i = 0; i < kJointCount; ++i) {
    EXPECT_EQ(t[i].response.len, kJointStateBlockLen);
    EXPECT_EQ(static_cast<int32_t>(load_u32(t[i].response.payload + 6)), 100 * i);
    EXPECT_EQ(bus.module(static_cast<uint8_t>(0x10 + i)).file.get_i32(reg::kJointTargetPosition),
              1000 * i);
  }
  // Second cycle with faults on some modules: still completes.
  bus.nack_writes = 1;
  bus.corrupt_responses = 2;
  EXPECT_EQ(master.run(t, n), Status::kOk);
}

TEST(BusMaster, SameAddressTwiceRunsInOrder) {
  FakeBus bus;
  Module& m = bus.add(kJ0);
  BusMaster master(bus);
  Transfer t[2] = {};
  t[0].address = kJ0;
  t[0].request.op = Op::kWrite;
  t[0].request.reg = reg::kJointTargetPosition;
  t[0].request.len = 4;
  store_u32(t[0].request.payload, 321);
  t[1].address = kJ0;
  t[1].request.op = Op::kRead;
  t[1].request.reg = reg::kJointTargetPosition;
  t[1].request.len = 4;
  ASSERT_EQ(master.run(t, 2), Status::kOk);
  EXPECT_EQ(load_u32(t[1].response.payload), 321u);
  EXPECT_EQ(m.file.bus_errors(), 0);
}

TEST(BusMaster, BadArgumentsNeverReachTheBus) {
  FakeBus bus;
  bus.add(kJ0);
  BusMaster master(bus);
  uint8_t buf[32] = {};
  EXPECT_EQ(master.read(kJ0, 0, 27, buf), Status::kBadArgument);
  EXPECT_EQ(master.read(kJ0, 0, 0, buf), Status::kBadArgument);
  EXPECT_EQ(master.write(kJ0, 0x22, buf, 27), Status::kBadArgument);
  EXPECT_EQ(master.write_read(kJ0, 0x22, buf, 25, 0x10, 2, buf), Status::kBadArgument);
  EXPECT_EQ(master.write_read(kJ0, 0x22, buf, 4, 0x10, 27, buf), Status::kBadArgument);
  EXPECT_EQ(bus.writes, 0);
}
