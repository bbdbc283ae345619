#include "as5047_model.h"

#include <math.h>

namespace milabot {
namespace hil {
namespace {
const double kTwoPi = 6.283185307179586;
const uint8_t kErrflBits = hal::kEncoderFraming | hal::kEncoderCommand | hal::kEncoderParity;
}  // namespace

As5047Model::As5047Model(uint32_t seed) : rng_(seed ? seed : 1u) {}

double As5047Model::uniform() {
  // xorshift32: deterministic, fast, good enough for sensor noise.
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 17;
  rng_ ^= rng_ << 5;
  return (static_cast<double>(rng_) + 1.0) / 4294967297.0;
}

double As5047Model::gaussian() {
  const double u1 = uniform();
  const double u2 = uniform();
  return sqrt(-2.0 * log(u1)) * cos(kTwoPi * u2);
}

uint16_t As5047Model::ideal_counts() const {
  double turns = angle() / kTwoPi;
  turns -= floor(turns);
  double counts = direction_ * turns * hal::kEncoderCounts + offset_;
  counts = fmod(counts, static_cast<double>(hal::kEncoderCounts));
  if (counts < 0) counts += hal::kEncoderCounts;
  return static_cast<uint16_t>(static_cast<uint32_t>(counts) % hal::kEncoderCounts);
}

hal::EncoderAngle As5047Model::read_angle() {
  ++reads_;
  hal::EncoderAngle out{0, hal::kEncoderOk};
  if (dead_) {
    out.errors = hal::kEncoderNoAnswer;
    ++errors_reported_;
    return out;
  }
  uint8_t errors = 0;
  if (glitch_reads_ > 0) {
    --glitch_reads_;
    errors = glitch_errors_;
  } else if (glitch_rate_ > 0.0 && uniform() < glitch_rate_) {
    errors = hal::kEncoderParity;
  }
  if (magnet_errors_ & (hal::kEncoderMagnetLow | hal::kEncoderCordicOverflow)) {
    // The chip still answers, but the angle is meaningless: the error flag is set on the frame.
    errors = static_cast<uint8_t>(errors | hal::kEncoderFraming);
    out.raw = static_cast<uint16_t>(static_cast<uint32_t>(uniform() * hal::kEncoderCounts) &
                                    (hal::kEncoderCounts - 1u));
  } else {
    double counts = direction_ * (angle() / kTwoPi) * hal::kEncoderCounts + offset_;
    if (sigma_ > 0.0) counts += sigma_ * gaussian();
    counts = floor(counts + 0.5);
    counts = fmod(counts, static_cast<double>(hal::kEncoderCounts));
    if (counts < 0) counts += hal::kEncoderCounts;
    out.raw = static_cast<uint16_t>(static_cast<uint32_t>(counts) % hal::kEncoderCounts);
  }
  if (errors) {
    pending_errfl_ = static_cast<uint8_t>(pending_errfl_ | (errors & kErrflBits));
    ++errors_reported_;
  }
  out.errors = errors;
  return out;
}

hal::EncoderDiagnostics As5047Model::read_diagnostics() {
  hal::EncoderDiagnostics d{};
  if (dead_) {
    d.errors = hal::kEncoderNoAnswer;
    return d;
  }
  d.magnitude = magnitude_;
  d.agc = static_cast<uint8_t>(magnitude_ > 8000 ? 40 : 128);
  // ERRFL is clear-on-read: report what the angle reads collected since the last diagnostics.
  d.errors = static_cast<uint8_t>(pending_errfl_ | magnet_errors_);
  pending_errfl_ = 0;
  return d;
}

}  // namespace hil
}  // namespace milabot
