/* hertzchain — the API's sweep object (see sweep_json.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The full document is written as text (json/json_text.h) rather than
 * built as a jansson tree and dumped: for 10 000 points that was ~1 s of
 * CPU and 25 MB held at once.  Its members are, in order, the summary's
 * (hc__sweep_summary_json, so lists and documents share one writer), then
 * axes, replicas, points, failed and fits; each point is the sweep
 * table's row (hc_sweep_point_write) with its state and runs.
 */
#include "http/sweep_json.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json/json_build.h"
#include "json/json_text.h"

/* The "progress" object of a sweep (a new reference). */
static json_t *progress_json(const hc_sweep_counts *c, size_t n_runs)
{
    return json_pack("{s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:f}", "runs",
                     (json_int_t)n_runs, "queued", (json_int_t)c->queued,
                     "running", (json_int_t)c->running, "succeeded",
                     (json_int_t)c->succeeded, "failed",
                     (json_int_t)(c->failed + c->refused), "cancelled",
                     (json_int_t)c->cancelled, "done",
                     (json_int_t)(c->succeeded + c->failed + c->refused +
                                  c->cancelled),
                     "fraction", c->fraction);
}

/* An ISO time string, or null for 0 ("not yet"); a new reference. */
static json_t *iso_or_null(int64_t t_us)
{
    char buf[HC_STORE_TIME_ISO_LEN];
    return t_us ? json_string(hc_store_time_iso(t_us, buf)) : json_null();
}

json_t *hc__sweep_summary_json(const hc_sweep_row *row,
                               const hc_sweep_counts *c)
{
    char self[64], table[80], cancel[80];
    snprintf(self, sizeof self, "/v1/sweeps/%lld", (long long)row->id);
    snprintf(table, sizeof table, "%s?format=csv", self);
    snprintf(cancel, sizeof cancel, "%s/cancel", self);
    return json_pack("{s:I, s:s, s:s, s:s, s:o, s:o, s:I, s:I, s:o, s:{s:s, s:s, s:s}}",
                     "id", (json_int_t)row->id, "name", row->name, "owner",
                     row->owner, "state", hc_sweep_state(c, row->cancelled_us != 0),
                     "created_at", iso_or_null(row->created_us), "cancelled_at",
                     iso_or_null(row->cancelled_us), "n_points",
                     (json_int_t)row->n_points, "n_runs", (json_int_t)row->n_runs,
                     "progress", progress_json(c, (size_t)row->n_runs), "links",
                     "self", self, "table_csv", table, "cancel", cancel);
}

/* ---- the full document, piece by piece --------------------------------- */

/* A piece is one point (a few KiB) or the head or tail; points are
 * batched up to about this many bytes per piece. */
#define PIECE_TARGET ((size_t)64 << 10)
/* A piece's hard maximum: a point's values are spec fields of a request
 * of at most 1 MiB. */
#define PIECE_MAX ((size_t)16 << 20)

typedef enum { DOC_HEAD, DOC_POINTS, DOC_TAIL } doc_phase;

typedef struct sweep_doc {
    hc_sweep_view v;
    doc_phase phase;
    size_t next_point;
    bool csv;
} sweep_doc;

/* The summary's members, then axes and replicas, up to the points. */
static void write_head(sweep_doc *d, hc__textbuf *b)
{
    hc_sweep_counts c = hc_sweep_count_runs(d->v.runs, d->v.n_runs);
    json_t *summary = hc__sweep_summary_json(&d->v.row, &c);
    char *text = summary ? hc__json_dumps_shortest(
                               summary, JSON_COMPACT | JSON_ENSURE_ASCII)
                         : NULL;
    json_decref(summary);
    size_t len = text ? strlen(text) : 0;
    if (len < 2) {
        b->failed = true;
        free(text);
        return;
    }
    /* All but the closing brace: the document goes on from there. */
    hc__textbuf_append(b, text, len - 1);
    free(text);
    const hc_sweep_expansion *ex = d->v.ex;
    hc__textbuf_puts(b, ",\"axes\":[");
    for (size_t a = 0; a < ex->n_axes; a++) {
        if (a)
            hc__textbuf_append(b, ",", 1);
        hc__json_put_string(b, ex->axis_labels[a]);
    }
    /* replicas: the request's K (each point's job an ensemble of K);
     * runs_per_point: the jobs of a point (1; K in sweeps stored before
     * replicas became ensembles). */
    hc__textbuf_puts(b, "],\"replicas\":");
    hc__json_put_int(b, ex->ensemble_replicas > 1 ? ex->ensemble_replicas
                                                  : ex->replicas);
    hc__textbuf_puts(b, ",\"runs_per_point\":");
    hc__json_put_int(b, ex->replicas);
    hc__textbuf_puts(b, ",\"points\":[");
}

/* A run's ,"job_id":…,"state":… members (null for a refused run). */
static void put_job_state(hc__textbuf *b, const hc_sweep_run_row *r)
{
    hc__textbuf_puts(b, ",\"job_id\":");
    if (r->job_id > 0)
        hc__json_put_int(b, r->job_id);
    else
        hc__textbuf_puts(b, "null");
    hc__textbuf_puts(b, ",\"state\":");
    hc__json_put_string(b, hc_sweep_run_state(r));
}

