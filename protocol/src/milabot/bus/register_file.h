// Slave side of the MILAbot I2C bus: a module's register bytes, the request engine and the
// ISR-to-loop handoff (docs/bus.md, "Slave engine" and "ISR handoff").
//
// Handoff (no locks, single-core MCUs):
//   I2C receive ISR  -> receive(bytes, n): copies the raw request into the mailbox (only when the
//                       mailbox is empty; a frame arriving while one is pending is dropped and
//                       counted as an overrun, the master then sees BUSY or a stale seq and
//                       retries). A zero-byte write (address probe) is ignored.
//   main loop        -> service(now_ms): decodes and executes the pending request (validation,
//                       hooks, atomic apply), builds the response, then frees the mailbox. Call it
//                       every loop iteration; control code reads/writes typed values in the same
//                       context, so it never sees a half-applied write.
//   I2C request ISR  -> respond(out, max): copies the finished response, or a BUSY frame echoing
//                       the pending seq while service() has not run yet. Never blocks.
// The mailbox flag is the only variable both sides write; each buffer has one writer at a time.
//
// Request engine (service):
//   1. frame errors (SHORT_FRAME, BAD_CRC, BAD_OP, BAD_LENGTH from decode_request): answered with
//      the received seq/reg echoed, counted, NOT executed and seq NOT consumed;
//   2. seq: equal to the last executed seq with the same CRC -> RETRY: the stored response is
//      replayed, nothing runs again (writes are at-most-once); 0 -> resync, executed; last+1
//      (1..255 wrapping to 1) -> executed; anything else -> BAD_SEQUENCE (not executed);
//   3. executed requests consume their seq and store their response (OK or error) for replay:
//      register checks (UNKNOWN_REGISTER, BAD_LENGTH, READ_ONLY, OUT_OF_RANGE), then the module
//      hook validate_write (REJECTED, ...), and only then the bytes apply, all or nothing; a
//      WRITE_READ validates its read block too before anything applies.
//   Every error response increments BUS_ERRORS (saturating) and sets LAST_ERROR.
// Common registers handled here: STATUS writes clear the bits written as 1 (RESET,
// WATCHDOG_EXPIRED); W registers (CLEAR_FAULTS, UNLOCK, CALIBRATION_SAVE) read as 0 after the
// hook saw them; BUS_ERRORS, LAST_ERROR, BUS_ADDRESS, MODULE_KIND, PROTOCOL_VERSION are kept here.
#ifndef MILABOT_BUS_REGISTER_FILE_H
#define MILABOT_BUS_REGISTER_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "milabot/bus/bytes.h"
#include "milabot/bus/frame.h"
#include "milabot/bus/registers.h"
#include "milabot/bus/status.h"

namespace milabot {
namespace bus {

// What a module adds to the generic engine. Both run in the loop context (inside service()).
class RegisterHooks {
 public:
  // Called after the generic checks passed and before anything applies; `data` are the new bytes
  // for [reg, reg + len) (current values are still readable through the RegisterFile). Return
  // kOk to accept, or an error (kRejected for a safety rule, kOutOfRange for a cross-register
  // limit such as a target beyond the soft limits, kBusy if the module cannot take it now).
  virtual Status validate_write(uint8_t reg, const uint8_t* data, uint8_t len) = 0;
  // Called after the bytes applied (W registers still hold the written value during the call).
  virtual void on_write(uint8_t reg, uint8_t len) = 0;

 protected:
  ~RegisterHooks() = default;  // never deleted through the interface
};

class RegisterFile {
 public:
  // `storage` (at least register_space(table) bytes) is owned by the module, e.g.
  // `uint8_t regs_[kJointRegisterBytes]`. `hooks` may be null. Nothing is usable before begin().
  RegisterFile(uint8_t address, ModuleKind kind, const RegisterInfo* table, size_t count,
               uint8_t* storage, size_t storage_size, RegisterHooks* hooks);

  // Reset values from the table, identity registers, STATUS = RESET, seq state cleared, watchdog
  // timer started. Call once at boot (and from tests to simulate a module reset).
  void begin(uint32_t uid, uint16_t fw_version, uint32_t now_ms);

  // ---- ISR side ----
  void receive(const uint8_t* data, size_t n);
  size_t respond(uint8_t* out, size_t max);

  // ---- loop side ----
  // Executes a pending request; true when one was processed.
  bool service(uint32_t now_ms);
  // True while the bus has been silent (no request addressed here with a good CRC) for longer
  // than WATCHDOG_TIMEOUT_MS (0 = off); on expiry sets STATUS.WATCHDOG_EXPIRED (latched, W1C).
  bool watchdog_expired(uint32_t now_ms);
#if MILABOT_BUS_MASTER
  // receive + service + respond in one call, for tests and simulated buses without an ISR.
  size_t transact(const uint8_t* request, size_t n, uint8_t* response, size_t max,
                  uint32_t now_ms);
#endif

