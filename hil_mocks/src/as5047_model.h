// AS5047 magnetic angle encoder model: implements hal::Encoder. 14-bit angle of a mechanical
// angle (read through a pointer the model is attached to, or set by hand), with a mounting offset
// and direction, Gaussian noise in counts (deterministic seed), a CORDIC magnitude that follows
// the magnet's distance, and error injection: glitches (ERRFL framing/parity for the next N reads
// or at random), magnet faults (MAGL/MAGH/COF) and a dead bus (no answer).
#ifndef MILABOT_HIL_AS5047_MODEL_H
#define MILABOT_HIL_AS5047_MODEL_H

#include <stdint.h>

#include "milabot/hal/encoder.h"

namespace milabot {
namespace hil {

class As5047Model final : public hal::Encoder {
 public:
  explicit As5047Model(uint32_t seed = 0x5047u);

  // The mechanical angle (rad) the magnet is at; read at every read_angle().
  void attach(const double* angle_rad) { source_ = angle_rad; }
  void set_angle(double angle_rad) { angle_ = angle_rad; source_ = nullptr; }
  void set_mounting(uint16_t offset_counts, int direction) {
    offset_ = offset_counts;
    direction_ = direction < 0 ? -1 : 1;
  }
  void set_noise(double sigma_counts) { sigma_ = sigma_counts; }
  void set_magnitude(uint16_t magnitude) { magnitude_ = magnitude; }
  // Persistent DIAAGC bits (magnet too weak/strong, CORDIC overflow); the angle is garbage while
  // MAGL or COF is set, as on the chip.
  void set_magnet_errors(uint8_t errors) { magnet_errors_ = errors; }
  // The next `reads` angle reads report `errors` (ERRFL bits: framing, parity, ...).
  void glitch_next(uint8_t reads, uint8_t errors = hal::kEncoderParity) {
    glitch_reads_ = reads;
    glitch_errors_ = errors;
  }
  // Each read fails with probability `p` (random parity errors).
  void set_glitch_rate(double p) { glitch_rate_ = p; }
  void set_dead(bool dead) { dead_ = dead; }

  hal::EncoderAngle read_angle() override;
  hal::EncoderDiagnostics read_diagnostics() override;

  // The count a perfect, noiseless read would give now.
  uint16_t ideal_counts() const;
  uint32_t reads() const { return reads_; }
  uint32_t errors_reported() const { return errors_reported_; }

 private:
  double angle() const { return source_ ? *source_ : angle_; }
  double uniform();
  double gaussian();

  const double* source_ = nullptr;
  double angle_ = 0.0;
  uint16_t offset_ = 0;
  int direction_ = 1;
  double sigma_ = 0.7;
  uint16_t magnitude_ = 5000;
  uint8_t magnet_errors_ = 0;
  uint8_t glitch_reads_ = 0;
  uint8_t glitch_errors_ = 0;
  uint8_t pending_errfl_ = 0;
  double glitch_rate_ = 0.0;
  bool dead_ = false;
  uint32_t rng_;
  uint32_t reads_ = 0;
  uint32_t errors_reported_ = 0;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_AS5047_MODEL_H
