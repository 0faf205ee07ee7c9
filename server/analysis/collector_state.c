/* hertzchain — the collector's state as bytes, for checkpoints.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The daemon stores the series decimated (a row budget), so a resumed job
 * can no longer rebuild its collector by replaying stored rows: the state
 * is checkpointed instead, together with the integrator's.  Everything the
 * collector changes while it collects is written, doubles as their bytes
 * (a checkpoint is read back by the same build: the engine version and the
 * run hash guard that); what hc_collector_new derives from the spec is
 * not, but the shape of every buffer (columns, cap, mode) is written and
 * checked, so that bytes of another configuration are refused.
 *
 * One walker serves size, save and load (a NULL buffer only counts), so
 * the three can never disagree on the layout.
 */
#include "analysis/analysis_internal.h"
#include "common/unconst.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define STATE_MAGIC 0x43434348u /* "HCCC" */
#define STATE_VERSION 2u   /* 2: blocking accumulators for the late means */

typedef struct walker {
    unsigned char *out;         /* save: destination, NULL: count only */
    const unsigned char *in;    /* load: source */
    size_t pos, size;
    bool bad;                   /* load: overrun, mismatch or no memory */
    bool nomem;
} walker;

/* Move len bytes between p and the stream. */
static void raw(walker *w, void *p, size_t len)
{
    if (w->bad)
        return;
    if (w->in) {
        if (len > w->size - w->pos) {
            w->bad = true;
            return;
        }
        memcpy(p, w->in + w->pos, len);
    } else if (w->out) {
        memcpy(w->out + w->pos, p, len);
    }
    w->pos += len;
}

static void u64(walker *w, uint64_t *v) { raw(w, v, sizeof *v); }
static void f64(walker *w, double *v) { raw(w, v, sizeof *v); }

static void size_v(walker *w, size_t *v)
{
    uint64_t x = (uint64_t)*v;
    u64(w, &x);
    *v = (size_t)x;
}

static void flag(walker *w, bool *v)
{
    uint64_t x = *v ? 1u : 0u;
    u64(w, &x);
    if (w->in && x > 1)
        w->bad = true;
    *v = x == 1;
}

/* A value that must equal what the fresh collector has. */
static void same(walker *w, uint64_t v)
{
    uint64_t x = v;
    u64(w, &x);
    if (w->in && x != v)
        w->bad = true;
}

/* A decimating buffer: its shape is checked, its contents restored.  On
 * load the allocation is made exactly `rows` (dbuf_store grows it from
 * there as it would have). */
static void dbuf(walker *w, hc__dbuf *b)
{
    same(w, (uint64_t)b->mode);
    same(w, (uint64_t)b->ncols);
    same(w, (uint64_t)b->cap);
    size_t rows = b->rows;
    size_v(w, &rows);
    size_v(w, &b->stride);
    size_v(w, &b->seen);
    size_v(w, &b->pending);
    if (w->bad)
        return;
    if (w->in) {
        if (rows > b->cap || b->stride == 0) {
            w->bad = true;
            return;
        }
        if (rows > b->alloc) {
            double *p = realloc(b->data, rows * b->ncols * sizeof *p);
            if (!p) {
                w->bad = w->nomem = true;
                return;
            }
            b->data = p;
            b->alloc = rows;
        }
        b->rows = rows;
    }
    raw(w, b->acc, b->ncols * sizeof *b->acc);
    if (rows)
        raw(w, b->data, rows * b->ncols * sizeof *b->data);
}

/* gsl_rstat keeps its running moments and a P² median estimator in
 * public structs (gsl_rstat.h); both are plain numbers. */
/* A blocking accumulator (uncertainty.c) is plain numbers: its bytes. */
static void blocking(walker *w, hc_blocking *b)
{
    raw(w, b, sizeof *b);
}

static void ke_acc(walker *w, hc__ke_acc *a)
{
    uint64_t cur = (uint64_t)(int64_t)a->current;
    u64(w, &cur);
    a->current = (long)(int64_t)cur;
    f64(w, &a->sumsq);
    size_v(w, &a->count);
    size_t n = a->n;
    size_v(w, &n);
    if (w->bad)
        return;
    if (w->in && n > a->alloc) {
        /* At most t_end / tau intervals exist; a larger count is damage. */
        if (n > ((size_t)1 << 32)) {
            w->bad = true;
            return;
        }
        double *s = realloc(a->sigma, n * sizeof *s);
        if (s)
            a->sigma = s;
        long *ix = s ? realloc(a->index, n * sizeof *ix) : NULL;
        if (ix)
            a->index = ix;
        if (!s || !ix) {
            w->bad = w->nomem = true;
            return;
        }
        a->alloc = n;
    }
    a->n = n;
    if (n) {
        raw(w, a->sigma, n * sizeof *a->sigma);
        raw(w, a->index, n * sizeof *a->index);
    }
}

