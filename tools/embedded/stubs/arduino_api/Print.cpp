// Stand-in body of the Print stub: the buffer write as a loop over the byte write, as upstream's
// Print::write(const uint8_t*, size_t). Not upstream code.
#include "Stream.h"

size_t Print::write(const uint8_t* buffer, size_t size) {
  size_t n = 0;
  while (size-- > 0 && write(*buffer++) == 1) ++n;
  return n;
}
