#include "world.h"

#include <math.h>

#include <sstream>

namespace milabot {
namespace sim {

namespace {

std::string cell_text(const Cell& c) {
  std::ostringstream s;
  s << "[" << c.x << ", " << c.y << ", " << c.z << "]";
  return s.str();
}

// The rigid transform foot A -> foot B of joint vector q, as B seen from A at the origin, yaw 0.
master::FootFrame relative_b(const master::Geometry& g, const master::JointVector& q) {
  master::FootFrame origin;
  master::FootFrame b;
  master::forward(g, origin, q, &b);
  return b;
}

}  // namespace

std::vector<Cell> block_cells(const BlockSpec& spec, const Cell& origin, uint32_t rotation) {
  const bool odd = (rotation & 1u) != 0;
  const int32_t ex = odd ? spec.sy : spec.sx;
  const int32_t ey = odd ? spec.sx : spec.sy;
  std::vector<Cell> cells;
  cells.reserve(static_cast<size_t>(ex * ey * spec.layers));
  for (int32_t k = 0; k < spec.layers; ++k) {
    for (int32_t j = 0; j < ey; ++j) {
      for (int32_t i = 0; i < ex; ++i) cells.push_back({origin.x + i, origin.y + j, origin.z + k});
    }
  }
  return cells;
}

World::World(const WorldConfig& config) : config_(config) {}

size_t World::add_robot(const std::string& id, const Cell& foot_a, const Cell& foot_b) {
  RobotBody body;
  body.id = id;
  const float beta = master::round_quarter(
      atan2f(static_cast<float>(foot_b.y - foot_a.y), static_cast<float>(foot_b.x - foot_a.x)));
  const Cell feet[2] = {foot_a, foot_b};
  const float yaw[2] = {beta, master::wrap_angle(beta + master::kPi)};
  for (int f = 0; f < 2; ++f) {
    body.feet[f].attached = true;
    body.feet[f].vertex = feet[f];
    body.feet[f].frame =
        master::lattice_foot(config_.geometry, feet[f].x, feet[f].y, feet[f].z, yaw[f]);
  }
  robots_.push_back(body);
  return robots_.size() - 1;
}

bool World::can_grip(const Cell& v) const {
  for (int32_t dy = -1; dy <= 0; ++dy) {
    for (int32_t dx = -1; dx <= 0; ++dx) {
      if (v.z > 0 && !solid({v.x + dx, v.y + dy, v.z - 1})) return false;
      for (int32_t k = 0; k < config_.foot_clearance; ++k) {
        if (solid({v.x + dx, v.y + dy, v.z + k})) return false;
      }
    }
  }
  return v.z >= 0;
}

bool World::seat(const master::FootFrame& f, Cell* out) const {
  const double p = config_.geometry.pitch_m;
  const Cell c{static_cast<int32_t>(lround(f.x / p)), static_cast<int32_t>(lround(f.y / p)),
               static_cast<int32_t>(lround(f.z / p))};
  *out = c;
  const double ex = f.x - c.x * p, ey = f.y - c.y * p, ez = f.z - c.z * p;
  return sqrt(ex * ex + ey * ey) <= config_.seat_tolerance_m &&
         fabs(ez) <= config_.seat_tolerance_m;
}

void World::event(double t, const std::string& robot, const std::string& kind,
                  const std::string& detail) {
  events_.push_back({t, robot, kind, detail});
}

void World::update_pose(size_t r, const master::JointVector& q, double now_s) {
  RobotBody& b = robots_[r];
  if (b.fallen) return;
  FootBody& a = b.feet[0];
  FootBody& fb = b.feet[1];
  if (a.attached && fb.attached) return;  // a closed chain: the feet stay where they grip
  if (!a.attached && !fb.attached) {
    b.fallen = true;
    ++falls_;
    event(now_s, b.id, "fall", "no foot grips the lattice");
    return;
  }
  const master::FootFrame rel = relative_b(config_.geometry, q);
  if (a.attached) {
    master::forward(config_.geometry, a.frame, q, &fb.frame);
  } else {
    // A = B composed with the inverse of A -> B.
    const float yaw_a = master::wrap_angle(fb.frame.yaw - rel.yaw);
    const float c = cosf(yaw_a), s = sinf(yaw_a);
    a.frame.yaw = yaw_a;
    a.frame.x = fb.frame.x - (c * rel.x - s * rel.y);
    a.frame.y = fb.frame.y - (s * rel.x + c * rel.y);
    a.frame.z = fb.frame.z - rel.z;
  }
}

void World::foot_closed(size_t r, int f, double now_s) {
  RobotBody& b = robots_[r];
  FootBody& foot = b.feet[f];
  if (b.fallen || foot.attached) return;
  Cell v;
  const bool near = seat(foot.frame, &v);
  const char* name = f == 0 ? "A" : "B";
  if (!near || !can_grip(v)) {
    ++grip_misses_;
    event(now_s, b.id, "grip_miss",
          std::string("foot ") + name + " closed " + (near ? "at " : "off the lattice near ") +
              cell_text(v) + (near ? " where there is no 2x2 patch to grip" : ""));
    return;
  }
  foot.attached = true;
  foot.vertex = v;
  const double p = config_.geometry.pitch_m;
  foot.frame.x = static_cast<float>(v.x * p);
  foot.frame.y = static_cast<float>(v.y * p);
  foot.frame.z = static_cast<float>(v.z * p);
  foot.frame.yaw = master::round_quarter(foot.frame.yaw);
  event(now_s, b.id, "grip", std::string("foot ") + name + " at " + cell_text(v));
}

void World::foot_opened(size_t r, int f, double now_s) {
  RobotBody& b = robots_[r];
  FootBody& foot = b.feet[f];
  if (b.fallen || !foot.attached) return;
  foot.attached = false;
  const char* name = f == 0 ? "A" : "B";
  event(now_s, b.id, "release", std::string("foot ") + name + " from " + cell_text(foot.vertex));
  if (!b.feet[1 - f].attached) {
    b.fallen = true;
    ++falls_;
    event(now_s, b.id, "fall", std::string("foot ") + name + " opened with the other not gripping");
  }
}

bool World::under_carrier(const RobotBody& b, Cell* cell) const {
  // The carriers ride on leg A: at a pick or place the master hovers foot A's sole over the cell.
  const double p = config_.geometry.pitch_m;
  const master::FootFrame& f = b.feet[0].frame;
  *cell = {static_cast<int32_t>(floor(f.x / p)), static_cast<int32_t>(floor(f.y / p)),
           static_cast<int32_t>(floor(f.z / p))};
  return b.feet[1].attached && !b.feet[0].attached && !b.fallen;
}

void World::carrier_closed(size_t r, int k, uint32_t step_block, double now_s) {
  RobotBody& b = robots_[r];
  if (b.fallen || b.carriers[k] || step_block == 0) return;
  const std::string who = "carrier " + std::to_string(k + 1);
  Cell over;
  const bool swinging = under_carrier(b, &over);
  const Feed* feed = nullptr;
  for (const Feed& f : feeds_) {
    if (swinging && f.cell.x == over.x && f.cell.y == over.y && over.z >= f.cell.z &&
        over.z <= f.cell.z + 3) {
      feed = &f;
      break;
    }
  }
  if (feed == nullptr) {
    event(now_s, b.id, "pick_empty",
          who + " closed over " + cell_text(over) +
              (swinging ? ", where there is no feed" : " with leg A not swinging from foot B"));
    return;
  }
  auto it = stock_.find(step_block);
  if (it == stock_.end()) {
    event(now_s, b.id, "pick_empty",
          who + ": block " + std::to_string(step_block) + " is not in stock at feed " + feed->id);
    return;
  }
  b.carriers[k] = it->second;
  stock_.erase(it);
  event(now_s, b.id, "pick", who + " took block " + std::to_string(step_block) + " at feed " +
                                 feed->id);
}

bool World::cells_free(const std::vector<Cell>& cells) const {
  for (const Cell& c : cells) {
    if (c.z < 0 || solid(c)) return false;
  }
  return true;
}

bool World::supported(const std::vector<Cell>& cells) const {
  std::set<Cell> own(cells.begin(), cells.end());
  for (const Cell& c : cells) {
    if (c.z == 0) return true;
    const Cell below{c.x, c.y, c.z - 1};
    if (!own.count(below) && solid(below)) return true;
    const Cell side[4] = {{c.x + 1, c.y, c.z}, {c.x - 1, c.y, c.z}, {c.x, c.y + 1, c.z},
                          {c.x, c.y - 1, c.z}};
    for (const Cell& s : side) {
      if (!own.count(s) && solid(s)) return true;
    }
  }
  return false;
}

Cell World::settle(const BlockSpec& spec, Cell origin, uint32_t rotation) const {
  // Into occupied cells: it rests on top of what is there.
  while (!cells_free(block_cells(spec, origin, rotation))) ++origin.z;
  // Unsupported: it falls until something holds it.
  while (origin.z > 0 && !supported(block_cells(spec, origin, rotation))) {
    const Cell lower{origin.x, origin.y, origin.z - 1};
    if (!cells_free(block_cells(spec, lower, rotation))) break;
    origin = lower;
  }
  return origin;
}

void World::carrier_opened(size_t r, int k, const PlaceIntent& place, double now_s) {
  RobotBody& b = robots_[r];
  if (!b.carriers[k]) return;
  const BlockSpec spec = *b.carriers[k];
  b.carriers[k].reset();
  PlacedBlock pb;
  pb.spec = spec;
  pb.robot = b.id;
  pb.time_s = now_s;
  pb.job_id = place.job_id;
  pb.step_id = place.step_id;
  Cell over;
  under_carrier(b, &over);
  // The block drops from the carrier into the column under it: at the commanded place when the
  // robot really is over it, else wherever it hangs.
  // "Over it" = above any column of its footprint (the master aims at the footprint's centre,
  // or at the origin voxel when the step does not give the block's size).
  bool there = false;
  if (place.valid && over.z >= place.origin.z) {
    for (const Cell& c : block_cells(spec, place.origin, place.rotation)) {
      if (c.x == over.x && c.y == over.y) there = true;
    }
  }
  Cell target = there ? place.origin : Cell{over.x, over.y, over.z < 0 ? 0 : over.z};
  const uint32_t rotation = place.valid ? place.rotation : 0;
  pb.as_commanded = there;
  pb.commanded = place.valid ? place.origin : target;
  const Cell landed = settle(spec, target, rotation);
  pb.origin = landed;
  pb.rotation = rotation;
  pb.settled_elsewhere = landed != target;
  for (const Cell& c : block_cells(spec, landed, rotation)) solid_.insert(c);
  placed_.push_back(pb);
  const std::string what = "block " + std::to_string(spec.id) + " (" + spec.type + ")";
  if (!there) {
    event(now_s, b.id, "drop_elsewhere",
          what + (place.valid ? " dropped with the carrier over " + cell_text(over) +
                                    ", not over its place " + cell_text(place.origin)
                              : " dropped outside a place step") +
              "; landed at " + cell_text(landed));
  } else if (pb.settled_elsewhere) {
    event(now_s, b.id, "place_settled",
          what + " commanded at " + cell_text(target) + " settled at " + cell_text(landed));
  } else {
    event(now_s, b.id, "place", what + " at " + cell_text(landed));
  }
}

}  // namespace sim
}  // namespace milabot
