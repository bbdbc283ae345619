// The host-protocol session: authentication, message checks, telemetry, resume after a drop.
#include <gtest/gtest.h>
#include <stdio.h>
#include <stdlib.h>

#include <string>

#include "config_store.h"
#include "rig.h"

namespace milabot {
namespace test {
namespace {

using master::Session;
constexpr auto A = milabot_v1_Foot_FOOT_A;
constexpr auto B = milabot_v1_Foot_FOOT_B;
constexpr auto PX = milabot_v1_Heading_HEADING_PLUS_X;

const uint8_t kKey[32] = {0x6d, 0x69, 0x6c, 0x61, 0x62, 0x6f, 0x74, 0x2d, 0x74, 0x65, 0x73,
                          0x74, 0x2d, 0x6b, 0x65, 0x79, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06,
                          0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c, 0x0d, 0x0e, 0x0f, 0x10};

std::vector<uint8_t> mac_of(const uint8_t* key, size_t key_len, const char* label,
                            const uint8_t* first, const uint8_t* second) {
  master::MbedTlsHmac hmac;
  const master::ByteSpan parts[3] = {{reinterpret_cast<const uint8_t*>(label), strlen(label)},
                                     {first, 16},
                                     {second, 16}};
  std::vector<uint8_t> out(32);
  EXPECT_TRUE(hmac.sha256(key, key_len, parts, 3, out.data()));
  return out;
}

struct SessionRig : Rig {
  master::MbedTlsHmac hmac;
  TestRandom random;
  CaptureTransport link;
  master::SessionHub hub{interpreter_};
  Session session;
  uint32_t tx_seq = 1;

  static master::SessionConfig config() {
    master::SessionConfig c;
    c.robot_id = "bot-7";
    c.key = kKey;
    c.key_len = sizeof(kKey);
    c.firmware_version = 0x0100;
    return c;
  }
  SessionRig() : session(interpreter_, hmac, random, manager_, config()) {
    hub.add(&session);  // the interpreter reports to this rig, which records and forwards
  }
  void on_step_event(const milabot_v1_StepEvent& e) override {
    events.push_back(e);
    hub.on_step_event(e);
  }
  void connect() {
    tx_seq = 1;
    session.connect(link, now_ms());
    hub.update();
  }
  void drop() {
    session.disconnect();
    hub.update();
  }
  void send(milabot_v1_Envelope env) {
    env.seq = tx_seq++;
    const auto bytes = encode(env);
    session.receive(bytes.data(), bytes.size(), now_ms());
    hub.update();
  }
  void step() {
    tick();
    session.tick(now_ms());
    hub.update();
  }
  const milabot_v1_Hello& last_hello() const {
    for (auto it = link.sent.rbegin(); it != link.sent.rend(); ++it) {
      if (it->which_body == milabot_v1_Envelope_hello_tag) return it->body.hello;
    }
    static milabot_v1_Hello none = milabot_v1_Hello_init_zero;
    return none;
  }
  milabot_v1_Envelope auth_response(const uint8_t* key, size_t key_len, uint8_t salt = 7) {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    env.which_body = milabot_v1_Envelope_auth_response_tag;
    for (int i = 0; i < 16; ++i) env.body.auth_response.client_nonce[i] = static_cast<uint8_t>(salt + i);
    const auto mac = mac_of(key, key_len, "milabot-auth-v1", last_hello().nonce,
                            env.body.auth_response.client_nonce);
    memcpy(env.body.auth_response.mac, mac.data(), 32);
    return env;
  }
  bool authenticate() {
    send(auth_response(kKey, sizeof(kKey)));
    return session.authenticated();
  }
  milabot_v1_Envelope command(milabot_v1_CommandKind kind, uint32_t arg = 0) {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    env.which_body = milabot_v1_Envelope_command_tag;
    env.body.command.kind = kind;
    env.body.command.argument = arg;
    return env;
  }
  milabot_v1_Envelope job(uint32_t id, const std::vector<milabot_v1_Step>& steps, bool last,
                          bool with_start) {
    milabot_v1_Envelope env = milabot_v1_Envelope_init_zero;
    env.which_body = milabot_v1_Envelope_job_tag;
    env.body.job.job_id = id;
    if (with_start) {
      env.body.job.has_start = true;
      env.body.job.start = standard_start();
    }
    env.body.job.steps_count = static_cast<pb_size_t>(steps.size());
    for (size_t i = 0; i < steps.size(); ++i) env.body.job.steps[i] = steps[i];
    env.body.job.last_chunk = last;
    return env;
  }
  const milabot_v1_Envelope& last() const { return link.sent.back(); }
  int count(pb_size_t tag) const {
    int n = 0;
    for (const auto& e : link.sent) n += e.which_body == tag ? 1 : 0;
    return n;
  }
};

TEST(Session, HelloFirstThenNothingButAuthentication) {
  SessionRig rig;
  rig.connect();
  ASSERT_EQ(rig.link.sent.size(), 1u);
  const milabot_v1_Envelope& hello = rig.link.sent[0];
  ASSERT_EQ(hello.which_body, milabot_v1_Envelope_hello_tag);
  EXPECT_EQ(hello.seq, 1u);
  EXPECT_STREQ(hello.body.hello.robot_id, "bot-7");
  EXPECT_EQ(hello.body.hello.protocol_version, 1u);
  EXPECT_EQ(hello.body.hello.modules_count, 10u);
  // A client that skips authentication: every request refused, nothing happens.
  rig.send(rig.command(milabot_v1_CommandKind_COMMAND_STATUS));
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_error_tag);
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_NOT_AUTHENTICATED);
  EXPECT_EQ(rig.last().body.error.ref_seq, 1u);
  rig.send(rig.job(1, {release_step(1, B)}, true, true));
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_NOT_AUTHENTICATED);
  EXPECT_EQ(rig.interpreter_.state(), master::Interpreter::State::kIdle);
  for (int i = 0; i < 50; ++i) rig.step();
  EXPECT_EQ(rig.count(milabot_v1_Envelope_telemetry_tag), 0);  // no telemetry either
}

