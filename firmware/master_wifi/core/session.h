// One host connection (docs/host-protocol.md): Envelope framing, sequence numbers,
// authentication, and the dispatch of jobs and commands to the interpreter.
//
// Session states and transitions:
//   kClosed   --connect()-->  kChallenge (Hello with a fresh 16-byte nonce sent)
//   kChallenge --AuthResponse with the right MAC--> kAuthenticated (AuthResult ok + Status)
//   kChallenge --wrong MAC--> kChallenge (AuthResult not ok, a NEW nonce in a new Hello: every
//                nonce answers one attempt, so a recorded response never works twice);
//                after max_auth_failures the transport is asked to close
//   any       --disconnect()--> kClosed (the interpreter finishes its step and holds)
// Every received message goes through, in order: size (ERROR_OVERSIZED), decode and body
// (ERROR_MALFORMED), seq == last + 1 (ERROR_OUT_OF_ORDER), authentication (only AuthResponse
// before it: ERROR_NOT_AUTHENTICATED), then its handler. A refused message changes nothing and
// is answered with one Error naming its seq; the expected seq advances only past a message that
// decoded and was in order (oversized, malformed and out-of-order ones leave it unchanged).
#ifndef MILABOT_MASTER_SESSION_H
#define MILABOT_MASTER_SESSION_H

#include <stddef.h>
#include <stdint.h>

#include "hmac.h"
#include "interpreter.h"
#include "milabot.pb.h"

namespace milabot {
namespace master {

constexpr size_t kMaxMessageSize = milabot_v1_Envelope_size;
constexpr size_t kNonceSize = 16;

class Transport {
 public:
  // Sends one whole message (a binary WebSocket message or one serial frame).
  virtual bool send(const uint8_t* data, size_t n) = 0;
  // Asks the board to drop this client (repeated authentication failures).
  virtual void close() = 0;

 protected:
  ~Transport() = default;
};

class ModuleList {
 public:
  // Fills up to `max` module descriptions (for Hello); returns how many.
  virtual uint8_t module_info(milabot_v1_ModuleInfo* out, uint8_t max) const = 0;

 protected:
  ~ModuleList() = default;
};

class ProvisionSink {
 public:
  // Stores credentials, key and calibration; false with a one-line reason on refusal.
  virtual bool provision(const milabot_v1_Provision& request, const char** detail) = 0;

 protected:
  ~ProvisionSink() = default;
};

struct SessionConfig {
  const char* robot_id = "milabot";
  const uint8_t* key = nullptr;  // pre-shared key from non-volatile storage (never in source)
  size_t key_len = 0;            // 0: not provisioned, every authentication fails
  uint32_t firmware_version = 0;
  uint32_t telemetry_period_ms = 40;  // 25 Hz
  uint8_t max_auth_failures = 3;
  ProvisionSink* provisioning = nullptr;  // set on the USB serial session only
};

class Session {
 public:
  enum class State : uint8_t { kClosed, kChallenge, kAuthenticated };

  Session(Interpreter& interpreter, Hmac& hmac, Random& random, const ModuleList& modules,
          const SessionConfig& config);

  void connect(Transport& transport, uint32_t now_ms);
  void disconnect();
  void receive(const uint8_t* data, size_t n, uint32_t now_ms);
  // Telemetry at the configured period while authenticated.
  void tick(uint32_t now_ms);
  void send_step_event(const milabot_v1_StepEvent& event);
  // New key (after provisioning): the next connection authenticates with it.
  void set_key(const uint8_t* key, size_t key_len);

  State state() const { return state_; }
  bool authenticated() const { return state_ == State::kAuthenticated; }
  uint32_t messages_refused() const { return refused_; }

 private:
  void send_hello();
  void send_error(milabot_v1_ErrorCode code, uint32_t ref_seq, const char* detail);
  void send_status(uint32_t ref_seq);
  bool send_envelope();
  void handle_auth(const milabot_v1_AuthResponse& auth, uint32_t seq);
  void handle_provision(const milabot_v1_Provision& request, uint32_t seq);

  Interpreter& interpreter_;
  Hmac& hmac_;
  Random& random_;
  const ModuleList& modules_;
  SessionConfig config_;
  Transport* transport_ = nullptr;
  State state_ = State::kClosed;
  uint8_t nonce_[kNonceSize] = {};
  uint32_t rx_expected_ = 1;
  uint32_t tx_seq_ = 1;
  uint8_t failures_ = 0;
  uint32_t last_telemetry_ms_ = 0;
  uint32_t refused_ = 0;
  milabot_v1_Envelope rx_;
  milabot_v1_Envelope tx_;
  uint8_t buffer_[kMaxMessageSize];
};

// Fans the interpreter's step events out to every session, and tells the interpreter whether an
// authenticated host is still there (Wi-Fi and USB serial sessions share one robot).
class SessionHub final : public StepEventSink {
 public:
  explicit SessionHub(Interpreter& interpreter) : interpreter_(interpreter) {}
  void add(Session* session);
  // Call after any connect, disconnect or authentication change (the board does it every loop).
  void update();
  void on_step_event(const milabot_v1_StepEvent& event) override;

 private:
  Interpreter& interpreter_;
  Session* sessions_[2] = {nullptr, nullptr};
  bool connected_ = false;
};

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_SESSION_H
