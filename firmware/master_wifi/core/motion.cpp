#include "motion.h"

#include <math.h>

namespace milabot {
namespace master {

namespace {

float lerpf(float a, float b, float t) { return a + (b - a) * t; }

// Appends the IK of the free foot at `free` to the plan (hint: the plan's last point).
IkStatus append(const Geometry& g, const FootFrame& anchor, bool anchored_a,
                const FootFrame& free, MotionPlan* out) {
  if (out->count >= kMaxWaypoints) return IkStatus::kJointLimit;
  const JointVector& hint = out->points[out->count - 1];
  JointVector q;
  const IkStatus s = anchored_a ? solve(g, anchor, free, true, hint, &q)
                                : solve(g, free, anchor, false, hint, &q);
  if (s != IkStatus::kOk) return s;
  out->points[out->count++] = q;
  return IkStatus::kOk;
}

// The swing of plan_swing / plan_swing_arc: lift, transfer (an arc of `dang` about the anchored
// foot, or a line when `line`), lower; the free foot's world yaw turns by `dyaw` on the way.
IkStatus plan_transfer(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                       bool anchored_a, const FootFrame& from, const FootFrame& to, bool line,
                       float dang, float dyaw, const JointVector& start, MotionPlan* out) {
  out->count = 0;
  out->points[out->count++] = start;
  const float hover = (from.z > to.z ? from.z : to.z) + p.lift_m;
  // Climbing from a wide stance, the higher patch's hover level can be out of reach above the
  // lower foot (d = 4 flat to d = 3 two levels up): then the foot hovers over its own level and
  // the transfer ramps the height from one hover level to the other.
  const float hover_from = from.z + p.lift_m;
  const float hover_to = to.z + p.lift_m;
  FootFrame f = from;
  f.z = hover;
  IkStatus s = append(g, anchor, anchored_a, f, out);
  if (s == IkStatus::kTooFar && hover_from < hover) {
    f.z = hover_from;
    s = append(g, anchor, anchored_a, f, out);
  }
  if (s != IkStatus::kOk) return s;
  const float ax0 = from.x - anchor.x, ay0 = from.y - anchor.y;
  const float ax1 = to.x - anchor.x, ay1 = to.y - anchor.y;
  const float rho0 = sqrtf(ax0 * ax0 + ay0 * ay0), rho1 = sqrtf(ax1 * ax1 + ay1 * ay1);
  const float ang0 = atan2f(ay0, ax0);
  // Waypoints on the transfer: the configured count for up to a quarter turn, then one every
  // eighth of a turn (a joint-space segment between two points of an arc stays on it).
  int n = p.transfer_points;
  const int per_eighth = static_cast<int>(ceilf(fabsf(dang) / (0.25f * kPi) - 1e-4f));
  if (!line && per_eighth > n) n = per_eighth;
  if (n > kMaxWaypoints - 5) n = kMaxWaypoints - 5;
  for (int i = 1; i <= n; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(n + 1);
    FootFrame v;
    if (line) {
      v.x = lerpf(from.x, to.x, t);
      v.y = lerpf(from.y, to.y, t);
    } else {
      const float rho = lerpf(rho0, rho1, t);
      const float ang = ang0 + dang * t;
      v.x = anchor.x + rho * cosf(ang);
      v.y = anchor.y + rho * sinf(ang);
    }
    v.z = hover;
    v.yaw = wrap_angle(from.yaw + dyaw * t);
    // Keep the ankles at least the folded reach apart: go higher where the feet come close.
    const float hx = v.x - anchor.x, hy = v.y - anchor.y;
    const float h2 = hx * hx + hy * hy;
    const float need2 = p.min_ankle_distance_m * p.min_ankle_distance_m;
    if (h2 < need2) {
      const float zmin = anchor.z + sqrtf(need2 - h2);
      if (v.z < zmin) v.z = zmin;
    }
    s = append(g, anchor, anchored_a, v, out);
    if (s == IkStatus::kTooFar) {
      const float ramp = lerpf(hover_from, hover_to, t);
      if (ramp < v.z) {
        v.z = ramp;
        s = append(g, anchor, anchored_a, v, out);
      }
    }
    if (s != IkStatus::kOk) return s;
  }
  f = to;
  f.z = hover;
  s = append(g, anchor, anchored_a, f, out);
  if (s == IkStatus::kTooFar && hover_to < hover) {
    f.z = hover_to;
    s = append(g, anchor, anchored_a, f, out);
  }
  if (s != IkStatus::kOk) return s;
  return append(g, anchor, anchored_a, to, out);
}

}  // namespace

IkStatus plan_swing(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                    bool anchored_a, const FootFrame& from, const FootFrame& to,
                    const JointVector& start, MotionPlan* out) {
  // Transfer: polar about the anchored foot the short way, unless the foot passes over it.
  const float ax0 = from.x - anchor.x, ay0 = from.y - anchor.y;
  const float ax1 = to.x - anchor.x, ay1 = to.y - anchor.y;
  const float rho0 = sqrtf(ax0 * ax0 + ay0 * ay0), rho1 = sqrtf(ax1 * ax1 + ay1 * ay1);
  const float dang = wrap_angle(atan2f(ay1, ax1) - atan2f(ay0, ax0));
  const bool line = fabsf(dang) > 0.75f * kPi || rho0 < 1e-4f || rho1 < 1e-4f;
  // The free foot's world yaw turns by whatever moves its yaw joint the short way from where it
  // is to where it lands (yaw_a = beta - psi_a, yaw_b = psi_b - beta - pi, beta the heading from
  // A to B): wrapping to.yaw - from.yaw alone is ambiguous at a half turn, and the wrong way
  // round takes the yaw joint past its limit on the way.
  float dyaw = wrap_angle(to.yaw - from.yaw);
  if (!line) {
    const float beta1 = anchored_a ? atan2f(ay1, ax1) : atan2f(-ay1, -ax1);
    const int joint = anchored_a ? kYawB : kYawA;
    const float yaw0 = start.q[joint];
    const float yaw1 = anchored_a ? wrap_angle(to.yaw - beta1 - kPi) : wrap_angle(beta1 - to.yaw);
    float djoint = wrap_angle(yaw1 - yaw0);
    if (yaw0 + djoint > g.joint_max_rad[joint]) djoint -= 2.0f * kPi;
    if (yaw0 + djoint < g.joint_min_rad[joint]) djoint += 2.0f * kPi;
    dyaw = anchored_a ? dang + djoint : dang - djoint;
  }
  return plan_transfer(g, p, anchor, anchored_a, from, to, line, dang, dyaw, start, out);
}

IkStatus plan_swing_arc(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                        bool anchored_a, const FootFrame& from, const FootFrame& to,
                        float turn_rad, const JointVector& start, MotionPlan* out) {
  return plan_transfer(g, p, anchor, anchored_a, from, to, false, turn_rad, to.yaw - from.yaw,
                       start, out);
}

IkStatus plan_stomp(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                    bool anchored_a, const FootFrame& foot, float press_m,
                    const JointVector& start, MotionPlan* out) {
  out->count = 0;
  out->points[out->count++] = start;
  FootFrame f = foot;
  f.z = foot.z + p.lift_m;
  IkStatus s = append(g, anchor, anchored_a, f, out);
  if (s != IkStatus::kOk) return s;
  f.z = foot.z - press_m;
  s = append(g, anchor, anchored_a, f, out);
  if (s != IkStatus::kOk) return s;
  f.z = foot.z + p.lift_m;
  s = append(g, anchor, anchored_a, f, out);
  if (s != IkStatus::kOk) return s;
  return append(g, anchor, anchored_a, foot, out);
}

void Segment::start(const JointVector& from, const JointVector& to, const MotionParams& p,
                    float speed_scale, uint32_t now_ms) {
  from_ = from;
  to_ = to;
  start_ms_ = now_ms;
  float travel = 0.0f;
  for (int j = 0; j < kJointCount; ++j) {
    const float d = fabsf(to.q[j] - from.q[j]);
    if (d > travel) travel = d;
  }
  const float scale = speed_scale > 0.01f ? speed_scale : 0.01f;
  const float speed = p.max_joint_speed_rad_s * scale;
  const float accel = p.max_joint_accel_rad_s2 * scale * scale;
  // A cosine profile over travel T in D seconds peaks at pi T / (2 D) rad/s and pi^2 T / (2 D^2)
  // rad/s^2: size the duration for both peaks.
  float seconds = 0.5f * kPi * travel / speed;
  const float by_accel = kPi * sqrtf(travel / (2.0f * accel));
  if (by_accel > seconds) seconds = by_accel;
  uint32_t ms = static_cast<uint32_t>(seconds * 1000.0f + 0.5f);
  if (ms < p.min_segment_ms) ms = p.min_segment_ms;
  duration_ms_ = ms;
}

bool Segment::sample(uint32_t now_ms, JointVector* q) const {
  const uint32_t t = now_ms - start_ms_;
  if (t >= duration_ms_) {
    *q = to_;
    return true;
  }
  const float x = static_cast<float>(t) / static_cast<float>(duration_ms_);
  const float s = 0.5f - 0.5f * cosf(kPi * x);
  for (int j = 0; j < kJointCount; ++j) q->q[j] = from_.q[j] + (to_.q[j] - from_.q[j]) * s;
  return false;
}

}  // namespace master
}  // namespace milabot
