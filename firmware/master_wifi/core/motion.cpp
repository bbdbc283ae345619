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

}  // namespace

IkStatus plan_swing(const Geometry& g, const MotionParams& p, const FootFrame& anchor,
                    bool anchored_a, const FootFrame& from, const FootFrame& to,
                    const JointVector& start, MotionPlan* out) {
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
  // Transfer: polar about the anchored foot unless the foot passes over it (a flip).
  const float ax0 = from.x - anchor.x, ay0 = from.y - anchor.y;
  const float ax1 = to.x - anchor.x, ay1 = to.y - anchor.y;
  const float rho0 = sqrtf(ax0 * ax0 + ay0 * ay0), rho1 = sqrtf(ax1 * ax1 + ay1 * ay1);
  const float ang0 = atan2f(ay0, ax0);
  const float dang = wrap_angle(atan2f(ay1, ax1) - ang0);
  const bool flip = fabsf(dang) > 0.75f * kPi || rho0 < 1e-4f || rho1 < 1e-4f;
  const float dyaw = wrap_angle(to.yaw - from.yaw);
  const int n = p.transfer_points;
  for (int i = 1; i <= n; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(n + 1);
    FootFrame v;
    if (flip) {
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
  const float speed = p.max_joint_speed_rad_s * (speed_scale > 0.01f ? speed_scale : 0.01f);
  // A cosine profile peaks at pi/2 times the mean speed: size the duration for the peak.
  const float seconds = 0.5f * kPi * travel / speed;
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
