/* hertzchain — recorded streams (series, ke_density, grain_velocities) and
 * analysis curves of a job, as column-oriented JSON, CSV or NumPy .npy.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A stream reply is streamed: the handler opens a snapshot reader
 * (hc_store_reader) on a database connection of its own, which it takes
 * from the request (rq->db, so dispatch does not give it back), and
 * libmicrohttpd's content-reader callback writes the text chunk by chunk.
 * Memory per download is the reader's one decoded chunk, the connection's
 * page cache and about 64 KiB of text, whatever the reply's size (a
 * decimated reply also holds its kept rows, at most 4194304 values).
 *
 * The connection: an hc_store is used by one thread at a time.  MHD calls a
 * connection's callbacks — the handler, the content reader and the free
 * callback — from the one thread that owns that connection, so the reader's
 * connection is used by that thread alone until the free callback closes
 * the reader (ending its read transaction) and returns the connection to
 * the pool.  The snapshot: every pass of the reply (the count, the
 * decimation, each column of a JSON document) reads inside one read
 * transaction, so a job that appends, resumes or is deleted meanwhile
 * changes nothing in a download already started (WAL keeps the snapshot's
 * pages until the read ends; a stalled client is cut by MHD's 120 s
 * inactivity timeout).  An error after the first bytes (a damaged chunk)
 * ends the transfer without its terminating chunk, so the client sees a
 * truncated download, never a short one that looks complete.
 *
 * Numbers are printed as %.17g (hc__format_g17, the same bytes faster),
 * which round-trips every double exactly, so two runs with bit-identical
 * rows give byte-identical documents.
 *
 * format=npy is the same rows as a NumPy .npy file (common/npy.h): one
 * record per row, one little-endian double per column, the dtype's field
 * names the columns' names.  The header holds the row count, which the
 * reader knows before the first row (hc_store_reader_info's nrows), so the
 * reply's length is known too and is sent as Content-Length; a reply the
 * store cannot finish is cut short of it, which every client notices.
 * A value that is not finite, empty in the CSV and null in the JSON, is
 * NaN in the .npy, so the three formats say the same thing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/npy.h"
#include "common/textbuf.h"
#include "http/handlers.h"
#include "http/job_json.h"

/* Text is produced in pieces of about this size. */
#define HC_STREAM_PIECE ((size_t)64 << 10)

/* The reply's format: the index in reply_stream's list of choices. */
typedef enum stream_format { FMT_JSON, FMT_CSV, FMT_NPY } stream_format;

typedef enum phase {
    PHASE_HEAD,         /* header row / document opening */
    PHASE_BODY,         /* rows (CSV) or the current column (JSON) */
    PHASE_TAIL,         /* document closing */
    PHASE_DONE
} phase;

/* One streamed reply: owns the reader and its connection. */
typedef struct stream_reply {
    hc_store_pool *dbs;
    hc_store *db;
    hc_store_reader *rd;
    stream_format fmt;
    bool csv;               /* fmt == FMT_CSV */
    uint64_t rows_out;      /* npy: records written, checked against the
                               header's count */
    int64_t job_id;
    const char *stream;
    phase ph;
    size_t col;             /* JSON: the column being written */
    bool col_open;          /* JSON: its '[' is written */
    bool first_value;       /* JSON: no value of the column yet */
    const double *batch;    /* rows or values not yet written */
    size_t batch_n, batch_at;
    hc__textbuf out;        /* produced text, not yet sent from `sent` */
    size_t sent;
} stream_reply;

/* The most text one step of produce() writes past HC_STREAM_PIECE: the
 * opening (every column name escaped, or the .npy header) or one row (ncols
 * numbers, commas, a newline) or the closing.  produce() stops once a piece
 * is full, so PIECE + this bounds the reply's text buffer (its textbuf
 * maximum): memory per download stays bounded whatever the row count. */
