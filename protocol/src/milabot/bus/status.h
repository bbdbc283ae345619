// Status codes of the MILAbot I2C bus (docs/bus.md, "Status codes"). Codes below 0x80 travel in
// the status byte of a response frame; codes from 0x80 up are produced by the master helper only
// (BusMaster) and never appear on the wire.
#ifndef MILABOT_BUS_STATUS_H
#define MILABOT_BUS_STATUS_H

#include <stdint.h>

#include "milabot/bus/config.h"

namespace milabot {
namespace bus {

enum class Status : uint8_t {
  kOk = 0,               // executed (or replayed: a retry of the last executed request)
  kBadCrc = 1,           // CRC over address + frame did not match; nothing executed
  kShortFrame = 2,       // fewer than 6 bytes (or nothing) received; nothing executed
  kBadOp = 3,            // unknown op (request) / unknown status code (response decode)
  kUnknownRegister = 4,  // start address is not in this module's register map
  kBadLength = 5,        // len 0, too long, not ending on a register boundary, starting inside
                         // a register, or frame size disagrees with its len field
  kReadOnly = 6,         // a write covers a read-only register; nothing applied
  kBadSequence = 7,      // seq is neither 0 (resync), last (retry) nor last+1; not executed
  kOutOfRange = 8,       // a written value is outside its register's [min, max]; nothing applied
  kRejected = 9,         // a safety rule refused the write (e.g. foot open without unlock)
  kBusy = 10,            // the module has not finished the request yet: read the response again

  // Master-side only (never on the wire).
  kNack = 0x80,          // the module never acknowledged its address (absent, or bus stuck)
  kBadResponse = 0x81,   // every response read failed its CRC, was short, or answered another seq
  kTimeout = 0x82,       // the module still answered BUSY after every poll
  kBadArgument = 0x83,   // the caller asked for something no frame can carry (len > 26, ...)
};

constexpr uint8_t kLastWireStatus = 10;  // highest status code a response may carry

inline bool is_wire_status(uint8_t code) { return code <= kLastWireStatus; }

#if MILABOT_BUS_NAMES
// Short upper-case name ("OK", "BAD_CRC", ...) for logs; "?" for an unknown code.
const char* status_name(Status status);
#endif

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_STATUS_H