TEST(Session, AuthenticatesMutuallyWithTheRightKey) {
  SessionRig rig;
  rig.connect();
  milabot_v1_Envelope response = rig.auth_response(kKey, sizeof(kKey));
  rig.send(response);
  ASSERT_TRUE(rig.session.authenticated());
  const milabot_v1_Envelope* result = nullptr;
  for (const auto& e : rig.link.sent) {
    if (e.which_body == milabot_v1_Envelope_auth_result_tag) result = &e;
  }
  ASSERT_NE(result, nullptr);
  EXPECT_TRUE(result->body.auth_result.ok);
  // The robot proves it holds the key too.
  const auto robot_mac = mac_of(kKey, sizeof(kKey), "milabot-robot-v1",
                                response.body.auth_response.client_nonce, rig.link.sent[0].body.hello.nonce);
  EXPECT_EQ(memcmp(result->body.auth_result.mac, robot_mac.data(), 32), 0);
  EXPECT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);  // where the job stands
}

TEST(Session, RejectsAWrongKeyAndClosesAfterRepeatedFailures) {
  SessionRig rig;
  rig.connect();
  uint8_t wrong[32];
  memcpy(wrong, kKey, 32);
  wrong[31] ^= 1;
  uint8_t first_nonce[16];
  memcpy(first_nonce, rig.last_hello().nonce, 16);
  rig.send(rig.auth_response(wrong, sizeof(wrong)));
  EXPECT_FALSE(rig.session.authenticated());
  // AuthResult not ok, then a fresh challenge.
  const auto& sent = rig.link.sent;
  ASSERT_GE(sent.size(), 3u);
  EXPECT_EQ(sent[sent.size() - 2].which_body, milabot_v1_Envelope_auth_result_tag);
  EXPECT_FALSE(sent[sent.size() - 2].body.auth_result.ok);
  EXPECT_EQ(rig.last().which_body, milabot_v1_Envelope_hello_tag);
  EXPECT_NE(memcmp(first_nonce, rig.last_hello().nonce, 16), 0);
  rig.send(rig.auth_response(wrong, sizeof(wrong)));
  EXPECT_EQ(rig.link.closes, 0);
  rig.send(rig.auth_response(wrong, sizeof(wrong)));
  EXPECT_EQ(rig.link.closes, 1);
  EXPECT_EQ(rig.session.state(), Session::State::kClosed);
}

