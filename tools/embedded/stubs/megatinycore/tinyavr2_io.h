// Stub of the ATtiny1624 registers the gripper board layer and the megaTinyCore stand-ins use,
// as avr-libc's avr/iotn1624.h declares them (Microchip ATtiny_DFP): the signature row
// (SIGROW_t: DEVICEID0..2 then SERNUM0..9 from 0x1103, the PROD_SIGNATURES start) and the
// EEPROM's data-space mapping (256 bytes at 0x1400). register8_t is volatile uint8_t. Not
// upstream code.
#ifndef MILABOT_STUB_TINYAVR2_IO_H
#define MILABOT_STUB_TINYAVR2_IO_H

#include <stdint.h>

typedef volatile uint8_t register8_t;
typedef volatile uint16_t register16_t;

typedef struct SIGROW_struct {
  register8_t DEVICEID0;
  register8_t DEVICEID1;
  register8_t DEVICEID2;
  register8_t SERNUM0;
  register8_t SERNUM1;
  register8_t SERNUM2;
  register8_t SERNUM3;
  register8_t SERNUM4;
  register8_t SERNUM5;
  register8_t SERNUM6;
  register8_t SERNUM7;
  register8_t SERNUM8;
  register8_t SERNUM9;
} SIGROW_t;

#define SIGROW (*(SIGROW_t*)0x1100)

#define MAPPED_EEPROM_START (0x1400U)
#define EEPROM_SIZE (256U)

#endif  // MILABOT_STUB_TINYAVR2_IO_H
