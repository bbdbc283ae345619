#include "sim_clock.h"

namespace milabot {
namespace hil {

void SimClock::advance_us(uint32_t us) {
  now_us_ += us;
  elapsed_us_ += us;
}

void SimClock::advance_s(double seconds) {
  if (seconds <= 0.0) return;
  advance_us(static_cast<uint32_t>(seconds * 1e6 + 0.5));
}

}  // namespace hil
}  // namespace milabot
