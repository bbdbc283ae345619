#include <gtest/gtest.h>

#include "simulation.h"

namespace milabot {
namespace sim {
namespace {

TEST(SimBoot, FindsAllTenModules) {
  SimOptions o;
  o.key = std::string(16, 'k');
  Simulation s(default_world(1), o);
  SoftwareRobot& r = s.robot(0);
  for (int m = 0; m < 10; ++m) {
    EXPECT_EQ(r.bus_manager().link(static_cast<uint8_t>(m)), master::BusManager::Link::kOnline);
  }
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(r.joint(j).core().state(), joint::State::kClosedLoop) << "joint " << j;
    EXPECT_EQ(r.joint(j).core().faults(), 0u);
  }
  EXPECT_EQ(r.modules_found(), 10);
}

}  // namespace
}  // namespace sim
}  // namespace milabot
