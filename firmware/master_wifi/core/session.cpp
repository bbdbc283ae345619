#include "session.h"

#include <pb_decode.h>
#include <pb_encode.h>
#include <string.h>

namespace milabot {
namespace master {

namespace {

const uint8_t kClientLabel[] = {'m', 'i', 'l', 'a', 'b', 'o', 't', '-', 'a', 'u', 't', 'h',
                                '-', 'v', '1'};
const uint8_t kRobotLabel[] = {'m', 'i', 'l', 'a', 'b', 'o', 't', '-', 'r', 'o', 'b', 'o',
                               't', '-', 'v', '1'};

void copy_text(char* out, size_t cap, const char* text) {
  size_t n = strlen(text);
  if (n >= cap) n = cap - 1;
  memcpy(out, text, n);
  out[n] = '\0';
}

}  // namespace

Session::Session(Interpreter& interpreter, Hmac& hmac, Random& random,
                 const ModuleList& modules, const SessionConfig& config)
    : interpreter_(interpreter), hmac_(hmac), random_(random), modules_(modules),
      config_(config) {
  memset(&rx_, 0, sizeof(rx_));
  memset(&tx_, 0, sizeof(tx_));
}

void Session::set_key(const uint8_t* key, size_t key_len) {
  config_.key = key;
  config_.key_len = key_len;
}

void Session::connect(Transport& transport, uint32_t now_ms) {
  transport_ = &transport;
  state_ = State::kChallenge;
  rx_expected_ = 1;
  tx_seq_ = 1;
  failures_ = 0;
  last_telemetry_ms_ = now_ms;
  send_hello();
}

void Session::disconnect() {
  transport_ = nullptr;
  state_ = State::kClosed;
  memset(nonce_, 0, sizeof(nonce_));
}

bool Session::send_envelope() {
  if (transport_ == nullptr) return false;
  tx_.seq = tx_seq_;
  pb_ostream_t out = pb_ostream_from_buffer(buffer_, sizeof(buffer_));
  if (!pb_encode(&out, milabot_v1_Envelope_fields, &tx_)) return false;
  ++tx_seq_;
  return transport_->send(buffer_, out.bytes_written);
}

void Session::send_hello() {
  random_.fill(nonce_, sizeof(nonce_));
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_hello_tag;
  milabot_v1_Hello& h = tx_.body.hello;
  copy_text(h.robot_id, sizeof(h.robot_id), config_.robot_id);
  h.firmware_version = config_.firmware_version;
  h.protocol_version = milabot_v1_ProtocolVersion_PROTOCOL_VERSION;
  h.modules_count = modules_.module_info(h.modules, 12);
  memcpy(h.nonce, nonce_, sizeof(nonce_));
  send_envelope();
}

void Session::send_error(milabot_v1_ErrorCode code, uint32_t ref_seq, const char* detail) {
  ++refused_;
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_error_tag;
  tx_.body.error.code = code;
  tx_.body.error.ref_seq = ref_seq;
  copy_text(tx_.body.error.detail, sizeof(tx_.body.error.detail), detail);
  send_envelope();
}

void Session::send_status(uint32_t ref_seq) {
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_status_tag;
  milabot_v1_Status& s = tx_.body.status;
  s.mode = interpreter_.mode();
  s.job_id = interpreter_.job_id();
  s.last_done_step_id = interpreter_.last_done_step_id();
  s.queued_steps = interpreter_.queued_steps();
  s.fault_bits = interpreter_.fault_bits();
  s.authenticated = authenticated();
  s.last_queued_step_id = interpreter_.last_queued_step_id();
  s.step_id = interpreter_.current_step_id();
  s.ref_seq = ref_seq;
  s.job_active = interpreter_.state() != Interpreter::State::kIdle;
  send_envelope();
}

void Session::send_step_event(const milabot_v1_StepEvent& event) {
  if (!authenticated()) return;
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_step_event_tag;
  tx_.body.step_event = event;
  send_envelope();
}

void Session::handle_auth(const milabot_v1_AuthResponse& auth, uint32_t seq) {
  (void)seq;
  uint8_t expected[kMacSize];
  const ByteSpan parts[3] = {{kClientLabel, sizeof(kClientLabel)},
                             {nonce_, sizeof(nonce_)},
                             {auth.client_nonce, sizeof(auth.client_nonce)}};
  const bool ok = config_.key_len > 0 &&
                  hmac_.sha256(config_.key, config_.key_len, parts, 3, expected) &&
                  mac_equal(expected, auth.mac, kMacSize);
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_auth_result_tag;
  if (ok) {
    const ByteSpan robot_parts[3] = {{kRobotLabel, sizeof(kRobotLabel)},
                                     {auth.client_nonce, sizeof(auth.client_nonce)},
                                     {nonce_, sizeof(nonce_)}};
    uint8_t mac[kMacSize];
    hmac_.sha256(config_.key, config_.key_len, robot_parts, 3, mac);
    tx_.body.auth_result.ok = true;
    memcpy(tx_.body.auth_result.mac, mac, kMacSize);
    state_ = State::kAuthenticated;
    memset(nonce_, 0, sizeof(nonce_));  // used up
    send_envelope();
    send_status(seq);  // where the job stands: the host resumes from here
    return;
  }
  ++refused_;
  ++failures_;
  tx_.body.auth_result.ok = false;
  send_envelope();
  if (failures_ >= config_.max_auth_failures) {
    if (transport_ != nullptr) transport_->close();
    disconnect();
    return;
  }
  send_hello();  // a fresh nonce: the failed one is never accepted again
}

void Session::handle_provision(const milabot_v1_Provision& request, uint32_t seq) {
  (void)seq;
  const char* detail = "";
  const bool ok = config_.provisioning->provision(request, &detail);
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_provision_result_tag;
  tx_.body.provision_result.ok = ok;
  copy_text(tx_.body.provision_result.detail, sizeof(tx_.body.provision_result.detail),
            ok ? "stored" : detail);
  if (!ok) ++refused_;
  send_envelope();
}

void Session::receive(const uint8_t* data, size_t n, uint32_t now_ms) {
  if (state_ == State::kClosed) return;
  if (n > kMaxMessageSize) {
    send_error(milabot_v1_ErrorCode_ERROR_OVERSIZED, 0, "message larger than the largest Envelope");
    return;
  }
  rx_ = milabot_v1_Envelope_init_zero;
  pb_istream_t in = pb_istream_from_buffer(data, n);
  if (n == 0 || !pb_decode(&in, milabot_v1_Envelope_fields, &rx_)) {
    send_error(milabot_v1_ErrorCode_ERROR_MALFORMED, 0, "not a decodable Envelope");
    return;
  }
  const uint32_t seq = rx_.seq;
  if (rx_.which_body == 0) {
    send_error(milabot_v1_ErrorCode_ERROR_MALFORMED, seq, "Envelope without a body");
    return;
  }
  if (seq != rx_expected_) {
    send_error(milabot_v1_ErrorCode_ERROR_OUT_OF_ORDER, seq, "seq is not last + 1");
    return;
  }
  ++rx_expected_;  // in order: the seq is used, whatever the content's fate
  const pb_size_t body = rx_.which_body;
  if (body == milabot_v1_Envelope_provision_tag) {
    if (config_.provisioning == nullptr) {
      send_error(milabot_v1_ErrorCode_ERROR_BAD_STATE, seq, "provisioning only over USB serial");
      return;
    }
    handle_provision(rx_.body.provision, seq);
    return;
  }
  if (state_ != State::kAuthenticated) {
    if (body != milabot_v1_Envelope_auth_response_tag) {
      send_error(milabot_v1_ErrorCode_ERROR_NOT_AUTHENTICATED, seq, "authenticate first");
      return;
    }
    handle_auth(rx_.body.auth_response, seq);
    return;
  }
  switch (body) {
    case milabot_v1_Envelope_auth_response_tag:
      send_error(milabot_v1_ErrorCode_ERROR_BAD_STATE, seq, "already authenticated");
      return;
    case milabot_v1_Envelope_job_tag: {
      const char* detail = "";
      const milabot_v1_ErrorCode code = interpreter_.accept_job(rx_.body.job, now_ms, &detail);
      if (code != milabot_v1_ErrorCode_ERROR_NONE) {
        send_error(code, seq, detail);
        return;
      }
      send_status(seq);  // the acknowledgement: queued steps, last queued id
      return;
    }
    case milabot_v1_Envelope_command_tag: {
      const milabot_v1_Command& c = rx_.body.command;
      if (c.kind != milabot_v1_CommandKind_COMMAND_STATUS) {
        const char* detail = "";
        const milabot_v1_ErrorCode code = interpreter_.command(c.kind, c.argument, &detail);
        if (code != milabot_v1_ErrorCode_ERROR_NONE) {
          send_error(code, seq, detail);
          return;
        }
      }
      send_status(seq);
      return;
    }
    case milabot_v1_Envelope_error_tag:
      // the host's complaint; never answered (no error ping-pong)
      return;
    default:
      send_error(milabot_v1_ErrorCode_ERROR_BAD_STATE, seq, "robot-to-host message");
      return;
  }
}

void Session::tick(uint32_t now_ms) {
  if (state_ != State::kAuthenticated) return;
  if (now_ms - last_telemetry_ms_ < config_.telemetry_period_ms) return;
  last_telemetry_ms_ = now_ms;
  tx_ = milabot_v1_Envelope_init_zero;
  tx_.which_body = milabot_v1_Envelope_telemetry_tag;
  interpreter_.fill_telemetry(&tx_.body.telemetry, now_ms);
  send_envelope();
}

void SessionHub::add(Session* session) {
  for (Session*& slot : sessions_) {
    if (slot == nullptr) {
      slot = session;
      return;
    }
  }
}

void SessionHub::update() {
  bool any = false;
  for (Session* s : sessions_) {
    if (s != nullptr && s->authenticated()) any = true;
  }
  if (any != connected_) {
    connected_ = any;
    interpreter_.set_connected(any);
  }
}

void SessionHub::on_step_event(const milabot_v1_StepEvent& event) {
  for (Session* s : sessions_) {
    if (s != nullptr) s->send_step_event(event);
  }
}

}  // namespace master
}  // namespace milabot
