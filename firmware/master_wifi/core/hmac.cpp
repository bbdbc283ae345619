#include "hmac.h"

#if defined(MILABOT_MASTER_MBEDTLS)
#include <mbedtls/md.h>
#endif

namespace milabot {
namespace master {

bool mac_equal(const uint8_t* a, const uint8_t* b, size_t n) {
  uint8_t diff = 0;
  for (size_t i = 0; i < n; ++i) diff = static_cast<uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

#if defined(MILABOT_MASTER_MBEDTLS)
bool MbedTlsHmac::sha256(const uint8_t* key, size_t key_len, const ByteSpan* parts,
                         size_t count, uint8_t out[kMacSize]) {
  const mbedtls_md_info_t* info = mbedtls_md_info_from_type(MBEDTLS_MD_SHA256);
  if (info == nullptr) return false;
  mbedtls_md_context_t ctx;
  mbedtls_md_init(&ctx);
  bool ok = mbedtls_md_setup(&ctx, info, 1) == 0 && mbedtls_md_hmac_starts(&ctx, key, key_len) == 0;
  for (size_t i = 0; ok && i < count; ++i) {
    ok = mbedtls_md_hmac_update(&ctx, parts[i].data, parts[i].size) == 0;
  }
  ok = ok && mbedtls_md_hmac_finish(&ctx, out) == 0;
  mbedtls_md_free(&ctx);
  return ok;
}
#endif

}  // namespace master
}  // namespace milabot
