// Stand-in registers for the library stubs of the embedded check (tools/embedded_check.py,
// docs/embedded-check.md). Every stub body reads or writes one of these volatile locations, so
// the compiler keeps each call and its arguments and nothing the board layer does folds away,
// while the stubs add no RAM of their own. The addresses are never dereferenced at run time:
// the images are linked, never run. This is MILAbot's own file, not part of any library.
#ifndef MILABOT_EMBEDDED_STUBS_STANDIN_H
#define MILABOT_EMBEDDED_STUBS_STANDIN_H

#include <stddef.h>
#include <stdint.h>

namespace standin {

inline volatile uint8_t& reg8(uintptr_t address) {
  return *reinterpret_cast<volatile uint8_t*>(address);
}
inline volatile uint16_t& reg16(uintptr_t address) {
  return *reinterpret_cast<volatile uint16_t*>(address);
}
inline volatile uint32_t& reg32(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}
inline volatile float& regf(uintptr_t address) {
  return *reinterpret_cast<volatile float*>(address);
}

// Copies n bytes out to a stand-in data register, one store each (a transmit FIFO).
inline void put(uintptr_t address, const void* data, size_t n) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) reg8(address) = p[i];
}
// Fills n bytes from a stand-in data register (a receive FIFO).
inline void get(uintptr_t address, void* data, size_t n) {
  uint8_t* p = static_cast<uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) p[i] = reg8(address);
}

}  // namespace standin

#endif  // MILABOT_EMBEDDED_STUBS_STANDIN_H
