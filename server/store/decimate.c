/* hertzchain — min/max decimation into between K/2 and K rows (the
 * argument is in decimate.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdlib.h>
#include <string.h>

#include "store/decimate.h"

struct hc__decim {
    size_t ncols, nkeys;
    bool wide;
    uint64_t unit_rows;
    /* Closed units: first row, and per key the extremes. */
    size_t n, cap;
    uint64_t *first;
    double *minv, *maxv;        /* [cap * nkeys] */
    uint64_t *mini, *maxi;
    /* The open unit. */
    uint64_t cur_first, cur_n, next_index;
    double *cminv, *cmaxv;
    uint64_t *cmini, *cmaxi;
};

hc__decim *hc__decim_new(size_t ncols, bool wide, uint64_t unit_rows)
{
    hc__decim *d = calloc(1, sizeof *d);
    if (!d)
        return NULL;
    d->ncols = ncols;
    d->wide = wide || ncols < 2;
    d->nkeys = d->wide ? 1 : ncols - 1;
    d->unit_rows = unit_rows ? unit_rows : 1;
    d->cminv = malloc(d->nkeys * sizeof *d->cminv);
    d->cmaxv = malloc(d->nkeys * sizeof *d->cmaxv);
    d->cmini = malloc(d->nkeys * sizeof *d->cmini);
    d->cmaxi = malloc(d->nkeys * sizeof *d->cmaxi);
    if (!d->cminv || !d->cmaxv || !d->cmini || !d->cmaxi) {
        hc__decim_free(d);
        return NULL;
    }
    return d;
}

void hc__decim_free(hc__decim *d)
{
    if (!d)
        return;
    free(d->first);
    free(d->minv);
    free(d->maxv);
    free(d->mini);
    free(d->maxi);
    free(d->cminv);
    free(d->cmaxv);
    free(d->cmini);
    free(d->cmaxi);
    free(d);
}

size_t hc__decim_nkeys(const hc__decim *d)
{
    return d->nkeys;
}

/* (v, i) beats the minimum (bv, bi): smaller, or equal and earlier. */
static bool beats_min(double v, uint64_t i, double bv, uint64_t bi)
{
    return bi == HC__DECIM_NONE || v < bv || (v == bv && i < bi);
}

static bool beats_max(double v, uint64_t i, double bv, uint64_t bi)
{
    return bi == HC__DECIM_NONE || v > bv || (v == bv && i < bi);
}

static bool finite(double v)
{
    return v == v && v - v == 0;
}

/* Close the open unit into the arrays. */
static int close_unit(hc__decim *d, hc_error *err)
{
    if (d->cur_n == 0)
        return HC_OK;
    if (d->n == d->cap) {
        size_t cap = d->cap ? 2 * d->cap : 256;
        size_t k = d->nkeys;
        uint64_t *first = realloc(d->first, cap * sizeof *first);
        if (first)
            d->first = first;
        double *minv = first ? realloc(d->minv, cap * k * sizeof *minv) : NULL;
        if (minv)
            d->minv = minv;
        double *maxv = minv ? realloc(d->maxv, cap * k * sizeof *maxv) : NULL;
        if (maxv)
            d->maxv = maxv;
        uint64_t *mini = maxv ? realloc(d->mini, cap * k * sizeof *mini) : NULL;
        if (mini)
            d->mini = mini;
        uint64_t *maxi = mini ? realloc(d->maxi, cap * k * sizeof *maxi) : NULL;
        if (maxi)
            d->maxi = maxi;
        if (!maxi)
            return hc_error_set(err, HC_ENOMEM, NULL,
                                "out of memory for decimation");
        d->cap = cap;
    }
    size_t k = d->nkeys, at = d->n * k;
    d->first[d->n] = d->cur_first;
    memcpy(d->minv + at, d->cminv, k * sizeof *d->minv);
    memcpy(d->maxv + at, d->cmaxv, k * sizeof *d->maxv);
    memcpy(d->mini + at, d->cmini, k * sizeof *d->mini);
    memcpy(d->maxi + at, d->cmaxi, k * sizeof *d->maxi);
    d->n++;
    d->cur_n = 0;
    return HC_OK;
}

