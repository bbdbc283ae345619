// ESP32-C3 DevKitM-1 wiring of the MILAbot bus master.
#ifndef MILABOT_MASTER_BOARD_PINS_H
#define MILABOT_MASTER_BOARD_PINS_H

#ifndef MILABOT_I2C_SDA
#define MILABOT_I2C_SDA 8  // GPIO8 (on-board RGB LED pin on some boards: move it there if so)
#endif
#ifndef MILABOT_I2C_SCL
#define MILABOT_I2C_SCL 9  // GPIO9 (boot strap: keep the bus pull-ups, they hold it high)
#endif
#ifndef MILABOT_WS_PORT
#define MILABOT_WS_PORT 81
#endif
#define MILABOT_I2C_HZ 400000
#define MILABOT_FIRMWARE_VERSION 0x0100  // major << 8 | minor

#endif  // MILABOT_MASTER_BOARD_PINS_H
