#include "samd51_flash.h"

#include <Arduino.h>
#include <string.h>

namespace {

const size_t kBlockBytes = 8192;  // SAMD51 NVM erase granularity

// The reserved block: aligned to an erase block, kept by the linker. Its first bytes are 0xFF
// (not the record magic) so a freshly flashed board reads "no calibration stored"; the rest is 0.
__attribute__((used, aligned(kBlockBytes))) const uint8_t kStore[kBlockBytes] = {
    0xFF, 0xFF, 0xFF, 0xFF};

// The block as the CPU reads it. kStore is a const object with a known initializer, so the
// compiler may assume it never changes and fold reads of it into the initializer's bytes; but
// write() reprograms it. Reads go through a pointer the compiler cannot see through.
const uint8_t* store() {
  const uint8_t* p = kStore;
  __asm__("" : "+r"(p));
  return p;
}

void wait_ready() {
  while (NVMCTRL->STATUS.bit.READY == 0) {
  }
}

void command(uint32_t cmd) {
  NVMCTRL->CTRLB.reg = static_cast<uint16_t>(NVMCTRL_CTRLB_CMDEX_KEY | cmd);
  wait_ready();
}

}  // namespace

bool Samd51FlashStorage::read(uint32_t offset, uint8_t* data, size_t len) {
  if (offset > kPageBytes || len > kPageBytes - offset) return false;
  memcpy(data, store() + offset, len);
  return true;
}

bool Samd51FlashStorage::write(uint32_t offset, const uint8_t* data, size_t len) {
  if (offset > kPageBytes || len > kPageBytes - offset) return false;
  alignas(4) uint8_t page[kPageBytes];
  memcpy(page, store(), kPageBytes);
  memcpy(page + offset, data, len);

  const uint32_t addr = reinterpret_cast<uint32_t>(store());
  noInterrupts();  // the ISR's code runs from flash too; keep it out while the NVM is busy
  // Errata: disable the NVM caches while programming.
  const bool cache0 = NVMCTRL->CTRLA.bit.CACHEDIS0;
  const bool cache1 = NVMCTRL->CTRLA.bit.CACHEDIS1;
  NVMCTRL->CTRLA.bit.CACHEDIS0 = 1;
  NVMCTRL->CTRLA.bit.CACHEDIS1 = 1;
  NVMCTRL->CTRLA.bit.WMODE = NVMCTRL_CTRLA_WMODE_MAN_Val;  // the field value, not the mask
  wait_ready();
  // Error flags stay set until written with 1: clear what an earlier operation left, so the
  // check below sees this write's errors only.
  NVMCTRL->INTFLAG.reg = static_cast<uint16_t>(NVMCTRL_INTFLAG_PROGE | NVMCTRL_INTFLAG_LOCKE |
                                               NVMCTRL_INTFLAG_NVME | NVMCTRL_INTFLAG_ADDRE);
  NVMCTRL->ADDR.reg = addr;
  command(NVMCTRL_CTRLB_CMD_EB);  // erase the block
  command(NVMCTRL_CTRLB_CMD_PBC);  // clear the page buffer
  volatile uint32_t* dst = reinterpret_cast<volatile uint32_t*>(addr);
  const uint32_t* src = reinterpret_cast<const uint32_t*>(page);
  for (size_t i = 0; i < kPageBytes / 4; ++i) dst[i] = src[i];
  NVMCTRL->ADDR.reg = addr;
  command(NVMCTRL_CTRLB_CMD_WP);  // program the page
  NVMCTRL->CTRLA.bit.CACHEDIS0 = cache0;
  NVMCTRL->CTRLA.bit.CACHEDIS1 = cache1;
  const bool ok = (NVMCTRL->INTFLAG.reg & (NVMCTRL_INTFLAG_PROGE | NVMCTRL_INTFLAG_LOCKE |
                                           NVMCTRL_INTFLAG_NVME | NVMCTRL_INTFLAG_ADDRE)) == 0;
  interrupts();
  return ok && memcmp(store() + offset, data, len) == 0;
}
