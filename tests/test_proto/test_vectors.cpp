// The robot's side of the shared vectors: nanopb decodes every binary vector into exactly the
// values its JSON form holds, re-encodes it to the same bytes, and refuses every vector that is
// over a static limit of milabot.options.
#include <gtest/gtest.h>

#include <set>

#include "milabot.pb.h"
#include "vectors.h"

namespace milabot_test {
namespace {

TEST(ProtoVectors, IndexCoversEveryEnvelopeBodyAndSeveralPrograms) {
  std::set<std::string> bodies;
  int programs = 0;
  for (const Vector& v : step_vectors()) {
    if (!v.accept) continue;
    if (v.type == "milabot.v1.StepProgram") ++programs;
    if (v.type != "milabot.v1.Envelope") continue;
    for (const auto& m : v.json.members)
      if (m.first != "seq") bodies.insert(m.first);
  }
  std::set<std::string> all;  // every member of Envelope.body, from the generated code
  for (const FieldInfo& f : find_message("milabot.v1.Envelope")->fields)
    if (f.oneof) all.insert(json_name(f.name));
  EXPECT_GE(all.size(), 9u);
  EXPECT_EQ(bodies, all);
  EXPECT_GE(programs, 4);
}

TEST(ProtoVectors, DecodeMatchesJsonAndReencodesByteExact) {
  for (const Vector& v : step_vectors()) {
    if (!v.accept) continue;
    SCOPED_TRACE(v.name);
    auto msg = message_buffer(*v.info);
    std::string error;
    ASSERT_TRUE(decode(*v.info, v.binary.data(), v.binary.size(), msg.get(), &error)) << error;
    std::vector<std::string> diffs;
    compare(v.json, v.info->desc, msg.get(), v.name, &diffs);
    for (const auto& d : diffs) ADD_FAILURE() << d;
    std::vector<uint8_t> again;
    ASSERT_TRUE(encode(*v.info, msg.get(), &again));
    EXPECT_EQ(again, v.binary) << "re-encoded " << again.size() << " bytes, vector has " << v.binary.size();
    EXPECT_LE(v.binary.size(), v.info->max_encoded_size);
  }
}

TEST(ProtoVectors, OverLimitVectorsAreRefused) {
  int refused = 0;
  for (const Vector& v : step_vectors()) {
    if (v.accept) continue;
    SCOPED_TRACE(v.name);
    auto msg = message_buffer(*v.info);
    std::string error;
    EXPECT_FALSE(decode(*v.info, v.binary.data(), v.binary.size(), msg.get(), &error));
    EXPECT_FALSE(error.empty());
    ++refused;
  }
  EXPECT_GE(refused, 5);
}

TEST(ProtoVectors, ComparisonNoticesADifference) {
  // The comparator must not be vacuous: change one decoded value and it reports it.
  for (const Vector& v : step_vectors()) {
    if (v.name != "envelope_telemetry") continue;
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    ASSERT_TRUE(decode(*v.info, v.binary.data(), v.binary.size(), &env, nullptr));
    ASSERT_EQ(env.which_body, milabot_v1_Envelope_telemetry_tag);
    env.body.telemetry.joints[1].velocity_rad_s += 1e-6f;
    env.body.telemetry.feet[1] = milabot_v1_GripperState_GRIPPER_JAMMED;
    std::vector<std::string> diffs;
    compare(v.json, v.info->desc, &env, v.name, &diffs);
    EXPECT_EQ(diffs.size(), 2u);
    return;
  }
  FAIL() << "envelope_telemetry vector missing";
}

TEST(ProtoVectors, JobChunkHoldsAtMostThirtyTwoSteps) {
  milabot_v1_Job job = milabot_v1_Job_init_zero;
  EXPECT_EQ(sizeof(job.steps) / sizeof(job.steps[0]), 32u);
  milabot_v1_StepProgram program = milabot_v1_StepProgram_init_zero;
  EXPECT_EQ(sizeof(program.steps) / sizeof(program.steps[0]), 64u);
  // A whole Envelope always fits one USB-serial frame (protocol/src/milabot/serial/frame.h).
  EXPECT_LE(milabot_v1_Envelope_size, 4096);
}

TEST(ProtoVectors, EnumNamesComeFromTheSchema) {
  int32_t value = -1;
  ASSERT_TRUE(enum_value("MOVE_TURN_CLIMB_DOWN", &value));
  EXPECT_EQ(value, milabot_v1_MoveKind_MOVE_TURN_CLIMB_DOWN);
  ASSERT_TRUE(enum_value("HEADING_PLUS_X", &value));
  EXPECT_EQ(value, 0);
  EXPECT_FALSE(enum_value("MOVE_SIDEWAYS", &value));
  EXPECT_EQ(json_name("last_done_step_id"), "lastDoneStepId");
  EXPECT_EQ(json_name("velocity_rad_s"), "velocityRadS");
}

}  // namespace
}  // namespace milabot_test
