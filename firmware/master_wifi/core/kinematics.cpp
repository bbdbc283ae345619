#include "kinematics.h"

#include <math.h>

namespace milabot {
namespace master {

const char* ik_status_name(IkStatus status) {
  switch (status) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kTooFar: return "foot out of reach";
    case IkStatus::kTooClose: return "feet too close";
    case IkStatus::kJointLimit: return "joint limit";
  }
  return "?";
}

float wrap_angle(float a) {
  while (a > kPi) a -= 2.0f * kPi;
  while (a <= -kPi) a += 2.0f * kPi;
  return a;
}

float round_quarter(float a) {
  const float quarter = 0.5f * kPi;
  return wrap_angle(quarter * floorf(a / quarter + 0.5f));
}

FootFrame lattice_foot(const Geometry& g, int32_t x, int32_t y, int32_t z, float yaw) {
  FootFrame f;
  f.x = static_cast<float>(x) * g.pitch_m;
  f.y = static_cast<float>(y) * g.pitch_m;
  f.z = static_cast<float>(z) * g.pitch_m;
  f.yaw = yaw;
  return f;
}

static float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

IkStatus solve(const Geometry& g, const FootFrame& a, const FootFrame& b, bool anchored_a,
               const JointVector& hint, JointVector* out) {
  const float dx = b.x - a.x;
  const float dy = b.y - a.y;
  const float horiz = sqrtf(dx * dx + dy * dy);
  // The chain plane heading: through both feet, or (feet one above the other) the current one.
  float beta0;
  if (horiz > 1e-5f) {
    beta0 = atan2f(dy, dx);
  } else if (anchored_a) {
    beta0 = wrap_angle(a.yaw + hint.q[kYawA]);
  } else {
    beta0 = wrap_angle(b.yaw - kPi - hint.q[kYawB]);
  }
  // Two planes contain both feet: heading beta0 with B ahead (d > 0), or beta0 + pi with B
  // behind (d < 0). The anchored foot's yaw joint picks the one nearer its current angle.
  float beta = beta0;
  float d = horiz;
  {
    const float alt = wrap_angle(beta0 + kPi);
    float cost0, cost1;
    if (anchored_a) {
      cost0 = fabsf(wrap_angle(wrap_angle(beta0 - a.yaw) - hint.q[kYawA]));
      cost1 = fabsf(wrap_angle(wrap_angle(alt - a.yaw) - hint.q[kYawA]));
    } else {
      cost0 = fabsf(wrap_angle(wrap_angle(b.yaw - beta0 - kPi) - hint.q[kYawB]));
      cost1 = fabsf(wrap_angle(wrap_angle(b.yaw - alt - kPi) - hint.q[kYawB]));
    }
    if (cost1 + 1e-4f < cost0) {
      beta = alt;
      d = -horiz;
    }
  }
  const float la = g.link_a_m;
  const float lb = g.link_b_m;
  const float du = d;
  const float dw = b.z - a.z;  // both ankles sit ankle_height above their soles
  const float r = sqrtf(du * du + dw * dw);
  if (r > la + lb - g.extension_margin_m) return IkStatus::kTooFar;
  if (r < 1e-4f) return IkStatus::kTooClose;
  const float cos_inner = clampf((la * la + lb * lb - r * r) / (2.0f * la * lb), -1.0f, 1.0f);
  const float bend = kPi - acosf(cos_inner);
  if (bend > g.joint_max_rad[kPitchMid] && bend > -g.joint_min_rad[kPitchMid]) {
    return IkStatus::kTooClose;
  }
  const float alpha = acosf(clampf((la * la + r * r - lb * lb) / (2.0f * la * r), -1.0f, 1.0f));
  const float theta = atan2f(dw, du);
  // Elbow up: rotate link A from the ankle-to-ankle line towards the vertical.
  const float phi1 = cosf(theta) >= 0.0f ? theta + alpha : theta - alpha;
  const float mu = la * cosf(phi1);
  const float mw = la * sinf(phi1);
  const float phi2 = atan2f(dw - mw, du - mu);

  JointVector q;
  q.q[kYawA] = wrap_angle(beta - a.yaw);
  q.q[kPitchA] = wrap_angle(0.5f * kPi - phi1);
  q.q[kPitchMid] = wrap_angle(phi1 - phi2);
  q.q[kPitchB] = wrap_angle(phi2 + 0.5f * kPi);
  q.q[kYawB] = wrap_angle(b.yaw - beta - kPi);
  for (int j = 0; j < kJointCount; ++j) {
    if (q.q[j] < g.joint_min_rad[j] - 1e-5f || q.q[j] > g.joint_max_rad[j] + 1e-5f) {
      return j == kPitchMid ? IkStatus::kTooClose : IkStatus::kJointLimit;
    }
  }
  *out = q;
  return IkStatus::kOk;
}

void forward(const Geometry& g, const FootFrame& a, const JointVector& q, FootFrame* b_out) {
  const float beta = a.yaw + q.q[kYawA];
  const float s1 = 0.5f * kPi - q.q[kPitchA];
  const float s2 = s1 - q.q[kPitchMid];
  const float s3 = s2 - q.q[kPitchB];
  const float u = g.link_a_m * cosf(s1) + g.link_b_m * cosf(s2) + g.ankle_height_m * cosf(s3);
  const float w = g.ankle_height_m + g.link_a_m * sinf(s1) + g.link_b_m * sinf(s2) +
                  g.ankle_height_m * sinf(s3);
  b_out->x = a.x + u * cosf(beta);
  b_out->y = a.y + u * sinf(beta);
  b_out->z = a.z + w;
  b_out->yaw = wrap_angle(beta + kPi + q.q[kYawB]);
}

}  // namespace master
}  // namespace milabot
