// The step interpreter: runs a job (a queue of steps, docs/steps.md) on the modules, one step at a
// time, with the safety rules in firmware.
//
// States (State below) and transitions:
//   kIdle       --accept_job(first chunk)-->  kSettleStart (joints eased onto the start stance)
//   kSettleStart --settled--> kReady         --queue empty, last chunk seen--> kIdle (job done)
//   kReady      --step queued--> one of the step states:
//       kGrip (foot closing), kRelease (foot opening), kMove (swing segments),
//       kSettle (end of a segment, waiting for the joints to arrive), kCarrier (pick/place),
//       kWaitSync, kHome; pick/place are excursions: kMove (leg A out over the cell) ->
//       kCarrier (open, dwell, close) -> kMove (back onto foot A's place) -> done
//     each --step done--> kReady (STEP_DONE event) or --failure--> kFault (STEP_FAILED event)
//   kMove/kSettle --tracking fault or deviation--> kRealignBack (to the segment's start, slow)
//     --arrived--> kMove (same segment, slow) ... at most max_realign_attempts, then kFault
//   any step state --pause / connection lost / abort requested--> finishes the step, then
//     kHolding (both feet commanded closed; PAUSED, HOLDING or, after abort, kIdle)
//   kHolding --resume--> kReopen (re-opens the foot the hold closed, foot rule checked) --> kReady
//   kFault   --CLEAR_FAULT--> kIdle (job dropped; latched faults cleared on purpose); with a free
//     foot held open in the air (kFaultFootInAir): kMove (back onto the seat it left, slowly,
//     realigning as a swing does) -> kRecover (close it, wait for CLOSED) -> kIdle
//   kRelease of foot X, when the next queued Move of X would wind the other foot Y's yaw joint
//     past yaw_limit_rad: first kReindex (open Y, X reporting closed) -> kMove (lift Y, turn its
//     yaw joint back a quarter or half turn, lower it on the same patch) -> kReindex (close Y,
//     wait for CLOSED) -> then the release of X as usual (the patch is symmetric under quarter
//     turns, so the lattice pose does not change)
//
// Safety rules, checked here and again in the bus manager:
//   * a foot is opened only when the other foot REPORTS closed (fresh from its module) and is
//     commanded closed; so both feet are never open;
//   * while a foot is open, the other must keep reporting closed; if not (slip, reset, lost
//     module), the open foot is closed at once and the robot faults;
//   * on any doubt (fault, lost module, lost connection, pause) the robot holds with both feet
//     closed and its joints where they are.
#ifndef MILABOT_MASTER_INTERPRETER_H
#define MILABOT_MASTER_INTERPRETER_H

#include <stddef.h>
#include <stdint.h>

#include "kinematics.h"
#include "milabot.pb.h"
#include "motion.h"
#include "robot_io.h"

namespace milabot {
namespace master {

constexpr size_t kQueueCapacity = 64;  // steps held at once (the job window)

class StepEventSink {
 public:
  virtual void on_step_event(const milabot_v1_StepEvent& event) = 0;

 protected:
  ~StepEventSink() = default;
};

struct InterpreterParams {
  MotionParams motion;
  float settle_tolerance_rad = 0.05f;   // a segment has arrived when every joint is this close
  uint32_t settle_timeout_ms = 600;     // ... within this time, else the pose deviates
  float deviation_rad = 0.35f;          // setpoint - position beyond this during a move: deviation
  float start_tolerance_rad = 0.25f;    // joints must be this close to the start stance
  uint8_t max_realign_attempts = 3;
  float realign_back_speed = 0.25f;     // fraction of the top joint speed
  float realign_approach_speed = 0.4f;  // halved again on every further attempt
  uint32_t gripper_timeout_ms = 3000;
  uint32_t carrier_dwell_ms = 400;      // carrier held open for the block to drop in or out
  float stomp_press_m = 0.003f;
  // The yaw joints' soft limit (joint modules, joint_params.h): a swing that would take a yaw
  // joint beyond it first re-indexes the anchored foot in place (kReindex).
  float yaw_limit_rad = 2.8f;
  // A fault in mid-swing closes the free foot only within this of a lattice seat (the world of
  // milabot-sim seats a closing foot within 15 mm); farther, it is held open in the air.
  float seat_tolerance_m = 0.015f;
};

class Interpreter {
 public:
  enum class State : uint8_t {
    kIdle,
    kSettleStart,
    kReady,
    kGrip,
    kRelease,
    kMove,
    kSettle,
    kRealignBack,
    kCarrier,
    kWaitSync,
    kHome,
    kReindex,
    kHolding,
    kReopen,
    kRecover,
    kFault,
  };
  enum class HoldReason : uint8_t { kNone, kPause, kDisconnect, kAbort };