/* Point p: the table's row, its state and its runs. */
static void write_point(sweep_doc *d, size_t p, hc__textbuf *b)
{
    const hc_sweep_expansion *ex = d->v.ex;
    size_t reps = (size_t)ex->replicas;
    const hc_sweep_run_row *runs = &d->v.runs[p * reps];
    hc__textbuf_puts(b, p ? ",{" : "{");
    hc_sweep_point_write(b, ex, p, d->v.results);
    hc_sweep_counts pc = hc_sweep_count_runs(runs, reps);
    hc__textbuf_puts(b, ",\"state\":");
    hc__json_put_string(b, hc_sweep_state(&pc, false));
    hc__textbuf_puts(b, ",\"runs\":[");
    for (size_t k = 0; k < reps; k++) {
        const hc_sweep_run_row *r = &runs[k];
        hc__textbuf_puts(b, k ? ",{\"replica\":" : "{\"replica\":");
        hc__json_put_int(b, (int64_t)k);
        put_job_state(b, r);
        hc__textbuf_puts(b, ",\"error\":");
        hc__json_put_string(b, r->error);
        hc__textbuf_puts(b, ",\"link\":");
        if (r->job_id > 0)
            hc__textbuf_printf(b, "\"/v1/jobs/%lld\"}", (long long)r->job_id);
        else
            hc__textbuf_puts(b, "null}");
    }
    hc__textbuf_puts(b, "]}");
}

/* The failed runs (failed jobs and refusals), the fits, the end. */
static void write_tail(sweep_doc *d, hc__textbuf *b)
{
    const hc_sweep_expansion *ex = d->v.ex;
    size_t reps = (size_t)ex->replicas;
    hc__textbuf_puts(b, "],\"failed\":[");
    bool first = true;
    for (size_t i = 0; i < d->v.n_runs; i++) {
        const hc_sweep_run_row *r = &d->v.runs[i];
        if (r->job_state != HC_JOB_FAILED && r->job_state >= 0)
            continue;
        hc__textbuf_puts(b, first ? "{\"point\":" : ",{\"point\":");
        first = false;
        hc__json_put_int(b, (int64_t)(i / reps));
        hc__textbuf_puts(b, ",\"replica\":");
        hc__json_put_int(b, (int64_t)(i % reps));
        put_job_state(b, r);
        hc__textbuf_puts(b, ",\"error\":");
        hc__json_put_string(b, r->error ? r->error : "(no message)");
        hc__textbuf_append(b, "}", 1);
    }
    hc__textbuf_puts(b, "],\"fits\":");
    json_t *fits = hc_sweep_fits_json(ex, d->v.results);
    if (!fits)
        b->failed = true;
    hc__json_put_value(b, fits);
    json_decref(fits);
    hc__textbuf_append(b, "}", 1);
}

static int doc_produce(void *ctx, hc__textbuf *out, bool *done)
{
    sweep_doc *d = ctx;
    const hc_sweep_expansion *ex = d->v.ex;
    switch (d->phase) {
    case DOC_HEAD:
        if (d->csv)
            hc_sweep_table_csv_header(out, ex);
        else
            write_head(d, out);
        d->phase = DOC_POINTS;
        break;
    case DOC_POINTS:
        while (d->next_point < ex->n_points && out->len < PIECE_TARGET &&
               !out->failed) {
            if (d->csv)
                hc_sweep_table_csv_row(out, ex, d->next_point, d->v.results);
            else
                write_point(d, d->next_point, out);
            d->next_point++;
        }
        if (d->next_point == ex->n_points)
            d->phase = DOC_TAIL;
        break;
    case DOC_TAIL:
        if (!d->csv)
            write_tail(d, out);
        *done = true;
        break;
    }
    if (out->failed) {
        fprintf(stderr, "hertzchaind: sweep %lld: reply cut: %s\n",
                (long long)d->v.row.id,
                out->over_max ? "a piece over its maximum" : "out of memory");
        return HC_ENOMEM;
    }
    return HC_OK;
}

static void doc_release(void *ctx)
{
    sweep_doc *d = ctx;
    hc_sweep_view_clear(&d->v);
    free(d);
}

/* The response of either form, taking v over. */
static struct MHD_Response *doc_response(hc_sweep_view *v, bool csv)
{
    sweep_doc *d = calloc(1, sizeof *d);
    if (!d) {
        hc_sweep_view_clear(v);
        return NULL;
    }
    d->v = *v;
    d->csv = csv;
    memset(v, 0, sizeof *v);
    return hc__piecewise_response(csv ? "text/csv; charset=utf-8"
                                      : "application/json",
                                  PIECE_MAX, doc_produce, doc_release, d);
}

struct MHD_Response *hc__sweep_doc_response(hc_sweep_view *v)
{
    return doc_response(v, false);
}

struct MHD_Response *hc__sweep_csv_response(hc_sweep_view *v)
{
    return doc_response(v, true);
}