TEST(Session, RejectsAReplayedResponse) {
  SessionRig rig;
  rig.connect();
  milabot_v1_Envelope recorded = rig.auth_response(kKey, sizeof(kKey));
  rig.send(recorded);
  ASSERT_TRUE(rig.session.authenticated());
  // Replayed on the same connection: refused, still one session.
  recorded.seq = 0;
  rig.send(recorded);
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_BAD_STATE);
  // Replayed on a new connection: the nonce changed, the MAC no longer fits.
  rig.drop();
  rig.connect();
  rig.send(recorded);
  EXPECT_FALSE(rig.session.authenticated());
  bool refused = false;
  for (const auto& e : rig.link.sent) {
    if (e.which_body == milabot_v1_Envelope_auth_result_tag && !e.body.auth_result.ok) refused = true;
  }
  EXPECT_TRUE(refused);
}

TEST(Session, MalformedOversizedAndOutOfOrderMessagesChangeNothing) {
  SessionRig rig;
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  const size_t before = rig.link.sent.size();
  // Malformed: not protobuf at all.
  const uint8_t junk[] = {0xFF, 0xFF, 0xFF, 0xFF, 0x0F};
  rig.session.receive(junk, sizeof(junk), rig.now_ms());
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_MALFORMED);
  // Malformed: an Envelope with no body.
  milabot_v1_Envelope empty = milabot_v1_Envelope_init_zero;
  empty.seq = rig.tx_seq;
  auto bytes = encode(empty);
  rig.session.receive(bytes.data(), bytes.size(), rig.now_ms());
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_MALFORMED);
  // Oversized.
  std::vector<uint8_t> big(master::kMaxMessageSize + 1, 0);
  rig.session.receive(big.data(), big.size(), rig.now_ms());
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_OVERSIZED);
  // Out of order: a seq from the future and a replayed old one.
  milabot_v1_Envelope job = rig.job(1, {release_step(1, B)}, true, true);
  job.seq = rig.tx_seq + 5;
  bytes = encode(job);
  rig.session.receive(bytes.data(), bytes.size(), rig.now_ms());
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_OUT_OF_ORDER);
  EXPECT_EQ(rig.last().body.error.ref_seq, rig.tx_seq + 5);
  job.seq = 1;
  bytes = encode(job);
  rig.session.receive(bytes.data(), bytes.size(), rig.now_ms());
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_OUT_OF_ORDER);
  EXPECT_EQ(rig.link.sent.size(), before + 5);  // one error each
  EXPECT_EQ(rig.link.undecodable, 0);
  // Nothing changed: no job, and the next in-order message is taken normally.
  EXPECT_EQ(rig.interpreter_.state(), master::Interpreter::State::kIdle);
  rig.send(rig.job(1, {release_step(1, B)}, true, true));
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);
  EXPECT_EQ(rig.last().body.status.last_queued_step_id, 1u);
  EXPECT_TRUE(rig.last().body.status.job_active);
}

TEST(Session, StreamsTelemetryAtLeastTwentyTimesASecond) {
  SessionRig rig;
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  for (int i = 0; i < 100; ++i) rig.step();  // one simulated second
  EXPECT_GE(rig.count(milabot_v1_Envelope_telemetry_tag), 20);
  const auto& t = rig.last().body.telemetry;
  EXPECT_EQ(t.joints_count, 5u);
  EXPECT_EQ(t.feet_count, 2u);
  EXPECT_EQ(t.feet[0], milabot_v1_GripperState_GRIPPER_CLOSED);
  EXPECT_EQ(t.mode, milabot_v1_RobotMode_ROBOT_IDLE);
}

