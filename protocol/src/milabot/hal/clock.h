// Time source shared by every firmware core. The board layer implements it with micros();
// hil_mocks implements it with a simulated clock that tests and the software robot advance.
#ifndef MILABOT_HAL_CLOCK_H
#define MILABOT_HAL_CLOCK_H

#include <stdint.h>

namespace milabot {
namespace hal {

class Clock {
 public:
  // Microseconds since start-up; wraps after about 71 minutes, so compare with differences.
  virtual uint32_t micros() const = 0;
  uint32_t millis() const { return micros() / 1000u; }

 protected:
  ~Clock() = default;  // never deleted through the interface (no heap in cores)
};

// Elapsed microseconds from `since` to `now`, correct across the 32-bit wrap.
inline uint32_t elapsed_us(uint32_t now, uint32_t since) { return now - since; }

}  // namespace hal
}  // namespace milabot

#endif  // MILABOT_HAL_CLOCK_H
