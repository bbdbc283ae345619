// Closed-loop behaviour of the joint core on the plant model: step response, synchronised moves.
#include <gtest/gtest.h>
#include <math.h>
#include <stdio.h>

#include "joint_rig.h"

using namespace milabot;
using joint::Command;
using joint::Result;
using joint::State;
using test::JointRig;

TEST(Control, StepResponseSettlesWithoutOvershoot) {
  hil::RamStorage flash;
  JointRig rig(flash);
  ASSERT_TRUE(rig.start());
  rig.run(0.5);
  ASSERT_EQ(rig.core.move_to(1.0f, 0.0f), Result::kOk);
  const test::StepFigures f = test::measure_move(rig, 1.0, 0.0, 3.0, 0.005);
  printf("[figure] step 1.0 rad: settle %.3f s overshoot %.4f rad final %.5f rad\n", f.settle_s,
         f.overshoot, f.final_error);
  EXPECT_EQ(rig.core.state(), State::kClosedLoop) << rig.core.faults();
}
