/* Stub of mbedTLS 2.28 include/mbedtls/md.h (the generic message-digest API ESP-IDF 4.4 ships
 * and Arduino-ESP32 2.0.x links): the digest types, the context, and the HMAC calls the master
 * core's MbedTlsHmac makes, with upstream's signatures. Bodies (md.c) are stand-ins: not a
 * digest, and not in the budgeted flash. Not upstream code. */
#ifndef MILABOT_STUB_MBEDTLS_MD_H
#define MILABOT_STUB_MBEDTLS_MD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  MBEDTLS_MD_NONE = 0,
  MBEDTLS_MD_MD2,
  MBEDTLS_MD_MD4,
  MBEDTLS_MD_MD5,
  MBEDTLS_MD_SHA1,
  MBEDTLS_MD_SHA224,
  MBEDTLS_MD_SHA256,
  MBEDTLS_MD_SHA384,
  MBEDTLS_MD_SHA512,
  MBEDTLS_MD_RIPEMD160
} mbedtls_md_type_t;

#define MBEDTLS_MD_MAX_SIZE 64

typedef struct mbedtls_md_info_t mbedtls_md_info_t;

typedef struct mbedtls_md_context_t {
  const mbedtls_md_info_t* md_info;
  void* md_ctx;
  void* hmac_ctx;
} mbedtls_md_context_t;

const mbedtls_md_info_t* mbedtls_md_info_from_type(mbedtls_md_type_t md_type);
void mbedtls_md_init(mbedtls_md_context_t* ctx);
void mbedtls_md_free(mbedtls_md_context_t* ctx);
int mbedtls_md_setup(mbedtls_md_context_t* ctx, const mbedtls_md_info_t* md_info, int hmac);
unsigned char mbedtls_md_get_size(const mbedtls_md_info_t* md_info);
int mbedtls_md_hmac_starts(mbedtls_md_context_t* ctx, const unsigned char* key, size_t keylen);
int mbedtls_md_hmac_update(mbedtls_md_context_t* ctx, const unsigned char* input, size_t ilen);
int mbedtls_md_hmac_finish(mbedtls_md_context_t* ctx, unsigned char* output);

#ifdef __cplusplus
}
#endif

#endif /* MILABOT_STUB_MBEDTLS_MD_H */
