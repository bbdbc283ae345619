#include "ram_storage.h"

#include <string.h>

namespace milabot {
namespace hil {

RamStorage::RamStorage(size_t size) : size_(size > kCapacity ? kCapacity : size) { erase(); }

void RamStorage::erase() { memset(data_, 0xFF, sizeof(data_)); }

bool RamStorage::read(uint32_t offset, uint8_t* data, size_t len) {
  if (fail_reads_ || offset > size_ || len > size_ - offset) return false;
  memcpy(data, data_ + offset, len);
  ++reads_;
  return true;
}

bool RamStorage::write(uint32_t offset, const uint8_t* data, size_t len) {
  if (fail_writes_ || offset > size_ || len > size_ - offset) return false;
  size_t n = len;
  if (tear_armed_) {
    tear_armed_ = false;
    if (tear_after_ < n) n = tear_after_;
  }
  memcpy(data_ + offset, data, n);
  ++writes_;
  return true;
}

void RamStorage::corrupt(uint32_t offset, uint8_t xor_mask) {
  if (offset < size_) data_[offset] = static_cast<uint8_t>(data_[offset] ^ xor_mask);
}

}  // namespace hil
}  // namespace milabot
