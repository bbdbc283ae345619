// The bus manager over the simulated I2C bus: scan, poll budget, retries, lost and rebooted
// modules, watchdog feeding, and the foot rule's second check.
#include <gtest/gtest.h>

#include "rig.h"

namespace milabot {
namespace test {
namespace {

using master::BusManager;

void poll(Rig& rig, int cycles) {
  for (int i = 0; i < cycles; ++i) {
    rig.now_ms_ += 10;
    for (auto& j : rig.joints_) j.set_time(rig.now_ms_);
    for (auto& f : rig.feet_) f.set_time(rig.now_ms_);
    for (auto& c : rig.carriers_) c.set_time(rig.now_ms_);
    rig.manager_.poll(rig.now_ms_);
  }
}

TEST(BusManager, OneCycleOfTheWholeRobotFitsTenMillisecondsAt400kHz) {
  Rig rig;
  const uint64_t before = rig.bus_.stats().wire_time_us;
  poll(rig, 100);
  const double per_cycle_us = static_cast<double>(rig.bus_.stats().wire_time_us - before) / 100.0;
  RecordProperty("wire_us_per_cycle", static_cast<int>(per_cycle_us));
  EXPECT_LT(per_cycle_us, 10000.0) << "a full-state refresh must allow 100 Hz";
  EXPECT_EQ(rig.manager_.failed_polls(), 0u);
  for (uint8_t j = 0; j < 5; ++j) EXPECT_GE(rig.joints_[j].targets_received(), 100u);
}

TEST(BusManager, FeedsEveryWatchdog) {
  Rig rig;
  poll(rig, 100);  // one second: every module heard from every 10 ms
  for (auto& j : rig.joints_) EXPECT_FALSE(j.regs().watchdog_expired(rig.now_ms_));
  for (auto& f : rig.feet_) EXPECT_FALSE(f.regs().watchdog_expired(rig.now_ms_));
  // Silence longer than WATCHDOG_TIMEOUT_MS (200 ms) expires them: the feeding is what matters.
  EXPECT_TRUE(rig.joints_[0].regs().watchdog_expired(rig.now_ms_ + 300));
}

TEST(BusManager, RetriesThroughNacksAndCorruptedBytes) {
  Rig rig;
  rig.bus_.nack(0x11, 2);
  rig.bus_.corrupt_read(0x12, 1);
  rig.bus_.corrupt_write(0x20, 1);
  poll(rig, 3);
  EXPECT_EQ(rig.manager_.failed_polls(), 0u);
  EXPECT_EQ(rig.manager_.link(1), BusManager::Link::kOnline);
  EXPECT_GT(rig.master_.stats().rewrites + rig.master_.stats().rereads, 0u);
  EXPECT_EQ(rig.bus_.stats().corrupted, 2u);
  // Random faults at 5 %: retries absorb them, nothing is ever taken for lost.
  rig.bus_.set_random_faults(0.05, 99);
  poll(rig, 200);
  for (uint8_t m = 0; m < 10; ++m) EXPECT_EQ(rig.manager_.link(m), BusManager::Link::kOnline);
}

TEST(BusManager, DetectsAVanishedModuleAndTakesItBack) {
  Rig rig;
  rig.bus_.detach(0x13);
  poll(rig, 3);
  EXPECT_EQ(rig.manager_.link(3), BusManager::Link::kAbsent);
  master::JointReport r;
  rig.manager_.joint(3, &r);
  EXPECT_FALSE(r.present);
  rig.bus_.attach(0x13, &rig.joints_[3]);
  poll(rig, 12);  // absent modules are probed one per cycle
  EXPECT_EQ(rig.manager_.link(3), BusManager::Link::kOnline);
}

TEST(BusManager, AStuckBusLosesEveryModuleUntilReleased) {
  Rig rig;
  rig.bus_.set_stuck(true);
  poll(rig, 3);
  for (uint8_t m = 0; m < 10; ++m) EXPECT_EQ(rig.manager_.link(m), BusManager::Link::kAbsent);
  rig.bus_.set_stuck(false);
  poll(rig, 12);
  for (uint8_t m = 0; m < 10; ++m) EXPECT_EQ(rig.manager_.link(m), BusManager::Link::kOnline);
}

TEST(BusManager, ARebootedModuleStaysFlaggedUntilFaultsAreCleared) {
  Rig rig;
  rig.bus_.reset(0x12);
  poll(rig, 2);
  master::JointReport r;
  rig.manager_.joint(2, &r);
  EXPECT_TRUE(r.was_reset);
  EXPECT_TRUE(r.present);
  rig.manager_.clear_all_faults();
  poll(rig, 2);
  rig.manager_.joint(2, &r);
  EXPECT_FALSE(r.was_reset);
  EXPECT_EQ(rig.joints_[2].regs().get_u8(bus::reg::kJointMode),
            static_cast<uint8_t>(bus::JointMode::kClosedLoop));
}

TEST(BusManager, RefusesToOpenAFootUnlessTheOtherReportsClosed) {
  Rig rig;
  poll(rig, 1);
  rig.feet_[1].set_misreport(true, bus::GripperState::kClosing);
  poll(rig, 1);
  EXPECT_FALSE(rig.manager_.command_foot(0, true));
  EXPECT_EQ(rig.manager_.refused_opens(), 1u);
  rig.feet_[1].set_misreport(false, bus::GripperState::kClosed);
  poll(rig, 1);
  EXPECT_TRUE(rig.manager_.command_foot(0, true));
  EXPECT_FALSE(rig.manager_.command_foot(1, true));  // A is now commanded open
  poll(rig, 1);
  EXPECT_EQ(rig.feet_[0].opens_accepted(), 1u);  // it carried the unlock
  EXPECT_EQ(rig.feet_[0].opens_rejected(), 0u);
}

TEST(BusManager, AHeldGripperIsReportedHeldAndIsNotClosed) {
  Rig rig;
  poll(rig, 1);
  rig.feet_[1].set_misreport(true, bus::GripperState::kHeld);
  poll(rig, 1);
  master::GripperReport r;
  rig.manager_.foot(1, &r);
  EXPECT_EQ(r.state, master::GripState::kHeld);
  EXPECT_FALSE(rig.manager_.command_foot(0, true));  // held is not closed: the foot rule refuses
}

}  // namespace
}  // namespace test
}  // namespace milabot
