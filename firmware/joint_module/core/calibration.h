// The joint's calibration record in flash (hal::Storage): the motor encoder's electrical
// alignment (SimpleFOC zero_electric_angle and sensor direction) and the output encoder's count
// at the joint's zero. A record is trusted only when its magic, version, size, pole-pair count
// and CRC all match; a blank, old or worn record is reported and the joint stays uncalibrated.
// Layout (little-endian, 20 bytes, at offset 0): see docs/joint-module.md.
#ifndef MILABOT_JOINT_CALIBRATION_H
#define MILABOT_JOINT_CALIBRATION_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/hal/motor_driver.h"
#include "milabot/hal/storage.h"

namespace milabot {
namespace joint {

static const uint32_t kCalibrationMagic = 0x4A4C424Du;  // "MBLJ" little-endian
static const uint16_t kCalibrationVersion = 1;
static const size_t kCalibrationBytes = 20;

enum CalibrationFlags : uint8_t {
  kCalMotorAligned = 1u << 0,  // zero_electric_angle and direction are valid
  kCalOutputZero = 1u << 1,    // output_zero_raw was set on purpose (else the default)
};

struct Calibration {
  hal::MotorAlignment alignment;
  uint16_t output_zero_raw;
  uint8_t pole_pairs;
  uint8_t flags;
};

enum class CalibrationLoad : uint8_t {
  kOk = 0,
  kReadFailed = 1,
  kBlank = 2,        // wrong magic (never written, or erased)
  kBadVersion = 3,   // written by another firmware version
  kBadCrc = 4,       // torn write or worn flash
  kMismatch = 5,     // another motor (pole pairs) or values out of range
};

// Serialises `cal` into exactly kCalibrationBytes bytes.
void encode_calibration(const Calibration& cal, uint8_t out[kCalibrationBytes]);
CalibrationLoad decode_calibration(const uint8_t in[kCalibrationBytes], uint8_t pole_pairs,
                                   Calibration& out);
CalibrationLoad load_calibration(hal::Storage& storage, uint8_t pole_pairs, Calibration& out);
bool save_calibration(hal::Storage& storage, const Calibration& cal);
const char* calibration_load_name(CalibrationLoad result);

}  // namespace joint
}  // namespace milabot

#endif  // MILABOT_JOINT_CALIBRATION_H