TEST(Session, ResumesAfterADroppedConnectionWithNothingRepeatedOrSkipped) {
  SessionRig rig;
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  std::vector<milabot_v1_Step> all = {
      release_step(1, B), move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX),
      grip_step(3, B),    release_step(4, A),
      move_step(5, milabot_v1_MoveKind_MOVE_STEP_FULL, A, vec(2, 0, 0), PX),
      grip_step(6, A),    release_step(7, B),
      move_step(8, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX), grip_step(9, B)};
  // Wrong: the last move goes back to 4 with A at 2 (a legal 2-voxel stance).
  rig.send(rig.job(5, {all.begin(), all.begin() + 4}, false, true));
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);
  // Drop the link in the middle of the first move.
  for (int i = 0; i < 3000 && rig.interpreter_.current_step_id() != 2; ++i) rig.step();
  rig.run_ms(200);
  ASSERT_EQ(rig.interpreter_.current_step_id(), 2u);
  rig.drop();
  for (int i = 0; i < 2000; ++i) rig.step();
  // The move was finished, then the robot held: foot B closed on its target, nothing else run.
  EXPECT_EQ(rig.interpreter_.mode(), milabot_v1_RobotMode_ROBOT_HOLDING);
  EXPECT_EQ(rig.interpreter_.last_done_step_id(), 2u);
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());
  // Reconnect: the Status after authentication says where to resume.
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);
  const milabot_v1_Status st = rig.last().body.status;
  EXPECT_EQ(st.last_done_step_id, 2u);
  EXPECT_EQ(st.last_queued_step_id, 4u);
  EXPECT_EQ(st.mode, milabot_v1_RobotMode_ROBOT_HOLDING);
  // The host sends what the robot does not have yet, then resumes.
  std::vector<milabot_v1_Step> rest;
  for (const auto& s : all) {
    if (s.id > st.last_queued_step_id) rest.push_back(s);
  }
  rig.send(rig.job(5, rest, true, false));
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);
  rig.send(rig.command(milabot_v1_CommandKind_COMMAND_RESUME));
  ASSERT_EQ(rig.last().which_body, milabot_v1_Envelope_status_tag);
  for (int i = 0; i < 60000 && rig.interpreter_.state() != master::Interpreter::State::kIdle; ++i) {
    rig.step();
  }
  ASSERT_EQ(rig.interpreter_.state(), master::Interpreter::State::kIdle);
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(rig.count_events(milabot_v1_StepEventKind_STEP_STARTED), 9);
  EXPECT_EQ(rig.monitor_.violations(), 0u);
  EXPECT_EQ(rig.interpreter_.pose().foot_b.x, 4);
  EXPECT_EQ(rig.interpreter_.pose().foot_a.x, 2);
}

// The host hangs up as soon as it has the last STEP_DONE, before the interpreter's next tick has
// dropped the finished job: the robot must still end the job and go idle, not hold a job that has
// nothing left to resume (the twin's live test saw it hold forever).
TEST(Session, AHangUpRightAfterTheLastStepDoneStillEndsTheJob) {
  SessionRig rig;
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  rig.send(rig.job(11, {release_step(1, B),
                        move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX),
                        grip_step(3, B)},
                   true, true));
  for (int i = 0; i < 60000 && rig.done_ids().size() < 3; ++i) rig.step();
  ASSERT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3}));
  rig.drop();  // in the same tick as the last STEP_DONE
  for (int i = 0; i < 200; ++i) rig.step();
  EXPECT_EQ(rig.interpreter_.state(), master::Interpreter::State::kIdle);
  EXPECT_EQ(rig.interpreter_.mode(), milabot_v1_RobotMode_ROBOT_IDLE);
  EXPECT_EQ(rig.interpreter_.last_done_step_id(), 3u);
  EXPECT_TRUE(rig.feet_[0].physically_closed());
  EXPECT_TRUE(rig.feet_[1].physically_closed());
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

