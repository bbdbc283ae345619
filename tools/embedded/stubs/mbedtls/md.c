/* Stand-in bodies of the mbedTLS md stub: each call touches a volatile stand-in register so the
 * core's MbedTlsHmac and its arguments stay in the image. Not a digest. Not upstream code. */
#include <stdint.h>

#include "mbedtls/md.h"

#define STANDIN(offset) (*(volatile uint32_t*)(0x3FCDFC00u + (offset)))

struct mbedtls_md_info_t {
  mbedtls_md_type_t type;
  unsigned char size;
};

static const mbedtls_md_info_t sha256_info = {MBEDTLS_MD_SHA256, 32};

const mbedtls_md_info_t* mbedtls_md_info_from_type(mbedtls_md_type_t md_type) {
  return md_type == MBEDTLS_MD_SHA256 ? &sha256_info : 0;
}
void mbedtls_md_init(mbedtls_md_context_t* ctx) {
  ctx->md_info = 0;
  ctx->md_ctx = 0;
  ctx->hmac_ctx = 0;
}
void mbedtls_md_free(mbedtls_md_context_t* ctx) { STANDIN(0) = (uint32_t)(uintptr_t)ctx; }
int mbedtls_md_setup(mbedtls_md_context_t* ctx, const mbedtls_md_info_t* md_info, int hmac) {
  ctx->md_info = md_info;
  STANDIN(4) = (uint32_t)hmac;
  return md_info ? 0 : -0x5100; /* MBEDTLS_ERR_MD_BAD_INPUT_DATA */
}
unsigned char mbedtls_md_get_size(const mbedtls_md_info_t* md_info) {
  return md_info ? md_info->size : 0;
}
int mbedtls_md_hmac_starts(mbedtls_md_context_t* ctx, const unsigned char* key, size_t keylen) {
  size_t i;
  for (i = 0; i < keylen; ++i) STANDIN(8) = key[i];
  return ctx->md_info ? 0 : -0x5100;
}
int mbedtls_md_hmac_update(mbedtls_md_context_t* ctx, const unsigned char* input, size_t ilen) {
  size_t i;
  for (i = 0; i < ilen; ++i) STANDIN(8) = input[i];
  return ctx->md_info ? 0 : -0x5100;
}
int mbedtls_md_hmac_finish(mbedtls_md_context_t* ctx, unsigned char* output) {
  unsigned char i;
  for (i = 0; i < mbedtls_md_get_size(ctx->md_info); ++i) output[i] = (unsigned char)STANDIN(12);
  return ctx->md_info ? 0 : -0x5100;
}
