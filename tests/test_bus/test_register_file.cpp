// Slave engine semantics: seq rules, retry replay, resync, atomic writes, hooks, error counting,
// the ISR mailbox, the watchdog and typed access.
#include <gtest/gtest.h>

#include "bus_test_util.h"
#include "milabot/bus/bytes.h"

using namespace bus_test;

namespace {

constexpr uint8_t kJ = 0x11;
constexpr uint8_t kFootA = 0x20;

class RecordingHooks : public RegisterHooks {
 public:
  Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) override {
    ++validations;
    last_reg = reg;
    last_len = len;
    if (reject_target_above != 0 && reg == reg::kJointTargetPosition &&
        static_cast<int32_t>(load_u32(data)) > reject_target_above) {
      return Status::kOutOfRange;
    }
    return answer;
  }
  void on_write(uint8_t reg, uint8_t len) override {
    ++writes;
    written_reg = reg;
    written_len = len;
    if (file != nullptr) seen_clear_faults = file->get_u16(reg::kClearFaults);
  }
  Status answer = Status::kOk;
  int32_t reject_target_above = 0;
  int validations = 0, writes = 0;
  uint8_t last_reg = 0, last_len = 0, written_reg = 0, written_len = 0;
  uint16_t seen_clear_faults = 0;
  RegisterFile* file = nullptr;
};

}  // namespace

TEST(RegisterFile, BeginSetsIdentityAndResetValues) {
  Module m(kJ);
  EXPECT_EQ(m.file.get_u8(reg::kModuleKind), static_cast<uint8_t>(ModuleKind::kJoint));
  EXPECT_EQ(m.file.get_u8(reg::kProtocolVersion), 1);
  EXPECT_EQ(m.file.get_u32(reg::kUid), 0x12345678u);
  EXPECT_EQ(m.file.get_u16(reg::kFwVersion), 0x0100);
  EXPECT_EQ(m.file.get_u8(reg::kBusAddress), kJ);
  EXPECT_EQ(m.file.status_flags(), status_flag::kReset);
  EXPECT_EQ(m.file.get_u8(reg::kJointMode), static_cast<uint8_t>(JointMode::kBoot));
  EXPECT_EQ(m.file.get_i32(reg::kJointPositionMin), -28000);
  EXPECT_EQ(m.file.get_u16(reg::kJointKp), 20000);
  EXPECT_EQ(m.file.get_u16(reg::kWatchdogTimeoutMs), 200);
}

TEST(RegisterFile, ReadReturnsRegisterBytes) {
  Module m(kJ);
  m.file.set_i32(reg::kJointPresentPosition, -31416);
  m.file.set_i16(reg::kJointPresentCurrent, -250);
  const Response r = m.send(read_frame(kJ, 1, reg::kStatus, kJointStateBlockLen));
  ASSERT_EQ(m.last_decode, Status::kOk);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_EQ(r.len, kJointStateBlockLen);
  EXPECT_EQ(r.reg, reg::kStatus);
  EXPECT_EQ(static_cast<int32_t>(load_u32(r.payload + (reg::kJointPresentPosition - reg::kStatus))),
            -31416);
  EXPECT_EQ(static_cast<int16_t>(load_u16(r.payload + (reg::kJointPresentCurrent - reg::kStatus))),
            -250);
}

TEST(RegisterFile, SequenceWrapsFrom255To1) {
  Module m(kJ);
  uint8_t seq = 0;
  for (int i = 0; i < 600; ++i) {
    const Response r = m.send(read_frame(kJ, seq, reg::kProtocolVersion, 1));
    ASSERT_EQ(r.status, Status::kOk) << "seq " << int(seq);
    ASSERT_EQ(r.seq, seq);
    seq = next_seq(seq);
    ASSERT_NE(seq, 0);
  }
  EXPECT_EQ(next_seq(255), 1);
  // After 255 comes 1, not 0 or 256: 0 would be a resync, which is also accepted.
  EXPECT_EQ(m.file.bus_errors(), 0);
}

TEST(RegisterFile, RetryReplaysAndWritesApplyOnce) {
  RecordingHooks hooks;
  Module m(kJ, &hooks);
  const auto w = write_frame(kJ, 1, reg::kJointTargetPosition, le32(4242));
  EXPECT_EQ(m.send(w).status, Status::kOk);
  EXPECT_EQ(hooks.writes, 1);
  m.file.set_i32(reg::kJointTargetPosition, 7);  // the module moved on (e.g. clamped)
  const Response again = m.send(w);
  EXPECT_EQ(again.status, Status::kOk);
  EXPECT_EQ(again.seq, 1);
  EXPECT_EQ(hooks.writes, 1) << "a retry must not execute again";
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 7);
  EXPECT_EQ(m.file.last_seq(), 1);
}