static size_t step_bound(const hc_store_rows *info, const char *stream)
{
    size_t b = 256 + 6 * strlen(stream);
    for (size_t c = 0; c < info->ncols; c++)
        b += 6 * strlen(info->columns[c]) + 3;
    size_t npy = hc__npy_header_size((const char *const *)info->columns,
                                     info->ncols, info->nrows);
    size_t row = info->ncols * (HC_NUM_TEXT_MAX + 1) + 1;
    if (npy > b)
        b = npy;
    return row > b ? row : b;
}

/* The reply's text could not grow: out of memory, or (a fault of
 * step_bound) past its maximum. */
static int text_failed(const stream_reply *sr, hc_error *err)
{
    if (sr->out.over_max)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "reply text past its bound of %zu bytes",
                            sr->out.max);
    return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
}

/* Append n bytes; false when the buffer failed. */
static bool put(stream_reply *sr, const char *s, size_t n)
{
    return hc__textbuf_append(&sr->out, s, n);
}

/* Write a double at o: %.17g, or null (JSON) / nothing (CSV) when not
 * finite; at most HC_NUM_TEXT_MAX bytes, returns how many. */
static size_t format_number(const stream_reply *sr, double x, char *o)
{
    if (isfinite(x))
        return hc__format_g17(x, o);
    if (sr->csv)
        return 0;
    memcpy(o, "null", 4);
    return 4;
}

/* The opening: CSV's header row, the .npy header, or the JSON document up
 * to "data":[. */
static bool produce_head(stream_reply *sr)
{
    const hc_store_rows *info = hc_store_reader_info(sr->rd);
    if (sr->fmt == FMT_NPY) {
        const char *const *names = (const char *const *)info->columns;
        size_t n = hc__npy_header_size(names, info->ncols, info->nrows);
        char *o = n ? hc__textbuf_room(&sr->out, n) : NULL;
        if (!o)
            return false;
        hc__textbuf_commit(&sr->out, hc__npy_header_write(
                                         o, names, info->ncols, info->nrows));
        return true;
    }
    if (sr->csv) {
        for (size_t c = 0; c < info->ncols; c++) {
            if (c)
                put(sr, ",", 1);
            hc__textbuf_puts(&sr->out, info->columns[c]);
        }
        return put(sr, "\n", 1);
    }
    /* Column names are plain identifiers; they are escaped all the same. */
    hc__textbuf_printf(&sr->out, "{\"job_id\":%lld,\"stream\":",
                       (long long)sr->job_id);
    hc__textbuf_json_string(&sr->out, sr->stream);
    put(sr, ",\"columns\":[", 12);
    for (size_t c = 0; c < info->ncols; c++) {
        if (c)
            put(sr, ",", 1);
        hc__textbuf_json_string(&sr->out, info->columns[c]);
    }
    return put(sr, "],\"data\":[", 10);
}

/* The closing of the JSON document. */
static bool produce_tail(stream_reply *sr)
{
    const hc_store_rows *info = hc_store_reader_info(sr->rd);
    return hc__textbuf_printf(&sr->out,
                              "],\"points\":%zu,\"total_points\":%zu,"
                              "\"decimated\":%s}", info->nrows,
                              info->total_rows,
                              info->decimated ? "true" : "false");
}

/* Produce about a piece of text (or everything that is left).  Returns
 * HC_OK, or a status with err filled (the reply is then cut). */
