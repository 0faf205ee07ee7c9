/* hertzchain — chunk formats: XOR + byte shuffle + zstd per column, and
 * the per-block min/max summary (formats described in chunk_codec.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Why these transforms: neighbouring samples of a smooth signal share
 * their sign, exponent and leading mantissa bits, so the difference of
 * their bit patterns (as 64-bit integers, wrapping) has mostly zero high
 * bytes — for a monotone column like t_us or a cumulative impulse nearly
 * all of them; the byte shuffle puts each byte position of a column
 * together, where zstd finds the runs.  Columns that jump (the KE density
 * of grains a wave has not reached, small counts) compress better without
 * the difference, so each column keeps the smaller of the two.  Measured on the full-rate
 * reference job (README, "Storage"): t_us, steps and the integer columns
 * shrink by one to two orders of magnitude, the float columns by 1.3-3x.
 * Every step is a bijection on the bits, so decoding is exact.
 */
#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include "store/chunk_codec.h"

static void put_le32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t get_le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

static void put_le64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t bits_of(double d)
{
    uint64_t b;
    memcpy(&b, &d, sizeof b);
    return b;
}

static double double_of(uint64_t b)
{
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

/* Byte planes of n 64-bit words: out[b * n + i] = byte b of w[i]. */
static void shuffle(const uint64_t *w, size_t n, unsigned char *out)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t v = w[i];
        for (int b = 0; b < 8; b++)
            out[(size_t)b * n + i] = (unsigned char)(v >> (8 * b));
    }
}

/* Inverse of shuffle. */
static void unshuffle(const unsigned char *in, size_t n, uint64_t *w)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t v = 0;
        for (int b = 7; b >= 0; b--)
            v = v << 8 | in[(size_t)b * n + i];
        w[i] = v;
    }
}

void hc__chunk_blobs_free(hc__chunk_blobs *b)
{
    if (!b)
        return;
    free(b->steps);
    free(b->data);
    free(b->summary);
    free(b->coarse);
    memset(b, 0, sizeof *b);
}

/* zstd-compress src into a fresh malloc'ed buffer. */
static int compress_new(const void *src, size_t n, unsigned char **out,
                        size_t *out_len, hc_error *err)
{
    size_t cap = ZSTD_compressBound(n);
    unsigned char *dst = malloc(cap ? cap : 1);
    if (!dst)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    size_t len = ZSTD_compress(dst, cap, src, n, HC__CHUNK_ZSTD_LEVEL);
    if (ZSTD_isError(len)) {
        free(dst);
        return hc_error_set(err, HC_EIO, NULL, "zstd: %s",
                            ZSTD_getErrorName(len));
    }
    *out = dst;
    *out_len = len;
    return HC_OK;
}

/* The summary's block length for nkeys keys (see chunk_codec.h). */
static uint32_t block_rows_for(size_t nkeys)
{
    uint32_t r = 64;
    while (r < 16 * nkeys)
        r *= 2;
    return r;
}

/* Keep (v, row) as a key's extreme when it beats the current one. */
static void track(double v, uint32_t row, double *minv, uint32_t *mini,
                  double *maxv, uint32_t *maxi)
{
    if (v != v || v - v != 0)   /* NaN or infinite */
        return;
    if (*mini == HC__SUMMARY_NONE || v < *minv) {
        *minv = v;
        *mini = row;
    }
    if (*maxi == HC__SUMMARY_NONE || v > *maxv) {
        *maxv = v;
        *maxi = row;
    }
}

/* Build the raw summary of a chunk into a malloc'ed buffer: blocks of the
 * fine block length, or (coarse) one block of the whole chunk -- its
 * length the power of two >= max(nrows, the fine length). */
