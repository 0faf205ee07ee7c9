/* hertzchain — min/max decimation that keeps its promise: for max_points
 * K >= 2 and a window of more than K rows, between ceil(K/2) and K rows,
 * and every bin's minimum and maximum kept.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure (no SQLite).  The window's rows, numbered 0.. in time order, are fed
 * one by one (hc__decim_row) or as blocks whose extremes are already known
 * (hc__decim_block, from a chunk's stored summary: a decimated read then
 * never decodes the chunk).  They are grouped into units of about
 * unit_rows rows as they come, so memory is O(units * keys), not O(rows).
 *
 * Bins are runs of whole units.  A bin keeps, for every key, the row of
 * its minimum and the row of its maximum (finite values only; the earliest
 * row wins ties); a bin with no finite value keeps its first row.  Keys are
 * the value columns (every column but t_us), or one key, "any value
 * column" (wide), when there are too many columns for K.
 *
 * Why the count lands in [ceil(K/2), K]: start from one bin and halve bins
 * (level by level, visiting a level's bins in bit-reversed order so that
 * a level left half done is refined evenly over the window) while fewer
 * than ceil(K/2) rows are kept, accepting a split only if the count stays
 * <= K.  A split adds at most one row per key and extreme (the half that
 * does not hold the bin's extreme gets its own), i.e. at most 2 * keys.
 * With one key, a refused split therefore means K - 1 rows or more are
 * kept, which is >= ceil(K/2) for K >= 2; and once every bin is one unit,
 * at least one row per unit is kept and there are >= ceil(K/2) units (the
 * caller picks unit_rows <= rows / K).  With per-column keys a split can be
 * refused below ceil(K/2); hc__decim_choose then reports it and the caller
 * chooses again with wide = true.
 */
#ifndef HC_STORE_DECIMATE_H
#define HC_STORE_DECIMATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hertzchain/error.h"

#define HC__DECIM_NONE UINT64_MAX

typedef struct hc__decim hc__decim;

/* A decimator for rows of ncols columns (t_us first): per-column keys, or
 * one wide key.  unit_rows >= 1.  NULL when out of memory. */
hc__decim *hc__decim_new(size_t ncols, bool wide, uint64_t unit_rows);
void hc__decim_free(hc__decim *d);   /* accepts NULL */
/* Keys tracked per unit: ncols - 1, or 1 when wide (at least 1). */
size_t hc__decim_nkeys(const hc__decim *d);

/* Feed the row numbered index (rows come in order, numbered 0, 1, ...). */
int hc__decim_row(hc__decim *d, uint64_t index, const double *row,
                  hc_error *err);
/* Feed rows [first, first + n) whose per-key extremes are given: minv[k],
 * mini[k] the minimum of key k and its row (HC__DECIM_NONE: no finite
 * value), maxv/maxi the maximum. */
int hc__decim_block(hc__decim *d, uint64_t first, uint64_t n,
                    const double *minv, const uint64_t *mini,
                    const double *maxv, const uint64_t *maxi, hc_error *err);

/* Choose the bins for K = max_points >= 2 after the last row.  wide: use
 * one key even though per-column keys were tracked.  *keep (malloc'ed,
 * sorted) receives the rows to send, *bins (malloc'ed) the first row of
 * each bin; *reached tells whether nkeep >= ceil(K/2) (always true when
 * wide, or when there are at most K rows).  nkeep <= K always. */
int hc__decim_choose(hc__decim *d, size_t K, bool wide, uint64_t **keep,
                     size_t *nkeep, uint64_t **bins, size_t *nbins,
                     bool *reached, hc_error *err);

#endif