static int produce(stream_reply *sr, hc_error *err)
{
    const hc_store_rows *info = hc_store_reader_info(sr->rd);
    size_t ncols = info->ncols;
    while (sr->out.len < HC_STREAM_PIECE && sr->ph != PHASE_DONE) {
        if (sr->ph == PHASE_HEAD) {
            if (!produce_head(sr))
                return text_failed(sr, err);
            sr->ph = PHASE_BODY;
            continue;
        }
        if (sr->ph == PHASE_TAIL) {
            if (sr->fmt == FMT_NPY && sr->rows_out != info->nrows)
                return hc_error_set(err, HC_EINTERNAL, NULL,
                                    "%llu rows read, the .npy header "
                                    "announced %zu",
                                    (unsigned long long)sr->rows_out,
                                    info->nrows);
            if (sr->fmt == FMT_JSON && !produce_tail(sr))
                return text_failed(sr, err);
            sr->ph = PHASE_DONE;
            continue;
        }
        if (sr->batch_at == sr->batch_n) {
            int rc;
            sr->batch_at = 0;
            if (sr->fmt != FMT_JSON) {
                rc = hc_store_reader_rows(sr->rd, &sr->batch, &sr->batch_n,
                                          err);
                if (rc != HC_OK)
                    return rc;
                if (sr->batch_n == 0)
                    sr->ph = PHASE_TAIL;
                continue;
            }
            if (sr->col == ncols) {
                sr->ph = PHASE_TAIL;
                continue;
            }
            if (!sr->col_open) {
                if (!put(sr, sr->col ? ",[" : "[", sr->col ? 2 : 1))
                    return text_failed(sr, err);
                sr->col_open = true;
                sr->first_value = true;
            }
            rc = hc_store_reader_column(sr->rd, sr->col, &sr->batch,
                                        &sr->batch_n, err);
            if (rc != HC_OK)
                return rc;
            if (sr->batch_n == 0) {
                if (!put(sr, "]", 1))
                    return text_failed(sr, err);
                sr->col++;
                sr->col_open = false;
            }
            continue;
        }
        if (sr->fmt == FMT_NPY) {
            /* One record: ncols doubles.  Never more records than the
             * header announced (the reply's Content-Length). */
            if (sr->rows_out == info->nrows)
                return hc_error_set(err, HC_EINTERNAL, NULL,
                                    "more rows than the %zu the .npy header "
                                    "announced", info->nrows);
            unsigned char *o =
                (unsigned char *)hc__textbuf_room(&sr->out, 8 * ncols);
            if (!o)
                return text_failed(sr, err);
            const double *row = sr->batch + sr->batch_at * ncols;
            for (size_t c = 0; c < ncols; c++)
                hc__npy_put_f8(o + 8 * c, isfinite(row[c]) ? row[c] : NAN);
            hc__textbuf_commit(&sr->out, 8 * ncols);
            sr->batch_at++;
            sr->rows_out++;
        } else if (sr->csv) {
            /* One row: ncols numbers of at most 24 bytes, commas, newline. */
            char *o0 = hc__textbuf_room(&sr->out,
                                        ncols * (HC_NUM_TEXT_MAX + 1) + 1);
            if (!o0)
                return text_failed(sr, err);
            char *o = o0;
            const double *row = sr->batch + sr->batch_at * ncols;
            for (size_t c = 0; c < ncols; c++) {
                if (c)
                    *o++ = ',';
                o += format_number(sr, row[c], o);
            }
            *o++ = '\n';
            hc__textbuf_commit(&sr->out, (size_t)(o - o0));
            sr->batch_at++;
        } else {
            char *o0 = hc__textbuf_room(&sr->out, HC_NUM_TEXT_MAX + 1);
            if (!o0)
                return text_failed(sr, err);
            char *o = o0;
            if (!sr->first_value)
                *o++ = ',';
            sr->first_value = false;
            o += format_number(sr, sr->batch[sr->batch_at++], o);
            hc__textbuf_commit(&sr->out, (size_t)(o - o0));
        }
    }
    return HC_OK;
}

/* MHD's content reader: copy produced text into buf, producing more when
 * it runs out. */