static int build_summary(const double *data, size_t nrows, size_t ncols,
                         bool coarse, unsigned char **out, size_t *out_len,
                         hc_error *err)
{
    size_t m = ncols - 1;
    size_t nkeys = m <= HC__SUMMARY_MAX_KEYS ? m : 1;
    bool wide = m > HC__SUMMARY_MAX_KEYS;
    uint32_t R = block_rows_for(wide ? 0 : nkeys);
    while (coarse && R < nrows)
        R *= 2;
    size_t nblocks = (nrows + R - 1) / R;
    size_t per_row = 4 + 8 * ncols;
    /* Each block keeps at most min(2 nkeys, its rows) rows (1 when none). */
    size_t keep_max = 2 * nkeys < R ? 2 * nkeys : R;
    if (keep_max < 1)
        keep_max = 1;
    size_t cap = 12 + nblocks * (4 + 8 * nkeys + keep_max * per_row);
    unsigned char *buf = malloc(cap);
    double *minv = malloc(nkeys * sizeof *minv);
    double *maxv = malloc(nkeys * sizeof *maxv);
    uint32_t *mini = malloc(nkeys * sizeof *mini);
    uint32_t *maxi = malloc(nkeys * sizeof *maxi);
    uint32_t *rows = malloc(2 * nkeys * sizeof *rows + sizeof *rows);
    if (!buf || !minv || !maxv || !mini || !maxi || !rows) {
        free(buf);
        free(minv);
        free(maxv);
        free(mini);
        free(maxi);
        free(rows);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    unsigned char *p = buf;
    put_le32(p, R);
    put_le32(p + 4, (uint32_t)nkeys);
    put_le32(p + 8, (uint32_t)nblocks);
    p += 12;
    for (size_t blk = 0; blk < nblocks; blk++) {
        uint32_t first = (uint32_t)(blk * R);
        uint32_t n = nrows - first < R ? (uint32_t)(nrows - first) : R;
        for (size_t k = 0; k < nkeys; k++)
            mini[k] = maxi[k] = HC__SUMMARY_NONE;
        for (uint32_t r = first; r < first + n; r++) {
            const double *row = data + (size_t)r * ncols;
            if (wide) {
                for (size_t c = 1; c < ncols; c++)
                    track(row[c], r, minv, mini, maxv, maxi);
            } else {
                for (size_t k = 0; k < nkeys; k++)
                    track(row[k + 1], r, minv + k, mini + k, maxv + k,
                          maxi + k);
            }
        }
        /* The distinct rows, ascending (insertion into a short list). */
        size_t nd = 0;
        for (size_t k = 0; k < 2 * nkeys; k++) {
            uint32_t r = k % 2 ? maxi[k / 2] : mini[k / 2];
            if (r == HC__SUMMARY_NONE)
                continue;
            size_t i = 0;
            while (i < nd && rows[i] < r)
                i++;
            if (i < nd && rows[i] == r)
                continue;
            memmove(rows + i + 1, rows + i, (nd - i) * sizeof *rows);
            rows[i] = r;
            nd++;
        }
        if (nd == 0)
            rows[nd++] = first;
        put_le32(p, (uint32_t)nd);
        p += 4;
        for (size_t i = 0; i < nd; i++, p += 4)
            put_le32(p, rows[i]);
        for (size_t k = 0; k < 2 * nkeys; k++, p += 4) {
            uint32_t r = k % 2 ? maxi[k / 2] : mini[k / 2];
            uint32_t slot = HC__SUMMARY_NONE;
            for (size_t i = 0; r != HC__SUMMARY_NONE && i < nd; i++)
                if (rows[i] == r)
                    slot = (uint32_t)i;
            put_le32(p, slot);
        }
        for (size_t i = 0; i < nd; i++)
            for (size_t c = 0; c < ncols; c++, p += 8)
                put_le64(p, bits_of(data[(size_t)rows[i] * ncols + c]));
    }
    free(minv);
    free(maxv);
    free(mini);
    free(maxi);
    free(rows);
    *out = buf;
    *out_len = (size_t)(p - buf);
    return HC_OK;
}

int hc__chunk_encode(const int64_t *steps, const double *data, size_t nrows,
                     size_t ncols, hc__chunk_blobs *out, hc_error *err)
{
    memset(out, 0, sizeof *out);
    if (nrows == 0 || ncols == 0 || nrows > UINT32_MAX / 2
        || ncols > UINT32_MAX / 8)
        return hc_error_set(err, HC_EINVAL, "chunks",
                            "chunks: %zu rows of %zu columns cannot be "
                            "encoded", nrows, ncols);
    uint64_t *words = malloc(nrows * sizeof *words);
    unsigned char *planes = malloc(8 * nrows);
    size_t head = 8 + 5 * ncols;
    size_t bound = ZSTD_compressBound(8 * nrows);
    size_t cap = head + ncols * bound;
    unsigned char *dbuf = malloc(cap);
    unsigned char *tmp = malloc(bound);
    int rc = HC_OK;
    if (!words || !planes || !dbuf || !tmp) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto out;
    }
    /* Steps: deltas (exact in uint64 arithmetic, wrapping), shuffled. */
    for (size_t r = 0; r < nrows; r++)
        words[r] = (uint64_t)steps[r] - (r ? (uint64_t)steps[r - 1] : 0);
    shuffle(words, nrows, planes);
    if ((rc = compress_new(planes, 8 * nrows, &out->steps, &out->steps_len,
                           err)) != HC_OK)
        goto out;
    put_le32(dbuf, (uint32_t)ncols);
    put_le32(dbuf + 4, (uint32_t)nrows);
    size_t at = head;
    for (size_t c = 0; c < ncols; c++) {
        /* Each column keeps the smaller of its two transforms: the plain
         * shuffle is written in place, the difference into tmp. */
        size_t len[2];
        for (int t = 0; t < 2; t++) {
            uint64_t prev = 0;
            for (size_t r = 0; r < nrows; r++) {
                uint64_t bits = bits_of(data[r * ncols + c]);
                words[r] = t ? bits - prev : bits;
                prev = bits;
            }
            shuffle(words, nrows, planes);
            len[t] = t ? ZSTD_compress(tmp, bound, planes, 8 * nrows,
                                       HC__CHUNK_ZSTD_LEVEL)
                       : ZSTD_compress(dbuf + at, cap - at, planes, 8 * nrows,
                                       HC__CHUNK_ZSTD_LEVEL);
            if (ZSTD_isError(len[t])) {
                rc = hc_error_set(err, HC_EIO, NULL, "zstd: %s",
                                  ZSTD_getErrorName(len[t]));
                goto out;
            }
        }
        int pick = len[1] < len[0];
        if (pick)
            memcpy(dbuf + at, tmp, len[1]);
        dbuf[8 + 4 * ncols + c] = pick ? HC__XFORM_SUB : HC__XFORM_NONE;
        put_le32(dbuf + 8 + 4 * c, (uint32_t)len[pick]);
        at += len[pick];
    }
    out->data = dbuf;
    out->data_len = at;
    dbuf = NULL;
    for (int coarse = 0; ncols > 1 && coarse < 2 && rc == HC_OK; coarse++) {
        unsigned char *raw = NULL;
        size_t raw_len = 0;
        if ((rc = build_summary(data, nrows, ncols, coarse, &raw, &raw_len,
                                err)) != HC_OK)
            goto out;
        rc = coarse ? compress_new(raw, raw_len, &out->coarse,
                                   &out->coarse_len, err)
                    : compress_new(raw, raw_len, &out->summary,
                                   &out->summary_len, err);
        free(raw);
    }
out:
    free(words);
    free(planes);
    free(dbuf);
    free(tmp);
    if (rc != HC_OK)
        hc__chunk_blobs_free(out);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Decoding                                                             */

struct hc__chunk_decoder {
    ZSTD_DCtx *dctx;
    unsigned char *buf;     /* decompressed bytes */
    size_t buf_cap;
    uint64_t *words;
    size_t words_cap;
};

hc__chunk_decoder *hc__chunk_decoder_new(void)
{
    hc__chunk_decoder *d = calloc(1, sizeof *d);
    if (d && !(d->dctx = ZSTD_createDCtx())) {
        free(d);
        d = NULL;
    }
    return d;
}

void hc__chunk_decoder_free(hc__chunk_decoder *d)
{
    if (!d)
        return;
    ZSTD_freeDCtx(d->dctx);
    free(d->buf);
    free(d->words);
    free(d);
}

/* Room for n bytes in d->buf and n / 8 words. */
static int reserve(hc__chunk_decoder *d, size_t n, hc_error *err)
{
    if (n > d->buf_cap) {
        unsigned char *b = realloc(d->buf, n);
        if (!b)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        d->buf = b;
        d->buf_cap = n;
    }
    size_t w = n / 8 + 1;
    if (w > d->words_cap) {
        uint64_t *ws = realloc(d->words, w * sizeof *ws);
        if (!ws)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        d->words = ws;
        d->words_cap = w;
    }
    return HC_OK;
}

static int damaged(hc_error *err, const char *what)
{
    return hc_error_set(err, HC_EIO, NULL, "database: a chunk's %s is "
                        "damaged", what);
}

/* Decompress one frame that must give exactly n bytes into d->buf. */
static int decompress_exact(hc__chunk_decoder *d, const void *src, size_t len,
                            size_t n, const char *what, hc_error *err)
{
    int rc = reserve(d, n, err);
    if (rc != HC_OK)
        return rc;
    size_t got = ZSTD_decompressDCtx(d->dctx, d->buf, n, src, len);
    if (ZSTD_isError(got) || got != n)
        return damaged(err, what);
    return HC_OK;
}

int hc__chunk_decode_steps(hc__chunk_decoder *d, int format, const void *blob,
                           size_t len, size_t nrows, int64_t *out,
                           hc_error *err)
{
    if (format == HC__CHUNK_FORMAT_RAW) {
        if (len != 8 * nrows)
            return damaged(err, "steps");
        for (size_t r = 0; r < nrows; r++)
            out[r] = (int64_t)get_le64((const unsigned char *)blob + 8 * r);
        return HC_OK;
    }
    if (format != HC__CHUNK_FORMAT_Z1)
        return hc_error_set(err, HC_EIO, NULL, "database: chunk format %d "
                            "is unknown to this binary", format);
    int rc = decompress_exact(d, blob, len, 8 * nrows, "steps", err);
    if (rc != HC_OK)
        return rc;
    unshuffle(d->buf, nrows, d->words);
    uint64_t acc = 0;
    for (size_t r = 0; r < nrows; r++) {
        acc += d->words[r];
        out[r] = (int64_t)acc;
    }
    return HC_OK;
}

/* Check a format-1 data header; *frames points at the first frame. */
static int z1_header(const void *blob, size_t len, size_t nrows, size_t ncols,
                     const unsigned char **frames, hc_error *err)
{
    const unsigned char *p = blob;
    size_t head = 8 + 5 * ncols;
    if (len < head || hc__get_le32(p) != ncols || hc__get_le32(p + 4) != nrows)
        return damaged(err, "data header");
    size_t total = head;
    for (size_t c = 0; c < ncols; c++) {
        total += hc__get_le32(p + 8 + 4 * c);
        unsigned char x = p[8 + 4 * ncols + c];
        if (x != HC__XFORM_NONE && x != HC__XFORM_SUB)
            return damaged(err, "data header");
    }
    if (total != len)
        return damaged(err, "data header");
    *frames = p + head;
    return HC_OK;
}

/* Decode the frame of a column (at p, of length flen, transform xform)
 * into d->words as the values' bits. */
static int z1_column(hc__chunk_decoder *d, const unsigned char *p, size_t flen,
                     int xform, size_t nrows, hc_error *err)
{
    int rc = decompress_exact(d, p, flen, 8 * nrows, "data", err);
    if (rc != HC_OK)
        return rc;
    unshuffle(d->buf, nrows, d->words);
    if (xform == HC__XFORM_SUB) {
        uint64_t prev = 0;
        for (size_t r = 0; r < nrows; r++) {
            prev += d->words[r];
            d->words[r] = prev;
        }
    }
    return HC_OK;
}

int hc__chunk_decode_rows(hc__chunk_decoder *d, int format, const void *blob,
                          size_t len, size_t nrows, size_t ncols, double *out,
                          hc_error *err)
{
    if (format == HC__CHUNK_FORMAT_RAW) {
        if (len != 8 * nrows * ncols)
            return damaged(err, "data");
        const unsigned char *p = blob;
        for (size_t i = 0; i < nrows * ncols; i++)
            out[i] = hc__get_f64(p + 8 * i);
        return HC_OK;
    }
    if (format != HC__CHUNK_FORMAT_Z1)
        return hc_error_set(err, HC_EIO, NULL, "database: chunk format %d "
                            "is unknown to this binary", format);
    const unsigned char *frame;
    int rc = z1_header(blob, len, nrows, ncols, &frame, err);
    for (size_t c = 0; rc == HC_OK && c < ncols; c++) {
        const unsigned char *h = blob;
        size_t flen = hc__get_le32(h + 8 + 4 * c);
        if ((rc = z1_column(d, frame, flen, h[8 + 4 * ncols + c], nrows, err))
            != HC_OK)
            break;
        for (size_t r = 0; r < nrows; r++)
            out[r * ncols + c] = double_of(d->words[r]);
        frame += flen;
    }
    return rc;
}

int hc__chunk_decode_column(hc__chunk_decoder *d, int format,
                            const void *blob, size_t len, size_t nrows,
                            size_t ncols, size_t col, double *out,
                            hc_error *err)
{
    if (col >= ncols)
        return hc_error_set(err, HC_EINVAL, "col", "col: %zu of %zu", col,
                            ncols);
    if (format == HC__CHUNK_FORMAT_RAW) {
        if (len != 8 * nrows * ncols)
            return damaged(err, "data");
        const unsigned char *p = blob;
        for (size_t r = 0; r < nrows; r++)
            out[r] = hc__get_f64(p + 8 * (r * ncols + col));
        return HC_OK;
    }
    if (format != HC__CHUNK_FORMAT_Z1)
        return hc_error_set(err, HC_EIO, NULL, "database: chunk format %d "
                            "is unknown to this binary", format);
    const unsigned char *frame;
    int rc = z1_header(blob, len, nrows, ncols, &frame, err);
    if (rc != HC_OK)
        return rc;
    const unsigned char *lens = (const unsigned char *)blob + 8;
    for (size_t c = 0; c < col; c++)
        frame += hc__get_le32(lens + 4 * c);
    if ((rc = z1_column(d, frame, hc__get_le32(lens + 4 * col),
                        lens[4 * ncols + col], nrows, err)) != HC_OK)
        return rc;
    for (size_t r = 0; r < nrows; r++)
        out[r] = double_of(d->words[r]);
    return HC_OK;
}

int hc__summary_open(hc__chunk_decoder *d, const void *blob, size_t len,
                     size_t nrows, size_t ncols, hc__summary *out,
                     hc_error *err)
{
    memset(out, 0, sizeof *out);
    unsigned long long n = ZSTD_getFrameContentSize(blob, len);
    if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN || n < 12
        || n > ((size_t)64 << 20))
        return damaged(err, "summary");
    int rc = decompress_exact(d, blob, len, (size_t)n, "summary", err);
    if (rc != HC_OK)
        return rc;
    out->block_rows = hc__get_le32(d->buf);
    out->nkeys = hc__get_le32(d->buf + 4);
    out->nblocks = hc__get_le32(d->buf + 8);
    out->ncols = ncols;
    out->p = d->buf + 12;
    out->end = d->buf + n;
    out->next_first = 0;
    out->left = (uint32_t)nrows;
    if (out->block_rows == 0 || out->nkeys == 0
        || (uint64_t)out->nblocks * out->block_rows < nrows
        || (uint64_t)(out->nblocks - 1) * out->block_rows >= nrows)
        return damaged(err, "summary");
    return HC_OK;
}

bool hc__summary_next(hc__summary *s, hc__summary_block *b)
{
    if (s->left == 0 || (size_t)(s->end - s->p) < 4)
        return false;
    uint32_t nd = hc__get_le32(s->p);
    size_t need = 4 + 4 * (size_t)nd + 8 * (size_t)s->nkeys
                  + 8 * s->ncols * (size_t)nd;
    if (nd == 0 || (size_t)(s->end - s->p) < need)
        return false;
    b->first = s->next_first;
    b->nrows = s->left < s->block_rows ? s->left : s->block_rows;
    b->nd = nd;
    b->rows = s->p + 4;
    b->slots = b->rows + 4 * (size_t)nd;
    b->values = b->slots + 8 * (size_t)s->nkeys;
    s->p += need;
    s->next_first += b->nrows;
    s->left -= b->nrows;
    return true;
}
