// Trapezoidal motion profile of the output shaft: from the present position and velocity to a
// target at rest, within a velocity and an acceleration limit, either as fast as the limits allow
// or in exactly a given duration (so that several joints started together arrive together).
// Three constant-acceleration segments: reach the cruise velocity, cruise, stop.
#ifndef MILABOT_JOINT_PROFILE_H
#define MILABOT_JOINT_PROFILE_H

#include <stdint.h>

namespace milabot {
namespace joint {

struct ProfileSample {
  float position;
  float velocity;
  float accel;
};

enum class PlanResult : uint8_t {
  kOk = 0,
  kTooShort = 1,    // the duration is shorter than the limits allow
  kBadLimits = 2,   // a limit is not positive or not finite
  kBadInput = 3,    // a position, velocity or duration is not finite (or negative)
};

class TrapezoidProfile {
 public:
  // Holds `position` at rest.
  void reset(float position);
  // Plans from (p0, v0) to p1 at rest. duration <= 0: as fast as the limits allow; otherwise
  // exactly `duration` seconds (kTooShort if the limits cannot make it; the old plan is kept).
  PlanResult plan(float p0, float v0, float p1, float v_max, float a_max, float duration);
  // Plans the fastest stop from (p0, v0): decelerate at a_max, then rest where it stops.
  void plan_stop(float p0, float v0, float a_max);
  // State at t seconds after the start of the plan (t beyond the end: at rest on the target).
  ProfileSample sample(float t) const;

  float duration() const { return t_[0] + t_[1] + t_[2]; }
  float target() const { return target_; }
  // Shortest duration of the move from (p0, v0) to p1 within the limits.
  static float min_duration(float p0, float v0, float p1, float v_max, float a_max);

 private:
  float p0_ = 0.0f;
  float v0_ = 0.0f;
  float target_ = 0.0f;
  float t_[3] = {0.0f, 0.0f, 0.0f};   // segment durations
  float a_[3] = {0.0f, 0.0f, 0.0f};   // segment accelerations
};

}  // namespace joint
}  // namespace milabot

#endif  // MILABOT_JOINT_PROFILE_H