static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    stream_reply *sr = cls;
    if (sr->sent == sr->out.len) {
        hc__textbuf_reset(&sr->out);
        sr->sent = 0;
        if (sr->ph == PHASE_DONE)
            return MHD_CONTENT_READER_END_OF_STREAM;
        hc_error err;
        hc_error_clear(&err);
        if (produce(sr, &err) != HC_OK) {
            fprintf(stderr, "hertzchaind: job %lld %s download cut: %s\n",
                    (long long)sr->job_id, sr->stream, err.message);
            return MHD_CONTENT_READER_END_WITH_ERROR;
        }
        if (sr->out.len == 0)
            return MHD_CONTENT_READER_END_OF_STREAM;
    }
    size_t n = sr->out.len - sr->sent;
    if (n > max)
        n = max;
    memcpy(buf, sr->out.data + sr->sent, n);
    sr->sent += n;
    return (ssize_t)n;
}

/* MHD's free callback, on the connection's thread: end the snapshot and
 * give the connection back. */
static void stream_free(void *cls)
{
    stream_reply *sr = cls;
    hc_store_reader_close(sr->rd);
    hc_store_pool_put(sr->dbs, sr->db);
    hc__textbuf_finish(&sr->out);
    free(sr);
}

/* GET /v1/jobs/{id}/<stream>: parse the window, open a snapshot, stream. */
static enum MHD_Result reply_stream(hc__request *rq, int stream)
{
    enum MHD_Result ret;
    /* In the order of stream_format. */
    static const char *const formats[] = {"json", "csv", "npy", NULL};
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
    if (max_points == 1)
        return hc__reply_error(rq, 400, "bad_request", "max_points",
                               "max_points: 1 is below the minimum of 2 (0 "
                               "asks for every row)");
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

    hc_error err;
    hc_error_clear(&err);
    hc_store_reader *rd = hc_store_reader_open(rq->db, rq->id, stream, from_us,
                                               to_us, (size_t)max_points,
                                               false, &err);
    if (!rd && err.code == HC_STORE_ENOTFOUND)
        return hc__reply_error(rq, 404, "not_found", NULL,
                               "job %lld recorded no %s", (long long)rq->id,
                               hc_store_stream_name(stream));
    if (!rd)
        return hc__reply_store_error(rq, err.code, &err);
    stream_reply *sr = calloc(1, sizeof *sr);
    if (!sr) {
        hc_store_reader_close(rd);
        return MHD_NO;
    }
    sr->dbs = rq->srv->dbs;
    sr->db = rq->db;
    sr->rd = rd;
    sr->fmt = (stream_format)format;
    sr->csv = sr->fmt == FMT_CSV;
    sr->job_id = rq->id;
    sr->stream = hc_store_stream_name(stream);
    hc__textbuf_init(&sr->out, HC_STREAM_PIECE +
                                   step_bound(hc_store_reader_info(rd),
                                              sr->stream) + 1);
    /* The reply owns the connection from here (dispatch skips NULL). */
    rq->db = NULL;
    uint64_t size = MHD_SIZE_UNKNOWN;
    if (sr->fmt == FMT_NPY) {
        const hc_store_rows *info = hc_store_reader_info(rd);
        size_t head = hc__npy_header_size(
            (const char *const *)info->columns, info->ncols, info->nrows);
        if (!head) {
            stream_free(sr);
            return hc__reply_error(rq, 500, "internal", NULL,
                                   "job %lld %s: a column has no name",
                                   (long long)rq->id, sr->stream);
        }
        size = (uint64_t)head + (uint64_t)info->nrows * info->ncols * 8;
    }
    struct MHD_Response *resp = MHD_create_response_from_callback(
        size, HC_STREAM_PIECE, stream_read, sr, stream_free);
    if (!resp) {
        stream_free(sr);
        return MHD_NO;
    }
    static const char *const types[] = {"application/json",
                                        "text/csv; charset=utf-8",
                                        "application/octet-stream"};
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            types[sr->fmt]);
    if (sr->fmt == FMT_NPY) {
        char disp[96];
        snprintf(disp, sizeof disp, "attachment; filename=\"job-%lld-%s.npy\"",
                 (long long)rq->id, sr->stream);
        MHD_add_response_header(resp, "Content-Disposition", disp);
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return hc__reply(rq, 200, resp);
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
