// Non-volatile storage in RAM: implements hal::Storage. The object outlives the cores that use it,
// so a test "resets" a module by building a new core on the same RamStorage. Starts erased (0xFF
// like flash); writes can be made to fail or be torn, and bytes can be corrupted on purpose.
#ifndef MILABOT_HIL_RAM_STORAGE_H
#define MILABOT_HIL_RAM_STORAGE_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/hal/storage.h"

namespace milabot {
namespace hil {

class RamStorage final : public hal::Storage {
 public:
  static const size_t kCapacity = 1024;

  explicit RamStorage(size_t size = 256);
  bool read(uint32_t offset, uint8_t* data, size_t len) override;
  bool write(uint32_t offset, const uint8_t* data, size_t len) override;
  size_t size() const override { return size_; }

  void erase();                                   // every byte back to 0xFF
  void corrupt(uint32_t offset, uint8_t xor_mask = 0x5A);
  void fail_writes(bool fail) { fail_writes_ = fail; }
  void fail_reads(bool fail) { fail_reads_ = fail; }
  // The next write stops after `bytes` bytes (power lost mid-write) and reports success.
  void tear_next_write(size_t bytes) { tear_after_ = bytes; tear_armed_ = true; }
  uint32_t writes() const { return writes_; }
  uint32_t reads() const { return reads_; }
  const uint8_t* bytes() const { return data_; }

 private:
  uint8_t data_[kCapacity];
  size_t size_;
  bool fail_writes_ = false;
  bool fail_reads_ = false;
  bool tear_armed_ = false;
  size_t tear_after_ = 0;
  uint32_t writes_ = 0;
  uint32_t reads_ = 0;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_RAM_STORAGE_H
