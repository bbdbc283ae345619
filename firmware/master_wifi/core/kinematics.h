// Inverse kinematics of the five-joint inchworm, in lattice coordinates.
//
// The chain, from foot A to foot B: yaw_a (about the vertical at foot A), pitch_a (ankle A),
// pitch_mid, pitch_b (ankle B), yaw_b. Both ankle pitch axes sit `ankle_height` above their
// soles; the links between them are `link_a` and `link_b`. The geometry is solved in the
// vertical plane of the chain with foot A as the base, whichever foot bears the weight: a stance
// (both feet flat) has the same joint angles whether A or B is the anchored foot.
//
// Joint conventions (all angles rad, 0 = the straight upright chain):
//   pitch_a   = s0 - s1, pitch_mid = s1 - s2, pitch_b = s2 - s3, with s_i the direction in the
//               chain plane of: s0 sole A -> ankle A, s1 link_a, s2 link_b, s3 ankle B -> sole B.
//               Both soles flat means s0 = +pi/2 and s3 = -pi/2, so pitch_a + pitch_mid + pitch_b
//               = +-pi (the test checks it).
//   yaw_a     = beta - psi_a (beta: world heading of the chain plane, from A towards B for a
//               positive in-plane distance; psi_a: world yaw of foot A)
//   yaw_b     = psi_b - beta - pi (foot B faces back along the chain when yaw_b = 0)
// The middle joint always bends upwards ("elbow up").
//
// Calibration: the joint module is commanded `ik + offset[j]` and reports `measured`; the master
// works in IK angles, `measured - offset[j]` (per-robot offsets stored with the key).
#ifndef MILABOT_MASTER_KINEMATICS_H
#define MILABOT_MASTER_KINEMATICS_H

#include <stdint.h>

namespace milabot {
namespace master {

constexpr int kJointCount = 5;
enum JointIndex : uint8_t { kYawA = 0, kPitchA = 1, kPitchMid = 2, kPitchB = 3, kYawB = 4 };

constexpr float kPi = 3.14159265358979f;

// Defaults are protocol/robot/milabot_robot.json (a test checks them against that file).
struct Geometry {
  float pitch_m = 0.065f;
  float ankle_height_m = 0.050f;
  float link_a_m = 0.140f;
  float link_b_m = 0.140f;
  // Kept off full extension when solving (mechanical margin; the planner keeps a larger one).
  float extension_margin_m = 0.005f;
  float joint_min_rad[kJointCount] = {-2.8f, -2.2f, -2.2f, -2.2f, -2.8f};
  float joint_max_rad[kJointCount] = {2.8f, 2.2f, 2.2f, 2.2f, 2.8f};
};

struct Calibration {
  float offset_rad[kJointCount] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
};

struct JointVector {
  float q[kJointCount] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
};

// A foot's sole point in metres (world frame, z up, origin at lattice vertex 0,0 level 0) and
// its world yaw in rad.
struct FootFrame {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  float yaw = 0.0f;
};

enum class IkStatus : uint8_t { kOk = 0, kTooFar, kTooClose, kJointLimit };

const char* ik_status_name(IkStatus status);

// Wraps an angle to (-pi, pi].
float wrap_angle(float a);
// The multiple of pi/2 nearest to `a` (a foot lands aligned with the lattice).
float round_quarter(float a);

// Lattice vertex (x, y) at level z to the sole point of a foot standing there.
FootFrame lattice_foot(const Geometry& g, int32_t x, int32_t y, int32_t z, float yaw);

// Joint angles that put both soles flat at `a` and `b`. `hint` is the current joint vector:
// of the two planes through both feet (beta and beta + pi) the one nearer the current yaw of
// the anchored foot's joint is used, so the chain never spins half a turn. `anchored_a` says
// which foot bears the weight (its yaw joint picks the plane; the other foot's yaw follows its
// requested yaw). Returns kOk and fills `out`, or the reason there is no solution.
IkStatus solve(const Geometry& g, const FootFrame& a, const FootFrame& b, bool anchored_a,
               const JointVector& hint, JointVector* out);

// Forward kinematics for the tests and the pose check: from foot A's frame and the joints, the
// sole point and yaw of foot B (assuming foot B flat is not required: `b_out->z` is its sole).
void forward(const Geometry& g, const FootFrame& a, const JointVector& q, FootFrame* b_out);

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_KINEMATICS_H
