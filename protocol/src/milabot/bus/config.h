// Build configuration of the bus library.
//   MILABOT_BUS_MASTER  1: compile the master side and host conveniences (encode_request,
//                       encode_response, decode_response, BusMaster, RegisterFile::transact).
//                       Default 1 everywhere but AVR: the ATtiny gripper is a slave only, and the
//                       2 KB part should not carry master code (flash budget of its core).
//   MILABOT_BUS_NAMES   1: register tables carry names and units (host, SAMD51, ESP32-C3).
//                       Default 0 on AVR (15 bytes a register instead of 19 plus the strings).
#ifndef MILABOT_BUS_CONFIG_H
#define MILABOT_BUS_CONFIG_H

#ifndef MILABOT_BUS_MASTER
#if defined(__AVR__)
#define MILABOT_BUS_MASTER 0
#else
#define MILABOT_BUS_MASTER 1
#endif
#endif

#ifndef MILABOT_BUS_NAMES
#if defined(__AVR__)
#define MILABOT_BUS_NAMES 0
#else
#define MILABOT_BUS_NAMES 1
#endif
#endif

// Every target (AVR, Cortex-M4, RV32, x86-64 hosts) is little-endian, like the bus; register
// bytes are copied straight into and out of integers.
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "milabot bus: big-endian targets are not supported"
#endif

#endif  // MILABOT_BUS_CONFIG_H
