// Absolute magnetic angle encoder (AS5047 class: 14-bit angle over SPI, error flag on every frame,
// diagnostics and CORDIC magnitude in separate registers). The board layer implements it with
// SimpleFOCDrivers' MagneticSensorAS5047; hil_mocks with a model (noise, error flags, magnitude).
#ifndef MILABOT_HAL_ENCODER_H
#define MILABOT_HAL_ENCODER_H

#include <stdint.h>

namespace milabot {
namespace hal {

// Counts per turn of a 14-bit encoder.
static const uint16_t kEncoderCounts = 16384u;

// Error bits an encoder read can report (ERRFL and DIAAGC of the AS5047, plus "no answer").
enum EncoderError : uint8_t {
  kEncoderOk = 0,
  kEncoderFraming = 1u << 0,         // ERRFL.FRERR: SPI frame error
  kEncoderCommand = 1u << 1,         // ERRFL.INVCOMM: invalid command
  kEncoderParity = 1u << 2,          // ERRFL.PARERR or a bad parity bit in the answer
  kEncoderMagnetLow = 1u << 3,       // DIAAGC.MAGL: field too weak (magnet missing / too far)
  kEncoderMagnetHigh = 1u << 4,      // DIAAGC.MAGH: field too strong
  kEncoderCordicOverflow = 1u << 5,  // DIAAGC.COF: angle invalid
  kEncoderNoAnswer = 1u << 6,        // nothing came back (bus stuck at 0x0000 or 0xFFFF)
};

// One fast angle read (one SPI transfer).
struct EncoderAngle {
  uint16_t raw;    // 0 .. kEncoderCounts-1
  uint8_t errors;  // EncoderError bits of this read (kEncoderOk: the angle is valid)
};

// A slow diagnostic read (two or three SPI transfers; the core asks for it at a low rate).
struct EncoderDiagnostics {
  uint16_t magnitude;  // CORDIC magnitude, 14-bit
  uint8_t agc;         // automatic gain control value
  uint8_t errors;      // EncoderError bits (ERRFL, cleared by the read, and DIAAGC)
};

class Encoder {
 public:
  virtual EncoderAngle read_angle() = 0;
  virtual EncoderDiagnostics read_diagnostics() = 0;

 protected:
  ~Encoder() = default;  // never deleted through the interface (no heap in cores)
};

}  // namespace hal
}  // namespace milabot

#endif  // MILABOT_HAL_ENCODER_H