TEST(RegisterFile, ResyncAcceptedAnytimeAndBadSequenceNotExecuted) {
  RecordingHooks hooks;
  Module m(kJ, &hooks);
  EXPECT_EQ(m.send(read_frame(kJ, 1, 0, 1)).status, Status::kOk);
  EXPECT_EQ(m.send(write_frame(kJ, 9, reg::kJointTargetPosition, le32(1))).status,
            Status::kBadSequence);
  EXPECT_EQ(hooks.validations, 0);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 0);
  EXPECT_EQ(m.send(write_frame(kJ, 0, reg::kJointTargetPosition, le32(1))).status, Status::kOk);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 1);
  EXPECT_EQ(m.send(read_frame(kJ, 1, 0, 1)).status, Status::kOk);
  EXPECT_EQ(m.file.bus_errors(), 1);
  EXPECT_EQ(m.file.get_u8(reg::kLastError), static_cast<uint8_t>(Status::kBadSequence));
}

TEST(RegisterFile, ErrorResponsesAreNotReplayedAsTheLastExecuted) {
  Module m(kJ);
  EXPECT_EQ(m.send(read_frame(kJ, 1, reg::kBusErrors, 2)).status, Status::kOk);
  auto bad = read_frame(kJ, 2, reg::kBusErrors, 2);
  bad[2] ^= 0x10;
  EXPECT_EQ(m.send(bad).status, Status::kBadCrc);
  // seq 2 was not consumed by the damaged frame.
  const Response r = m.send(read_frame(kJ, 2, reg::kBusErrors, 2));
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(load_u16(r.payload), 1);
}

TEST(RegisterFile, AtomicWriteAppliesAllOrNothing) {
  Module m(kJ);
  std::vector<uint8_t> block = le32(1000);
  const auto bad_duration = le16(60001);
  block.insert(block.end(), bad_duration.begin(), bad_duration.end());
  EXPECT_EQ(m.send(write_frame(kJ, 1, reg::kJointTargetPosition, block)).status,
            Status::kOutOfRange);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 0);
  // A block mixing RW and R registers: READ_ONLY wins, nothing applied.
  std::vector<uint8_t> mixed = {0x01, 0x00};  // MODE = CLOSED_LOOP, TEMPERATURE_FLAGS
  EXPECT_EQ(m.send(write_frame(kJ, 2, reg::kJointMode, mixed)).status, Status::kReadOnly);
  EXPECT_EQ(m.file.get_u8(reg::kJointMode), static_cast<uint8_t>(JointMode::kBoot));
  // A whole limits block applies at once.
  std::vector<uint8_t> limits;
  for (uint16_t v : {uint16_t{900}, uint16_t{3000}}) {
    const auto b = le16(v);
    limits.insert(limits.end(), b.begin(), b.end());
  }
  EXPECT_EQ(m.send(write_frame(kJ, 3, reg::kJointVelocityLimit, limits)).status, Status::kOk);
  EXPECT_EQ(m.file.get_u16(reg::kJointVelocityLimit), 900);
  EXPECT_EQ(m.file.get_u16(reg::kJointAccelLimit), 3000);
}

TEST(RegisterFile, HookCanRejectBeforeAnythingApplies) {
  RecordingHooks hooks;
  hooks.reject_target_above = 20000;  // e.g. beyond POSITION_MAX
  Module m(kJ, &hooks);
  EXPECT_EQ(m.send(write_frame(kJ, 1, reg::kJointTargetPosition, le32(25000))).status,
            Status::kOutOfRange);
  EXPECT_EQ(m.file.get_i32(reg::kJointTargetPosition), 0);
  EXPECT_EQ(hooks.writes, 0);
  hooks.answer = Status::kRejected;
  EXPECT_EQ(m.send(write_frame(kJ, 2, reg::kJointMode, {1})).status, Status::kRejected);
  EXPECT_EQ(hooks.last_reg, reg::kJointMode);
  EXPECT_EQ(hooks.last_len, 1);
  hooks.answer = Status::kOk;
  EXPECT_EQ(m.send(write_frame(kJ, 3, reg::kJointMode, {1})).status, Status::kOk);
  EXPECT_EQ(hooks.writes, 1);
  EXPECT_EQ(hooks.written_reg, reg::kJointMode);
}

