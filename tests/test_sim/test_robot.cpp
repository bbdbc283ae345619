// End to end inside one process: a host (tests/test_sim/host_harness.h) drives a software robot
// through its real Session; the world says what physically happened.
#include <gtest/gtest.h>

#include "host_harness.h"
#include "simulation.h"

namespace milabot {
namespace sim_test {
namespace {

const std::string kKey = "0123456789abcdef";

sim::SimOptions options() {
  sim::SimOptions o;
  o.key = kKey;
  o.telemetry_ms = 200;
  return o;
}

TEST(SimRobot, AuthenticatesWithTheKeyOnly) {
  sim::Simulation s(sim::default_world(1), options());
  Host bad(s, 0, "fedcba9876543210");
  EXPECT_FALSE(bad.connect());
  bad.disconnect();
  Host good(s, 0, kKey);
  EXPECT_TRUE(good.connect());
}

TEST(SimRobot, WalksOneFullStep) {
  sim::Simulation s(sim::default_world(1), options());
  ASSERT_EQ(s.robot(0).modules_found(), 10);
  Host host(s, 0, kKey);
  ASSERT_TRUE(host.connect());
  Program p(pose(vec(0, 0, 0), vec(2, 0, 0), milabot_v1_Heading_HEADING_PLUS_X,
                 milabot_v1_Foot_FOOT_A));
  p.release(milabot_v1_Foot_FOOT_B);
  p.move(milabot_v1_MoveKind_MOVE_STEP_FULL, milabot_v1_Foot_FOOT_B, vec(4, 0, 0),
         milabot_v1_Heading_HEADING_PLUS_X);
  p.grip(milabot_v1_Foot_FOOT_B);
  const bool done = run_program(s, host, p, 1, 60.0);
  ASSERT_TRUE(done);
  const sim::RobotBody& b = s.world().robots()[0];
  EXPECT_TRUE(b.feet[0].attached);
  EXPECT_TRUE(b.feet[1].attached);
  EXPECT_EQ(b.feet[1].vertex, (sim::Cell{4, 0, 0}));
  EXPECT_EQ(s.world().grip_misses(), 0u);
  EXPECT_EQ(s.world().falls(), 0u);
}

}  // namespace
}  // namespace sim_test
}  // namespace milabot
