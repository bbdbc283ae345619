// The step interpreter on fake register-level modules over the simulated I2C bus.
#include <gtest/gtest.h>
#include <math.h>

#include <random>

#include "rig.h"

namespace milabot {
namespace test {
namespace {

using master::Interpreter;
using State = master::Interpreter::State;
constexpr auto A = milabot_v1_Foot_FOOT_A;
constexpr auto B = milabot_v1_Foot_FOOT_B;
constexpr auto PX = milabot_v1_Heading_HEADING_PLUS_X;
constexpr auto PY = milabot_v1_Heading_HEADING_PLUS_Y;
constexpr auto MY = milabot_v1_Heading_HEADING_MINUS_Y;

// The joint angles of a stance with foot A at `a` (yaw ya) and foot B at `b` (yaw yb).
master::JointVector stance(milabot_v1_Vec3i a, float ya, milabot_v1_Vec3i b, float yb,
                           bool anchored_a) {
  master::Geometry g;
  master::JointVector q;
  EXPECT_EQ(master::solve(g, master::lattice_foot(g, a.x, a.y, a.z, ya),
                          master::lattice_foot(g, b.x, b.y, b.z, yb), anchored_a,
                          master::JointVector(), &q),
            master::IkStatus::kOk);
  return q;
}

void expect_joints_at(Rig& rig, const master::JointVector& q, float tol = 2e-3f) {
  for (int j = 0; j < 5; ++j) {
    EXPECT_NEAR(rig.joints_[j].target(), q.q[j], tol) << "joint " << j << " target";
    EXPECT_NEAR(rig.joints_[j].position(), q.q[j], 0.05f) << "joint " << j << " position";
  }
}

TEST(Interpreter, ScanFindsEveryModule) {
  Rig rig;
  EXPECT_EQ(rig.found, 10);
  milabot_v1_ModuleInfo info[12];
  EXPECT_EQ(rig.manager_.module_info(info, 12), 10);
  EXPECT_EQ(info[5].kind, milabot_v1_ModuleKind_MODULE_FOOT);
  EXPECT_TRUE(info[9].present);
}

// Release B, move B, grip B: the joints end on the IK of the new stance.
struct MoveCase {
  const char* name;
  milabot_v1_Pose start;
  milabot_v1_MoveKind kind;
  milabot_v1_Vec3i target;
  milabot_v1_Heading heading;
  float yaw_b_end;  // world yaw of foot B after the move
};

TEST(Interpreter, EveryMoveKindEndsOnItsStance) {
  const milabot_v1_Pose flat = standard_start();
  const milabot_v1_Pose high = pose(vec(0, 0, 1), vec(2, 0, 1), PX, A);
  const MoveCase cases[] = {
      {"step_full", flat, milabot_v1_MoveKind_MOVE_STEP_FULL, vec(4, 0, 0), PX, master::kPi},
      {"step_half", flat, milabot_v1_MoveKind_MOVE_STEP_HALF, vec(3, 0, 0), PX, master::kPi},
      {"turn_left", flat, milabot_v1_MoveKind_MOVE_TURN_LEFT, vec(0, 2, 0), PY, -0.5f * master::kPi},
      {"turn_right", flat, milabot_v1_MoveKind_MOVE_TURN_RIGHT, vec(0, -2, 0), MY, 0.5f * master::kPi},
      {"climb_up", flat, milabot_v1_MoveKind_MOVE_CLIMB_UP, vec(3, 0, 1), PX, master::kPi},
      {"climb_down", high, milabot_v1_MoveKind_MOVE_CLIMB_DOWN, vec(3, 0, 0), PX, master::kPi},
      {"turn_climb_up", flat, milabot_v1_MoveKind_MOVE_TURN_CLIMB_UP, vec(0, 3, 1), PY,
       -0.5f * master::kPi},
      {"turn_climb_down", high, milabot_v1_MoveKind_MOVE_TURN_CLIMB_DOWN, vec(0, -3, 0), MY,
       0.5f * master::kPi},
  };
  for (const MoveCase& c : cases) {
    SCOPED_TRACE(c.name);
    Rig rig(c.start);
    ASSERT_EQ(rig.submit(7, {release_step(1, B), move_step(2, c.kind, B, c.target, c.heading),
                             grip_step(3, B)},
                         true, &c.start),
              milabot_v1_ErrorCode_ERROR_NONE);
    ASSERT_TRUE(rig.run_until_idle(60000)) << master::state_name(rig.interpreter_.state());
    EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3}));
    const master::JointVector q = stance(c.start.foot_a, 0.0f, c.target, c.yaw_b_end, true);
    expect_joints_at(rig, q);
    EXPECT_TRUE(rig.feet_[0].physically_closed());
    EXPECT_TRUE(rig.feet_[1].physically_closed());
    const milabot_v1_Pose& p = rig.interpreter_.pose();
    EXPECT_EQ(p.foot_b.x, c.target.x);
    EXPECT_EQ(p.foot_b.y, c.target.y);
    EXPECT_EQ(p.foot_b.z, c.target.z);
    EXPECT_EQ(rig.monitor_.violations(), 0u);
  }
}

