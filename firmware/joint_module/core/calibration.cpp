#include "calibration.h"

#include <math.h>
#include <string.h>

namespace milabot {
namespace joint {
namespace {

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of the record body.
uint16_t record_crc(const uint8_t* data, size_t len) {
  uint16_t crc = 0xFFFFu;
  for (size_t i = 0; i < len; ++i) {
    crc = static_cast<uint16_t>(crc ^ static_cast<uint16_t>(data[i] << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v & 0xFFu);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>((v >> (8 * i)) & 0xFFu);
}
uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

const size_t kBody = kCalibrationBytes - 2;

}  // namespace

void encode_calibration(const Calibration& cal, uint8_t out[kCalibrationBytes]) {
  memset(out, 0, kCalibrationBytes);
  put_u32(out + 0, kCalibrationMagic);
  put_u16(out + 4, kCalibrationVersion);
  put_u16(out + 6, static_cast<uint16_t>(kCalibrationBytes));
  uint32_t angle_bits = 0;
  memcpy(&angle_bits, &cal.alignment.zero_electric_angle, sizeof(angle_bits));
  put_u32(out + 8, angle_bits);
  put_u16(out + 12, cal.output_zero_raw);
  out[14] = cal.pole_pairs;
  out[15] = static_cast<uint8_t>(cal.alignment.direction);
  out[16] = cal.flags;
  out[17] = 0;
  put_u16(out + kBody, record_crc(out, kBody));
}

CalibrationLoad decode_calibration(const uint8_t in[kCalibrationBytes], uint8_t pole_pairs,
                                   Calibration& out) {
  if (get_u32(in + 0) != kCalibrationMagic) return CalibrationLoad::kBlank;
  if (get_u16(in + 4) != kCalibrationVersion || get_u16(in + 6) != kCalibrationBytes) {
    return CalibrationLoad::kBadVersion;
  }
  if (get_u16(in + kBody) != record_crc(in, kBody)) return CalibrationLoad::kBadCrc;
  Calibration cal{};
  const uint32_t angle_bits = get_u32(in + 8);
  memcpy(&cal.alignment.zero_electric_angle, &angle_bits, sizeof(angle_bits));
  cal.output_zero_raw = get_u16(in + 12);
  cal.pole_pairs = in[14];
  cal.alignment.direction = static_cast<int8_t>(in[15]);
  cal.flags = in[16];
  const float angle = cal.alignment.zero_electric_angle;
  const bool angle_ok = isfinite(angle) && angle >= 0.0f && angle < 6.2832f;
  const bool dir_ok = cal.alignment.direction == 1 || cal.alignment.direction == -1;
  if (cal.pole_pairs != pole_pairs || !angle_ok || !dir_ok || cal.output_zero_raw >= 16384u) {
    return CalibrationLoad::kMismatch;
  }
  out = cal;
  return CalibrationLoad::kOk;
}

CalibrationLoad load_calibration(hal::Storage& storage, uint8_t pole_pairs, Calibration& out) {
  uint8_t buf[kCalibrationBytes];
  if (!storage.read(0, buf, sizeof(buf))) return CalibrationLoad::kReadFailed;
  return decode_calibration(buf, pole_pairs, out);
}

bool save_calibration(hal::Storage& storage, const Calibration& cal) {
  uint8_t buf[kCalibrationBytes];
  encode_calibration(cal, buf);
  if (!storage.write(0, buf, sizeof(buf))) return false;
  // Read back: flash that does not keep what was written is not trusted.
  uint8_t check[kCalibrationBytes];
  return storage.read(0, check, sizeof(check)) && memcmp(buf, check, sizeof(buf)) == 0;
}

const char* calibration_load_name(CalibrationLoad result) {
  switch (result) {
    case CalibrationLoad::kOk: return "ok";
    case CalibrationLoad::kReadFailed: return "storage read failed";
    case CalibrationLoad::kBlank: return "no calibration stored (bad magic)";
    case CalibrationLoad::kBadVersion: return "calibration from another firmware version";
    case CalibrationLoad::kBadCrc: return "calibration CRC mismatch";
    case CalibrationLoad::kMismatch: return "calibration for another motor or out of range";
  }
  return "unknown";
}

}  // namespace joint
}  // namespace milabot