/* Make room for rows starting at index: close a full unit, open one. */
static int open_at(hc__decim *d, uint64_t index, hc_error *err)
{
    if (index != d->next_index)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "decimation: row %llu fed after row %llu",
                            (unsigned long long)index,
                            (unsigned long long)d->next_index);
    if (d->cur_n >= d->unit_rows) {
        int rc = close_unit(d, err);
        if (rc != HC_OK)
            return rc;
    }
    if (d->cur_n == 0) {
        d->cur_first = index;
        for (size_t k = 0; k < d->nkeys; k++)
            d->cmini[k] = d->cmaxi[k] = HC__DECIM_NONE;
    }
    return HC_OK;
}

int hc__decim_row(hc__decim *d, uint64_t index, const double *row,
                  hc_error *err)
{
    int rc = open_at(d, index, err);
    if (rc != HC_OK)
        return rc;
    for (size_t c = 1; c < d->ncols; c++) {
        double v = row[c];
        if (!finite(v))
            continue;
        size_t k = d->wide ? 0 : c - 1;
        if (beats_min(v, index, d->cminv[k], d->cmini[k])) {
            d->cminv[k] = v;
            d->cmini[k] = index;
        }
        if (beats_max(v, index, d->cmaxv[k], d->cmaxi[k])) {
            d->cmaxv[k] = v;
            d->cmaxi[k] = index;
        }
    }
    d->cur_n++;
    d->next_index = index + 1;
    return HC_OK;
}

int hc__decim_block(hc__decim *d, uint64_t first, uint64_t n,
                    const double *minv, const uint64_t *mini,
                    const double *maxv, const uint64_t *maxi, hc_error *err)
{
    if (n == 0)
        return HC_OK;
    int rc = open_at(d, first, err);
    if (rc != HC_OK)
        return rc;
    for (size_t k = 0; k < d->nkeys; k++) {
        if (mini[k] != HC__DECIM_NONE
            && beats_min(minv[k], mini[k], d->cminv[k], d->cmini[k])) {
            d->cminv[k] = minv[k];
            d->cmini[k] = mini[k];
        }
        if (maxi[k] != HC__DECIM_NONE
            && beats_max(maxv[k], maxi[k], d->cmaxv[k], d->cmaxi[k])) {
            d->cmaxv[k] = maxv[k];
            d->cmaxi[k] = maxi[k];
        }
    }
    d->cur_n += n;
    d->next_index = first + n;
    return HC_OK;
}

/* The row ids of the smallest and the largest value of keys k0..k1-1
 * over units a..b-1, appended to ids[n..]; returns the new n. */
static size_t bin_extremes(const hc__decim *d, size_t a, size_t b, size_t k0,
                           size_t k1, uint64_t *ids, size_t n)
{
    size_t nk = d->nkeys;
    double lo = 0, hi = 0;
    uint64_t loi = HC__DECIM_NONE, hii = HC__DECIM_NONE;
    for (size_t u = a; u < b; u++)
        for (size_t k = k0; k < k1; k++) {
            size_t s = u * nk + k;
            if (d->mini[s] != HC__DECIM_NONE
                && beats_min(d->minv[s], d->mini[s], lo, loi)) {
                lo = d->minv[s];
                loi = d->mini[s];
            }
            if (d->maxi[s] != HC__DECIM_NONE
                && beats_max(d->maxv[s], d->maxi[s], hi, hii)) {
                hi = d->maxv[s];
                hii = d->maxi[s];
            }
        }
    if (loi != HC__DECIM_NONE)
        ids[n++] = loi;
    if (hii != HC__DECIM_NONE)
        ids[n++] = hii;
    return n;
}

/* The rows bin [a, b) of units keeps, into ids (room for 2 * nkeys + 1),
 * sorted and distinct; returns how many. */
static size_t bin_rows(const hc__decim *d, size_t a, size_t b, bool wide,
                       uint64_t *ids)
{
    size_t nk = d->nkeys, n = 0;
    /* Wide: one minimum and one maximum over every key; else one of each
     * per key. */
    if (wide)
        n = bin_extremes(d, a, b, 0, nk, ids, n);
    else
        for (size_t k = 0; k < nk; k++)
            n = bin_extremes(d, a, b, k, k + 1, ids, n);
    if (n == 0) {
        ids[0] = d->first[a];
        return 1;
    }
    /* Insertion sort and dedupe: n <= 2 * nkeys, small. */
    for (size_t i = 1; i < n; i++) {
        uint64_t v = ids[i];
        size_t j = i;
        while (j > 0 && ids[j - 1] > v) {
            ids[j] = ids[j - 1];
            j--;
        }
        ids[j] = v;
    }
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (u == 0 || ids[u - 1] != ids[i])
            ids[u++] = ids[i];
    return u;
}