TEST(Interpreter, WalksForwardSwappingTheAnchoredFoot) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  ASSERT_EQ(rig.submit(1,
                       {release_step(1, B),
                        move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX),
                        grip_step(3, B), release_step(4, A),
                        move_step(5, milabot_v1_MoveKind_MOVE_STEP_FULL, A, vec(2, 0, 0), PX),
                        grip_step(6, A)},
                       true, &start),
            milabot_v1_ErrorCode_ERROR_NONE);
  ASSERT_TRUE(rig.run_until_idle(60000));
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3, 4, 5, 6}));
  expect_joints_at(rig, stance(vec(2, 0, 0), 0.0f, vec(4, 0, 0), master::kPi, false));
  EXPECT_EQ(rig.interpreter_.pose().foot_a.x, 2);
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

// While a carrier opens over `drop` (x, y, z set): leg A's yaw joint stays still on the swing (its
// foot turns with the chain, which swivels on foot B's yaw joint), so its sole faces foot B, and
// the chain from there ends on foot B, still at (2 pitch, 0, 0) of the standard start.
void expect_hanging_from_foot_b(const Rig& rig, const master::Geometry& g, master::FootFrame* drop) {
  EXPECT_NEAR(rig.interpreter_.setpoint().q[master::kYawA], 0.0f, 1e-3f);
  drop->yaw = atan2f(-drop->y, 2 * g.pitch_m - drop->x);
  master::FootFrame fb;
  master::forward(g, *drop, rig.interpreter_.setpoint(), &fb);
  EXPECT_NEAR(fb.x, 2 * g.pitch_m, 2e-3f);
  EXPECT_NEAR(fb.y, 0.0f, 2e-3f);
  EXPECT_NEAR(fb.z, 0.0f, 2e-3f);
}

TEST(Interpreter, CarrierStompSyncAndHomeSteps) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  const master::JointVector q0 = stance(vec(0, 0, 0), 0.0f, vec(2, 0, 0), master::kPi, true);
  milabot_v1_Step pick = carrier_step(2, true, 2);
  pick.action.pick.has_feed = true;
  pick.action.pick.feed = vec(0, 0, 0);
  milabot_v1_Step place = carrier_step(3, false, 2);
  place.action.place.has_origin = true;
  place.action.place.origin = vec(0, -1, 0);
  ASSERT_EQ(rig.submit(3,
                       {release_step(1, A), pick, place, grip_step(4, A), release_step(5, B),
                        stomp_step(6, B), grip_step(7, B), sync_step(8, 42), home_step(9)},
                       true, &start),
            milabot_v1_ErrorCode_ERROR_NONE);
  // Leg A swings out over the cell, the carrier opens there, closes, and leg A comes back.
  master::Geometry g;
  int opened_over_cell = 0;
  float stomp_lowest = 1.0f;
  bus::GripperState prev = bus::GripperState::kClosed;
  for (int i = 0; i < 6000 && rig.interpreter_.state() != State::kWaitSync; ++i) {
    rig.tick();
    const bus::GripperState now = rig.carriers_[1].state();
    if (now == bus::GripperState::kOpening && prev != now) {
      // Where is foot A? Forward kinematics from the cell's drop point must land on foot B.
      const milabot_v1_Vec3i cell = opened_over_cell == 0 ? vec(0, 0, 0) : vec(0, -1, 0);
      master::FootFrame drop;
      drop.x = (static_cast<float>(cell.x) + 0.5f) * g.pitch_m;
      drop.y = (static_cast<float>(cell.y) + 0.5f) * g.pitch_m;
      drop.z = (static_cast<float>(cell.z) + 1.5f) * g.pitch_m;
      expect_hanging_from_foot_b(rig, g, &drop);
      ++opened_over_cell;
    }
    prev = now;
    if (rig.interpreter_.current_step_id() == 6) {
      stomp_lowest = fminf(stomp_lowest, rig.joints_[1].target());
    }
  }
  ASSERT_EQ(rig.interpreter_.state(), State::kWaitSync);
  EXPECT_EQ(opened_over_cell, 2);
  EXPECT_TRUE(rig.carriers_[1].physically_closed());
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(rig.count_events(milabot_v1_StepEventKind_STEP_WAITING_SYNC), 1);
  expect_joints_at(rig, q0);  // the excursions and the stomp came back to the stance
  // A release for another token does not free it; the right one does.
  const char* detail;
  rig.interpreter_.command(milabot_v1_CommandKind_COMMAND_SYNC_RELEASE, 41, &detail);
  rig.run_ms(200);
  EXPECT_EQ(rig.interpreter_.state(), State::kWaitSync);
  rig.interpreter_.command(milabot_v1_CommandKind_COMMAND_SYNC_RELEASE, 42, &detail);
  ASSERT_TRUE(rig.run_until_idle(20000));
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  expect_joints_at(rig, q0);
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