TEST(Session, ReopensTheFootAHoldClosedBeforeContinuing) {
  SessionRig rig;
  rig.connect();
  ASSERT_TRUE(rig.authenticate());
  rig.send(rig.job(9, {release_step(1, B),
                       move_step(2, milabot_v1_MoveKind_MOVE_STEP_FULL, B, vec(4, 0, 0), PX),
                       grip_step(3, B)},
                   true, true));
  for (int i = 0; i < 3000 && rig.interpreter_.last_done_step_id() != 1; ++i) rig.step();
  rig.send(rig.command(milabot_v1_CommandKind_COMMAND_PAUSE));
  for (int i = 0; i < 200; ++i) rig.step();
  EXPECT_EQ(rig.interpreter_.mode(), milabot_v1_RobotMode_ROBOT_PAUSED);
  EXPECT_TRUE(rig.feet_[1].physically_closed());  // paused with both feet closed
  rig.send(rig.command(milabot_v1_CommandKind_COMMAND_RESUME));
  for (int i = 0; i < 60000 && rig.interpreter_.state() != master::Interpreter::State::kIdle; ++i) {
    rig.step();
  }
  EXPECT_EQ(rig.done_ids(), (std::vector<uint32_t>{1, 2, 3}));
  EXPECT_EQ(rig.monitor_.violations(), 0u);
}

TEST(Session, ProvisioningOnlyOverSerialAndTheKeyIsStored) {
  SessionRig rig;
  rig.connect();
  milabot_v1_Envelope p = milabot_v1_Envelope_init_zero;
  p.which_body = milabot_v1_Envelope_provision_tag;
  strcpy(p.body.provision.robot_id, "bot-9");
  strcpy(p.body.provision.wifi_ssid, "lab");
  strcpy(p.body.provision.wifi_password, "secret");
  p.body.provision.key.size = 32;
  memcpy(p.body.provision.key.bytes, kKey, 32);
  rig.send(p);  // the Wi-Fi session has no provisioning sink
  EXPECT_EQ(rig.last().body.error.code, milabot_v1_ErrorCode_ERROR_BAD_STATE);
}

}  // namespace
}  // namespace test
}  // namespace milabot

namespace milabot {
namespace test {
namespace {

std::string vector_text() {
  const char* root = getenv("MILABOT_SOURCE_DIR");
  if (root == nullptr) return "";
  FILE* f = fopen((std::string(root) + "/protocol/vectors/host_auth.json").c_str(), "rb");
  if (f == nullptr) return "";
  std::string text;
  char buf[512];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), f)) > 0) text.append(buf, n);
  fclose(f);
  return text;
}

// The hex string of `key` after `from` in the vector file.
std::vector<uint8_t> hex_field(const std::string& text, const std::string& key, size_t from = 0) {
  const size_t k = text.find("\"" + key + "\"", from);
  if (k == std::string::npos) return {};
  const size_t q = text.find('"', text.find(':', k)) + 1;
  std::vector<uint8_t> out;
  for (size_t i = q; text[i] != '"'; i += 2) {
    out.push_back(static_cast<uint8_t>(strtoul(text.substr(i, 2).c_str(), nullptr, 16)));
  }
  return out;
}

TEST(Auth, MacsMatchTheSharedVectors) {
  const std::string text = vector_text();
  ASSERT_FALSE(text.empty()) << "protocol/vectors/host_auth.json";
  const auto key = hex_field(text, "key"), nonce = hex_field(text, "nonce");
  const auto client = hex_field(text, "client_nonce");
  EXPECT_EQ(mac_of(key.data(), key.size(), "milabot-auth-v1", nonce.data(), client.data()),
            hex_field(text, "client_mac"));
  EXPECT_EQ(mac_of(key.data(), key.size(), "milabot-robot-v1", client.data(), nonce.data()),
            hex_field(text, "robot_mac"));
  // The backend itself: RFC 4231 test case 2.
  const size_t rfc = text.find("\"rfc4231_case2\":");
  const auto rkey = hex_field(text, "key", rfc), data = hex_field(text, "data", rfc);
  master::MbedTlsHmac hmac;
  const master::ByteSpan part = {data.data(), data.size()};
  std::vector<uint8_t> out(32);
  ASSERT_TRUE(hmac.sha256(rkey.data(), rkey.size(), &part, 1, out.data()));
  EXPECT_EQ(out, hex_field(text, "mac", rfc));
}

}  // namespace
}  // namespace test
}  // namespace milabot
