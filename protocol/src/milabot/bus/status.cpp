#include "milabot/bus/status.h"

#if MILABOT_BUS_NAMES

namespace milabot {
namespace bus {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return "OK";
    case Status::kBadCrc: return "BAD_CRC";
    case Status::kShortFrame: return "SHORT_FRAME";
    case Status::kBadOp: return "BAD_OP";
    case Status::kUnknownRegister: return "UNKNOWN_REGISTER";
    case Status::kBadLength: return "BAD_LENGTH";
    case Status::kReadOnly: return "READ_ONLY";
    case Status::kBadSequence: return "BAD_SEQUENCE";
    case Status::kOutOfRange: return "OUT_OF_RANGE";
    case Status::kRejected: return "REJECTED";
    case Status::kBusy: return "BUSY";
    case Status::kNack: return "NACK";
    case Status::kBadResponse: return "BAD_RESPONSE";
    case Status::kTimeout: return "TIMEOUT";
    case Status::kBadArgument: return "BAD_ARGUMENT";
  }
  return "?";
}

}  // namespace bus
}  // namespace milabot

#endif  // MILABOT_BUS_NAMES
