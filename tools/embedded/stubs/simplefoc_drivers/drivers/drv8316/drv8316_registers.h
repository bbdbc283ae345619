// Stub of SimpleFOCDrivers 1.0.8 src/drivers/drv8316/drv8316_registers.h: the three status
// registers as bit-field unions (bit positions per the TI DRV8316 datasheet, 8.6 Register Map).
// Not upstream code.
#ifndef MILABOT_STUB_DRV8316_REGISTERS_H
#define MILABOT_STUB_DRV8316_REGISTERS_H

#include <stdint.h>

#define IC_STATUS_REG 0x00
#define STATUS1_REG 0x01
#define STATUS2_REG 0x02
#define CTRL1_REG 0x03
#define CTRL2_REG 0x04

typedef union {
  struct {
    uint8_t FAULT : 1;
    uint8_t OT : 1;
    uint8_t OVP : 1;
    uint8_t NPOR : 1;
    uint8_t OCP : 1;
    uint8_t SPI_FLT : 1;
    uint8_t BK_FLT : 1;
    uint8_t : 1;
  };
  uint8_t reg;
} IC_Status;

typedef union {
  struct {
    uint8_t OCP_LA : 1;
    uint8_t OCP_HA : 1;
    uint8_t OCP_LB : 1;
    uint8_t OCP_HB : 1;
    uint8_t OCP_LC : 1;
    uint8_t OCP_HC : 1;
    uint8_t OTS : 1;
    uint8_t OTW : 1;
  };
  uint8_t reg;
} Status__1;

typedef union {
  struct {
    uint8_t SPI_ADDR_FLT : 1;
    uint8_t SPI_SCLK_FLT : 1;
    uint8_t SPI_PARITY : 1;
    uint8_t VCP_UV : 1;
    uint8_t BUCK_UV : 1;
    uint8_t BUCK_OCP : 1;
    uint8_t OTP_ERR : 1;
    uint8_t : 1;
  };
  uint8_t reg;
} Status__2;

#endif  // MILABOT_STUB_DRV8316_REGISTERS_H
