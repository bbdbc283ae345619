#include "interpreter.h"

#include <math.h>
#include <string.h>

namespace milabot {
namespace master {

namespace {

float heading_angle(milabot_v1_Heading h) {
  switch (h) {
    case milabot_v1_Heading_HEADING_PLUS_X: return 0.0f;
    case milabot_v1_Heading_HEADING_PLUS_Y: return 0.5f * kPi;
    case milabot_v1_Heading_HEADING_MINUS_X: return kPi;
    case milabot_v1_Heading_HEADING_MINUS_Y: return -0.5f * kPi;
  }
  return 0.0f;
}

bool valid_foot(milabot_v1_Foot f) {
  return f == milabot_v1_Foot_FOOT_A || f == milabot_v1_Foot_FOOT_B;
}

bool valid_heading(milabot_v1_Heading h) {
  return h >= milabot_v1_Heading_HEADING_PLUS_X && h <= milabot_v1_Heading_HEADING_MINUS_Y;
}

uint8_t foot_index(milabot_v1_Foot f) { return f == milabot_v1_Foot_FOOT_B ? 1 : 0; }

const milabot_v1_Vec3i& foot_pos(const milabot_v1_Pose& p, uint8_t foot) {
  return foot == 0 ? p.foot_a : p.foot_b;
}

bool same_vec(const milabot_v1_Vec3i& a, const milabot_v1_Vec3i& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

// Why a step cannot be run at all, or nullptr.
const char* step_problem(const milabot_v1_Step& s) {
  if (s.id == 0) return "step id 0";
  switch (s.which_action) {
    case milabot_v1_Step_move_tag: {
      const milabot_v1_Move& m = s.action.move;
      if (m.kind < milabot_v1_MoveKind_MOVE_STEP_FULL ||
          m.kind > milabot_v1_MoveKind_MOVE_TURN_CLIMB_DOWN) {
        return "move: unknown kind";
      }
      if (!valid_foot(m.swing_foot)) return "move: no swing foot";
      if (!m.has_target) return "move: no target";
      if (!valid_heading(m.heading)) return "move: bad heading";
      return nullptr;
    }
    case milabot_v1_Step_grip_tag:
      return valid_foot(s.action.grip.foot) ? nullptr : "grip: no foot";
    case milabot_v1_Step_release_tag:
      return valid_foot(s.action.release.foot) ? nullptr : "release: no foot";
    case milabot_v1_Step_stomp_tag:
      return valid_foot(s.action.stomp.foot) ? nullptr : "stomp: no foot";
    case milabot_v1_Step_pick_tag:
      return (s.action.pick.carrier >= 1 && s.action.pick.carrier <= kCarrierCount)
                 ? nullptr : "pick: carrier not 1..3";
    case milabot_v1_Step_place_tag:
      if (s.action.place.carrier < 1 || s.action.place.carrier > kCarrierCount) {
        return "place: carrier not 1..3";
      }
      return s.action.place.rotation <= 3 ? nullptr : "place: rotation not 0..3";
    case milabot_v1_Step_wait_sync_tag:
      return s.action.wait_sync.parties >= 1 ? nullptr : "wait_sync: no parties";
    case milabot_v1_Step_home_tag:
      return nullptr;
    default:
      return "step has no action";
  }
}

}  // namespace

const char* state_name(Interpreter::State state) {
  switch (state) {
    case Interpreter::State::kIdle: return "idle";
    case Interpreter::State::kSettleStart: return "settle_start";
    case Interpreter::State::kReady: return "ready";
    case Interpreter::State::kGrip: return "grip";
    case Interpreter::State::kRelease: return "release";
    case Interpreter::State::kMove: return "move";
    case Interpreter::State::kSettle: return "settle";
    case Interpreter::State::kRealignBack: return "realign_back";
    case Interpreter::State::kCarrier: return "carrier";
    case Interpreter::State::kWaitSync: return "wait_sync";
    case Interpreter::State::kHome: return "home";
    case Interpreter::State::kReindex: return "reindex";
    case Interpreter::State::kHolding: return "holding";
    case Interpreter::State::kReopen: return "reopen";
    case Interpreter::State::kRecover: return "recover";
    case Interpreter::State::kFault: return "fault";
  }
  return "?";
}

Interpreter::Interpreter(RobotIo& io, const Geometry& geometry, const Calibration& calibration,
                         const InterpreterParams& params)
    : io_(io), geometry_(geometry), calibration_(calibration), params_(params) {
  memset(&pose_, 0, sizeof(pose_));
  memset(&current_, 0, sizeof(current_));
  memset(&swing_target_, 0, sizeof(swing_target_));
}

milabot_v1_RobotMode Interpreter::mode() const {
  switch (state_) {
    case State::kIdle: return milabot_v1_RobotMode_ROBOT_IDLE;
    case State::kFault: return milabot_v1_RobotMode_ROBOT_FAULT;
    case State::kHolding:
      return hold_ == HoldReason::kPause ? milabot_v1_RobotMode_ROBOT_PAUSED
                                         : milabot_v1_RobotMode_ROBOT_HOLDING;
    default:
      if (hold_requested_ == HoldReason::kPause) return milabot_v1_RobotMode_ROBOT_PAUSED;
      return milabot_v1_RobotMode_ROBOT_RUNNING;
  }
}

uint32_t Interpreter::fault_bits() const {
  uint32_t bits = fault_bits_;
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    if (!r.present || r.was_reset || r.fault_bits != 0) bits |= 1u << j;
  }
  for (uint8_t f = 0; f < kFootCount; ++f) {
    GripperReport r;
    io_.foot(f, &r);
    if (!r.present || r.was_reset || r.fault_bits != 0 || r.state == GripState::kJammed) {
      bits |= 1u << (5 + f);
    }
  }
  for (uint8_t k = 0; k < kCarrierCount; ++k) {
    GripperReport r;
    io_.carrier(k, &r);
    if (!r.present || r.fault_bits != 0 || r.state == GripState::kJammed) bits |= 1u << (7 + k);
  }
  return bits;
}

// ---------------------------------------------------------------------------------------------
// Jobs.

milabot_v1_ErrorCode Interpreter::validate_chunk(const milabot_v1_Job& chunk,
                                                 const char** detail) const {
  uint32_t last = job_active_ ? last_queued_ : 0;
  for (pb_size_t i = 0; i < chunk.steps_count; ++i) {
    const milabot_v1_Step& s = chunk.steps[i];
    if (s.id <= last) {
      *detail = "step ids must increase past the last queued step";
      return milabot_v1_ErrorCode_ERROR_OUT_OF_ORDER;
    }
    last = s.id;
    const char* problem = step_problem(s);
    if (problem != nullptr) {
      *detail = problem;
      return milabot_v1_ErrorCode_ERROR_BAD_STEP;
    }
  }
  if ((job_active_ ? count_ : 0) + chunk.steps_count > kQueueCapacity) {
    *detail = "job window full: wait for steps to finish";
    return milabot_v1_ErrorCode_ERROR_QUEUE_FULL;
  }
  return milabot_v1_ErrorCode_ERROR_NONE;
}

milabot_v1_ErrorCode Interpreter::accept_job(const milabot_v1_Job& chunk, uint32_t now_ms,
                                             const char** detail) {
  *detail = "";
  if (state_ == State::kFault) {
    *detail = "robot in fault: clear it first";
    return milabot_v1_ErrorCode_ERROR_BAD_STATE;
  }
  if (chunk.job_id == 0) {
    *detail = "job_id 0";
    return milabot_v1_ErrorCode_ERROR_BAD_STEP;
  }
  if (job_active_) {
    if (chunk.job_id != job_id_) {
      *detail = "another job is running";
      return milabot_v1_ErrorCode_ERROR_BUSY;
    }
    if (last_chunk_) {
      *detail = "job already complete: no more chunks";
      return milabot_v1_ErrorCode_ERROR_BAD_STATE;
    }
  } else if (chunk.job_id == finished_job_id_) {
    *detail = "job already finished";
    return milabot_v1_ErrorCode_ERROR_BAD_STATE;
  }
  milabot_v1_ErrorCode code = validate_chunk(chunk, detail);
  if (code != milabot_v1_ErrorCode_ERROR_NONE) return code;

  if (!job_active_) {
    if (!chunk.has_start || !chunk.start.has_foot_a || !chunk.start.has_foot_b ||
        !valid_foot(chunk.start.anchored) || !valid_heading(chunk.start.heading)) {
      *detail = "first chunk needs the full start pose";
      return milabot_v1_ErrorCode_ERROR_BAD_STEP;
    }
    // Every joint present and healthy, both feet standing gripped.
    for (uint8_t j = 0; j < kJointCount; ++j) {
      JointReport r;
      io_.joint(j, &r);
      if (!r.present || r.was_reset || r.hard_fault || r.tracking_fault) {
        *detail = "a joint module is missing, rebooted or faulted";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
    }
    for (uint8_t f = 0; f < kFootCount; ++f) {
      GripperReport r;
      io_.foot(f, &r);
      if (!r.present || r.state != GripState::kClosed) {
        *detail = "both feet must report closed to start";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
    }
    // Foot yaws from the start stance: A faces B, B faces A.
    const milabot_v1_Pose& p = chunk.start;
    const float dx = static_cast<float>(p.foot_b.x - p.foot_a.x);
    const float dy = static_cast<float>(p.foot_b.y - p.foot_a.y);
    float beta_ab = heading_angle(p.heading);
    if (p.anchored == milabot_v1_Foot_FOOT_B) beta_ab = wrap_angle(beta_ab + kPi);
    if (dx != 0.0f || dy != 0.0f) beta_ab = round_quarter(atan2f(dy, dx));
    const float yaw_a = beta_ab;
    const float yaw_b = wrap_angle(beta_ab + kPi);
    JointVector now;
    measured(&now);
    JointVector stance;
    const FootFrame fa = lattice_foot(geometry_, p.foot_a.x, p.foot_a.y, p.foot_a.z, yaw_a);
    const FootFrame fb = lattice_foot(geometry_, p.foot_b.x, p.foot_b.y, p.foot_b.z, yaw_b);
    if (solve(geometry_, fa, fb, p.anchored == milabot_v1_Foot_FOOT_A, now, &stance) !=
        IkStatus::kOk) {
      *detail = "start pose out of reach";
      return milabot_v1_ErrorCode_ERROR_BAD_STEP;
    }
    for (int j = 0; j < kJointCount; ++j) {
      if (fabsf(stance.q[j] - now.q[j]) > params_.start_tolerance_rad) {
        *detail = "joints do not match the start pose";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
    }
    job_id_ = chunk.job_id;
    job_active_ = true;
    last_chunk_ = false;
    last_done_ = 0;
    last_queued_ = 0;
    head_ = 0;
    count_ = 0;
    running_ = false;
    failure_ = milabot_v1_FailReason_FAIL_NONE;
    fault_bits_ = 0;
    pose_ = p;
    foot_yaw_[0] = yaw_a;
    foot_yaw_[1] = yaw_b;
    foot_open_cmd_[0] = foot_open_cmd_[1] = false;
    reopen_foot_ = -1;
    hold_ = hold_requested_ = HoldReason::kNone;
    sync_released_ = false;
    plan_.count = 2;
    plan_.points[0] = now;
    plan_.points[1] = stance;
    plan_index_ = 0;
    setpoint_ = now;
    segment_.start(now, stance, params_.motion, params_.realign_back_speed, now_ms);
    phase_ = 0;
    state_ = State::kSettleStart;
  }
  for (pb_size_t i = 0; i < chunk.steps_count; ++i) {
    queue_[(head_ + count_) % kQueueCapacity] = chunk.steps[i];
    ++count_;
    last_queued_ = chunk.steps[i].id;
  }
  if (chunk.last_chunk) last_chunk_ = true;
  return milabot_v1_ErrorCode_ERROR_NONE;
}

void Interpreter::pop_front(milabot_v1_Step* out) {
  *out = queue_[head_];
  head_ = (head_ + 1) % kQueueCapacity;
  --count_;
}

void Interpreter::push_front(const milabot_v1_Step& step) {
  head_ = (head_ + kQueueCapacity - 1) % kQueueCapacity;
  queue_[head_] = step;
  ++count_;
}

void Interpreter::drop_job() {
  job_active_ = false;
  finished_job_id_ = job_id_;
  count_ = 0;
  head_ = 0;
  running_ = false;
  reopen_foot_ = -1;
  hold_ = hold_requested_ = HoldReason::kNone;
}

milabot_v1_ErrorCode Interpreter::command(milabot_v1_CommandKind kind, uint32_t argument,
                                          const char** detail) {
  *detail = "";
  switch (kind) {
    case milabot_v1_CommandKind_COMMAND_PAUSE:
      if (!job_active_ || state_ == State::kFault || state_ == State::kHolding) {
        *detail = "nothing running to pause";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
      if (hold_requested_ == HoldReason::kNone) hold_requested_ = HoldReason::kPause;
      return milabot_v1_ErrorCode_ERROR_NONE;
    case milabot_v1_CommandKind_COMMAND_RESUME:
      if (job_active_ && state_ != State::kHolding && state_ != State::kFault &&
          (hold_requested_ == HoldReason::kPause || hold_requested_ == HoldReason::kDisconnect)) {
        hold_requested_ = HoldReason::kNone;  // resumed before the hold took effect
        return milabot_v1_ErrorCode_ERROR_NONE;
      }
      if (state_ != State::kHolding) {
        *detail = "not paused or holding";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
      hold_ = HoldReason::kNone;
      if (reopen_foot_ >= 0) {
        const uint8_t f = static_cast<uint8_t>(reopen_foot_);
        if (!open_foot(f)) {
          fail(milabot_v1_FailReason_FAIL_FOOT_RULE, phase_start_ms_);
          *detail = "cannot reopen the foot: the other is not closed";
          return milabot_v1_ErrorCode_ERROR_BAD_STATE;
        }
        state_ = State::kReopen;
        phase_ = 0;
        phase_start_ms_ = 0;  // set on the next tick
      } else {
        state_ = State::kReady;
      }
      return milabot_v1_ErrorCode_ERROR_NONE;
    case milabot_v1_CommandKind_COMMAND_ABORT:
      if (!job_active_ || state_ == State::kFault) {
        *detail = state_ == State::kFault ? "in fault: use CLEAR_FAULT" : "no job to abort";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
      hold_requested_ = HoldReason::kAbort;
      return milabot_v1_ErrorCode_ERROR_NONE;
    case milabot_v1_CommandKind_COMMAND_CLEAR_FAULT:
      if (state_ != State::kFault) {
        *detail = "no fault to clear";
        return milabot_v1_ErrorCode_ERROR_BAD_STATE;
      }
      io_.clear_all_faults();
      fault_bits_ = 0;
      failure_ = milabot_v1_FailReason_FAIL_NONE;
      drop_job();
      state_ = State::kIdle;
      for (uint8_t f = 0; f < kFootCount; ++f) {
        if (foot_open_cmd_[f]) {  // held open in the air: back onto its seat first (kRecover)
          recover_foot_ = static_cast<int8_t>(f);
          phase_ = 0;
          state_ = State::kRecover;
          break;
        }
      }
      return milabot_v1_ErrorCode_ERROR_NONE;
    case milabot_v1_CommandKind_COMMAND_SYNC_RELEASE:
      sync_released_ = true;
      sync_released_token_ = argument;
      return milabot_v1_ErrorCode_ERROR_NONE;
    default:
      *detail = "unknown command";
      return milabot_v1_ErrorCode_ERROR_MALFORMED;
  }
}

void Interpreter::set_connected(bool connected) {
  connected_ = connected;
  if (!connected && job_active_ && state_ != State::kFault && state_ != State::kHolding &&
      hold_requested_ == HoldReason::kNone) {
    hold_requested_ = HoldReason::kDisconnect;
  }
}

// ---------------------------------------------------------------------------------------------
// Feet: the foot rule.

bool Interpreter::foot_rule_allows_open(uint8_t foot) const {
  const uint8_t other = foot == 0 ? 1 : 0;
  if (foot_open_cmd_[other]) return false;
  GripperReport r;
  io_.foot(other, &r);
  return r.present && !r.was_reset && r.state == GripState::kClosed && r.fault_bits == 0;
}

bool Interpreter::open_foot(uint8_t foot) {
  if (!foot_rule_allows_open(foot)) return false;
  if (!io_.command_foot(foot, true)) return false;
  foot_open_cmd_[foot] = true;
  pose_.anchored = foot == 0 ? milabot_v1_Foot_FOOT_B : milabot_v1_Foot_FOOT_A;
  return true;
}

void Interpreter::close_foot(uint8_t foot) {
  io_.command_foot(foot, false);
  foot_open_cmd_[foot] = false;
}

// Returns false (and faults) when something is wrong enough to stop whatever runs.
bool Interpreter::check_safety(uint32_t now_ms) {
  for (uint8_t f = 0; f < kFootCount; ++f) {
    GripperReport r;
    io_.foot(f, &r);
    if (!r.present || r.was_reset) {
      fail(milabot_v1_FailReason_FAIL_MODULE_LOST, now_ms);
      return false;
    }
  }
  for (uint8_t f = 0; f < kFootCount; ++f) {
    if (!foot_open_cmd_[f]) continue;
    const uint8_t other = f == 0 ? 1 : 0;
    GripperReport r;
    io_.foot(other, &r);
    if (foot_open_cmd_[other] || r.state != GripState::kClosed) {
      close_foot(f);  // closing is always allowed; never leave both open
      fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
      return false;
    }
  }
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    if (!r.present || r.was_reset) {
      fail(milabot_v1_FailReason_FAIL_MODULE_LOST, now_ms);
      return false;
    }
    if (r.hard_fault) {
      fail(milabot_v1_FailReason_FAIL_JOINT_FAULT, now_ms);
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Motion.

void Interpreter::measured(JointVector* q) const {
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    q->q[j] = r.present ? r.position_rad - calibration_.offset_rad[j] : setpoint_.q[j];
  }
}

void Interpreter::send_setpoint() {
  float module[kJointCount];
  for (int j = 0; j < kJointCount; ++j) module[j] = setpoint_.q[j] + calibration_.offset_rad[j];
  io_.set_joint_targets(module);
}

FootFrame Interpreter::foot_frame(uint8_t foot) const {
  const milabot_v1_Vec3i& p = foot_pos(pose_, foot);
  return lattice_foot(geometry_, p.x, p.y, p.z, foot_yaw_[foot]);
}

bool Interpreter::settled(const JointVector& target) const {
  JointVector now;
  measured(&now);
  for (int j = 0; j < kJointCount; ++j) {
    if (fabsf(now.q[j] - target.q[j]) > params_.settle_tolerance_rad) return false;
  }
  return true;
}

bool Interpreter::tracking_trouble() const {
  JointVector now;
  measured(&now);
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    if (r.tracking_fault) return true;
    if (fabsf(now.q[j] - setpoint_.q[j]) > params_.deviation_rad) return true;
  }
  return false;
}

void Interpreter::start_segment(uint32_t now_ms, float speed) {
  segment_.start(plan_.points[plan_index_], plan_.points[plan_index_ + 1], params_.motion, speed,
                 now_ms);
  segment_speed_ = speed;
  state_ = State::kMove;
}

void Interpreter::realign(uint32_t now_ms) {
  ++attempt_;
  if (attempt_ > params_.max_realign_attempts) {
    fail(milabot_v1_FailReason_FAIL_TRACKING, now_ms);
    return;
  }
  emit(milabot_v1_StepEventKind_STEP_REALIGNING, milabot_v1_FailReason_FAIL_NONE, attempt_);
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    if (r.tracking_fault) io_.clear_joint_faults(j);  // recovery clears it on purpose
  }
  // Back to the last valid pose (the start of the failed segment), slowly, from where we are.
  JointVector now;
  measured(&now);
  setpoint_ = now;
  segment_.start(now, plan_.points[plan_index_], params_.motion, params_.realign_back_speed,
                 now_ms);
  phase_ = 0;
  phase_start_ms_ = now_ms;
  state_ = State::kRealignBack;
}

// CLEAR_FAULT with a free foot held open in the air: back onto the seat it left (the last valid
// pose), slowly, from where it is, then grip there (kRecover) and go idle. The anchored foot must
// report closed (foot rule); a failure on the way faults again, holding.
bool Interpreter::start_recovery(uint8_t foot, uint32_t now_ms) {
  if (!foot_rule_allows_open(foot)) return false;
  const uint8_t other = foot == 0 ? 1 : 0;
  FootFrame from = free_sole(foot);
  FootFrame to = foot_frame(foot);
  to.yaw = from.yaw + wrap_angle(to.yaw - from.yaw);
  JointVector now;
  measured(&now);
  setpoint_ = now;
  if (plan_swing(geometry_, params_.motion, foot_frame(other), other == 0, from, to, now,
                 &plan_) != IkStatus::kOk) {
    return false;
  }
  recover_foot_ = static_cast<int8_t>(foot);
  swing_foot_ = foot;
  excursion_ = 0;
  reindex_foot_ = -1;
  attempt_ = 0;
  plan_index_ = 0;
  start_segment(now_ms, params_.realign_back_speed);
  return true;
}

void Interpreter::motion_done(uint32_t now_ms) {
  if (recover_foot_ >= 0) {  // back on its seat: grip it (kRecover waits for CLOSED)
    close_foot(static_cast<uint8_t>(recover_foot_));
    phase_ = 1;
    phase_start_ms_ = now_ms;
    state_ = State::kRecover;
    return;
  }
  if (reindex_foot_ >= 0) {  // re-indexed foot down on its patch: grip it again
    const uint8_t f = static_cast<uint8_t>(reindex_foot_);
    foot_yaw_[f] = reindex_yaw_;
    close_foot(f);
    phase_ = 2;
    phase_start_ms_ = now_ms;
    state_ = State::kReindex;
    return;
  }
  if (excursion_ == 1) {  // leg A over the cell: drop or take the block
    io_.command_carrier(carrier_, true);
    phase_ = 0;
    phase_start_ms_ = now_ms;
    state_ = State::kCarrier;
    return;
  }
  if (excursion_ == 2) {
    excursion_ = 0;
    finish_step(now_ms);
    return;
  }
  if (current_.which_action == milabot_v1_Step_move_tag) {
    const milabot_v1_Move& m = current_.action.move;
    if (swing_foot_ == 0) {
      pose_.foot_a = m.target;
      pose_.has_foot_a = true;
    } else {
      pose_.foot_b = m.target;
      pose_.has_foot_b = true;
    }
    pose_.heading = m.heading;
    pose_.anchored = swing_foot_ == 0 ? milabot_v1_Foot_FOOT_B : milabot_v1_Foot_FOOT_A;
    foot_yaw_[swing_foot_] = static_cast<float>(swing_heading_) * 0.5f * kPi;
  }
  finish_step(now_ms);
}

// ---------------------------------------------------------------------------------------------
// Re-indexing an anchored foot in place.
//
// The anchored foot's yaw joint turns with the body on every turn (yaw_a = beta - psi_a) while
// its foot stays put, so two turns the same way about one anchor need +-pi there, beyond the
// joints' soft limits. A foot grips the middle of a 2x2 patch of voxel tops, symmetric under
// quarter turns: with the other foot gripped and reporting closed the master releases it, lifts
// it, turns its yaw joint back by a quarter or half turn, lowers it on the same patch and grips
// it. The lattice pose does not change; only the foot's world yaw (foot_yaw_) does.

// World yaw of a swing foot landing at `target`: square on the lattice, facing the anchored foot.
// The swinging foot's yaw joint so unwinds to 0 at every step; turning with the body instead
// would keep each turn's quarter turn in the yaw joints.
float Interpreter::landing_yaw(const milabot_v1_Vec3i& anchor,
                               const milabot_v1_Vec3i& target) const {
  return round_quarter(atan2f(static_cast<float>(anchor.y - target.y),
                              static_cast<float>(anchor.x - target.x)));
}

// The largest |yaw joint| over the current stance (anchor's world yaw `anchor_yaw`) and the
// swing of `m` about `anchor` from there; a huge value when it cannot be planned or a yaw
// joint would jump (wrap) between waypoints.
float Interpreter::swing_yaw_peak(uint8_t anchor, float anchor_yaw, const milabot_v1_Move& m,
                                  const JointVector& hint) const {
  const float kBad = 1e9f;
  const uint8_t swing = anchor == 0 ? 1 : 0;
  const milabot_v1_Vec3i& ap = foot_pos(pose_, anchor);
  const FootFrame anchor_f = lattice_foot(geometry_, ap.x, ap.y, ap.z, anchor_yaw);
  const FootFrame from = foot_frame(swing);
  JointVector stance;
  const IkStatus st = anchor == 0 ? solve(geometry_, anchor_f, from, true, hint, &stance)
                                  : solve(geometry_, from, anchor_f, false, hint, &stance);
  if (st != IkStatus::kOk) return kBad;
  const FootFrame to = lattice_foot(geometry_, m.target.x, m.target.y, m.target.z,
                                    landing_yaw(ap, m.target));
  MotionPlan plan;
  if (plan_swing(geometry_, params_.motion, anchor_f, anchor == 0, from, to, stance, &plan) !=
      IkStatus::kOk) {
    return kBad;
  }
  float peak = 0.0f;
  for (uint8_t i = 0; i < plan.count; ++i) {
    for (int j = kYawA; j <= kYawB; j += kYawB - kYawA) {
      const float v = fabsf(plan.points[i].q[j]);
      if (v > peak) peak = v;
      if (i > 0 && fabsf(plan.points[i].q[j] - plan.points[i - 1].q[j]) > 0.5f * kPi + 0.2f) {
        return kBad;
      }
    }
  }
  return peak;
}

// The pick and place excursions queued next (up to the first step that is not a pick, place,
// stomp or sync): true when each has a way round with foot B's yaw joint starting at `yaw_b`,
// with the largest |yaw_b| on the way in `peak`.
bool Interpreter::excursions_peak(float yaw_b, float* peak) const {
  *peak = fabsf(yaw_b);
  const FootFrame anchor = foot_frame(1);
  const FootFrame home = foot_frame(0);
  for (size_t i = 0; i < count_; ++i) {
    const milabot_v1_Step& s = queue_[(head_ + i) % kQueueCapacity];
    if (s.which_action == milabot_v1_Step_pick_tag || s.which_action == milabot_v1_Step_place_tag) {
      float turn = 0.0f, p = 0.0f;
      if (!excursion_turn(yaw_b, anchor, home, excursion_target(s), &turn, &p)) return false;
      if (p > *peak) *peak = p;
    } else if (s.which_action != milabot_v1_Step_stomp_tag &&
               s.which_action != milabot_v1_Step_wait_sync_tag) {
      break;
    }
  }
  return true;
}

// Before releasing `release_foot`: would the next queued Move of that foot, or (releasing leg A)
// a pick or place excursion queued next, take a yaw joint past its limit? If so, and a re-index
// of the other foot by a quarter or half turn fixes it, true with that foot's new world yaw in
// `new_yaw`.
bool Interpreter::reindex_needed(uint8_t release_foot, float* new_yaw) const {
  const milabot_v1_Move* next = nullptr;
  bool excursions = false;
  for (size_t i = 0; i < count_ && next == nullptr; ++i) {
    const milabot_v1_Step& s = queue_[(head_ + i) % kQueueCapacity];
    if (s.which_action == milabot_v1_Step_move_tag) {
      if (foot_index(s.action.move.swing_foot) != release_foot) break;
      next = &s.action.move;
    } else if (s.which_action == milabot_v1_Step_pick_tag ||
               s.which_action == milabot_v1_Step_place_tag) {
      excursions = true;
    } else if (s.which_action != milabot_v1_Step_stomp_tag &&
               s.which_action != milabot_v1_Step_wait_sync_tag) {
      break;  // the feet change before any move: nothing further to look ahead to
    }
  }
  excursions = excursions && release_foot == 0;  // excursions swing leg A about foot B
  if (next == nullptr && !excursions) return false;
  const uint8_t anchor = release_foot == 0 ? 1 : 0;
  const float limit = yaw_limit();
  float peak = 0.0f;
  bool fits = true;
  if (excursions) fits = excursions_peak(setpoint_.q[kYawB], &peak);
  if (fits && next != nullptr) fits = swing_yaw_peak(anchor, foot_yaw_[anchor], *next, setpoint_) <= limit;
  if (fits) return false;
  // Candidates: the anchor's world yaw turned by a quarter turn either way or a half turn. The
  // re-index swings it about the release foot (still gripped) with its yaw only changing.
  const milabot_v1_Vec3i& ap = foot_pos(pose_, anchor);
  const FootFrame here = foot_frame(anchor);
  const FootFrame pivot = foot_frame(release_foot);
  float best = limit;
  bool found = false;
  const float turns[3] = {1.0f, -1.0f, 2.0f};
  for (int c = 0; c < 3; ++c) {
    const float yaw = wrap_angle(foot_yaw_[anchor] + turns[c] * 0.5f * kPi);
    FootFrame there = lattice_foot(geometry_, ap.x, ap.y, ap.z, yaw);
    MotionPlan plan;
    if (plan_swing(geometry_, params_.motion, pivot, release_foot == 0, here, there, setpoint_,
                   &plan) != IkStatus::kOk) {
      continue;
    }
    bool ok = true;
    for (uint8_t i = 0; i < plan.count && ok; ++i) {
      ok = fabsf(plan.points[i].q[kYawA]) <= limit && fabsf(plan.points[i].q[kYawB]) <= limit;
    }
    if (!ok) continue;
    const JointVector& after = plan.points[plan.count - 1];
    float worst = 0.0f;
    if (excursions) {
      float p = 0.0f;
      if (!excursions_peak(after.q[kYawB], &p)) continue;
      worst = p;
    }
    if (next != nullptr) worst = fmaxf(worst, swing_yaw_peak(anchor, yaw, *next, after));
    if (worst <= best) {
      best = worst;
      *new_yaw = yaw;
      found = true;
    }
  }
  return found;
}

// The re-indexed foot is open: lift it, turn it in place to reindex_yaw_, lower it.
bool Interpreter::start_reindex_motion(uint32_t now_ms) {
  const uint8_t f = static_cast<uint8_t>(reindex_foot_);
  const uint8_t pivot = f == 0 ? 1 : 0;
  const FootFrame from = foot_frame(f);
  FootFrame to = from;
  to.yaw = reindex_yaw_;
  swing_foot_ = f;
  if (plan_swing(geometry_, params_.motion, foot_frame(pivot), pivot == 0, from, to, setpoint_,
                 &plan_) != IkStatus::kOk) {
    fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
    return false;
  }
  plan_index_ = 0;
  start_segment(now_ms, 1.0f);
  return true;
}

// Starts the motion of the current Move or Stomp step; false (and a failure) when it cannot.
bool Interpreter::start_plan(uint32_t now_ms) {
  const bool is_move = current_.which_action == milabot_v1_Step_move_tag;
  const milabot_v1_Foot foot = is_move ? current_.action.move.swing_foot : current_.action.stomp.foot;
  swing_foot_ = foot_index(foot);
  const uint8_t anchor = swing_foot_ == 0 ? 1 : 0;
  GripperReport anchor_r, swing_r;
  io_.foot(anchor, &anchor_r);
  io_.foot(swing_foot_, &swing_r);
  if (foot_open_cmd_[anchor] || anchor_r.state != GripState::kClosed) {
    fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
    return false;
  }
  if (!foot_open_cmd_[swing_foot_] || swing_r.state != GripState::kOpen) {
    fail(milabot_v1_FailReason_FAIL_BAD_STEP, now_ms);  // the swinging foot was never released
    return false;
  }
  const FootFrame anchor_f = foot_frame(anchor);
  const FootFrame from = foot_frame(swing_foot_);
  JointVector now;
  measured(&now);
  IkStatus s;
  if (is_move) {
    const milabot_v1_Move& m = current_.action.move;
    // The swinging foot lands square on the lattice facing the anchored foot (as at the start:
    // A faces B, B faces A), so its yaw joint unwinds to 0 at every step. Turning with the body
    // instead keeps each turn's quarter turn in the yaw joints, and a few turns the same way wind
    // them past the joints' soft limits (+-2.8 rad), which the real joints refuse (milabot-sim).
    const float yaw_to = landing_yaw(foot_pos(pose_, anchor), m.target);
    swing_heading_ = static_cast<int32_t>(floorf(yaw_to / (0.5f * kPi) + 0.5f));
    swing_target_ = m.target;
    const FootFrame to = lattice_foot(geometry_, m.target.x, m.target.y, m.target.z, yaw_to);
    s = plan_swing(geometry_, params_.motion, anchor_f, anchor == 0, from, to, setpoint_, &plan_);
  } else {
    s = plan_stomp(geometry_, params_.motion, anchor_f, anchor == 0, from, params_.stomp_press_m,
                   setpoint_, &plan_);
  }
  if (s != IkStatus::kOk) {
    fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
    return false;
  }
  plan_index_ = 0;
  start_segment(now_ms, 1.0f);
  return true;
}

// Where a pick or place hovers leg A's sole: over the cell's centre half a pitch above its top
// or, for a place that gives the block's size, over the centre of its footprint (a vertex or a
// voxel centre) with the sole at the block's top, where the planner checked its reach
// (plan_swing_arc comes down onto it from lift_m above). The yaw is left 0.
FootFrame Interpreter::excursion_target(const milabot_v1_Step& step) const {
  const milabot_v1_Vec3i& c =
      step.which_action == milabot_v1_Step_pick_tag ? step.action.pick.feed : step.action.place.origin;
  float cx = 0.5f, cy = 0.5f, top = 1.5f;
  if (step.which_action == milabot_v1_Step_place_tag && step.action.place.has_size) {
    const milabot_v1_Vec3i& n = step.action.place.size;
    if (n.x > 0 && n.y > 0 && n.z > 0) {
      cx = 0.5f * static_cast<float>(n.x);
      cy = 0.5f * static_cast<float>(n.y);
      top = static_cast<float>(n.z);
    }
  }
  FootFrame to;
  to.x = (static_cast<float>(c.x) + cx) * geometry_.pitch_m;
  to.y = (static_cast<float>(c.y) + cy) * geometry_.pitch_m;
  to.z = (static_cast<float>(c.z) + top) * geometry_.pitch_m;
  return to;
}

// The arc leg A travels about foot B from `home` to over `target`: the chain swivels on foot B's
// yaw joint (yaw_b = psi_b - beta - pi falls by the arc) while leg A's yaw joint stays still
// (the foot turns with the chain). Of the two ways round (and a full turn less or more) the
// shortest that keeps foot B's yaw joint, now at `yaw_b`, within the soft limit; false if none
// does (a re-index of foot B first gives it room: reindex_needed). `peak` gets the largest
// |yaw_b| on the way.
bool Interpreter::excursion_turn(float yaw_b, const FootFrame& anchor, const FootFrame& home,
                                 const FootFrame& target, float* turn, float* peak) const {
  const float ang0 = atan2f(home.y - anchor.y, home.x - anchor.x);
  const float ang1 = atan2f(target.y - anchor.y, target.x - anchor.x);
  const float base = wrap_angle(ang1 - ang0);
  const float limit = yaw_limit() - 0.05f;
  bool found = false;
  float best = 0.0f;
  for (int k = -1; k <= 1; ++k) {
    const float t = base + static_cast<float>(k) * 2.0f * kPi;
    const float end = yaw_b - t;
    if (fabsf(end) > limit || fabsf(t) > 1.5f * kPi) continue;
    if (!found || fabsf(t) < fabsf(best)) {
      best = t;
      found = true;
    }
  }
  if (!found) return false;
  *turn = best;
  if (peak != nullptr) *peak = fmaxf(fabsf(yaw_b), fabsf(yaw_b - best));
  return true;
}

// The soft limit of the yaw joints as the master uses it: the interpreter's and the geometry's.
float Interpreter::yaw_limit() const {
  float limit = params_.yaw_limit_rad;
  if (geometry_.joint_max_rad[kYawB] < limit) limit = geometry_.joint_max_rad[kYawB];
  if (-geometry_.joint_min_rad[kYawB] < limit) limit = -geometry_.joint_min_rad[kYawB];
  return limit;
}

// Pick and place swing the released leg A about the gripped foot B: out to hover over the cell
// (excursion_target), swivelling on foot B's yaw joint the way it has room for (excursion_turn),
// and back onto foot A's own place afterwards by the same arc reversed (docs/steps.md: excursions
// do not change the pose).
bool Interpreter::start_excursion(uint32_t now_ms, bool out) {
  GripperReport a, b;
  io_.foot(0, &a);
  io_.foot(1, &b);
  if (foot_open_cmd_[1] || b.state != GripState::kClosed) {
    fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
    return false;
  }
  if (!foot_open_cmd_[0] || a.state != GripState::kOpen) {
    fail(milabot_v1_FailReason_FAIL_BAD_STEP, now_ms);  // leg A must be released
    return false;
  }
  const FootFrame anchor = foot_frame(1);
  FootFrame from, to;
  float turn = 0.0f;
  if (out) {
    excursion_home_ = foot_frame(0);
    from = excursion_home_;
    to = excursion_target(current_);
    if (!excursion_turn(setpoint_.q[kYawB], anchor, from, to, &turn, nullptr)) {
      fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
      return false;
    }
    to.yaw = from.yaw + turn;  // unwrapped: leg A's yaw joint stays still
    drop_point_ = to;
    excursion_turn_ = turn;
  } else {
    from = drop_point_;
    to = excursion_home_;
    turn = -excursion_turn_;
  }
  swing_foot_ = 0;
  const IkStatus s = plan_swing_arc(geometry_, params_.motion, anchor, false, from, to, turn,
                                    setpoint_, &plan_);
  if (s != IkStatus::kOk) {
    fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
    return false;
  }
  excursion_ = out ? 1 : 2;
  plan_index_ = 0;
  start_segment(now_ms, 1.0f);
  return true;
}

void Interpreter::run_motion(uint32_t now_ms) {
  if (state_ == State::kMove) {
    const bool done = segment_.sample(now_ms, &setpoint_);
    send_setpoint();
    if (tracking_trouble()) {
      realign(now_ms);
      return;
    }
    if (done) {
      state_ = State::kSettle;
      phase_start_ms_ = now_ms;
    }
    return;
  }
  if (state_ == State::kSettle) {
    if (tracking_trouble()) {
      realign(now_ms);
      return;
    }
    if (settled(segment_.to())) {
      ++plan_index_;
      if (plan_index_ + 1 >= plan_.count) {
        motion_done(now_ms);
      } else {
        start_segment(now_ms, recover_foot_ >= 0 ? params_.realign_back_speed : 1.0f);
      }
      return;
    }
    if (now_ms - phase_start_ms_ > params_.settle_timeout_ms) realign(now_ms);  // deviation
    return;
  }
  // kRealignBack: phase 0 moving back, phase 1 settling there.
  if (phase_ == 0) {
    const bool done = segment_.sample(now_ms, &setpoint_);
    send_setpoint();
    if (tracking_trouble()) {
      realign(now_ms);
      return;
    }
    if (done) {
      phase_ = 1;
      phase_start_ms_ = now_ms;
    }
    return;
  }
  if (tracking_trouble()) {
    realign(now_ms);
    return;
  }
  if (settled(segment_.to())) {
    float speed = params_.realign_approach_speed;
    for (uint8_t i = 1; i < attempt_; ++i) speed *= 0.5f;
    start_segment(now_ms, speed);  // re-approach the same segment, slowly
    return;
  }
  if (now_ms - phase_start_ms_ > params_.settle_timeout_ms) realign(now_ms);
}

// ---------------------------------------------------------------------------------------------
// Steps.

void Interpreter::emit(milabot_v1_StepEventKind kind, milabot_v1_FailReason reason,
                       uint32_t attempt) {
  milabot_v1_StepEvent e = milabot_v1_StepEvent_init_zero;
  e.job_id = job_id_;
  e.step_id = running_ ? current_.id : 0;
  e.kind = kind;
  e.reason = reason;
  e.attempt = attempt;
  if (events_ != nullptr) events_->on_step_event(e);
}

void Interpreter::fail(milabot_v1_FailReason reason, uint32_t now_ms) {
  (void)now_ms;
  if (state_ == State::kFault) return;
  reindex_foot_ = -1;
  recover_foot_ = -1;
  emit(milabot_v1_StepEventKind_STEP_FAILED, reason, attempt_);
  running_ = false;
  failure_ = reason;
  switch (reason) {
    case milabot_v1_FailReason_FAIL_FOOT_RULE: fault_bits_ |= kFaultFootRule; break;
    case milabot_v1_FailReason_FAIL_TRACKING: fault_bits_ |= kFaultTracking; break;
    case milabot_v1_FailReason_FAIL_JOINT_FAULT: fault_bits_ |= kFaultJoint; break;
    case milabot_v1_FailReason_FAIL_GRIPPER_JAMMED: fault_bits_ |= kFaultGripper; break;
    case milabot_v1_FailReason_FAIL_MODULE_LOST: fault_bits_ |= kFaultModuleLost; break;
    case milabot_v1_FailReason_FAIL_UNREACHABLE: fault_bits_ |= kFaultUnreachable; break;
    default: fault_bits_ |= kFaultBadStep; break;
  }
  // Hold: joints where they are, the anchored foot closed. A free foot in mid-swing stays open
  // unless it is on (or within the seat tolerance of) a lattice seat: closed in the air it would
  // grip nothing yet report CLOSED, and the foot rule would then let the anchored foot open.
  measured(&setpoint_);
  send_setpoint();
  for (uint8_t f = 0; f < kFootCount; ++f) {
    // Only while the anchored foot reports closed: when it is in doubt (slip, reset, lost) the
    // free foot closes at once, whatever it grips.
    if (foot_open_cmd_[f] && foot_rule_allows_open(f) && free_foot_in_air(f)) {
      fault_bits_ |= kFaultFootInAir;
      continue;
    }
    close_foot(f);
  }
  state_ = State::kFault;
}

// Where the sole of `foot` is (and its world yaw): forward kinematics of the measured joints from
// the other foot, which grips.
FootFrame Interpreter::free_sole(uint8_t foot) const {
  const uint8_t other = foot == 0 ? 1 : 0;
  JointVector q;
  measured(&q);
  FootFrame sole;
  const FootFrame base = foot_frame(other);
  if (other == 0) {
    forward(geometry_, base, q, &sole);
  } else {
    // From foot B: foot A's world yaw follows from B's, then A = B - (B seen from A).
    FootFrame a0;
    a0.yaw = wrap_angle(base.yaw - q.q[kYawA] - kPi - q.q[kYawB]);
    FootFrame rel;
    forward(geometry_, a0, q, &rel);
    sole.x = base.x - rel.x;
    sole.y = base.y - rel.y;
    sole.z = base.z - rel.z;
    sole.yaw = a0.yaw;
  }
  return sole;
}

// Whether the open foot `foot` hangs in the air: forward kinematics of the measured joints from
// the other (gripped) foot puts its sole farther than seat_tolerance_m from the vertex it was
// released from and from the vertex a running move targets (only while a swing runs).
bool Interpreter::free_foot_in_air(uint8_t foot) const {
  if (state_ != State::kMove && state_ != State::kSettle && state_ != State::kRealignBack &&
      state_ != State::kCarrier && state_ != State::kRecover) {
    return false;
  }
  const FootFrame sole = free_sole(foot);
  const float tol2 = params_.seat_tolerance_m * params_.seat_tolerance_m;
  const FootFrame seat = foot_frame(foot);
  const float dx = sole.x - seat.x, dy = sole.y - seat.y, dz = sole.z - seat.z;
  if (dx * dx + dy * dy + dz * dz <= tol2) return false;
  if (running_ && current_.which_action == milabot_v1_Step_move_tag && swing_foot_ == foot) {
    const milabot_v1_Vec3i& t = current_.action.move.target;
    const FootFrame target = lattice_foot(geometry_, t.x, t.y, t.z, 0.0f);
    const float ex = sole.x - target.x, ey = sole.y - target.y, ez = sole.z - target.z;
    if (ex * ex + ey * ey + ez * ez <= tol2) return false;
  }
  return true;
}

void Interpreter::finish_step(uint32_t now_ms) {
  if (current_.has_expected) {
    const milabot_v1_Pose& e = current_.expected;
    if ((e.has_foot_a && !same_vec(e.foot_a, pose_.foot_a)) ||
        (e.has_foot_b && !same_vec(e.foot_b, pose_.foot_b))) {
      fail(milabot_v1_FailReason_FAIL_BAD_STEP, now_ms);  // program and robot disagree
      return;
    }
  }
  last_done_ = current_.id;
  emit(milabot_v1_StepEventKind_STEP_DONE, milabot_v1_FailReason_FAIL_NONE, attempt_);
  running_ = false;
  state_ = State::kReady;
}

void Interpreter::enter_holding(uint32_t now_ms) {
  (void)now_ms;
  const HoldReason reason = hold_requested_;
  hold_requested_ = HoldReason::kNone;
  for (uint8_t f = 0; f < kFootCount; ++f) {
    if (foot_open_cmd_[f]) {
      close_foot(f);
      if (reason != HoldReason::kAbort) reopen_foot_ = static_cast<int8_t>(f);
    }
  }
  if (reason == HoldReason::kAbort) {
    drop_job();
    state_ = State::kIdle;
    return;
  }
  hold_ = reason;
  state_ = State::kHolding;
}

void Interpreter::begin_step(uint32_t now_ms) {
  pop_front(&current_);
  running_ = true;
  attempt_ = 0;
  phase_ = 0;
  phase_start_ms_ = now_ms;
  emit(milabot_v1_StepEventKind_STEP_STARTED, milabot_v1_FailReason_FAIL_NONE, 0);
  switch (current_.which_action) {
    case milabot_v1_Step_grip_tag:
      close_foot(foot_index(current_.action.grip.foot));
      state_ = State::kGrip;
      return;
    case milabot_v1_Step_release_tag: {
      const uint8_t f = foot_index(current_.action.release.foot);
      float yaw = 0.0f;
      if (reindex_needed(f, &yaw)) {
        const uint8_t other = f == 0 ? 1 : 0;
        if (!open_foot(other)) {
          fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
          return;
        }
        reindex_foot_ = static_cast<int8_t>(other);
        reindex_yaw_ = yaw;
        state_ = State::kReindex;
        return;
      }
      if (!open_foot(f)) {
        fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
        return;
      }
      state_ = State::kRelease;
      return;
    }
    case milabot_v1_Step_move_tag:
    case milabot_v1_Step_stomp_tag:
      start_plan(now_ms);
      return;
    case milabot_v1_Step_pick_tag:
    case milabot_v1_Step_place_tag: {
      carrier_ = static_cast<uint8_t>((current_.which_action == milabot_v1_Step_pick_tag
                                           ? current_.action.pick.carrier
                                           : current_.action.place.carrier) - 1);
      GripperReport r;
      io_.carrier(carrier_, &r);
      if (!r.present) {
        fail(milabot_v1_FailReason_FAIL_MODULE_LOST, now_ms);
        return;
      }
      start_excursion(now_ms, true);
      return;
    }
    case milabot_v1_Step_wait_sync_tag:
      emit(milabot_v1_StepEventKind_STEP_WAITING_SYNC, milabot_v1_FailReason_FAIL_NONE, 0);
      state_ = State::kWaitSync;
      return;
    case milabot_v1_Step_home_tag:
      close_foot(0);
      close_foot(1);
      state_ = State::kHome;
      return;
    default:
      fail(milabot_v1_FailReason_FAIL_BAD_STEP, now_ms);
      return;
  }
}

void Interpreter::tick(uint32_t now_ms) {
  if (state_ == State::kIdle) return;
  if (state_ == State::kFault) {
    // Keep holding: feet closed (a reset foot is told again), joints where they were put.
    return;
  }
  if (!check_safety(now_ms)) return;
  switch (state_) {
    case State::kSettleStart: {
      if (phase_ == 0) {
        if (segment_.sample(now_ms, &setpoint_)) {
          phase_ = 1;
          phase_start_ms_ = now_ms;
        }
        send_setpoint();
        return;
      }
      if (settled(plan_.points[1])) {
        state_ = State::kReady;
      } else if (now_ms - phase_start_ms_ > params_.settle_timeout_ms) {
        fail(milabot_v1_FailReason_FAIL_TRACKING, now_ms);
      }
      return;
    }
    case State::kReady:
      // A link lost after the last step of a complete job leaves nothing to resume: the job ends
      // (feet closed, as idle is) instead of holding forever. A pause or abort still holds.
      if (hold_requested_ == HoldReason::kDisconnect && count_ == 0 && last_chunk_) {
        hold_requested_ = HoldReason::kNone;
      }
      if (hold_requested_ != HoldReason::kNone) {
        enter_holding(now_ms);
      } else if (count_ > 0) {
        begin_step(now_ms);
      } else if (last_chunk_) {
        drop_job();  // job done
        state_ = State::kIdle;
      }
      return;
    case State::kGrip:
    case State::kRelease:
    case State::kReopen: {
      const uint8_t f = state_ == State::kGrip ? foot_index(current_.action.grip.foot)
                        : state_ == State::kRelease ? foot_index(current_.action.release.foot)
                                                    : static_cast<uint8_t>(reopen_foot_);
      if (phase_start_ms_ == 0) phase_start_ms_ = now_ms;
      GripperReport r;
      io_.foot(f, &r);
      const GripState want = state_ == State::kGrip ? GripState::kClosed : GripState::kOpen;
      if (r.state == want) {
        if (state_ == State::kReopen) {
          reopen_foot_ = -1;
          state_ = State::kReady;
        } else {
          finish_step(now_ms);
        }
      } else if (r.state == GripState::kJammed ||
                 now_ms - phase_start_ms_ > params_.gripper_timeout_ms) {
        fail(milabot_v1_FailReason_FAIL_GRIPPER_JAMMED, now_ms);
      }
      return;
    }
    case State::kMove:
    case State::kSettle:
    case State::kRealignBack:
      run_motion(now_ms);
      return;
    case State::kRecover: {
      if (phase_ == 0) {
        if (!start_recovery(static_cast<uint8_t>(recover_foot_), now_ms)) {
          fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
        }
        return;
      }
      GripperReport r;
      io_.foot(static_cast<uint8_t>(recover_foot_), &r);
      if (r.state == GripState::kClosed) {
        recover_foot_ = -1;
        state_ = State::kIdle;
      } else if (r.state == GripState::kJammed ||
                 now_ms - phase_start_ms_ > params_.gripper_timeout_ms) {
        fail(milabot_v1_FailReason_FAIL_GRIPPER_JAMMED, now_ms);
      }
      return;
    }
    case State::kReindex: {
      // phase 0: the re-indexed foot opening; phase 2: closing again (the motion in between).
      const uint8_t f = static_cast<uint8_t>(reindex_foot_);
      GripperReport r;
      io_.foot(f, &r);
      if (phase_ == 0 && r.state == GripState::kOpen) {
        start_reindex_motion(now_ms);
      } else if (phase_ == 2 && r.state == GripState::kClosed) {
        reindex_foot_ = -1;
        const uint8_t release = foot_index(current_.action.release.foot);
        if (!open_foot(release)) {
          fail(milabot_v1_FailReason_FAIL_FOOT_RULE, now_ms);
          return;
        }
        phase_ = 0;
        phase_start_ms_ = now_ms;
        state_ = State::kRelease;
      } else if (r.state == GripState::kJammed ||
                 now_ms - phase_start_ms_ > params_.gripper_timeout_ms) {
        fail(milabot_v1_FailReason_FAIL_GRIPPER_JAMMED, now_ms);
      }
      return;
    }
    case State::kCarrier: {
      GripperReport r;
      io_.carrier(carrier_, &r);
      if (!r.present) {
        fail(milabot_v1_FailReason_FAIL_MODULE_LOST, now_ms);
        return;
      }
      if (r.state == GripState::kJammed ||
          (phase_ != 1 && now_ms - phase_start_ms_ > params_.gripper_timeout_ms)) {
        fail(milabot_v1_FailReason_FAIL_GRIPPER_JAMMED, now_ms);
        return;
      }
      if (phase_ == 0 && r.state == GripState::kOpen) {
        phase_ = 1;
        phase_start_ms_ = now_ms;
      } else if (phase_ == 1 && now_ms - phase_start_ms_ >= params_.carrier_dwell_ms) {
        io_.command_carrier(carrier_, false);
        phase_ = 2;
        phase_start_ms_ = now_ms;
      } else if (phase_ == 2 && r.state == GripState::kClosed) {
        start_excursion(now_ms, false);  // back over foot A's place
      }
      return;
    }
    case State::kWaitSync:
      if (hold_requested_ == HoldReason::kAbort) {
        fail(milabot_v1_FailReason_FAIL_ABORTED, now_ms);
        return;
      }
      if (hold_requested_ != HoldReason::kNone) {
        // Waiting is not a motion: hold now and wait again after the resume.
        push_front(current_);
        running_ = false;
        enter_holding(now_ms);
        return;
      }
      if (sync_released_ && sync_released_token_ == current_.action.wait_sync.token) {
        sync_released_ = false;
        finish_step(now_ms);
      }
      return;
    case State::kHome: {
      if (phase_ == 0) {
        GripperReport a, b;
        io_.foot(0, &a);
        io_.foot(1, &b);
        if (a.state == GripState::kClosed && b.state == GripState::kClosed) {
          JointVector now, stance;
          measured(&now);
          if (solve(geometry_, foot_frame(0), foot_frame(1), pose_.anchored != milabot_v1_Foot_FOOT_B,
                    now, &stance) != IkStatus::kOk) {
            fail(milabot_v1_FailReason_FAIL_UNREACHABLE, now_ms);
            return;
          }
          plan_.count = 2;
          plan_.points[0] = now;
          plan_.points[1] = stance;
          segment_.start(now, stance, params_.motion, params_.realign_back_speed, now_ms);
          phase_ = 1;
        } else if (now_ms - phase_start_ms_ > params_.gripper_timeout_ms) {
          fail(milabot_v1_FailReason_FAIL_GRIPPER_JAMMED, now_ms);
        }
        return;
      }
      if (phase_ == 1) {
        if (segment_.sample(now_ms, &setpoint_)) {
          phase_ = 2;
          phase_start_ms_ = now_ms;
        }
        send_setpoint();
        return;
      }
      if (settled(plan_.points[1])) {
        finish_step(now_ms);
      } else if (now_ms - phase_start_ms_ > params_.settle_timeout_ms) {
        fail(milabot_v1_FailReason_FAIL_TRACKING, now_ms);
      }
      return;
    }
    case State::kHolding:
    case State::kIdle:
    case State::kFault:
      return;
  }
}

void Interpreter::fill_telemetry(milabot_v1_Telemetry* t, uint32_t now_ms) const {
  *t = milabot_v1_Telemetry_init_zero;
  t->time_ms = now_ms;
  t->mode = mode();
  t->job_id = job_id_;
  t->step_id = current_step_id();
  t->last_done_step_id = last_done_;
  t->joints_count = kJointCount;
  for (uint8_t j = 0; j < kJointCount; ++j) {
    JointReport r;
    io_.joint(j, &r);
    milabot_v1_JointState& s = t->joints[j];
    s.target_rad = setpoint_.q[j];
    s.position_rad = r.position_rad - calibration_.offset_rad[j];
    s.velocity_rad_s = r.velocity_rad_s;
    s.current_a = r.current_a;
    s.fault_bits = r.fault_bits;
  }
  // GripState is numbered as the proto's GripperState, so telemetry casts it.
  static_assert(static_cast<int>(GripState::kJammed) == milabot_v1_GripperState_GRIPPER_JAMMED, "");
  static_assert(static_cast<int>(GripState::kHeld) == milabot_v1_GripperState_GRIPPER_HELD, "");
  static_assert(_milabot_v1_GripperState_MAX == milabot_v1_GripperState_GRIPPER_HELD, "");
  t->feet_count = kFootCount;
  for (uint8_t f = 0; f < kFootCount; ++f) {
    GripperReport r;
    io_.foot(f, &r);
    t->feet[f] = static_cast<milabot_v1_GripperState>(r.state);
  }
  t->carriers_count = kCarrierCount;
  for (uint8_t k = 0; k < kCarrierCount; ++k) {
    GripperReport r;
    io_.carrier(k, &r);
    t->carriers[k] = static_cast<milabot_v1_GripperState>(r.state);
  }
  t->fault_bits = fault_bits();
  t->has_pose = job_active_ || finished_job_id_ != 0;
  t->pose = pose_;
}

}  // namespace master
}  // namespace milabot
