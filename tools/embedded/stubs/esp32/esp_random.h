// Stub of ESP-IDF 4.4 components/esp_hw_support/include/esp_random.h (Arduino-ESP32 2.0.x's
// IDF): the hardware RNG, seeded by RF noise while Wi-Fi runs. Bodies (core.cpp) are stand-ins.
// Not upstream code.
#ifndef MILABOT_STUB_ESP_RANDOM_H
#define MILABOT_STUB_ESP_RANDOM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

uint32_t esp_random(void);
void esp_fill_random(void* buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif  // MILABOT_STUB_ESP_RANDOM_H
