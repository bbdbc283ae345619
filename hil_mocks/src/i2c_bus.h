// A simulated I2C bus: implements the master's bus::I2cPort; slaves attach by 7-bit address.
// Designed for the software robot as much as for tests: a slave is anything implementing
// I2cSlave (fake register-level modules in tests, the REAL joint/gripper cores' register files
// through a thin adapter later), and time on the wire is accounted at the bus clock (9 bits a
// byte plus start/stop), optionally advancing a SimClock.
//
// Fault injection (each counted, so tests can assert the master recovered from exactly them):
//   nack(address, n)        the next n transactions to `address` are not acknowledged
//   corrupt_write(addr, n)  the next n writes reach the slave with one byte flipped
//   corrupt_read(addr, n)   the next n reads return one byte flipped
//   set_stuck(true)         SDA held low: every transaction fails until released
//   reset(address)          the slave reboots (I2cSlave::on_reset)
//   set_random_faults(p, seed)  each transaction NACKs or is corrupted with probability p
#ifndef MILABOT_HIL_I2C_BUS_H
#define MILABOT_HIL_I2C_BUS_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/bus_master.h"
#include "sim_clock.h"

namespace milabot {
namespace hil {

class I2cSlave {
 public:
  // The master wrote `n` bytes to this slave (after the address was acknowledged).
  virtual void on_write(const uint8_t* data, size_t n) = 0;
  // The master reads `n` bytes; the slave fills what it has and returns that count (the rest of
  // the transaction reads 0xFF, the idle level of SDA).
  virtual size_t on_read(uint8_t* data, size_t n) = 0;
  // Power cycle (fault injection).
  virtual void on_reset() = 0;

 protected:
  ~I2cSlave() = default;
};

struct I2cStats {
  uint32_t writes = 0;
  uint32_t reads = 0;
  uint32_t bytes = 0;
  uint32_t nacks = 0;          // transactions not acknowledged (absent, injected, stuck)
  uint32_t corrupted = 0;      // transactions with a flipped byte
  uint64_t wire_time_us = 0;   // time the bus was busy
};

class SimI2cBus final : public bus::I2cPort {
 public:
  explicit SimI2cBus(SimClock* clock = nullptr, uint32_t bus_hz = 400000);

  bool attach(uint8_t address, I2cSlave* slave);
  void detach(uint8_t address);
  I2cSlave* slave(uint8_t address) const { return slaves_[address & 0x7F]; }

  // bus::I2cPort
  bool write(uint8_t address, const uint8_t* data, size_t n) override;
  size_t read(uint8_t address, uint8_t* data, size_t n) override;
  void pause_us(uint32_t us) override;

  // Fault injection.
  void nack(uint8_t address, uint32_t count) { nack_[address & 0x7F] += count; }
  void corrupt_write(uint8_t address, uint32_t count) { corrupt_w_[address & 0x7F] += count; }
  void corrupt_read(uint8_t address, uint32_t count) { corrupt_r_[address & 0x7F] += count; }
  void set_stuck(bool stuck) { stuck_ = stuck; }
  void reset(uint8_t address);
  void set_random_faults(double probability, uint32_t seed);

  const I2cStats& stats() const { return stats_; }

 private:
  bool fail_now(uint8_t address);
  bool corrupt_now(uint32_t* counter);
  uint32_t next_random();
  void spend(size_t bytes);

  SimClock* clock_;
  uint32_t bus_hz_;
  I2cSlave* slaves_[128] = {};
  uint32_t nack_[128] = {};
  uint32_t corrupt_w_[128] = {};
  uint32_t corrupt_r_[128] = {};
  bool stuck_ = false;
  uint32_t random_threshold_ = 0;  // out of 2^32
  uint32_t rng_ = 1;
  I2cStats stats_;
};

}  // namespace hil
}  // namespace milabot

#endif  // MILABOT_HIL_I2C_BUS_H
