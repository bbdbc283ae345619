// The lattice world the software robots share (docs/sim.md): which cells are solid, the blocks
// placed and where, the feeds with their stock of printed blocks, and where each robot's feet
// physically are. It is the physical truth the robots cannot see: the master believes its pose,
// the world knows it.
//
// Rules (the physics the simulation needs, nothing more):
//   * A foot grips only where the lattice is: closing a foot seats it on the nearest lattice vertex
//     when its sole is within `seat_tolerance` of it and the 2x2 voxel tops under that vertex are
//     solid (or it is the floor, level 0) with the two levels above free; otherwise the foot closes
//     on nothing and holds nothing (a "grip miss").
//   * A robot hangs on its attached feet: with one foot attached the other foot is wherever the
//     joints put it (forward kinematics of the true joint angles); with none it has fallen.
//   * The carriers ride on leg A: a pick takes the requested block from the stock of the feed whose
//     cell foot A's sole hovers over (leg A swinging from gripped foot B); a place drops the carried
//     block into the column under foot A's sole: at the commanded origin and rotation when the sole
//     is over that origin voxel, else wherever it hangs. A dropped block settles: it rests where it is when
//     a cell under it is solid (or it is on the floor) or a cell beside it is solid (snap-fit
//     interlock), else it falls until it does; a block dropped into occupied cells rests on top.
// Coordinates are lattice units (docs/steps.md): cells (i, j, k), foot vertices (x, y, z).
#ifndef MILABOT_SIM_WORLD_H
#define MILABOT_SIM_WORLD_H

#include <stdint.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "kinematics.h"

namespace milabot {
namespace sim {

struct Cell {
  int32_t x = 0, y = 0, z = 0;
  bool operator<(const Cell& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
  bool operator==(const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

// A printed block: its catalogue type and unrotated size (size_x, size_y, layers).
struct BlockSpec {
  uint32_t id = 0;
  std::string type;
  int32_t sx = 1, sy = 1, layers = 1;
};

// The cells a block fills at `origin` with `rotation` quarter turns (docs/structure.md).
std::vector<Cell> block_cells(const BlockSpec& spec, const Cell& origin, uint32_t rotation);

struct PlacedBlock {
  BlockSpec spec;
  Cell origin;
  uint32_t rotation = 0;
  std::string robot;
  uint32_t job_id = 0;
  uint32_t step_id = 0;
  double time_s = 0.0;
  // How it landed: where the robot's step said (as_commanded), or under the carrier (out of
  // carrier was not over its place), and whether it had to fall or rest on something to settle.
  bool as_commanded = false;
  bool settled_elsewhere = false;
  Cell commanded;
};

struct Feed {
  std::string id;
  Cell cell;
};

struct FootBody {
  bool attached = false;           // gripping the lattice at `vertex`
  Cell vertex;                     // last seat (valid while attached)
  master::FootFrame frame;         // sole point (m) and yaw, world frame
};

struct RobotBody {
  std::string id;
  FootBody feet[2];                // 0 = A, 1 = B
  std::optional<BlockSpec> carriers[3];
  bool fallen = false;
};

struct WorldEvent {
  double time_s;
  std::string robot;
  std::string kind;     // grip_miss, fall, pick, pick_empty, place, drop_elsewhere, ...
  std::string detail;
};

struct WorldConfig {
  master::Geometry geometry;
  double seat_tolerance_m = 0.015;
  int32_t foot_clearance = 2;    // free levels above a foot patch
};

class World {
 public:
  explicit World(const WorldConfig& config = WorldConfig());

  const WorldConfig& config() const { return config_; }

  // Set-up.
  void add_solid(const Cell& c) { solid_.insert(c); base_.insert(c); }
  void add_stock(const BlockSpec& block) { stock_[block.id] = block; }
  void add_feed(const Feed& feed) { feeds_.push_back(feed); }
  // A robot standing with both feet gripped at two lattice vertices; returns its index.
  size_t add_robot(const std::string& id, const Cell& foot_a, const Cell& foot_b);

  bool solid(const Cell& c) const { return solid_.count(c) != 0; }
  // Whether a foot may grip at vertex v (2x2 solid tops under it or the floor, clear above).
  bool can_grip(const Cell& v) const;

  // Physics, called by the software robot.
  // The true joint angles of robot r now (the free foot follows them).
  void update_pose(size_t r, const master::JointVector& q, double now_s);
  // Foot f of robot r closed / opened physically.
  void foot_closed(size_t r, int f, double now_s);
  void foot_opened(size_t r, int f, double now_s);
  // Carrier k closed around whatever is offered: at a Pick step the requested block from a feed
  // under leg A (step_block = 0 means no pick step is running).
  void carrier_closed(size_t r, int k, uint32_t step_block, double now_s);
  // Carrier k opened: what it holds drops. `place` is the running Place step, if any.
  struct PlaceIntent {
    bool valid = false;
    Cell origin;
    uint32_t rotation = 0;
    uint32_t block_id = 0;
    uint32_t job_id = 0;
    uint32_t step_id = 0;
  };
  void carrier_opened(size_t r, int k, const PlaceIntent& place, double now_s);

  // State.
  const std::vector<RobotBody>& robots() const { return robots_; }
  const std::vector<PlacedBlock>& placed() const { return placed_; }
  const std::vector<WorldEvent>& events() const { return events_; }
  const std::vector<Feed>& feeds() const { return feeds_; }
  size_t stock_left() const { return stock_.size(); }
  uint32_t grip_misses() const { return grip_misses_; }
  uint32_t falls() const { return falls_; }
  // Nearest lattice vertex of a sole point, and whether it is within the seat tolerance.
  bool seat(const master::FootFrame& f, Cell* out) const;
  // Robot state for scenario set-up (tests place a swinging leg by hand).
  RobotBody& body(size_t r) { return robots_[r]; }

 private:
  void event(double t, const std::string& robot, const std::string& kind,
             const std::string& detail);
  // Lands a block near `origin`: returns the origin it settles at.
  Cell settle(const BlockSpec& spec, Cell origin, uint32_t rotation) const;
  bool cells_free(const std::vector<Cell>& cells) const;
  bool supported(const std::vector<Cell>& cells) const;
  // The cell under the carriers (foot A's sole); true when leg A swings from gripped foot B.
  bool under_carrier(const RobotBody& b, Cell* cell) const;

  WorldConfig config_;
  std::set<Cell> solid_;
  std::set<Cell> base_;
  std::map<uint32_t, BlockSpec> stock_;
  std::vector<Feed> feeds_;
  std::vector<RobotBody> robots_;
  std::vector<PlacedBlock> placed_;
  std::vector<WorldEvent> events_;
  uint32_t grip_misses_ = 0;
  uint32_t falls_ = 0;
};

}  // namespace sim
}  // namespace milabot

#endif  // MILABOT_SIM_WORLD_H