// A place that gives the block's size drops it over the centre of its footprint (here a vertex
// in y, between the block's two voxels) with the sole at its top; without a size, over the
// origin voxel, half a pitch above it, as before.
TEST(Interpreter, PlaceWithSizeAimsAtTheFootprintCentre) {
  struct Case {
    const char* name;
    milabot_v1_Vec3i size;
    float x, y, z;  // the expected drop point, in pitches
  };
  const Case cases[] = {{"no size", vec(0, 0, 0), -0.5f, -0.5f, 1.5f},
                        {"1x2x1", vec(1, 2, 1), -0.5f, 0.0f, 1.0f},
                        {"1x2x2", vec(1, 2, 2), -0.5f, 0.0f, 2.0f}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Rig rig;
    const milabot_v1_Pose start = standard_start();
    milabot_v1_Step place = carrier_step(2, false, 1);
    place.action.place.has_origin = true;
    place.action.place.origin = vec(-1, -1, 0);
    place.action.place.has_size = c.size.x != 0;
    place.action.place.size = c.size;
    ASSERT_EQ(rig.submit(4, {release_step(1, A), place, grip_step(3, A)}, true, &start),
              milabot_v1_ErrorCode_ERROR_NONE);
    master::Geometry g;
    int opened = 0;
    bus::GripperState prev = bus::GripperState::kClosed;
    for (int i = 0; i < 6000 && rig.interpreter_.state() != State::kIdle; ++i) {
      rig.tick();
      const bus::GripperState now = rig.carriers_[0].state();
      if (now == bus::GripperState::kOpening && prev != now) {
        master::FootFrame drop;  // forward kinematics from the drop point must land on foot B
        drop.x = c.x * g.pitch_m;
        drop.y = c.y * g.pitch_m;
        drop.z = c.z * g.pitch_m;
        expect_hanging_from_foot_b(rig, g, &drop);
        ++opened;
      }
      prev = now;
    }
    ASSERT_EQ(rig.interpreter_.state(), State::kIdle) << master::state_name(rig.interpreter_.state());
    EXPECT_EQ(opened, 1);
    EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3}));
    EXPECT_EQ(rig.monitor_.violations(), 0u);
  }
}

// Turns the same way about one anchored foot wind its yaw joint by a quarter turn each: the
// second needs +-pi there, beyond the joints' soft limits (2.8 rad). The master re-indexes the
// anchored foot in place before the release that frees the swing foot, only when needed.
struct TurnRun {
  float peak_yaw = 0.0f;       // largest |yaw target| seen
  int anchor_openings = 0;     // times foot A (the anchor) physically opened
  bool idle = false;
};

