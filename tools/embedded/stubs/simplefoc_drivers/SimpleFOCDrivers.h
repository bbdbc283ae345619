// Stub of SimpleFOCDrivers 1.0.8 (simplefoc/Arduino-FOC-drivers) src/SimpleFOCDrivers.h, which
// upstream is empty: including it makes the Arduino IDE find the library; the drivers are
// included one by one. Not upstream code.
#ifndef MILABOT_STUB_SIMPLEFOC_DRIVERS_H
#define MILABOT_STUB_SIMPLEFOC_DRIVERS_H
#endif  // MILABOT_STUB_SIMPLEFOC_DRIVERS_H