/* The whole state, in one order for size, save and load. */
static void walk(walker *w, hc_collector *c)
{
    same(w, STATE_MAGIC);
    same(w, STATE_VERSION);
    same(w, c->selected);
    same(w, (uint64_t)c->n);
    same(w, (uint64_t)c->n_listed);
    same(w, c->e_sum != NULL);
    size_v(w, &c->series_seen);
    dbuf(w, &c->vmax);
    ke_acc(w, &c->ke);
    hc_blocking *bs[] = {&c->late_ke_frac, &c->late_gg, &c->late_gw,
                         &c->late_f[0],    &c->late_f[1], &c->late_ke};
    for (size_t i = 0; i < sizeof bs / sizeof bs[0]; i++)
        blocking(w, bs[i]);
    dbuf(w, &c->impulse);
    dbuf(w, &c->rebound);
    flag(w, &c->rebound_started);
    flag(w, &c->rebound_released);
    f64(w, &c->rebound_peak);
    raw(w, c->rebound_prev, sizeof c->rebound_prev);
    size_v(w, &c->rebound_rows_to_release);
    size_v(w, &c->rebound_extra);
    dbuf(w, &c->late_w);
    dbuf(w, &c->dct);
    if (c->e_sum) {
        raw(w, c->e_sum, (size_t)c->n * sizeof *c->e_sum);
        raw(w, c->e_bar, (size_t)c->n * sizeof *c->e_bar);
    }
    size_v(w, &c->e_rows);
    dbuf(w, &c->omega);
    same(w, STATE_MAGIC);
}

size_t hc_collector_state_size(const hc_collector *c)
{
    walker w = {0};
    /* Counting and saving only read c (walk writes into it only when
     * w.in is set). */
    walk(&w, hc__unconst(c));
    return w.pos;
}

int hc_collector_state_save(const hc_collector *c, void *buf, size_t size)
{
    if (!buf || size < hc_collector_state_size(c))
        return HC_EINVAL;
    walker w = {.out = buf, .size = size};
    walk(&w, hc__unconst(c));
    return HC_OK;
}

int hc_collector_state_load(hc_collector *c, const void *buf, size_t size,
                            hc_error *err)
{
    walker w = {.in = buf, .size = size};
    if (!buf)
        w.bad = true;
    else
        walk(&w, c);
    if (w.nomem)
        return hc_error_set(err, HC_ENOMEM, NULL,
                            "out of memory restoring the analyses' state");
    if (w.bad || w.pos != size)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "the analyses' checkpoint (%zu bytes) belongs to "
                            "another run or is damaged", size);
    return HC_OK;
}

/* Rows a decimating buffer of cap rows holds after seeing `in` rows. */
static double held(double in, double cap)
{
    return in < cap ? in : cap;
}

void hc_analysis_storage_bound(const hc_spec *spec,
                               const hc_record_cost *cost,
                               double *state_bytes, double *output_bytes)
{
    unsigned sel = hc_analysis_selected(spec);
    double n = spec->n;
    double k = spec->record.n_grain_velocities;
    double ser = (double)cost->streams[HC_STREAM_SERIES].analysed_rows;
    double late = (double)cost->streams[HC_STREAM_LATE_VELOCITIES].analysed_rows;
    double gv = (double)cost->streams[HC_STREAM_GRAIN_VELOCITIES].analysed_rows;
    double en = (double)cost->streams[HC_STREAM_GRAIN_ENERGIES].analysed_rows;
    double tau = spec->analysis_options.ke_interval_us > 0
                     ? spec->analysis_options.ke_interval_us : 100.0;
    double intervals = spec->t_end_us / tau + 2.0;
    double late_rows = floor((double)HC__LATE_VALUES_CAP / n);
    double dct_rows = floor((double)HC__DCT_VALUES_CAP / (k + 1.0));
    /* Values (8 bytes each) the collector holds, with every analysis on:
     * the buffers at their caps or their input, whichever is smaller. */
    double v = 0;
    v += 2 * held(ser, HC__VMAX_CAP);
    v += 2 * intervals;                      /* sigma_K and its index */
    v += 3 * held(ser, HC__IMPULSE_CAP);
    v += 2 * held(ser, HC__REBOUND_CAP);
    v += n * held(late, late_rows < 2 ? 2 : late_rows);
    v += (k + 1) * held(gv, dct_rows);
    v += 2 * held(en, HC__OMEGA_CAP);
    v += 2 * n + 8 * 24;                     /* e_sum, e_bar, accumulators */
    *state_bytes = 8.0 * v + 4096.0;         /* + headers and scalars */
    /* Curves (analysis.c): erfc and rebound thinned to HC__PLOT_ROWS rows,
     * ke_fluctuation, impulse and Omega to HC__PLOT_ROWS_SMOOTH, the
     * histogram, one DCT spectrum row per kept sample of each grain. */
    double c = 0;
    const double plot = HC__PLOT_ROWS + 1, smooth = HC__PLOT_ROWS_SMOOTH + 1;
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT))
        c += 3 * held(held(ser, HC__VMAX_CAP), plot);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_KE_FLUCTUATION))
        c += 3 * held(intervals, smooth);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_WALL_IMPULSE))
        c += 2 * 3 * held(ser, smooth);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_WALL_REBOUND))
        c += 2 * held(ser, plot);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN))
        c += 3 * (spec->analysis_options.histogram_bins + 1);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_DCT))
        c += 3 * k * held(gv, dct_rows);
    if (sel & HC_ANALYSIS_BIT(HC_ANALYSIS_ERGODICITY))
        c += 2 * held(en, smooth);
    *output_bytes = 26.0 * c + 65536.0;      /* + results.json */
}
