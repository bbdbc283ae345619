// libFuzzer target (clang only, not run by ctest):
//   cmake -DCMAKE_CXX_COMPILER=clang++ ... && ninja fuzz_bus && ./fuzz_bus -max_total_time=60
// Feeds arbitrary bytes to both decoders and to a joint and a foot engine.
#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/frame.h"
#include "milabot/bus/register_file.h"
#include "milabot/bus/registers.h"

using namespace milabot::bus;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static uint8_t joint_regs[kJointRegisterBytes];
  static uint8_t foot_regs[kGripperRegisterBytes];
  static RegisterFile joint(0x10, ModuleKind::kJoint, kJointRegisters,
                            table_size(kJointRegisters), joint_regs, sizeof(joint_regs), nullptr);
  static RegisterFile foot(0x20, ModuleKind::kFoot, kGripperRegisters,
                           table_size(kGripperRegisters), foot_regs, sizeof(foot_regs), nullptr);
  static bool started = false;
  if (!started) {
    joint.begin(1, 1, 0);
    foot.begin(2, 1, 0);
    started = true;
  }
  Request req;
  Response resp;
  if (decode_request(0x10, data, size, &req) == Status::kOk) {
    uint8_t out[kMaxFrame];
    if (encode_request(0x10, req, out, sizeof(out)) != size) __builtin_trap();
  }
  decode_response(0x10, data, size, &resp);
  uint8_t out[kMaxFrame];
  joint.transact(data, size, out, sizeof(out), 0);
  foot.transact(data, size, out, sizeof(out), 0);
  return 0;
}