TurnRun run_turns(int turns) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  // Foot B circles foot A counter-clockwise: (2,0) -> (0,2) -> (-2,0) -> (0,-2) ...
  const milabot_v1_Vec3i spots[4] = {vec(2, 0, 0), vec(0, 2, 0), vec(-2, 0, 0), vec(0, -2, 0)};
  const milabot_v1_Heading headings[4] = {PX, PY, milabot_v1_Heading_HEADING_MINUS_X, MY};
  std::vector<milabot_v1_Step> steps;
  uint32_t id = 1;
  for (int t = 1; t <= turns; ++t) {
    steps.push_back(release_step(id++, B));
    steps.push_back(move_step(id++, milabot_v1_MoveKind_MOVE_TURN_LEFT, B, spots[t % 4],
                              headings[t % 4]));
    steps.push_back(grip_step(id++, B));
  }
  EXPECT_EQ(rig.submit(1, steps, true, &start), milabot_v1_ErrorCode_ERROR_NONE);
  TurnRun run;
  bool a_was_closed = true;
  for (int i = 0; i < 20000; ++i) {
    rig.tick();
    run.peak_yaw = fmaxf(run.peak_yaw, fabsf(rig.joints_[0].target()));
    run.peak_yaw = fmaxf(run.peak_yaw, fabsf(rig.joints_[4].target()));
    const bool a_closed = rig.feet_[0].physically_closed();
    if (a_was_closed && !a_closed) ++run.anchor_openings;
    a_was_closed = a_closed;
    if (rig.interpreter_.state() == State::kIdle || rig.interpreter_.state() == State::kFault) {
      break;
    }
  }
  run.idle = rig.interpreter_.state() == State::kIdle;
  EXPECT_EQ(rig.done_ids().size(), static_cast<size_t>(3 * turns));
  EXPECT_EQ(rig.monitor_.violations(), 0u);
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());
  const milabot_v1_Pose& p = rig.interpreter_.pose();
  EXPECT_EQ(p.foot_a.x, 0);
  EXPECT_EQ(p.foot_a.y, 0);
  EXPECT_EQ(p.foot_b.x, spots[turns % 4].x);
  EXPECT_EQ(p.foot_b.y, spots[turns % 4].y);
  return run;
}

TEST(Interpreter, ReindexesTheAnchoredFootBeforeASecondTurnTheSameWay) {
  const float limit = master::InterpreterParams().yaw_limit_rad;
  {
    SCOPED_TRACE("one turn: no re-index");
    const TurnRun r = run_turns(1);
    EXPECT_TRUE(r.idle);
    EXPECT_EQ(r.anchor_openings, 0);
    EXPECT_NEAR(r.peak_yaw, 0.5f * master::kPi, 1e-3f);
  }
  for (int turns = 2; turns <= 4; ++turns) {
    SCOPED_TRACE(turns);
    const TurnRun r = run_turns(turns);
    EXPECT_TRUE(r.idle);
    EXPECT_LE(r.peak_yaw, limit);
    EXPECT_GE(r.anchor_openings, 1);
    EXPECT_LE(r.anchor_openings, turns - 1);
  }
}

TEST(Interpreter, RefusesToOpenAFootWhileTheOtherIsNotClosed) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  ASSERT_EQ(rig.submit(1, {release_step(1, B), release_step(2, A)}, true, &start),
            milabot_v1_ErrorCode_ERROR_NONE);
  EXPECT_FALSE(rig.run_until_idle(20000));
  EXPECT_EQ(rig.interpreter_.state(), State::kFault);
  ASSERT_FALSE(rig.events.empty());
  EXPECT_EQ(rig.events.back().kind, milabot_v1_StepEventKind_STEP_FAILED);
  EXPECT_EQ(rig.events.back().step_id, 2u);
  EXPECT_EQ(rig.events.back().reason, milabot_v1_FailReason_FAIL_FOOT_RULE);
  rig.run_ms(1000);
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());  // held with both feet closed
  EXPECT_EQ(rig.feet_[0].opens_accepted(), 0u);
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

TEST(Interpreter, AFootThatSlipsOpenMakesTheOtherCloseAtOnce) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  ASSERT_EQ(rig.submit(1, {release_step(1, B)}, false, &start), milabot_v1_ErrorCode_ERROR_NONE);
  rig.run_ms(2000);
  ASSERT_EQ(rig.done_ids(), (std::vector<uint32_t>{1}));
  rig.monitor_.injected_slip = true;
  rig.feet_[0].slip_open();  // the anchored foot lets go
  rig.run_ms(50);
  EXPECT_EQ(rig.interpreter_.state(), State::kFault);
  EXPECT_EQ(rig.events.back().reason, milabot_v1_FailReason_FAIL_FOOT_RULE);
  rig.run_ms(500);
  EXPECT_TRUE(rig.feet_[1].physically_closed());
}

