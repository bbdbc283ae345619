// HMAC-SHA256 for the host-protocol authentication, behind a narrow interface so the core stays
// portable: the ESP32 board and the native build use mbedTLS (MbedTlsHmac below, compiled where
// mbedTLS is available: ESP-IDF/Arduino-ESP32, or MILABOT_HAVE_MBEDTLS from extra.cmake).
//
// Random numbers (connection nonces) come from a second interface: esp_random() on the board,
// /dev/urandom or a seeded generator in tests.
#ifndef MILABOT_MASTER_HMAC_H
#define MILABOT_MASTER_HMAC_H

#include <stddef.h>
#include <stdint.h>

namespace milabot {
namespace master {

constexpr size_t kMacSize = 32;

struct ByteSpan {
  const uint8_t* data;
  size_t size;
};

class Hmac {
 public:
  // HMAC-SHA256 under `key` of the concatenation of `parts`; false if the backend failed.
  virtual bool sha256(const uint8_t* key, size_t key_len, const ByteSpan* parts, size_t count,
                      uint8_t out[kMacSize]) = 0;

 protected:
  ~Hmac() = default;
};

class Random {
 public:
  virtual void fill(uint8_t* out, size_t n) = 0;

 protected:
  ~Random() = default;
};

// Compares two MACs in time independent of where they differ.
bool mac_equal(const uint8_t* a, const uint8_t* b, size_t n);

#if defined(MILABOT_HAVE_MBEDTLS) || defined(ESP_PLATFORM)
#define MILABOT_MASTER_MBEDTLS 1
class MbedTlsHmac final : public Hmac {
 public:
  bool sha256(const uint8_t* key, size_t key_len, const ByteSpan* parts, size_t count,
              uint8_t out[kMacSize]) override;
};
#endif

}  // namespace master
}  // namespace milabot

#endif  // MILABOT_MASTER_HMAC_H