  Interpreter(RobotIo& io, const Geometry& geometry, const Calibration& calibration,
              const InterpreterParams& params);
  void set_events(StepEventSink* events) { events_ = events; }
  void set_calibration(const Calibration& calibration) { calibration_ = calibration; }

  // Takes one job chunk. On refusal returns the error code (nothing changed) and a detail.
  milabot_v1_ErrorCode accept_job(const milabot_v1_Job& chunk, uint32_t now_ms,
                                  const char** detail);
  // Host commands (PAUSE, RESUME, ABORT, CLEAR_FAULT, SYNC_RELEASE); STATUS is the session's.
  milabot_v1_ErrorCode command(milabot_v1_CommandKind kind, uint32_t argument,
                               const char** detail);
  // The host link went down (false) or an authenticated client is back (true).
  void set_connected(bool connected);
  // Advances the state machine; call after every bus poll (>= 100 Hz).
  void tick(uint32_t now_ms);

  State state() const { return state_; }
  milabot_v1_RobotMode mode() const;
  uint32_t job_id() const { return job_id_; }
  uint32_t current_step_id() const { return running_ ? current_.id : 0; }
  uint32_t last_done_step_id() const { return last_done_; }
  uint32_t last_queued_step_id() const { return last_queued_; }
  uint32_t queued_steps() const { return static_cast<uint32_t>(count_); }
  uint32_t fault_bits() const;
  const milabot_v1_Pose& pose() const { return pose_; }
  const JointVector& setpoint() const { return setpoint_; }  // IK frame
  void fill_telemetry(milabot_v1_Telemetry* out, uint32_t now_ms) const;

  // Interpreter fault bits (Telemetry/Status.fault_bits, above the modules' own bits).
  static constexpr uint32_t kFaultFootRule = 1u << 16;
  static constexpr uint32_t kFaultTracking = 1u << 17;
  static constexpr uint32_t kFaultJoint = 1u << 18;
  static constexpr uint32_t kFaultGripper = 1u << 19;
  static constexpr uint32_t kFaultModuleLost = 1u << 20;
  static constexpr uint32_t kFaultUnreachable = 1u << 21;
  static constexpr uint32_t kFaultBadStep = 1u << 22;
  // A fault in mid-swing: the free foot is held open in the air (never closed on nothing).
  static constexpr uint32_t kFaultFootInAir = 1u << 23;

