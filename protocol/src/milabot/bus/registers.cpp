#include "milabot/bus/registers.h"

#include "milabot/bus/bytes.h"

namespace milabot {
namespace bus {

namespace {

// Compile-time checks of the tables: sorted, adjacent (no gaps, no overlaps), sizes as declared.
constexpr bool contiguous(const RegisterInfo* table, size_t count) {
  for (size_t i = 1; i < count; ++i) {
    if (table[i].addr != table[i - 1].addr + type_size(table[i - 1].type)) return false;
  }
  return table[0].addr == 0;
}

static_assert(contiguous(kCommonRegisters, table_size(kCommonRegisters)), "common map has gaps");
static_assert(contiguous(kJointRegisters, table_size(kJointRegisters)), "joint map has gaps");
static_assert(contiguous(kGripperRegisters, table_size(kGripperRegisters)), "gripper map gaps");
static_assert(register_space(kCommonRegisters, table_size(kCommonRegisters)) ==
                  kCommonRegisterBytes, "common block size");
static_assert(register_space(kJointRegisters, table_size(kJointRegisters)) == kJointRegisterBytes,
              "joint map size");
static_assert(register_space(kGripperRegisters, table_size(kGripperRegisters)) ==
                  kGripperRegisterBytes, "gripper map size");
static_assert(reg::kJointPresentPosition + 4 == reg::kJointPresentVelocity, "joint layout");
static_assert(reg::kStatus + kJointStateBlockLen == reg::kJointTargetPosition, "joint state block");
static_assert(reg::kJointTargetPosition + kJointTargetBlockLen == reg::kJointVelocityLimit,
              "joint target block");
static_assert(reg::kStatus + kGripperStateBlockLen == reg::kGripperCommand, "gripper state block");
static_assert(reg::kGripperCommand + 1 == reg::kGripperUnlock, "UNLOCK must follow COMMAND");
static_assert(reg::kGripperCommand + kGripperCommandBlockLen == reg::kGripperHoldAngleUs,
              "gripper command block");
static_assert(reg::kGripperCalibrationSave + 2 == kGripperRegisterBytes, "gripper end");
static_assert(reg::kJointMotorOutputSlip + 2 == kJointRegisterBytes, "joint end");

}  // namespace

Status check_gripper_unlock(ModuleKind kind, uint8_t reg, const uint8_t* data, uint8_t len) {
  if (kind != ModuleKind::kFoot) return Status::kOk;
  const unsigned start = reg;
  const unsigned end = start + len;
  if (reg::kGripperCommand < start || reg::kGripperCommand >= end) return Status::kOk;
  const uint8_t command = data[reg::kGripperCommand - start];
  if (command != static_cast<uint8_t>(GripperCommand::kOpen) &&
      command != static_cast<uint8_t>(GripperCommand::kHoldAngle)) {
    return Status::kOk;
  }
  const unsigned unlock = reg::kGripperUnlock;
  if (unlock >= start && unlock + 2 <= end && load_u16(data + (unlock - start)) == kUnlockMagic) {
    return Status::kOk;
  }
  return Status::kRejected;
}

}  // namespace bus
}  // namespace milabot
