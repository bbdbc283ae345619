// Swing motions: a foot move as a short list of joint-space waypoints, and the time-synchronised
// segment that drives all five joints from one waypoint to the next in the same duration.
//
// A swing of the free foot from `from` to `to` about the anchored foot is: lift straight up to
// the hover level (one `lift` above the higher of both levels), transfer at that level (an arc
// about the anchored foot for turns, a line otherwise, raised wherever the feet would come
// closer than the folded reach), then lower straight down onto the target. Every waypoint is a
// full IK solution with the swing foot flat, so the foot never drags and lands square.
#ifndef MILABOT_MASTER_MOTION_H
#define MILABOT_MASTER_MOTION_H

#include <stdint.h>

#include "kinematics.h"

namespace milabot {
namespace master {

constexpr int kMaxWaypoints = 14;

struct MotionParams {
  float lift_m = 0.0325f;            // hover above the higher of the two patches (half a pitch)
  float min_ankle_distance_m = 0.130f;  // transfer points: folded reach (127 mm) plus 3 mm
  uint8_t transfer_points = 4;       // waypoints on the transfer arc
  // Peak joint speed and acceleration of a segment's cosine profile. The joint modules follow a
  // streamed setpoint within their own limits (joint_params.h: 0.6 rad/s, 3 rad/s^2); a profile
  // faster than those makes the joint lag and trips the deviation check (a test compares them).
  float max_joint_speed_rad_s = 0.5f;
  float max_joint_accel_rad_s2 = 2.0f;
  uint32_t min_segment_ms = 120;
};

struct MotionPlan {
  JointVector points[kMaxWaypoints];
  uint8_t count = 0;
};

// Plans a swing of the free foot. `anchor` is the gripped foot, `anchored_a` says which one it
// is; `from`/`to` are the free foot's frames; `start` the current joint vector (first point).
IkStatus plan_swing(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                    bool anchored_a, const FootFrame& from, const FootFrame& to,
                    const JointVector& start, MotionPlan* out);

// The same with the transfer's arc about the anchored foot given: the free foot travels `turn_rad`
// about it (sign = direction, up to a full turn either way) and its world yaw goes from
// `from.yaw` to `to.yaw` unwrapped (to.yaw - from.yaw = turn_rad keeps the free foot's yaw joint
// still: the foot turns with the chain). Pick and place use it to swivel leg A the way the
// anchored foot's yaw joint has room for.
IkStatus plan_swing_arc(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                        bool anchored_a, const FootFrame& from, const FootFrame& to,
                        float turn_rad, const JointVector& start, MotionPlan* out);

// Plans a press of the free foot at its place: up `lift`, down `press` below contact, back.
IkStatus plan_stomp(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                    bool anchored_a, const FootFrame& foot, float press_m,
                    const JointVector& start, MotionPlan* out);

// One time-synchronised segment: every joint starts and ends together (duration set by the joint
// with the largest travel at `speed_scale` of the top speed and acceleration), with a smooth
// (cosine) profile.
class Segment {
 public:
  void start(const JointVector& from, const JointVector& to, const MotionParams& p,
             float speed_scale, uint32_t now_ms);
  // Setpoint at `now_ms`; true once the segment's time is over (setpoint == `to`).
  bool sample(uint32_t now_ms, JointVector* q) const;
  uint32_t duration_ms() const { return duration_ms_; }
  const JointVector& from() const { return from_; }
  const JointVector& to() const { return to_; }

 private:
  JointVector from_;
  JointVector to_;
  uint32_t start_ms_ = 0;
  uint32_t duration_ms_ = 0;
};

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_MOTION_H
