// Stub of the SAMD51 NVMCTRL register definitions the joint board layer's flash storage uses,
// as declared by Microchip's SAMD51 device pack (CMSIS, samd51/include/component/nvmctrl.h and
// instance/nvmctrl.h, included through Adafruit's core as sam.h): the register unions with their
// bit fields, the CTRLB command values, the INTFLAG masks and the NVMCTRL instance at
// 0x41004000. Only the registers the board touches are spelled out; the layout (offsets) is the
// datasheet's (SAMD5x/E5x, 25.8 Register Summary). Not upstream code.
#ifndef MILABOT_STUB_SAMD51_NVMCTRL_H
#define MILABOT_STUB_SAMD51_NVMCTRL_H

#include <stdint.h>

typedef union {
  struct {
    uint16_t : 2;
    uint16_t AUTOWS : 1;
    uint16_t SUSPEN : 1;
    uint16_t WMODE : 2;
    uint16_t PRM : 2;
    uint16_t RWS : 4;
    uint16_t AHBNS0 : 1;
    uint16_t AHBNS1 : 1;
    uint16_t CACHEDIS0 : 1;
    uint16_t CACHEDIS1 : 1;
  } bit;
  uint16_t reg;
} NVMCTRL_CTRLA_Type;

typedef union {
  struct {
    uint16_t CMD : 7;
    uint16_t : 1;
    uint16_t CMDEX : 8;
  } bit;
  uint16_t reg;
} NVMCTRL_CTRLB_Type;

typedef union {
  struct {
    uint16_t DONE : 1;
    uint16_t ADDRE : 1;
    uint16_t PROGE : 1;
    uint16_t LOCKE : 1;
    uint16_t ECCSE : 1;
    uint16_t ECCDE : 1;
    uint16_t NVME : 1;
    uint16_t SUSP : 1;
    uint16_t SEESFULL : 1;
    uint16_t SEESOVF : 1;
    uint16_t SEEWRC : 1;
    uint16_t : 5;
  } bit;
  uint16_t reg;
} NVMCTRL_INTFLAG_Type;

typedef union {
  struct {
    uint16_t READY : 1;
    uint16_t PRM : 1;
    uint16_t LOAD : 1;
    uint16_t SUSP : 1;
    uint16_t AFIRST : 1;
    uint16_t BPDIS : 1;
    uint16_t : 2;
    uint16_t BOOTPROT : 4;
    uint16_t : 4;
  } bit;
  uint16_t reg;
} NVMCTRL_STATUS_Type;

typedef union {
  struct {
    uint32_t ADDR : 24;
    uint32_t : 8;
  } bit;
  uint32_t reg;
} NVMCTRL_ADDR_Type;

typedef struct {
  volatile NVMCTRL_CTRLA_Type CTRLA;      // 0x00
  volatile uint8_t Reserved1[0x2];
  volatile NVMCTRL_CTRLB_Type CTRLB;      // 0x04
  volatile uint8_t Reserved2[0x2];
  volatile uint32_t PARAM;                // 0x08
  volatile uint16_t INTENCLR;             // 0x0C
  volatile uint16_t INTENSET;             // 0x0E
  volatile NVMCTRL_INTFLAG_Type INTFLAG;  // 0x10
  volatile NVMCTRL_STATUS_Type STATUS;    // 0x12
  volatile NVMCTRL_ADDR_Type ADDR;        // 0x14
  volatile uint32_t RUNLOCK;              // 0x18
  volatile uint32_t PBLDATA[2];           // 0x1C
  volatile uint32_t ECCERR;               // 0x24
} Nvmctrl;

#define NVMCTRL_CTRLA_WMODE_Pos 4
#define NVMCTRL_CTRLA_WMODE_MAN_Val 0x0ul
#define NVMCTRL_CTRLA_WMODE_ADW_Val 0x1ul
#define NVMCTRL_CTRLA_WMODE_AQW_Val 0x2ul
#define NVMCTRL_CTRLA_WMODE_AP_Val 0x3ul
#define NVMCTRL_CTRLA_WMODE_MAN (NVMCTRL_CTRLA_WMODE_MAN_Val << NVMCTRL_CTRLA_WMODE_Pos)
#define NVMCTRL_CTRLA_WMODE_ADW (NVMCTRL_CTRLA_WMODE_ADW_Val << NVMCTRL_CTRLA_WMODE_Pos)
#define NVMCTRL_CTRLA_WMODE_AQW (NVMCTRL_CTRLA_WMODE_AQW_Val << NVMCTRL_CTRLA_WMODE_Pos)
#define NVMCTRL_CTRLA_WMODE_AP (NVMCTRL_CTRLA_WMODE_AP_Val << NVMCTRL_CTRLA_WMODE_Pos)

#define NVMCTRL_CTRLB_CMD_Pos 0
#define NVMCTRL_CTRLB_CMD_EP_Val 0x0ul
#define NVMCTRL_CTRLB_CMD_EB_Val 0x1ul
#define NVMCTRL_CTRLB_CMD_WP_Val 0x3ul
#define NVMCTRL_CTRLB_CMD_WQW_Val 0x4ul
#define NVMCTRL_CTRLB_CMD_PBC_Val 0x15ul
#define NVMCTRL_CTRLB_CMD_EP (NVMCTRL_CTRLB_CMD_EP_Val << NVMCTRL_CTRLB_CMD_Pos)
#define NVMCTRL_CTRLB_CMD_EB (NVMCTRL_CTRLB_CMD_EB_Val << NVMCTRL_CTRLB_CMD_Pos)
#define NVMCTRL_CTRLB_CMD_WP (NVMCTRL_CTRLB_CMD_WP_Val << NVMCTRL_CTRLB_CMD_Pos)
#define NVMCTRL_CTRLB_CMD_WQW (NVMCTRL_CTRLB_CMD_WQW_Val << NVMCTRL_CTRLB_CMD_Pos)
#define NVMCTRL_CTRLB_CMD_PBC (NVMCTRL_CTRLB_CMD_PBC_Val << NVMCTRL_CTRLB_CMD_Pos)
#define NVMCTRL_CTRLB_CMDEX_Pos 8
#define NVMCTRL_CTRLB_CMDEX_KEY_Val 0xA5ul
#define NVMCTRL_CTRLB_CMDEX_KEY (NVMCTRL_CTRLB_CMDEX_KEY_Val << NVMCTRL_CTRLB_CMDEX_Pos)

#define NVMCTRL_INTFLAG_DONE (0x1ul << 0)
#define NVMCTRL_INTFLAG_ADDRE (0x1ul << 1)
#define NVMCTRL_INTFLAG_PROGE (0x1ul << 2)
#define NVMCTRL_INTFLAG_LOCKE (0x1ul << 3)
#define NVMCTRL_INTFLAG_ECCSE (0x1ul << 4)
#define NVMCTRL_INTFLAG_ECCDE (0x1ul << 5)
#define NVMCTRL_INTFLAG_NVME (0x1ul << 6)
#define NVMCTRL_INTFLAG_MASK 0x07FFul

#define NVMCTRL ((Nvmctrl*)0x41004000UL)

#endif  // MILABOT_STUB_SAMD51_NVMCTRL_H
