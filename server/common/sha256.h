/* hertzchain — SHA-256 (FIPS 180-4), for the spec cache key and the
 * daemon's token hashes.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A small, dependency-free implementation: streaming (init / update /
 * final) plus one-shot helpers.  The context lives on the caller's stack;
 * nothing allocates.  Tested against the FIPS 180-2 example vectors.
 */
#ifndef HC_SHA256_H
#define HC_SHA256_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HC_SHA256_DIGEST_SIZE 32
#define HC_SHA256_HEX_SIZE 65 /* 64 hex digits + NUL */

typedef struct hc_sha256_ctx {
    uint32_t state[8];
    uint64_t length_bytes;   /* message bytes hashed so far */
    unsigned char block[64]; /* pending partial block */
    size_t block_used;
} hc_sha256_ctx;

/* Start a new hash in ctx. */
void hc_sha256_init(hc_sha256_ctx *ctx);

/* Hash len more bytes of data (data may be NULL when len is 0). */
void hc_sha256_update(hc_sha256_ctx *ctx, const void *data, size_t len);

/* Finish: write the 32-byte digest to out.  ctx must be re-initialised
 * before it is used again. */
void hc_sha256_final(hc_sha256_ctx *ctx, unsigned char out[HC_SHA256_DIGEST_SIZE]);

/* One-shot digest of len bytes. */
void hc_sha256(const void *data, size_t len,
               unsigned char out[HC_SHA256_DIGEST_SIZE]);

/* Lower-case hex of a digest, NUL-terminated, into hex (65 bytes). */
void hc_sha256_hex(const unsigned char digest[HC_SHA256_DIGEST_SIZE],
                   char hex[HC_SHA256_HEX_SIZE]);

/* One-shot lower-case hex digest of len bytes. */
void hc_sha256_hex_of(const void *data, size_t len,
                      char hex[HC_SHA256_HEX_SIZE]);

#ifdef __cplusplus
}
#endif
#endif
