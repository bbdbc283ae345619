// Master side of the MILAbot I2C bus (docs/bus.md, "Master"): builds requests, verifies responses
// (CRC, seq, status) and retries a bounded number of times over an abstract I2C port.
//
// Scatter/gather: run() writes the request of every transfer first, then reads every response,
// so each module has the time of the other writes to service its mailbox (no idle wait); a
// transfer that failed is retried in the next round:
//   NACK on write                 -> write again (same seq)
//   response CRC bad / short      -> read again, then write again (same seq: the module replays)
//   response answers another seq  -> write again (the module never got ours)
//   BUSY                          -> read again after pause_us (no rewrite)
//   BAD_CRC / SHORT_FRAME / BAD_LENGTH status (request damaged on the way) -> write again
//   BAD_SEQUENCE                  -> resync: the same request again with seq 0 (it was not
//                                    executed, so this stays at-most-once), then 1, 2, ...
//   any other status              -> final: the module's verdict (OK or its error)
// The seq always advances after a transfer, answered or not: if the module executed a request
// whose answer was lost, the next seq is still last+1 for it; if it did not, it answers
// BAD_SEQUENCE and the master resyncs. A module never seen (or after resync()) gets seq 0 first.
#ifndef MILABOT_BUS_BUS_MASTER_H
#define MILABOT_BUS_BUS_MASTER_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/config.h"
#include "milabot/bus/frame.h"
#include "milabot/bus/status.h"

namespace milabot {
namespace bus {

#if MILABOT_BUS_MASTER

// The board's I2C master (Wire on the ESP32-C3; hil_mocks' simulated bus in tests).
class I2cPort {
 public:
  // One I2C write transaction; true when the address and every byte were acknowledged.
  virtual bool write(uint8_t address, const uint8_t* data, size_t n) = 0;
  // One I2C read transaction of `n` bytes; returns the bytes received (0 on NACK).
  virtual size_t read(uint8_t address, uint8_t* data, size_t n) = 0;
  // Waits before re-reading a BUSY module (board: delayMicroseconds; tests: advance a clock).
  virtual void pause_us(uint32_t us) = 0;

 protected:
  ~I2cPort() = default;
};

struct MasterConfig {
  uint8_t attempts;       // writes of one request, resyncs included (>= 1)
  uint8_t reads;          // reads per write (BUSY polls and damaged responses) (>= 1)
  uint16_t busy_pause_us; // pause before re-reading a BUSY module
};

constexpr MasterConfig kDefaultMasterConfig = {4, 4, 100};

struct MasterStats {
  uint32_t transfers;     // transfers run
  uint32_t failures;      // transfers that ended with a master-side status (NACK, ...)
  uint32_t rewrites;      // request writes beyond the first
  uint32_t rereads;       // response reads beyond the first per write
  uint32_t nacks;
  uint32_t bad_responses; // responses with a bad CRC, short, or another seq
  uint32_t busy;          // BUSY answers
  uint32_t resyncs;       // BAD_SEQUENCE answers that made the master resync
};

// One request to one module and its outcome. Fill address and request (seq is set by the master).
struct Transfer {
  uint8_t address;
  Request request;
  Response response;  // valid when `result` is a wire status
  Status result;      // OK, the module's error status, or a master-side status (>= 0x80)
  // Bookkeeping of run() (no need to set them).
  uint8_t writes;
  uint8_t reads;
  uint8_t phase;
};

class BusMaster {
 public:
  explicit BusMaster(I2cPort& port, MasterConfig config = kDefaultMasterConfig);

  // Runs every transfer (scatter/gather with retries, see above). Returns kOk when every transfer
  // ended OK, else the result of the first one that did not. Transfers to the same address run
  // one after another (a module holds one request at a time).
  Status run(Transfer* transfers, size_t count);

  // Single transfers. `out` receives `len` bytes read. kBadArgument when a frame cannot carry it.
  Status read(uint8_t address, uint8_t reg, uint8_t len, uint8_t* out);
  Status write(uint8_t address, uint8_t reg, const uint8_t* data, uint8_t len);
  Status write_read(uint8_t address, uint8_t reg, const uint8_t* data, uint8_t len,
                    uint8_t read_reg, uint8_t read_len, uint8_t* out);

  // Typed single-register access (little-endian).
  Status read_u8(uint8_t address, uint8_t reg, uint8_t* value);
  Status read_u16(uint8_t address, uint8_t reg, uint16_t* value);
  Status read_i16(uint8_t address, uint8_t reg, int16_t* value);
  Status read_u32(uint8_t address, uint8_t reg, uint32_t* value);
  Status read_i32(uint8_t address, uint8_t reg, int32_t* value);
  Status write_u8(uint8_t address, uint8_t reg, uint8_t value);
  Status write_u16(uint8_t address, uint8_t reg, uint16_t value);
  Status write_i16(uint8_t address, uint8_t reg, int16_t value);
  Status write_u32(uint8_t address, uint8_t reg, uint32_t value);
  Status write_i32(uint8_t address, uint8_t reg, int32_t value);

  // The next request to `address` uses seq 0 (e.g. after the master itself restarted a module).
  void resync(uint8_t address);
  // The seq the next request to `address` will carry (0 = resync).
  uint8_t next_seq_for(uint8_t address) const { return next_seq_[address & 0x7F]; }

  const MasterStats& stats() const { return stats_; }
  void reset_stats();

 private:
  Status run_batch(Transfer* transfers, size_t count);
  void write_step(Transfer& t);
  bool read_step(Transfer& t);  // true when the transfer waits on a BUSY module
  void finish(Transfer& t, Status result);

  I2cPort& port_;
  MasterConfig config_;
  MasterStats stats_;
  uint8_t next_seq_[128];
};

#endif  // MILABOT_BUS_MASTER

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_BUS_MASTER_H