  // Typed access to register values (module side: present values, faults, mode...). Out-of-map
  // addresses read 0 and ignore writes. No range checks: the module is trusted.
  uint8_t get_u8(uint8_t reg) const { return fits(reg, 1) ? regs_[reg] : 0; }
  int8_t get_i8(uint8_t reg) const { return static_cast<int8_t>(get_u8(reg)); }
  uint16_t get_u16(uint8_t reg) const { return fits(reg, 2) ? load_u16(regs_ + reg) : 0; }
  int16_t get_i16(uint8_t reg) const { return static_cast<int16_t>(get_u16(reg)); }
  uint32_t get_u32(uint8_t reg) const { return fits(reg, 4) ? load_u32(regs_ + reg) : 0; }
  int32_t get_i32(uint8_t reg) const { return static_cast<int32_t>(get_u32(reg)); }
  void set_u8(uint8_t reg, uint8_t value) {
    if (fits(reg, 1)) regs_[reg] = value;
  }
  void set_i8(uint8_t reg, int8_t value) { set_u8(reg, static_cast<uint8_t>(value)); }
  void set_u16(uint8_t reg, uint16_t value) {
    if (fits(reg, 2)) store_u16(regs_ + reg, value);
  }
  void set_i16(uint8_t reg, int16_t value) { set_u16(reg, static_cast<uint16_t>(value)); }
  void set_u32(uint8_t reg, uint32_t value) {
    if (fits(reg, 4)) store_u32(regs_ + reg, value);
  }
  void set_i32(uint8_t reg, int32_t value) { set_u32(reg, static_cast<uint32_t>(value)); }

  // STATUS helpers: set and clear flag bits (status_flag::...).
  uint8_t status_flags() const { return get_u8(reg::kStatus); }
  void update_status_flags(uint8_t set, uint8_t clear);
  // Publishes latched faults: FAULT_BITS, FAULT_CODE (kept at the first fault until bits clear)
  // and STATUS.FAULT.
  void publish_faults(uint16_t bits, uint8_t first_fault_code);

  // Introspection.
  uint8_t address() const { return address_; }
  ModuleKind kind() const { return kind_; }
  uint8_t last_seq() const { return last_seq_; }
  uint16_t bus_errors() const { return get_u16(reg::kBusErrors); }
  uint16_t overruns() const { return overruns_; }
  // The table entry starting exactly at `reg`, or null.
  const RegisterInfo* find(uint8_t reg) const;
  const uint8_t* bytes() const { return regs_; }

 private:
  enum : uint8_t { kMailboxEmpty = 0, kMailboxFull = 1 };

  bool fits(uint8_t reg, unsigned size) const { return reg + size <= space_; }

  void execute(uint32_t now_ms);
  Status check_block(uint8_t reg, uint8_t len, bool write, const uint8_t* data) const;
  Status check_value(const RegisterInfo& info, const uint8_t* bytes) const;
  void apply_write(uint8_t reg, const uint8_t* data, uint8_t len);
  void clear_write_only(uint8_t reg, uint8_t len);
  void build_error(uint8_t seq, uint8_t reg, Status status);
  void build_response(uint8_t seq, Status status, uint8_t reg, uint8_t len);
  void count_error(Status status);

  uint8_t address_;
  ModuleKind kind_;
  const RegisterInfo* table_;
  uint8_t count_;
  uint8_t* regs_;
  uint8_t space_;
  RegisterHooks* hooks_;

  // Mailbox (ISR writes while empty, loop reads while full).
  uint8_t rx_[kMaxFrame];
  volatile uint8_t rx_len_;      // bytes received (capped), 0xFF marks an over-long frame
  volatile uint8_t mailbox_;
  volatile uint16_t overruns_;   // frames dropped because the mailbox was full

  // Responses (loop writes while the mailbox is full, ISR reads while it is empty).
  uint8_t tx_[kMaxFrame];        // last executed request's response (replayed on retry)
  uint8_t tx_len_;
  uint8_t err_[kMinFrame];       // response to a frame that was not executed
  volatile bool send_error_;     // respond with err_ (true) or tx_ (false)

  // Sequence state.
  uint8_t last_seq_;
  uint16_t last_crc_;
  bool has_last_;

  uint32_t last_rx_ms_;
  bool watchdog_latched_;
};

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_REGISTER_FILE_H
