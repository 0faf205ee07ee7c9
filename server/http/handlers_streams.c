/* hertzchain — recorded streams (series, ke_density, grain_velocities) and
 * analysis curves of a job, as column-oriented JSON or CSV.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The text is written directly (not through a jansson tree): a whole
 * million-row series asked for with max_points=0 costs its text and the
 * rows, not a DOM of a million objects.  Numbers are printed with %.17g,
 * which round-trips every double exactly, so two runs with bit-identical
 * rows give byte-identical documents.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "http/handlers.h"
#include "http/job_json.h"

/* Largest stream document we build (a whole long run at max_points=0). */
#define HC_STREAM_TEXT_MAX ((size_t)2 << 30)

/* Append a double as JSON/CSV text: %.17g, or null/empty when not finite. */
static void put_number(hc__textbuf *b, double x, bool csv)
{
    if (isfinite(x))
        hc__textbuf_printf(b, "%.17g", x);
    else if (!csv)
        hc__textbuf_append(b, "null", 4);
}

/* The column-oriented document of schema/api-v1.md. */
static void write_json(hc__textbuf *b, int64_t job_id, const char *stream,
                       const hc_store_rows *rows)
{
    hc__textbuf_printf(b, "{\"job_id\":%lld,\"stream\":", (long long)job_id);
    hc__textbuf_json_string(b, stream);
    hc__textbuf_append(b, ",\"columns\":[", 12);
    for (size_t c = 0; c < rows->ncols; c++) {
        if (c)
            hc__textbuf_append(b, ",", 1);
        hc__textbuf_json_string(b, rows->columns[c]);
    }
    hc__textbuf_append(b, "],\"data\":[", 10);
    for (size_t c = 0; c < rows->ncols; c++) {
        hc__textbuf_append(b, c ? ",[" : "[", c ? 2 : 1);
        for (size_t r = 0; r < rows->nrows; r++) {
            if (r)
                hc__textbuf_append(b, ",", 1);
            put_number(b, rows->data[r * rows->ncols + c], false);
        }
        hc__textbuf_append(b, "]", 1);
    }
    hc__textbuf_printf(b, "],\"points\":%zu,\"total_points\":%zu,"
                          "\"decimated\":%s}",
                       rows->nrows, rows->total_rows,
                       rows->decimated ? "true" : "false");
}

/* CSV: a header row of the column names, one row per point. */
static void write_csv(hc__textbuf *b, const hc_store_rows *rows)
{
    for (size_t c = 0; c < rows->ncols; c++) {
        if (c)
            hc__textbuf_append(b, ",", 1);
        hc__textbuf_append(b, rows->columns[c], strlen(rows->columns[c]));
    }
    hc__textbuf_append(b, "\n", 1);
    for (size_t r = 0; r < rows->nrows; r++) {
        for (size_t c = 0; c < rows->ncols; c++) {
            if (c)
                hc__textbuf_append(b, ",", 1);
            put_number(b, rows->data[r * rows->ncols + c], true);
        }
        hc__textbuf_append(b, "\n", 1);
    }
}

/* GET /v1/jobs/{id}/<stream>: parse the window, read, decimate, reply. */
static enum MHD_Result reply_stream(hc__request *rq, int stream)
{
    enum MHD_Result ret;
    static const char *const formats[] = {"json", "csv", NULL};
    double from_us = -INFINITY, to_us = INFINITY;
    bool has_from, has_to;
    int64_t max_points;
    int format;
    if (!hc__query_double(rq, "from_us", &from_us, &has_from, &ret) ||
        !hc__query_double(rq, "to_us", &to_us, &has_to, &ret) ||
        !hc__query_int(rq, "max_points", 2000, 0, 1000000000, &max_points,
                       &ret) ||
        !hc__query_choice(rq, "format", formats,
                          hc__accepts_csv(rq) ? 1 : 0, &format, &ret))
        return ret;
    if (!has_from)
        from_us = -INFINITY;
    if (!has_to)
        to_us = INFINITY;
    if (from_us > to_us)
        return hc__reply_error(rq, 400, "bad_request", "from_us",
                               "from_us (%g) is after to_us (%g)", from_us,
                               to_us);

    if (!hc__job_require_visible(rq, &ret))
        return ret;

    hc_store_rows rows;
    memset(&rows, 0, sizeof rows);
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_rows_read(rq->db, rq->id, stream, from_us, to_us,
                                (size_t)max_points, &rows, &err);
    if (rc == HC_STORE_ENOTFOUND)
        return hc__reply_error(rq, 404, "not_found", NULL,
                               "job %lld recorded no %s", (long long)rq->id,
                               hc_store_stream_name(stream));
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);

    hc__textbuf b;
    hc__textbuf_init(&b, HC_STREAM_TEXT_MAX);
    if (format == 1)
        write_csv(&b, &rows);
    else
        write_json(&b, rq->id, hc_store_stream_name(stream), &rows);
    hc_store_rows_clear(&rows);
    if (b.failed) {
        hc__textbuf_finish(&b);
        return hc__reply_error(rq, 413, "too_large", "max_points",
                               "the window is too large to send at once; "
                               "ask for fewer points or a narrower window");
    }
    size_t len;
    char *text = hc__textbuf_take(&b, &len);
    if (!text)
        return MHD_NO;
    return hc__reply_owned(rq, 200,
                           format == 1 ? "text/csv; charset=utf-8"
                                       : "application/json",
                           text, len);
}

enum MHD_Result hc__handle_job_series(hc__request *rq)
{
    return reply_stream(rq, HC_STORE_STREAM_SERIES);
}

enum MHD_Result hc__handle_job_ke_density(hc__request *rq)
{
    return reply_stream(rq, HC_STORE_STREAM_KE_DENSITY);
}

enum MHD_Result hc__handle_job_grain_velocities(hc__request *rq)
{
    return reply_stream(rq, HC_STORE_STREAM_GRAIN_VELOCITIES);
}

enum MHD_Result hc__handle_job_curves(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;
    char **names = NULL;
    size_t count = 0;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_curve_list(rq->db, rq->id, &names, &count, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *arr = json_array();
    for (size_t i = 0; i < count; i++)
        json_array_append_new(arr, json_string(names[i]));
    hc_store_names_free(names, count);
    return hc__reply_json(rq, 200, json_pack("{s:o}", "curves", arr));
}

enum MHD_Result hc__handle_job_curve(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;
    char *text = NULL;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_curve_get(rq->db, rq->id, rq->name, &text, &err);
    if (rc == HC_STORE_ENOTFOUND)
        return hc__reply_error(rq, 404, "not_found", NULL,
                               "job %lld has no curve '%s'", (long long)rq->id,
                               rq->name);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return hc__reply_owned(rq, 200, "application/json", text, strlen(text));
}