 private:
  milabot_v1_ErrorCode validate_chunk(const milabot_v1_Job& chunk, const char** detail) const;
  void begin_step(uint32_t now_ms);
  void finish_step(uint32_t now_ms);
  void fail(milabot_v1_FailReason reason, uint32_t now_ms);
  void emit(milabot_v1_StepEventKind kind, milabot_v1_FailReason reason, uint32_t attempt);
  void enter_holding(uint32_t now_ms);
  bool foot_rule_allows_open(uint8_t foot) const;
  bool open_foot(uint8_t foot);
  void close_foot(uint8_t foot);
  bool check_safety(uint32_t now_ms);
  bool free_foot_in_air(uint8_t foot) const;
  FootFrame free_sole(uint8_t foot) const;
  bool start_recovery(uint8_t foot, uint32_t now_ms);
  bool start_plan(uint32_t now_ms);
  bool start_excursion(uint32_t now_ms, bool out);
  FootFrame excursion_target(const milabot_v1_Step& step) const;
  bool excursion_turn(float yaw_b, const FootFrame& anchor, const FootFrame& home,
                      const FootFrame& target, float* turn, float* peak) const;
  float yaw_limit() const;
  bool excursions_peak(float yaw_b, float* peak) const;
  void start_segment(uint32_t now_ms, float speed);
  void run_motion(uint32_t now_ms);
  void measured(JointVector* q) const;
  void send_setpoint();
  FootFrame foot_frame(uint8_t foot) const;
  bool tracking_trouble() const;
  void realign(uint32_t now_ms);
  void motion_done(uint32_t now_ms);
  bool settled(const JointVector& target) const;
  void pop_front(milabot_v1_Step* out);
  void push_front(const milabot_v1_Step& step);
  void drop_job();
  float landing_yaw(const milabot_v1_Vec3i& anchor, const milabot_v1_Vec3i& target) const;
  float swing_yaw_peak(uint8_t anchor, float anchor_yaw, const milabot_v1_Move& m,
                       const JointVector& hint) const;
  bool reindex_needed(uint8_t release_foot, float* new_yaw) const;
  bool start_reindex_motion(uint32_t now_ms);

  RobotIo& io_;
  StepEventSink* events_ = nullptr;
  Geometry geometry_;
  Calibration calibration_;
  InterpreterParams params_;

  State state_ = State::kIdle;
  HoldReason hold_ = HoldReason::kNone;
  HoldReason hold_requested_ = HoldReason::kNone;
  bool connected_ = false;

  // Job.
  uint32_t job_id_ = 0;
  bool job_active_ = false;
  uint32_t finished_job_id_ = 0;
  bool last_chunk_ = false;
  uint32_t last_done_ = 0;
  uint32_t last_queued_ = 0;
  milabot_v1_Step queue_[kQueueCapacity];
  size_t head_ = 0;
  size_t count_ = 0;
  milabot_v1_Step current_;
  bool running_ = false;
  milabot_v1_FailReason failure_ = milabot_v1_FailReason_FAIL_NONE;
  uint32_t fault_bits_ = 0;

  // Where the robot is (lattice) and what it commands.
  milabot_v1_Pose pose_;
  float foot_yaw_[kFootCount] = {0.0f, 0.0f};
  bool foot_open_cmd_[kFootCount] = {false, false};
  int8_t reopen_foot_ = -1;  // foot the hold closed, reopened on resume
  JointVector setpoint_;

  // Step progress.
  uint32_t phase_start_ms_ = 0;
  uint8_t phase_ = 0;
  MotionPlan plan_;
  uint8_t plan_index_ = 0;  // segment plan_.points[plan_index_] -> [plan_index_ + 1]
  Segment segment_;
  float segment_speed_ = 1.0f;
  uint8_t attempt_ = 0;
  uint8_t swing_foot_ = 0;
  uint8_t carrier_ = 0;
  uint8_t excursion_ = 0;  // pick/place: 0 none, 1 leg A going out, 2 coming back
  FootFrame excursion_home_;
  FootFrame drop_point_;
  float excursion_turn_ = 0.0f;  // the arc of leg A about foot B on the way out (rad)
  uint32_t sync_released_token_ = 0;
  bool sync_released_ = false;
  milabot_v1_Vec3i swing_target_;
  int32_t swing_heading_ = 0;
  int8_t reindex_foot_ = -1;  // foot being re-indexed in place (kReindex), or -1
  int8_t recover_foot_ = -1;  // foot brought back to its seat after CLEAR_FAULT, or -1
  float reindex_yaw_ = 0.0f;  // its world yaw afterwards
};

const char* state_name(Interpreter::State state);

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_INTERPRETER_H