TEST(Interpreter, RealignsAfterAnInjectedBlockAndCompletes) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  ASSERT_EQ(rig.submit(1,
                       {release_step(1, B),
                        move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX),
                        grip_step(3, B)},
                       true, &start),
            milabot_v1_ErrorCode_ERROR_NONE);
  // Block the middle joint for a while once the move is under way.
  int ticks = 0;
  while (rig.interpreter_.state() != State::kMove && ticks++ < 2000) rig.tick();
  rig.run_ms(300);
  rig.joints_[2].set_blocked(true);
  for (int i = 0; i < 300 && rig.count_events(milabot_v1_StepEventKind_STEP_REALIGNING) == 0; ++i) {
    rig.tick();
  }
  ASSERT_EQ(rig.count_events(milabot_v1_StepEventKind_STEP_REALIGNING), 1);
  rig.joints_[2].set_blocked(false);
  ASSERT_TRUE(rig.run_until_idle(60000)) << master::state_name(rig.interpreter_.state());
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3}));
  expect_joints_at(rig, stance(vec(0, 0, 0), 0.0f, vec(4, 0, 0), master::kPi, true));
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

TEST(Interpreter, RealignmentIsBoundedThenFaultsAndHolds) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();  // for the jobs it must refuse afterwards
  rig.start_one_step_forward();
  rig.run_ms(300);
  rig.joints_[2].set_blocked(true);  // for good
  EXPECT_FALSE(rig.run_until_idle(120000));
  EXPECT_EQ(rig.interpreter_.state(), State::kFault);
  EXPECT_EQ(rig.count_events(milabot_v1_StepEventKind_STEP_REALIGNING), 3);
  EXPECT_EQ(rig.events.back().kind, milabot_v1_StepEventKind_STEP_FAILED);
  EXPECT_EQ(rig.events.back().reason, milabot_v1_FailReason_FAIL_TRACKING);
  EXPECT_EQ(rig.events.back().step_id, 2u);
  rig.run_ms(1000);
  // Hold the swing pose on the anchored foot; the swing foot, in the air, is NOT closed on
  // nothing (it would then report closed and let the anchored foot open): it stays open.
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_FALSE(rig.feet_[1].physically_closed());
  EXPECT_NE(rig.interpreter_.fault_bits() & Interpreter::kFaultTracking, 0u);
  EXPECT_NE(rig.interpreter_.fault_bits() & Interpreter::kFaultFootInAir, 0u);
  // A new job is refused until the fault is cleared on purpose.
  EXPECT_EQ(rig.submit(2, {grip_step(1, A)}, true, &start), milabot_v1_ErrorCode_ERROR_BAD_STATE);
  // Cleared (the joint freed): the foot held in the air goes back onto the seat it left, slowly,
  // grips there, and the robot is idle on its start stance, ready for a job.
  rig.joints_[2].set_blocked(false);
  const char* detail;
  EXPECT_EQ(rig.interpreter_.command(milabot_v1_CommandKind_COMMAND_CLEAR_FAULT, 0, &detail),
            milabot_v1_ErrorCode_ERROR_NONE);
  EXPECT_EQ(rig.interpreter_.state(), State::kRecover);
  EXPECT_TRUE(rig.run_until_idle(60000)) << master::state_name(rig.interpreter_.state());
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());
  EXPECT_EQ(rig.interpreter_.fault_bits(), 0u);
  expect_joints_at(rig, stance(vec(0, 0, 0), 0.0f, vec(2, 0, 0), master::kPi, true));
  EXPECT_EQ(rig.monitor_.violations(), 0u);
  EXPECT_EQ(rig.submit(2, {release_step(1, B), grip_step(2, B)}, true, &start),
            milabot_v1_ErrorCode_ERROR_NONE);
  EXPECT_TRUE(rig.run_until_idle(60000));
}

