#include "profile.h"

#include <math.h>

namespace milabot {
namespace joint {
namespace {

float sign_of(float x) { return x < 0.0f ? -1.0f : 1.0f; }

// Segments of the three-phase move from (v0) with signed cruise velocity vp over distance d.
// Returns false when the cruise would run backwards (vp too fast for d).
bool segments(float d, float v0, float vp, float a_max, float t[3], float a[3]) {
  const float t1 = fabsf(vp - v0) / a_max;
  const float d1 = 0.5f * (v0 + vp) * t1;
  const float t3 = fabsf(vp) / a_max;
  const float d3 = 0.5f * vp * t3;
  float tc = 0.0f;
  if (fabsf(vp) > 0.0f) tc = (d - d1 - d3) / vp;
  if (tc < 0.0f) {
    if (tc < -1e-4f) return false;
    tc = 0.0f;
  }
  t[0] = t1;
  a[0] = vp > v0 ? a_max : -a_max;
  t[1] = tc;
  a[1] = 0.0f;
  t[2] = t3;
  a[2] = -sign_of(vp) * a_max;
  return true;
}

// Cruise velocity of the fastest move (signed), 0 when the move is a plain stop.
float optimal_cruise(float d, float v0, float v_max, float a_max) {
  const float d_stop = 0.5f * v0 * fabsf(v0) / a_max;
  const float rest = d - d_stop;
  if (fabsf(rest) < 1e-7f) return 0.0f;
  const float s = sign_of(rest);
  float peak = sqrtf(fmaxf(s * d * a_max + 0.5f * v0 * v0, 0.0f));
  if (peak > v_max) peak = v_max;
  return s * peak;
}

bool finite(float x) { return isfinite(x) != 0; }

}  // namespace

void TrapezoidProfile::reset(float position) {
  p0_ = position;
  v0_ = 0.0f;
  target_ = position;
  for (int i = 0; i < 3; ++i) {
    t_[i] = 0.0f;
    a_[i] = 0.0f;
  }
}

float TrapezoidProfile::min_duration(float p0, float v0, float p1, float v_max, float a_max) {
  if (!(v_max > 0.0f) || !(a_max > 0.0f)) return INFINITY;
  const float d = p1 - p0;
  const float vp = optimal_cruise(d, v0, v_max, a_max);
  float t[3];
  float a[3];
  if (vp == 0.0f) return fabsf(v0) / a_max;
  if (!segments(d, v0, vp, a_max, t, a)) return INFINITY;
  return t[0] + t[1] + t[2];
}

void TrapezoidProfile::plan_stop(float p0, float v0, float a_max) {
  p0_ = p0;
  v0_ = v0;
  const float t = a_max > 0.0f ? fabsf(v0) / a_max : 0.0f;
  t_[0] = t;
  a_[0] = -sign_of(v0) * a_max;
  t_[1] = t_[2] = 0.0f;
  a_[1] = a_[2] = 0.0f;
  target_ = p0 + 0.5f * v0 * t;
}

PlanResult TrapezoidProfile::plan(float p0, float v0, float p1, float v_max, float a_max,
                                  float duration) {
  if (!finite(v_max) || !finite(a_max) || !(v_max > 0.0f) || !(a_max > 0.0f)) {
    return PlanResult::kBadLimits;
  }
  if (!finite(p0) || !finite(v0) || !finite(p1) || !finite(duration)) return PlanResult::kBadInput;
  const float d = p1 - p0;
  const float vp_opt = optimal_cruise(d, v0, v_max, a_max);
  float t[3];
  float a[3];
  if (vp_opt == 0.0f) {
    // Already on the target, or exactly a stop away from it.
    if (fabsf(v0) > 0.0f) {
      plan_stop(p0, v0, a_max);
      target_ = p1;
    } else {
      reset(p1);
    }
    return PlanResult::kOk;
  }
  if (!segments(d, v0, vp_opt, a_max, t, a)) return PlanResult::kBadInput;
  const float t_opt = t[0] + t[1] + t[2];
  if (duration > 0.0f) {
    if (duration < t_opt * (1.0f - 1e-5f) - 1e-5f) return PlanResult::kTooShort;
    if (duration > t_opt) {
      // The total time falls as the cruise speed rises: bisect the speed that takes `duration`.
      const float s = sign_of(vp_opt);
      float lo = 0.0f;
      float hi = fabsf(vp_opt);
      for (int i = 0; i < 40; ++i) {
        const float mid = 0.5f * (lo + hi);
        float tm[3];
        float am[3];
        if (!segments(d, v0, s * mid, a_max, tm, am)) {
          hi = mid;  // so fast the cruise would run backwards
          continue;
        }
        if (tm[0] + tm[1] + tm[2] > duration) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      if (!segments(d, v0, s * hi, a_max, t, a)) return PlanResult::kBadInput;
    }
  }
  p0_ = p0;
  v0_ = v0;
  target_ = p1;
  for (int i = 0; i < 3; ++i) {
    t_[i] = t[i];
    a_[i] = a[i];
  }
  return PlanResult::kOk;
}

ProfileSample TrapezoidProfile::sample(float t) const {
  float p = p0_;
  float v = v0_;
  if (t < 0.0f) t = 0.0f;
  for (int i = 0; i < 3; ++i) {
    if (t <= t_[i]) {
      return ProfileSample{p + v * t + 0.5f * a_[i] * t * t, v + a_[i] * t, a_[i]};
    }
    p += v * t_[i] + 0.5f * a_[i] * t_[i] * t_[i];
    v += a_[i] * t_[i];
    t -= t_[i];
  }
  return ProfileSample{target_, 0.0f, 0.0f};
}

}  // namespace joint
}  // namespace milabot
