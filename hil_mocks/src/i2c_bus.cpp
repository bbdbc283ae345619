#include "i2c_bus.h"

#include <string.h>

namespace milabot {
namespace hil {

SimI2cBus::SimI2cBus(SimClock* clock, uint32_t bus_hz) : clock_(clock), bus_hz_(bus_hz) {}

bool SimI2cBus::attach(uint8_t address, I2cSlave* slave) {
  address &= 0x7F;
  if (slaves_[address] != nullptr) return false;
  slaves_[address] = slave;
  return true;
}

void SimI2cBus::detach(uint8_t address) { slaves_[address & 0x7F] = nullptr; }

void SimI2cBus::reset(uint8_t address) {
  I2cSlave* s = slaves_[address & 0x7F];
  if (s != nullptr) s->on_reset();
}

void SimI2cBus::set_random_faults(double probability, uint32_t seed) {
  if (probability <= 0.0) {
    random_threshold_ = 0;
  } else if (probability >= 1.0) {
    random_threshold_ = 0xFFFFFFFFu;
  } else {
    random_threshold_ = static_cast<uint32_t>(probability * 4294967295.0);
  }
  rng_ = seed != 0 ? seed : 1;
}

uint32_t SimI2cBus::next_random() {
  // xorshift32: deterministic per seed.
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 17;
  rng_ ^= rng_ << 5;
  return rng_;
}

// Start + address byte + data bytes (9 bit times each: 8 data + ack) + stop.
void SimI2cBus::spend(size_t bytes) {
  const uint64_t bits = 2 + 9ull * (bytes + 1);
  const uint64_t us = (bits * 1000000ull + bus_hz_ - 1) / bus_hz_;
  stats_.wire_time_us += us;
  stats_.bytes += static_cast<uint32_t>(bytes);
  if (clock_ != nullptr) clock_->advance_us(static_cast<uint32_t>(us));
}

bool SimI2cBus::fail_now(uint8_t address) {
  if (stuck_ || slaves_[address] == nullptr) return true;
  if (nack_[address] > 0) {
    --nack_[address];
    return true;
  }
  return random_threshold_ != 0 && (next_random() & 1u) == 0 && next_random() < random_threshold_;
}

bool SimI2cBus::corrupt_now(uint32_t* counter) {
  if (*counter > 0) {
    --*counter;
    return true;
  }
  return random_threshold_ != 0 && (next_random() & 1u) == 0 && next_random() < random_threshold_;
}

bool SimI2cBus::write(uint8_t address, const uint8_t* data, size_t n) {
  address &= 0x7F;
  ++stats_.writes;
  if (fail_now(address)) {
    ++stats_.nacks;
    spend(0);
    return false;
  }
  spend(n);
  uint8_t copy[64];
  const size_t m = n < sizeof(copy) ? n : sizeof(copy);
  memcpy(copy, data, m);
  if (m > 0 && corrupt_now(&corrupt_w_[address])) {
    copy[next_random() % m] ^= static_cast<uint8_t>(1u << (next_random() % 8));
    ++stats_.corrupted;
  }
  slaves_[address]->on_write(copy, m);
  return true;
}

size_t SimI2cBus::read(uint8_t address, uint8_t* data, size_t n) {
  address &= 0x7F;
  ++stats_.reads;
  if (fail_now(address)) {
    ++stats_.nacks;
    spend(0);
    return 0;
  }
  spend(n);
  memset(data, 0xFF, n);
  slaves_[address]->on_read(data, n);
  if (n > 0 && corrupt_now(&corrupt_r_[address])) {
    data[next_random() % n] ^= static_cast<uint8_t>(1u << (next_random() % 8));
    ++stats_.corrupted;
  }
  return n;  // an I2C master clocks every byte it asked for
}

void SimI2cBus::pause_us(uint32_t us) {
  if (clock_ != nullptr) clock_->advance_us(us);
}

}  // namespace hil
}  // namespace milabot