TEST(RegisterFile, HookBusyDoesNotConsumeTheSequence) {
  RecordingHooks hooks;
  hooks.answer = Status::kBusy;
  Module m(kJ, &hooks);
  const auto w = write_frame(kJ, 1, reg::kJointMode, {1});
  EXPECT_EQ(m.send(w).status, Status::kBusy);
  hooks.answer = Status::kOk;
  EXPECT_EQ(m.send(w).status, Status::kOk);
  EXPECT_EQ(hooks.writes, 1);
  EXPECT_EQ(m.file.get_u8(reg::kJointMode), 1);
}

TEST(RegisterFile, WriteOnlyRegistersVisibleToHookThenReadZero) {
  RecordingHooks hooks;
  Module m(kJ, &hooks);
  hooks.file = &m.file;
  EXPECT_EQ(m.send(write_frame(kJ, 1, reg::kClearFaults, le16(kClearFaultsMagic))).status,
            Status::kOk);
  EXPECT_EQ(hooks.seen_clear_faults, kClearFaultsMagic);
  EXPECT_EQ(m.file.get_u16(reg::kClearFaults), 0);
  const Response r = m.send(read_frame(kJ, 2, reg::kClearFaults, 2));
  EXPECT_EQ(load_u16(r.payload), 0);
}

TEST(RegisterFile, StatusIsWriteOneToClear) {
  Module m(kJ);
  m.file.update_status_flags(status_flag::kCalibrated | status_flag::kWatchdogExpired, 0);
  EXPECT_EQ(m.send(write_frame(kJ, 1, reg::kStatus, {status_flag::kReset})).status, Status::kOk);
  EXPECT_EQ(m.file.status_flags(), status_flag::kCalibrated | status_flag::kWatchdogExpired);
  EXPECT_EQ(m.send(write_frame(kJ, 2, reg::kStatus, {status_flag::kCalibrated})).status,
            Status::kOutOfRange);
  EXPECT_EQ(m.send(write_frame(kJ, 3, reg::kStatus, {0})).status, Status::kOk);
  EXPECT_EQ(m.file.status_flags(), status_flag::kCalibrated | status_flag::kWatchdogExpired);
}

TEST(RegisterFile, PublishFaults) {
  Module m(kJ);
  m.file.publish_faults(fault_mask(static_cast<uint8_t>(JointFault::kSlip)) |
                            fault_mask(static_cast<uint8_t>(JointFault::kOverCurrent)),
                        fault_code(static_cast<uint8_t>(JointFault::kSlip)));
  EXPECT_EQ(m.file.get_u16(reg::kFaultBits), (1u << 6) | (1u << 8));
  EXPECT_EQ(m.file.get_u8(reg::kFaultCode), 7);
  EXPECT_TRUE(m.file.status_flags() & status_flag::kFault);
  m.file.publish_faults(0, 7);
  EXPECT_EQ(m.file.get_u8(reg::kFaultCode), 0);
  EXPECT_FALSE(m.file.status_flags() & status_flag::kFault);
}

TEST(RegisterFile, MailboxBusyOverrunAndProbe) {
  Module m(kJ);
  const auto r1 = read_frame(kJ, 1, reg::kProtocolVersion, 1);
  const auto r2 = read_frame(kJ, 2, reg::kProtocolVersion, 1);
  uint8_t out[kMaxFrame];
  Response r{};
  // Before anything: seq 0, SHORT_FRAME.
  ASSERT_EQ(decode_response(kJ, out, m.file.respond(out, sizeof(out)), &r), Status::kOk);
  EXPECT_EQ(r.status, Status::kShortFrame);
  EXPECT_EQ(r.seq, 0);
  m.file.receive(r1.data(), r1.size());
  ASSERT_EQ(decode_response(kJ, out, m.file.respond(out, sizeof(out)), &r), Status::kOk);
  EXPECT_EQ(r.status, Status::kBusy);
  EXPECT_EQ(r.seq, 1);
  m.file.receive(r2.data(), r2.size());  // dropped: the mailbox is full
  EXPECT_EQ(m.file.overruns(), 1);
  EXPECT_TRUE(m.file.service(0));
  EXPECT_FALSE(m.file.service(0));
  ASSERT_EQ(decode_response(kJ, out, m.file.respond(out, sizeof(out)), &r), Status::kOk);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.seq, 1);
  m.file.receive(nullptr, 0);  // probe
  EXPECT_FALSE(m.file.service(0));
  EXPECT_EQ(m.file.respond(out, 3), 0u) << "a buffer too small gets nothing";
}

