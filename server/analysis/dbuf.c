/* hertzchain — the bounded decimating row buffer of the collector.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include <stdlib.h>
#include <string.h>

/* Set up an empty buffer of ncols columns holding at most cap rows (cap is
 * rounded up to an even number >= 2).  Returns 0 or HC_ENOMEM. */
int hc__dbuf_init(hc__dbuf *b, size_t ncols, size_t cap, hc__dbuf_mode mode)
{
    memset(b, 0, sizeof *b);
    b->mode = mode;
    b->ncols = ncols;
    b->cap = cap < 2 ? 2 : cap + (cap & 1u);
    b->stride = 1;
    b->acc = calloc(ncols ? ncols : 1, sizeof *b->acc);
    return b->acc ? 0 : HC_ENOMEM;
}

/* Release the storage; the struct may be initialised again. */
void hc__dbuf_free(hc__dbuf *b)
{
    if (!b)
        return;
    free(b->data);
    free(b->acc);
    b->data = NULL;
    b->acc = NULL;
    b->rows = b->alloc = 0;
}

/* Halve the stored rows in place (rows == cap): invariant afterwards, each
 * stored row stands for 2*stride consecutive input rows. */
static void dbuf_halve(hc__dbuf *b)
{
    size_t half = b->rows / 2;
    for (size_t i = 0; i < half; i++) {
        double *dst = b->data + i * b->ncols;
        const double *r0 = b->data + 2 * i * b->ncols;
        const double *r1 = r0 + b->ncols;
        for (size_t j = 0; j < b->ncols; j++)
            dst[j] = b->mode == HC__DBUF_AVERAGE ? 0.5 * (r0[j] + r1[j]) : r0[j];
    }
    b->rows = half;
    b->stride *= 2;
}

/* Store one finished row, growing the allocation geometrically up to cap. */
static int dbuf_store(hc__dbuf *b, const double *row)
{
    if (b->rows == b->cap)
        dbuf_halve(b);
    if (b->rows == b->alloc) {
        size_t want = b->alloc ? 2 * b->alloc : 256;
        if (want > b->cap)
            want = b->cap;
        double *p = realloc(b->data, want * b->ncols * sizeof *p);
        if (!p)
            return HC_ENOMEM;
        b->data = p;
        b->alloc = want;
    }
    memcpy(b->data + b->rows * b->ncols, row, b->ncols * sizeof *row);
    b->rows++;
    return 0;
}

/* Append one input row (ncols values). */
int hc__dbuf_push(hc__dbuf *b, const double *row)
{
    if (b->mode == HC__DBUF_SUBSAMPLE) {
        /* Stored rows are the inputs whose index is a multiple of stride;
         * halving keeps the even ones, i.e. multiples of 2*stride. */
        size_t idx = b->seen;
        if (idx % b->stride == 0) {
            int rc = dbuf_store(b, row);
            if (rc)
                return rc;
            /* dbuf_store may have halved: an index that is not a multiple
             * of the new stride must not stay. */
            if (idx % b->stride != 0)
                b->rows--;
        }
        b->seen++;
        return 0;
    }
    for (size_t j = 0; j < b->ncols; j++)
        b->acc[j] += row[j];
    b->pending++;
    b->seen++;
    if (b->pending < b->stride)
        return 0;
    for (size_t j = 0; j < b->ncols; j++)
        b->acc[j] /= (double)b->pending;
    size_t old_stride = b->stride;
    int rc = dbuf_store(b, b->acc);
    if (rc) {
        for (size_t j = 0; j < b->ncols; j++)
            b->acc[j] *= (double)b->pending;
        return rc;
    }
    if (b->stride != old_stride) {
        /* The buffer halved while this bin (of the old stride) was being
         * stored: the newest row is half of a new, wider bin, so keep it
         * pending as the sum of its inputs instead. */
        b->rows--;
        for (size_t j = 0; j < b->ncols; j++)
            b->acc[j] *= (double)b->pending;
        return 0;
    }
    memset(b->acc, 0, b->ncols * sizeof *b->acc);
    b->pending = 0;
    return 0;
}

/* Copy column j of the stored rows into out. */
void hc__dbuf_column(const hc__dbuf *b, size_t j, double *out)
{
    for (size_t i = 0; i < b->rows; i++)
        out[i] = b->data[i * b->ncols + j];
}
