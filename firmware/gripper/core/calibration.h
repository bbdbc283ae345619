// Per-module calibration of a gripper: its servo endpoints, the potentiometer readings at them and
// its motion limits, kept in the ATtiny's EEPROM as one record with a magic, a version and a CRC so
// that a blank, foreign or half-written EEPROM is never trusted (the nominal values of the kind are
// used and the module says it is not calibrated). Record layout: docs/gripper-module.md.
//
// The KIND (foot or carrier) is not in the record: it follows from the module's bus address
// (bus::kind_for_address), so the master and the module can never disagree about which modules
// need the unlock to open.
#ifndef MILABOT_GRIPPER_CALIBRATION_H
#define MILABOT_GRIPPER_CALIBRATION_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "milabot/hal/storage.h"

namespace milabot {
namespace gripper {

// A foot holds the robot to the lattice (FeeTech servo) and opens only with the unlock value; a
// carrier holds a block in a petal (MG90S) and opens on command.
enum class Kind : uint8_t { kFoot = 0, kCarrier = 1 };

// Seven u16 fields in this order, which is also their order in the EEPROM record and in the bus
// register map (ENDPOINT_OPEN_US 0x20 .. JAM_TIMEOUT_MS 0x2C): code copies them as one array.
struct Calibration {
  uint16_t open_us;         // servo pulse at the open endpoint
  uint16_t closed_us;       // servo pulse at the closed endpoint
  uint16_t pot_open;        // potentiometer counts (12-bit) measured at the open endpoint
  uint16_t pot_closed;      // potentiometer counts measured at the closed endpoint
  uint16_t tolerance;       // counts: the band around a target that counts as arrived
  uint16_t slew_us_per_s;   // servo setpoint slew limit; 0 = none (jump)
  uint16_t jam_timeout_ms;  // time allowed after the setpoint arrives before a jam is declared
};

const size_t kCalibrationFields = 7;

// The fields as an array (in the order above) and back.
inline void calibration_to_fields(const Calibration& cal, uint16_t out[kCalibrationFields]) {
  memcpy(out, &cal, sizeof cal);
}
inline Calibration calibration_from_fields(const uint16_t in[kCalibrationFields]) {
  Calibration cal;
  memcpy(&cal, in, sizeof cal);
  return cal;
}

// Limits (the bus register ranges of docs/bus.md, plus consistency between registers).
const uint16_t kServoMinUs = 500;
const uint16_t kServoMaxUs = 2500;
const uint16_t kPotMax = 4095;            // 12-bit ADC
const uint16_t kMinEndpointSpanUs = 100;  // open and closed pulses at least this far apart
const uint16_t kMinPotSpan = 40;          // and their readings at least this far apart
const uint16_t kMinTolerance = 1;
const uint16_t kMaxTolerance = 1000;
const uint16_t kMaxSlewUsPerS = 60000;
const uint16_t kMinJamTimeoutMs = 50;
const uint16_t kMaxJamTimeoutMs = 10000;

// EEPROM record: magic "MG", version, the seven fields little-endian, then a CRC-16/CCITT-FALSE.
const uint8_t kRecordMagic0 = 'M';
const uint8_t kRecordMagic1 = 'G';
const uint8_t kRecordVersion = 1;
const size_t kRecordSize = 19;
const uint32_t kRecordOffset = 0;

// Nominal values of a kind (FeeTech foot or MG90S carrier) before the module is calibrated.
Calibration default_calibration(Kind kind);

// True when every field is within its limits, the endpoints are far enough apart and the
// potentiometer span is wider than twice the tolerance (so open and closed bands cannot overlap).
bool calibration_valid(const Calibration& cal);

// Serialises to / parses from the EEPROM record; parse fails on magic, version, CRC or limits.
void encode_record(const Calibration& cal, uint8_t out[kRecordSize]);
bool decode_record(const uint8_t in[kRecordSize], Calibration* cal);

// Storage round trip. load() leaves *cal untouched and returns false when no valid record exists;
// save() reads the record back and returns false unless it verifies.
bool load_calibration(hal::Storage& storage, Calibration* cal);
bool save_calibration(hal::Storage& storage, const Calibration& cal);

}  // namespace gripper
}  // namespace milabot

#endif  // MILABOT_GRIPPER_CALIBRATION_H