// The same failure before the swing foot has left its seat (a joint blocked from the start of
// the lift): the foot is within the seat tolerance of its patch, so the hold closes it there.
TEST(Interpreter, AFailureOnTheSeatClosesTheSwingFootWhereItGrips) {
  Rig rig;
  rig.start_one_step_forward();
  for (int j = 1; j <= 3; ++j) rig.joints_[j].set_blocked(true);  // the pitch joints cannot lift
  EXPECT_FALSE(rig.run_until_idle(120000));
  ASSERT_EQ(rig.interpreter_.state(), State::kFault);
  EXPECT_EQ(rig.events.back().reason, milabot_v1_FailReason_FAIL_TRACKING);
  rig.run_ms(1000);
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());
  EXPECT_EQ(rig.interpreter_.fault_bits() & Interpreter::kFaultFootInAir, 0u);
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

TEST(Interpreter, AVanishedOrRebootedModuleFaultsTheJob) {
  for (int variant = 0; variant < 2; ++variant) {
    SCOPED_TRACE(variant == 0 ? "vanished" : "rebooted");
    Rig rig;
    rig.start_one_step_forward();
    if (variant == 0) {
      rig.bus_.detach(0x13);
    } else {
      rig.bus_.reset(0x13);
    }
    EXPECT_FALSE(rig.run_until_idle(5000));
    EXPECT_EQ(rig.events.back().reason, milabot_v1_FailReason_FAIL_MODULE_LOST);
    EXPECT_NE(rig.interpreter_.fault_bits() & (1u << 3), 0u);
  }
}

TEST(Interpreter, RejectsBadChunksWithoutChangingAnything) {
  Rig rig;
  const milabot_v1_Pose start = standard_start();
  // No start pose on a first chunk; a step without action; ids not increasing.
  EXPECT_EQ(rig.submit(1, {grip_step(1, A)}, true, nullptr), milabot_v1_ErrorCode_ERROR_BAD_STEP);
  milabot_v1_Step empty = milabot_v1_Step_init_zero;
  empty.id = 1;
  EXPECT_EQ(rig.submit(1, {empty}, true, &start), milabot_v1_ErrorCode_ERROR_BAD_STEP);
  EXPECT_EQ(rig.submit(1, {grip_step(2, A), grip_step(2, A)}, true, &start),
            milabot_v1_ErrorCode_ERROR_OUT_OF_ORDER);
  EXPECT_EQ(rig.interpreter_.state(), State::kIdle);
  // Joints that do not match the start pose.
  const milabot_v1_Pose elsewhere = pose(vec(0, 0, 0), vec(4, 0, 0), PX, A);
  EXPECT_EQ(rig.submit(1, {grip_step(1, A)}, true, &elsewhere),
            milabot_v1_ErrorCode_ERROR_BAD_STATE);
  // A good first chunk, then a chunk of another job (busy) and a full window.
  ASSERT_EQ(rig.submit(1, {grip_step(1, A)}, false, &start), milabot_v1_ErrorCode_ERROR_NONE);
  EXPECT_EQ(rig.submit(2, {grip_step(2, A)}, false, &start), milabot_v1_ErrorCode_ERROR_BUSY);
  std::vector<milabot_v1_Step> many;
  for (uint32_t i = 0; i < 32; ++i) many.push_back(grip_step(10 + i, A));
  EXPECT_EQ(rig.submit(1, many, false), milabot_v1_ErrorCode_ERROR_NONE);
  many.clear();
  for (uint32_t i = 0; i < 32; ++i) many.push_back(grip_step(100 + i, A));
  EXPECT_EQ(rig.submit(1, many, false), milabot_v1_ErrorCode_ERROR_QUEUE_FULL);
  EXPECT_EQ(rig.interpreter_.queued_steps(), 33u);
  EXPECT_EQ(rig.interpreter_.last_queued_step_id(), 41u);
}

