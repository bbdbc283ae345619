// The whole simulation: one clock, one World, N software robots, stepped in lock-step one
// millisecond at a time; the world file that sets it up and the world-state JSON it reports
// (formats in docs/sim.md).
#ifndef MILABOT_SIM_SIMULATION_H
#define MILABOT_SIM_SIMULATION_H

#include <stdint.h>

#include <memory>
#include <string>
#include <vector>

#include "sim_clock.h"
#include "software_robot.h"
#include "world.h"

namespace milabot {
namespace sim {

struct RobotPlacement {
  std::string id;
  Cell foot_a;
  Cell foot_b;
};

struct WorldSpec {
  WorldConfig config;
  std::vector<Cell> solid;
  std::vector<BlockSpec> stock;
  std::vector<Feed> feeds;
  std::vector<RobotPlacement> robots;
};

// Reads a world file ("milabot-sim-world" version 1). False with a one-line reason.
bool load_world_file(const std::string& path, WorldSpec* out, std::string* error);
bool parse_world(const std::string& text, WorldSpec* out, std::string* error);
// The default world for `robots` robots: an empty floor, robots side by side along y.
WorldSpec default_world(size_t robots);

struct SimOptions {
  std::string key;            // pre-shared key bytes, the same for every robot
  uint32_t telemetry_ms = 40;
  FaultConfig faults;         // per robot (the seed is offset per robot)
};

class Simulation {
 public:
  Simulation(const WorldSpec& spec, const SimOptions& options);

  void step();  // one millisecond for everything
  bool busy() const;
  double time_s() const { return clock_.seconds(); }
  uint64_t steps() const { return steps_; }

  World& world() { return world_; }
  const World& world() const { return world_; }
  size_t robot_count() const { return robots_.size(); }
  SoftwareRobot& robot(size_t i) { return *robots_[i]; }
  const SoftwareRobot& robot(size_t i) const { return *robots_[i]; }

  // The world-state report ("milabot-sim-state" version 1).
  std::string state_json() const;

 private:
  hil::SimClock clock_;
  World world_;
  std::vector<std::unique_ptr<SoftwareRobot>> robots_;
  uint64_t steps_ = 0;
};

}  // namespace sim
}  // namespace milabot

#endif  // MILABOT_SIM_SIMULATION_H
