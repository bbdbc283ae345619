// The lattice world's physics: where a foot can grip, where a block lands.
#include <gtest/gtest.h>

#include "simulation.h"
#include "world.h"

namespace milabot {
namespace sim {
namespace {

BlockSpec block(uint32_t id, int32_t sx, int32_t sy, int32_t layers) {
  BlockSpec b;
  b.id = id;
  b.type = std::to_string(sx) + "x" + std::to_string(sy) + "x" + std::to_string(layers);
  b.sx = sx;
  b.sy = sy;
  b.layers = layers;
  return b;
}

World::PlaceIntent intent(Cell origin, uint32_t rotation, uint32_t id) {
  World::PlaceIntent p;
  p.valid = true;
  p.origin = origin;
  p.rotation = rotation;
  p.block_id = id;
  return p;
}

TEST(SimWorld, BlockCellsFollowTheRotation) {
  const BlockSpec b = block(1, 2, 4, 2);
  const auto r0 = block_cells(b, {1, 2, 3}, 0);
  ASSERT_EQ(r0.size(), 16u);
  EXPECT_EQ(r0.front(), (Cell{1, 2, 3}));
  EXPECT_EQ(r0.back(), (Cell{2, 5, 4}));
  const auto r1 = block_cells(b, {0, 0, 0}, 1);
  EXPECT_EQ(r1.back(), (Cell{3, 1, 1}));
}

TEST(SimWorld, FeetGripOnlyOnA2x2PatchWithRoomAbove) {
  World w;
  EXPECT_TRUE(w.can_grip({5, 5, 0}));  // the floor
  EXPECT_FALSE(w.can_grip({1, 1, 1}));  // in the air
  for (int x = 0; x < 2; ++x) {
    for (int y = 0; y < 2; ++y) w.add_solid({x, y, 0});
  }
  EXPECT_TRUE(w.can_grip({1, 1, 1}));   // the middle of the 2x2 top
  EXPECT_FALSE(w.can_grip({2, 1, 1}));  // half off the patch
  EXPECT_FALSE(w.can_grip({1, 1, 0}));  // inside the blocks
  w.add_solid({0, 0, 2});
  EXPECT_FALSE(w.can_grip({1, 1, 1}));  // no room above the foot
}

TEST(SimWorld, AFootClosingOffTheLatticeMissesAndOpeningTheLastFootIsAFall) {
  World w;
  const size_t r = w.add_robot("r", {0, 0, 0}, {2, 0, 0});
  w.foot_opened(r, 1, 1.0);
  EXPECT_FALSE(w.robots()[r].feet[1].attached);
  // Foot B hangs 20 mm above the floor between two vertices: closing grips nothing.
  RobotBody& b = const_cast<RobotBody&>(w.robots()[r]);
  b.feet[1].frame.x = 0.065f * 2.5f;
  b.feet[1].frame.z = 0.02f;
  w.foot_closed(r, 1, 2.0);
  EXPECT_FALSE(w.robots()[r].feet[1].attached);
  EXPECT_EQ(w.grip_misses(), 1u);
  w.foot_opened(r, 0, 3.0);
  EXPECT_TRUE(w.robots()[r].fallen);
  EXPECT_EQ(w.falls(), 1u);
}

// Leg A released and swung so that its sole hovers over cell (x, y) half a pitch above level z.
void hover_a(World& w, size_t r, int32_t x, int32_t y, int32_t z) {
  RobotBody& b = w.body(r);
  b.feet[0].attached = false;
  b.feet[0].frame.x = 0.065f * (static_cast<float>(x) + 0.5f);
  b.feet[0].frame.y = 0.065f * (static_cast<float>(y) + 0.5f);
  b.feet[0].frame.z = 0.065f * (static_cast<float>(z) + 0.5f);
}

TEST(SimWorld, PickTakesTheBlockFromTheFeedUnderLegA) {
  World w;
  w.add_stock(block(7, 2, 4, 2));
  w.add_stock(block(8, 1, 1, 1));
  w.add_feed({"feed1", {3, -1, 0}});
  const size_t r = w.add_robot("r", {0, 0, 0}, {2, 0, 0});
  w.carrier_closed(r, 0, 7, 0.5);  // leg A still gripped on the floor
  EXPECT_FALSE(w.body(r).carriers[0]);
  hover_a(w, r, 3, -1, 1);
  w.carrier_closed(r, 0, 99, 1.0);  // not in stock
  EXPECT_FALSE(w.body(r).carriers[0]);
  w.carrier_closed(r, 0, 7, 2.0);
  ASSERT_TRUE(w.body(r).carriers[0]);
  EXPECT_EQ(w.body(r).carriers[0]->id, 7u);
  EXPECT_EQ(w.stock_left(), 1u);
  hover_a(w, r, 4, -1, 1);  // one cell off the feed
  w.carrier_closed(r, 1, 8, 3.0);
  EXPECT_FALSE(w.body(r).carriers[1]);
  EXPECT_EQ(w.stock_left(), 1u);
}

TEST(SimWorld, APlacedBlockLandsUnderTheCarrierAndSettles) {
  World w;
  for (uint32_t id = 1; id <= 6; ++id) w.add_stock(block(id, 2, 2, 1));
  w.add_feed({"f", {3, 0, 0}});
  const size_t r = w.add_robot("r", {0, 0, 0}, {2, 0, 0});
  auto load = [&](uint32_t id) {
    hover_a(w, r, 3, 0, 1);
    w.carrier_closed(r, 0, id, 0.0);
    ASSERT_TRUE(w.body(r).carriers[0]);
  };
  load(1);
  hover_a(w, r, 4, 0, 1);
  w.carrier_opened(r, 0, intent({4, 0, 0}, 0, 1), 1.0);  // on the floor
  ASSERT_EQ(w.placed().size(), 1u);
  EXPECT_TRUE(w.placed()[0].as_commanded);
  EXPECT_FALSE(w.placed()[0].settled_elsewhere);
  EXPECT_TRUE(w.solid({5, 1, 0}));
  load(2);
  hover_a(w, r, 4, 0, 1);
  w.carrier_opened(r, 0, intent({4, 0, 0}, 0, 2), 2.0);  // into block 1: rests on top
  EXPECT_EQ(w.placed()[1].origin, (Cell{4, 0, 1}));
  EXPECT_TRUE(w.placed()[1].settled_elsewhere);
  load(3);
  hover_a(w, r, 6, 0, 2);
  w.carrier_opened(r, 0, intent({6, 0, 1}, 0, 3), 3.0);  // beside block 2: the snap fit holds it
  EXPECT_EQ(w.placed()[2].origin, (Cell{6, 0, 1}));
  EXPECT_FALSE(w.placed()[2].settled_elsewhere);
  load(4);
  hover_a(w, r, 0, 4, 3);
  w.carrier_opened(r, 0, intent({0, 4, 2}, 0, 4), 4.0);  // in the air: falls to the floor
  EXPECT_EQ(w.placed()[3].origin, (Cell{0, 4, 0}));
  load(5);
  hover_a(w, r, 9, 9, 1);
  w.carrier_opened(r, 0, intent({0, 8, 0}, 1, 5), 5.0);  // not over its place: lands below
  EXPECT_FALSE(w.placed()[4].as_commanded);
  EXPECT_EQ(w.placed()[4].origin, (Cell{9, 9, 0}));
  load(6);
  w.carrier_opened(r, 0, World::PlaceIntent(), 6.0);  // opened outside a place step
  EXPECT_FALSE(w.placed()[5].as_commanded);
}

TEST(SimWorld, WorldFileErrorsNameTheProblem) {
  WorldSpec spec;
  std::string error;
  EXPECT_FALSE(parse_world("[]", &spec, &error));
  EXPECT_NE(error.find("JSON object"), std::string::npos);
  EXPECT_FALSE(parse_world(R"({"format": "x", "version": 1})", &spec, &error));
  EXPECT_NE(error.find("format"), std::string::npos);
  EXPECT_FALSE(parse_world(R"({"format": "milabot-sim-world", "version": 1, "robots": []})", &spec,
                           &error));
  EXPECT_NE(error.find("robots"), std::string::npos);
  EXPECT_FALSE(parse_world(R"({"format": "milabot-sim-world", "version": 1,
      "robots": [{"id": "a", "foot_a": [0, 0], "foot_b": [2, 0, 0]}]})", &spec, &error));
  EXPECT_NE(error.find("robots[0].foot_a"), std::string::npos);
  EXPECT_FALSE(parse_world(R"({"format": "milabot-sim-world", "version": 1,
      "blocks": [{"id": 1, "size": [2, 4, 2]}, {"id": 1, "size": [1, 1, 1]}],
      "robots": [{"id": "a", "foot_a": [0, 0, 0], "foot_b": [2, 0, 0]}]})", &spec, &error));
  EXPECT_NE(error.find("appears twice"), std::string::npos);
  EXPECT_TRUE(parse_world(R"({"format": "milabot-sim-world", "version": 1,
      "solid": [[0, 0, 0]],
      "blocks": [{"id": 3, "type": "4x2x2", "size": [2, 4, 2]}],
      "feeds": [{"id": "f", "cell": [5, 5, 0]}],
      "robots": [{"id": "a", "foot_a": [0, 0, 0], "foot_b": [2, 0, 0]}]})", &spec, &error))
      << error;
  EXPECT_EQ(spec.stock.size(), 1u);
  EXPECT_EQ(spec.stock[0].sy, 4);
  EXPECT_EQ(spec.solid.size(), 1u);
}

}  // namespace
}  // namespace sim
}  // namespace milabot