TEST(RegisterFile, OverlongFrameIsBadLength) {
  Module m(kJ);
  std::vector<uint8_t> big(40, 0x11);
  const Response r = m.send(big);
  EXPECT_EQ(r.status, Status::kBadLength);
  EXPECT_EQ(r.seq, 0x11);
}

TEST(RegisterFile, WatchdogLatchesUntilCleared) {
  Module m(kJ);
  m.send(read_frame(kJ, 1, 0, 1), 1000);
  EXPECT_FALSE(m.file.watchdog_expired(1200));
  EXPECT_TRUE(m.file.watchdog_expired(1201));
  EXPECT_TRUE(m.file.status_flags() & status_flag::kWatchdogExpired);
  m.send(read_frame(kJ, 2, 0, 1), 1300);
  EXPECT_FALSE(m.file.watchdog_expired(1301));
  EXPECT_TRUE(m.file.status_flags() & status_flag::kWatchdogExpired) << "latched until W1C";
  m.send(write_frame(kJ, 3, reg::kStatus, {status_flag::kWatchdogExpired}), 1302);
  EXPECT_FALSE(m.file.status_flags() & status_flag::kWatchdogExpired);
  // A damaged frame does not feed the watchdog; 0 turns it off.
  auto bad = read_frame(kJ, 4, 0, 1);
  bad[0] ^= 1;
  m.send(bad, 1500);
  EXPECT_TRUE(m.file.watchdog_expired(1503));
  m.send(write_frame(kJ, 4, reg::kWatchdogTimeoutMs, le16(0)), 1504);
  EXPECT_FALSE(m.file.watchdog_expired(100000));
  // Wraps across the 32-bit millisecond counter.
  m.send(write_frame(kJ, 5, reg::kWatchdogTimeoutMs, le16(50)), 0xFFFFFFF0u);
  EXPECT_FALSE(m.file.watchdog_expired(20));
  EXPECT_TRUE(m.file.watchdog_expired(60));
}

TEST(RegisterFile, FootUnlockRuleHelper) {
  const uint8_t open_unlocked[] = {1, 0x5A, 0xA5};
  const uint8_t open_alone[] = {1};
  const uint8_t close[] = {2};
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kFoot, reg::kGripperCommand, open_unlocked, 3),
            Status::kOk);
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kFoot, reg::kGripperCommand, open_alone, 1),
            Status::kRejected);
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kFoot, reg::kGripperCommand, close, 1), Status::kOk);
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kCarrier, reg::kGripperCommand, open_alone, 1),
            Status::kOk);
  // A block starting before COMMAND (SERVO_US is R, but the rule looks only at the bytes).
  const uint8_t from_servo[] = {0, 0, 1, 0x5A, 0xA5};
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kFoot, reg::kGripperServoUs, from_servo, 5),
            Status::kOk);
  EXPECT_EQ(check_gripper_unlock(ModuleKind::kFoot, reg::kGripperServoUs, from_servo, 4),
            Status::kRejected);
}

TEST(RegisterFile, StorageTooSmallAnswersUnknownRegister) {
  uint8_t small[8];
  RegisterFile file(kJ, ModuleKind::kJoint, kJointRegisters, table_size(kJointRegisters), small,
                    sizeof(small), nullptr);
  file.begin(1, 1, 0);
  const auto f = read_frame(kJ, 1, 0, 1);
  uint8_t out[kMaxFrame];
  Response r{};
  ASSERT_EQ(decode_response(kJ, out, file.transact(f.data(), f.size(), out, sizeof(out), 0), &r),
            Status::kOk);
  EXPECT_EQ(r.status, Status::kUnknownRegister);
  EXPECT_EQ(file.get_u32(reg::kUid), 0u);
}

TEST(RegisterFile, GripperMapBlocks) {
  Module m(kFootA);
  EXPECT_EQ(m.file.get_u8(reg::kModuleKind), static_cast<uint8_t>(ModuleKind::kFoot));
  const Response r = m.send(read_frame(kFootA, 1, reg::kStatus, kGripperStateBlockLen));
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(m.send(read_frame(kFootA, 2, reg::kGripperCalibrationSave, 2)).status, Status::kOk);
  EXPECT_EQ(m.send(read_frame(kFootA, 3, kGripperRegisterBytes, 1)).status,
            Status::kUnknownRegister);
  EXPECT_EQ(m.send(read_frame(kFootA, 4, reg::kJointMotorOutputSlip, 2)).status,
            Status::kUnknownRegister);
}
