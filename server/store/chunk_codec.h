/* hertzchain — the byte formats of a stored chunk: lossless compression of
 * its steps and values, and its per-block min/max summary.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure functions (no SQLite): chunks.c stores and reads the blobs.  Every
 * chunk records its format (table chunk_meta, migration 3; a chunk without a
 * meta row is format 0), so databases written before compression still read.
 *
 * Format 0 (migration 1, written until migration 3):
 *   steps   nrows little-endian int64
 *   data    nrows * ncols little-endian IEEE doubles, row-major
 *   no summary
 * Format 1:
 *   steps   one zstd frame of the byte-shuffled little-endian deltas
 *           (steps[0], steps[1] - steps[0], ...)
 *   data    u32 ncols, u32 nrows, ncols * u32 frame lengths, ncols * u8
 *           transforms, then one zstd frame per column: the column's 64-bit
 *           patterns, as they are (transform 0) or as the wrapping
 *           difference from the previous row's (transform 1; the first
 *           from 0), byte-shuffled (plane b holds byte b of every value).
 *           The encoder keeps the smaller.  A column decodes alone (a JSON
 *           reply goes column by column; a window's edge needs only t_us).
 *   summary one zstd frame (below), or none when the stream has only t_us.
 * All integers little-endian.  Decoding gives the stored bits back exactly.
 *
 * Summary (format 1): the chunk's rows in blocks of R rows (the last one
 * shorter); for each block and each key, the row holding the block's
 * minimum and the row holding its maximum (finite values only; the earliest
 * row, then the lowest column, wins ties), and those rows in full.  Keys are
 * the value columns (every column but t_us) when there are at most
 * HC__SUMMARY_MAX_KEYS of them, else one key: any value column (the "wide"
 * summary of a long chain's ke_density).  A block without a finite value
 * keeps its first row and no key.  Layout:
 *   u32 R, u32 nkeys, u32 nblocks, then per block:
 *   u32 nd, nd * u32 row (in the chunk, ascending),
 *   nkeys * (u32 min slot, u32 max slot)   (slot into the nd rows, or
 *                                           0xffffffff: no finite value),
 *   nd * ncols f64 (the rows).
 * R is a power of two of at least 16 * nkeys (64 for a wide summary), so a
 * summary holds at most one row in eight.
 *
 * Coarse summary (chunk_meta.coarse, migration 9; written with every
 * summary since): the same layout with one block of the whole chunk (R the
 * power of two >= max(nrows, the fine R)): the rows of the chunk's
 * extremes, at most 2 * nkeys of them.  A decimated read of a long window
 * bins whole chunks from these alone (chunks.c).
 */
#ifndef HC_STORE_CHUNK_CODEC_H
#define HC_STORE_CHUNK_CODEC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "hertzchain/error.h"

#define HC__CHUNK_FORMAT_RAW 0
#define HC__CHUNK_FORMAT_Z1 1
/* The format new chunks are written in. */
#define HC__CHUNK_FORMAT_CURRENT HC__CHUNK_FORMAT_Z1

/* Per-column keys up to this many value columns, else one wide key. */
#define HC__SUMMARY_MAX_KEYS 64
/* zstd's level: 3 is its default, and the measured trade-off (README). */
#define HC__CHUNK_ZSTD_LEVEL 3
#define HC__SUMMARY_NONE UINT32_MAX
/* Per-column transforms of format 1. */
#define HC__XFORM_NONE 0
#define HC__XFORM_SUB 1

/* The encoded blobs of one chunk, malloc'ed (hc__chunk_blobs_free). */
typedef struct hc__chunk_blobs {
    unsigned char *steps, *data, *summary, *coarse;
    size_t steps_len, data_len, summary_len;   /* summary NULL: none */
    size_t coarse_len;                         /* coarse NULL: none */
} hc__chunk_blobs;

/* Encode nrows rows of ncols doubles (row-major) and their steps in the
 * current format, with the summary and the coarse summary (both NULL when
 * the stream has only t_us).  HC_ENOMEM or HC_EIO (zstd failed). */
int hc__chunk_encode(const int64_t *steps, const double *data, size_t nrows,
                     size_t ncols, hc__chunk_blobs *out, hc_error *err);
void hc__chunk_blobs_free(hc__chunk_blobs *b);

/* Decoding state reused across chunks (scratch buffers, a zstd context);
 * one per reader, used by one thread at a time. */
typedef struct hc__chunk_decoder hc__chunk_decoder;
hc__chunk_decoder *hc__chunk_decoder_new(void);
void hc__chunk_decoder_free(hc__chunk_decoder *d);   /* accepts NULL */

/* Decode the steps of a chunk of nrows rows into out[nrows].  HC_EIO naming
 * the damage when the blob does not decode to exactly nrows steps. */
int hc__chunk_decode_steps(hc__chunk_decoder *d, int format, const void *blob,
                           size_t len, size_t nrows, int64_t *out,
                           hc_error *err);
/* Decode every value into out[nrows * ncols], row-major. */
int hc__chunk_decode_rows(hc__chunk_decoder *d, int format, const void *blob,
                          size_t len, size_t nrows, size_t ncols, double *out,
                          hc_error *err);
/* Decode column col alone into out[nrows]. */
int hc__chunk_decode_column(hc__chunk_decoder *d, int format,
                            const void *blob, size_t len, size_t nrows,
                            size_t ncols, size_t col, double *out,
                            hc_error *err);

/* A decoded summary (pointers into the decoder's buffer: valid until the
 * decoder's next call). */
typedef struct hc__summary {
    uint32_t block_rows, nkeys, nblocks;
    size_t ncols;
    const unsigned char *p, *end;   /* the blocks, still encoded */
    uint32_t next_first, left;      /* iteration state */
} hc__summary;

/* One block of a summary, as hc__summary_next returns it. */
typedef struct hc__summary_block {
    uint32_t first, nrows;     /* rows [first, first + nrows) of the chunk */
    uint32_t nd;               /* rows kept */
    const unsigned char *rows; /* nd * u32 row numbers in the chunk */
    const unsigned char *slots;/* nkeys * (u32 min, u32 max) */
    const unsigned char *values; /* nd * ncols f64 */
} hc__summary_block;

/* Decompress and check a summary of a chunk of nrows rows and ncols
 * columns.  HC_EIO when damaged. */
int hc__summary_open(hc__chunk_decoder *d, const void *blob, size_t len,
                     size_t nrows, size_t ncols, hc__summary *out,
                     hc_error *err);
/* The next block, or false at the end. */
bool hc__summary_next(hc__summary *s, hc__summary_block *b);

/* Little-endian accessors of the summary's fields (inline: a decimated
 * read calls them for every key of every block). */
static inline uint32_t hc__get_le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16
           | (uint32_t)p[3] << 24;
}

static inline double hc__get_f64(const unsigned char *p)
{
    uint64_t v = (uint64_t)hc__get_le32(p)
                 | (uint64_t)hc__get_le32(p + 4) << 32;
    double d;
    memcpy(&d, &v, sizeof d);
    return d;
}

#endif
