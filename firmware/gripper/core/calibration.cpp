#include "calibration.h"

#include <string.h>

#include "milabot/bus/bytes.h"
#include "milabot/bus/crc16.h"

namespace milabot {
namespace gripper {
namespace {

static_assert(sizeof(Calibration) == 2 * kCalibrationFields, "Calibration is seven u16, no padding");

uint16_t span(uint16_t a, uint16_t b) {
  return a > b ? static_cast<uint16_t>(a - b) : static_cast<uint16_t>(b - a);
}

const size_t kFieldsOffset = 3;
const size_t kCrcOffset = kFieldsOffset + 2 * kCalibrationFields;
static_assert(kCrcOffset + 2 == kRecordSize, "record size");

// Nominal values (flash). Foot: FeeTech standard servo, about 0.09 deg/us, a 72 degree jaw stroke
// in 1 s. Carrier: MG90S micro servo, a 54 degree petal stroke in 0.4 s.
const Calibration kNominal[2] = {
    {1100, 1900, 1502, 2594, 40, 800, 600},
    {1800, 1200, 2458, 1638, 40, 1500, 400},
};

}  // namespace

Calibration default_calibration(Kind kind) { return kNominal[kind == Kind::kFoot ? 0 : 1]; }

bool calibration_valid(const Calibration& cal) {
  if (cal.open_us < kServoMinUs || cal.open_us > kServoMaxUs) return false;
  if (cal.closed_us < kServoMinUs || cal.closed_us > kServoMaxUs) return false;
  if (span(cal.open_us, cal.closed_us) < kMinEndpointSpanUs) return false;
  if (cal.pot_open > kPotMax || cal.pot_closed > kPotMax) return false;
  if (cal.tolerance < kMinTolerance || cal.tolerance > kMaxTolerance) return false;
  const uint16_t pot_span = span(cal.pot_open, cal.pot_closed);
  if (pot_span < kMinPotSpan || pot_span <= 2u * cal.tolerance) return false;
  if (cal.slew_us_per_s > kMaxSlewUsPerS) return false;
  return cal.jam_timeout_ms >= kMinJamTimeoutMs && cal.jam_timeout_ms <= kMaxJamTimeoutMs;
}

void encode_record(const Calibration& cal, uint8_t out[kRecordSize]) {
  out[0] = kRecordMagic0;
  out[1] = kRecordMagic1;
  out[2] = kRecordVersion;
  uint16_t fields[kCalibrationFields];
  calibration_to_fields(cal, fields);
  for (size_t i = 0; i < kCalibrationFields; ++i) {
    bus::store_u16(out + kFieldsOffset + 2 * i, fields[i]);
  }
  bus::store_u16(out + kCrcOffset, bus::crc16_ccitt(out, kCrcOffset));
}

bool decode_record(const uint8_t in[kRecordSize], Calibration* cal) {
  if (in[0] != kRecordMagic0 || in[1] != kRecordMagic1 || in[2] != kRecordVersion) return false;
  if (bus::load_u16(in + kCrcOffset) != bus::crc16_ccitt(in, kCrcOffset)) return false;
  uint16_t fields[kCalibrationFields];
  for (size_t i = 0; i < kCalibrationFields; ++i) {
    fields[i] = bus::load_u16(in + kFieldsOffset + 2 * i);
  }
  const Calibration c = calibration_from_fields(fields);
  if (!calibration_valid(c)) return false;
  *cal = c;
  return true;
}

bool load_calibration(hal::Storage& storage, Calibration* cal) {
  uint8_t record[kRecordSize];
  if (!storage.read(kRecordOffset, record, kRecordSize)) return false;
  return decode_record(record, cal);
}

bool save_calibration(hal::Storage& storage, const Calibration& cal) {
  if (!calibration_valid(cal)) return false;
  uint8_t record[kRecordSize];
  encode_record(cal, record);
  if (!storage.write(kRecordOffset, record, kRecordSize)) return false;
  // Read back: EEPROM cells wear out and power can drop mid-write; an unverified record is not
  // reported saved (and the CRC makes a torn one invisible at the next boot).
  Calibration back;
  return load_calibration(storage, &back) && memcmp(&back, &cal, sizeof cal) == 0;
}

}  // namespace gripper
}  // namespace milabot