// Random programs (sound and unsound), random gripper timing, lying sensors and bus faults:
// the physical feet are never both open, and no foot accepts OPEN while the other is not closed.
TEST(Interpreter, RandomProgramsNeverBreakTheFootRule) {
  std::mt19937 rng(20240607);
  auto rnd = [&rng]() { return static_cast<uint32_t>(rng()); };
  int faulted = 0, completed = 0;
  for (int program = 0; program < 60; ++program) {
    Rig rig;
    for (auto& f : rig.feet_) f.travel_ms = 100 + rnd() % 500;
    if (rnd() % 4 == 0) rig.bus_.set_random_faults(0.02, rnd() | 1u);
    const milabot_v1_Pose start = standard_start();
    // Mostly sound programs (walking, excursions, stomps) with unsound steps mixed in.
    std::vector<milabot_v1_Step> steps;
    int ax = 0, bx = 2;
    int open = -1;  // -1 none, 0 A, 1 B (the program's own idea)
    for (uint32_t id = 1; id <= 12; ++id) {
      const bool sound = rnd() % 100 < 85;
      const uint32_t pick = rnd();
      if (!sound) {
        const milabot_v1_Foot f = pick % 2 ? A : B;
        switch (pick % 3) {
          case 0: steps.push_back(release_step(id, f)); break;
          case 1: steps.push_back(move_step(id, milabot_v1_MoveKind_MOVE_STEP_HALF, f,
                                            vec(ax + 3, 0, 0), PX)); break;
          default: steps.push_back(carrier_step(id, true, 1 + pick % 3)); break;
        }
        continue;
      }
      if (open < 0) {
        open = pick % 2 ? 0 : 1;
        steps.push_back(release_step(id, open == 0 ? A : B));
      } else if (open == 1) {
        if (pick % 3 == 0) {
          bx = ax + 2 + static_cast<int>(rnd() % 3);
          steps.push_back(move_step(id, milabot_v1_MoveKind_MOVE_STEP_HALF, B, vec(bx, 0, 0), PX));
        } else if (pick % 3 == 1) {
          steps.push_back(stomp_step(id, B));
        } else {
          steps.push_back(grip_step(id, B));
          open = -1;
        }
      } else {
        if (pick % 3 == 0) {
          milabot_v1_Step c = carrier_step(id, pick % 2 == 0, 1 + rnd() % 3);
          if (c.which_action == milabot_v1_Step_pick_tag) {
            c.action.pick.has_feed = true;
            c.action.pick.feed = vec(bx - 2, 0, 0);
          } else {
            c.action.place.has_origin = true;
            c.action.place.origin = vec(bx - 2, 0, 0);
          }
          steps.push_back(c);
        } else if (pick % 3 == 1) {
          ax = bx - 2 - static_cast<int>(rnd() % 3);
          steps.push_back(move_step(id, milabot_v1_MoveKind_MOVE_STEP_HALF, A, vec(ax, 0, 0), PX));
        } else {
          steps.push_back(grip_step(id, A));
          open = -1;
        }
      }
    }
    ASSERT_EQ(rig.submit(static_cast<uint32_t>(program + 1), steps, true, &start),
              milabot_v1_ErrorCode_ERROR_NONE);
    // Misreports: a foot claims CLOSED while it is still closing, or jams.
    const uint32_t trick = rnd() % 4;
    for (int t = 0; t < 12000; ++t) {
      if (trick == 1 && t == 150) rig.feet_[0].set_misreport(true, bus::GripperState::kClosing);
      if (trick == 2 && t == 100) rig.feet_[1].set_jam(true);
      if (trick == 3 && t % 97 == 0) rig.bus_.nack(0x20, 2);
      rig.tick();
      if (rig.interpreter_.state() == State::kIdle || rig.interpreter_.state() == State::kFault) {
        break;
      }
    }
    rig.run_ms(200);
    if (rig.interpreter_.state() == State::kFault) ++faulted;
    if (rig.interpreter_.state() == State::kIdle) ++completed;
    ASSERT_EQ(rig.monitor_.violations(), 0u) << "program " << program;
    EXPECT_FALSE(!rig.feet_[0].physically_closed() && !rig.feet_[1].physically_closed());
  }
  // The programs really exercised both outcomes.
  RecordProperty("faulted", faulted);
  RecordProperty("completed", completed);
  EXPECT_GT(faulted, 5);
  EXPECT_GT(completed, 3);
}

}  // namespace
}  // namespace test
}  // namespace milabot

namespace milabot {
namespace test {
namespace {

TEST(Interpreter, RefusesAJobWithAJointMissing) {
  Rig rig;
  rig.bus_.detach(0x12);
  for (int i = 0; i < 5; ++i) rig.tick();
  const milabot_v1_Pose start = standard_start();
  EXPECT_EQ(rig.submit(1, {grip_step(1, milabot_v1_Foot_FOOT_A)}, true, &start),
            milabot_v1_ErrorCode_ERROR_BAD_STATE);
  EXPECT_EQ(rig.interpreter_.state(), master::Interpreter::State::kIdle);
  EXPECT_NE(rig.interpreter_.fault_bits() & (1u << 2), 0u);
}

}  // namespace
}  // namespace test
}  // namespace milabot
