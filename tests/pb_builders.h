// nanopb message builders shared by the native suites (test code: may use the C++ library).
#ifndef MILABOT_TESTS_PB_BUILDERS_H
#define MILABOT_TESTS_PB_BUILDERS_H

#include <stdint.h>

#include "milabot.pb.h"

namespace milabot {
namespace pb_builders {

inline milabot_v1_Vec3i vec(int32_t x, int32_t y, int32_t z) {
  milabot_v1_Vec3i v = milabot_v1_Vec3i_init_zero;
  v.x = x;
  v.y = y;
  v.z = z;
  return v;
}

inline milabot_v1_Pose pose(milabot_v1_Vec3i a, milabot_v1_Vec3i b, milabot_v1_Heading h,
                            milabot_v1_Foot anchored) {
  milabot_v1_Pose p = milabot_v1_Pose_init_zero;
  p.has_foot_a = p.has_foot_b = true;
  p.foot_a = a;
  p.foot_b = b;
  p.heading = h;
  p.anchored = anchored;
  return p;
}

}  // namespace pb_builders
}  // namespace milabot

#endif  // MILABOT_TESTS_PB_BUILDERS_H