/* Reverse the low `bits` bits of i. */
static size_t bit_reverse(size_t i, unsigned bits)
{
    size_t r = 0;
    for (unsigned b = 0; b < bits; b++, i >>= 1)
        r = r << 1 | (i & 1);
    return r;
}

int hc__decim_choose(hc__decim *d, size_t K, bool wide, uint64_t **keep,
                     size_t *nkeep, uint64_t **bins, size_t *nbins,
                     bool *reached, hc_error *err)
{
    *keep = NULL;
    *bins = NULL;
    *nkeep = *nbins = 0;
    *reached = true;
    int rc = close_unit(d, err);
    if (rc != HC_OK)
        return rc;
    if (d->n == 0)
        return HC_OK;
    if (K < 2)
        return hc_error_set(err, HC_EINVAL, "max_points",
                            "max_points: %zu is below the minimum of 2", K);
    wide = wide || d->wide;
    size_t room = wide ? 2 : 2 * d->nkeys;
    if (room > K)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "decimation: %zu keys cannot fit %zu points",
                            d->nkeys, K);
    size_t target = (K + 1) / 2;
    /* Bins: start[i] .. start[i + 1] (start[nb] = n); cnt[i] its rows. */
    size_t n = d->n;
    size_t *start = malloc((n + 1) * sizeof *start);
    size_t *cnt = malloc(n * sizeof *cnt);
    size_t *nstart = malloc((n + 1) * sizeof *nstart);
    size_t *ncnt = malloc(n * sizeof *ncnt);
    size_t *split = malloc(n * 3 * sizeof *split);   /* mid, left, right */
    uint64_t *ids = malloc((2 * d->nkeys + 1) * sizeof *ids);
    if (!start || !cnt || !nstart || !ncnt || !split || !ids) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory for decimation");
        goto out;
    }
    size_t nb = 1;
    start[0] = 0;
    start[1] = n;
    cnt[0] = bin_rows(d, 0, n, wide, ids);
    size_t total = cnt[0];
    while (total < target) {
        unsigned bits = 0;
        while (((size_t)1 << bits) < nb)
            bits++;
        bool changed = false;
        for (size_t i = 0; i < nb; i++)
            split[3 * i] = 0;
        for (size_t j = 0; j < ((size_t)1 << bits) && total < target; j++) {
            size_t i = bit_reverse(j, bits);
            if (i >= nb || start[i + 1] - start[i] < 2)
                continue;
            size_t a = start[i], b = start[i + 1], mid = a + (b - a) / 2;
            size_t l = bin_rows(d, a, mid, wide, ids);
            size_t r = bin_rows(d, mid, b, wide, ids);
            /* l + r >= cnt[i]: the bin's extremes are its halves'. */
            size_t grown = total - cnt[i] + l + r;
            if (grown > K)
                continue;
            total = grown;
            split[3 * i] = mid;
            split[3 * i + 1] = l;
            split[3 * i + 2] = r;
            changed = true;
        }
        if (!changed)
            break;
        size_t m = 0;
        for (size_t i = 0; i < nb; i++) {
            nstart[m] = start[i];
            if (split[3 * i]) {
                ncnt[m++] = split[3 * i + 1];
                nstart[m] = split[3 * i];
                ncnt[m++] = split[3 * i + 2];
            } else {
                ncnt[m++] = cnt[i];
            }
        }
        nstart[m] = n;
        size_t *t = start;
        start = nstart;
        nstart = t;
        t = cnt;
        cnt = ncnt;
        ncnt = t;
        nb = m;
    }
    *reached = total >= target;
    *keep = malloc(total * sizeof **keep);
    *bins = malloc(nb * sizeof **bins);
    if (!*keep || !*bins) {
        free(*keep);
        free(*bins);
        *keep = *bins = NULL;
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory for decimation");
        goto out;
    }
    size_t at = 0;
    for (size_t i = 0; i < nb; i++) {
        (*bins)[i] = d->first[start[i]];
        size_t c = bin_rows(d, start[i], start[i + 1], wide, ids);
        memcpy(*keep + at, ids, c * sizeof *ids);
        at += c;
    }
    *nkeep = at;
    *nbins = nb;
out:
    free(start);
    free(cnt);
    free(nstart);
    free(ncnt);
    free(split);
    free(ids);
    return rc;
}
