// Simulated time: implements hal::Clock; tests and the software robot advance it explicitly, so
// every run is deterministic and as fast as the host can go.
#ifndef MILABOT_HIL_SIM_CLOCK_H
#define MILABOT_HIL_SIM_CLOCK_H

#include <stdint.h>

#include "milabot/hal/clock.h"

namespace milabot {
namespace hil {

class SimClock final : public hal::Clock {
 public:
  explicit SimClock(uint32_t start_us = 0) : now_us_(start_us) {}
  uint32_t micros() const override { return now_us_; }
  // Moves time forward; micros() wraps at 2^32 like the real one, elapsed() does not.
  void advance_us(uint32_t us);
  void advance_s(double seconds);
  // Microseconds advanced since construction (no wrap), for logs and figures.
  uint64_t elapsed() const { return elapsed_us_; }
  double seconds() const { return static_cast<double>(elapsed_us_) * 1e-6; }

 private:
  uint32_t now_us_;
  uint64_t elapsed_us_ = 0;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_SIM_CLOCK_H
