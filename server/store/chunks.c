/* hertzchain — recorded streams: declaration, chunked appends together
 * with checkpoints, truncation for a resume, replay cursors, windowed and
 * decimated reads, and snapshot readers for streamed replies.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Invariant (relied on by resume): every chunk is written either alone
 * (a full buffer, between checkpoints) or in the transaction of a
 * checkpoint together with every pending row, so no chunk straddles a
 * checkpoint step: after a crash, the rows "beyond the checkpoint" are
 * exactly the chunks whose first step is greater than its step.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/chunk_codec.h"
#include "store/decimate.h"
#include "store/store_internal.h"

static const char *const stream_names[HC_STORE_STREAM_COUNT] = {
    "series", "ke_density", "grain_velocities", "late_velocities",
    "grain_energies"};

const char *hc_store_stream_name(int stream)
{
    if (stream < 0 || stream >= HC_STORE_STREAM_COUNT)
        return NULL;
    return stream_names[stream];
}

int hc_store_stream_from_name(const char *name)
{
    for (int i = 0; name && i < HC_STORE_STREAM_COUNT; i++)
        if (strcmp(name, stream_names[i]) == 0)
            return i;
    return -1;
}

/* HC_EINVAL naming "stream" unless 0 <= stream < HC_STORE_STREAM_COUNT. */
static int check_stream(int stream, hc_error *err)
{
    if (stream < 0 || stream >= HC_STORE_STREAM_COUNT)
        return hc_error_set(err, HC_EINVAL, "stream", "stream: %d is unknown",
                            stream);
    return HC_OK;
}

/* Column names joined by '\n' (names never contain one), malloc'ed. */
static char *join_columns(const char *const *columns, size_t ncols)
{
    size_t len = 1;
    for (size_t i = 0; i < ncols; i++) {
        if (!columns[i] || !*columns[i] || strchr(columns[i], '\n'))
            return NULL;
        len += strlen(columns[i]) + 1;
    }
    char *s = malloc(len);
    if (!s)
        return NULL;
    char *p = s;
    for (size_t i = 0; i < ncols; i++) {
        size_t l = strlen(columns[i]);
        memcpy(p, columns[i], l);
        p += l;
        if (i + 1 < ncols)
            *p++ = '\n';
    }
    *p = '\0';
    return s;
}

int hc_store_stream_declare(hc_store *db, int64_t job_id, int stream,
                            const char *const *columns, size_t ncols,
                            hc_error *err)
{
    int rc = check_stream(stream, err);
    if (rc != HC_OK)
        return rc;
    if (!columns || ncols < 1 || strcmp(columns[0] ? columns[0] : "", "t_us"))
        return hc_error_set(err, HC_EINVAL, "columns",
                            "columns: the first column must be t_us");
    char *joined = join_columns(columns, ncols);
    if (!joined)
        return hc_error_set(err, HC_EINVAL, "columns",
                            "columns: names must be non-empty, without "
                            "newlines (or out of memory)");
    hc__query q;
    if ((rc = hc__q_begin(&q, db, HC__STMT_STREAM_INFO, err)) != HC_OK)
        goto out;
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":stream", stream);
    if ((rc = hc__q_ready(&q)) != HC_OK)
        goto fail;
    int step = sqlite3_step(q.st);
    if (step == SQLITE_ROW) {
        const char *have = (const char *)sqlite3_column_text(q.st, 1);
        int same = have && strcmp(have, joined) == 0;
        sqlite3_reset(q.st);
        if (!same) {
            rc = hc_error_set(err, HC_STORE_ECONFLICT, "columns",
                              "job %lld already has a %s stream with other "
                              "columns", (long long)job_id,
                              stream_names[stream]);
            goto fail;
        }
        hc__rollback(db);
        rc = HC_OK;
        goto out;
    }
    sqlite3_reset(q.st);
    if (step != SQLITE_DONE) {
        rc = hc__sql_error(db, "read stream", err);
        goto fail;
    }
    hc__q_open(&q, db, HC__STMT_STREAM_DECLARE, err);
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":stream", stream);
    hc__q_i64(&q, ":ncols", (int64_t)ncols);
    hc__q_text(&q, ":columns", joined, "columns");
    if ((rc = hc__q_exec(&q, "declare stream")) != HC_OK)
        goto fail;
    rc = hc__commit(db, err);
    goto out;

fail:
    hc__rollback(db);
out:
    free(joined);
    return rc;
}

/* Inside a transaction: append one non-empty chunk, encoded in the current
 * format, with its meta row (format and summary). */
static int append_chunk(hc_store *db, int64_t job_id, const hc_store_chunk *c,
                        hc_error *err)
{
    int rc = check_stream(c->stream, err);
    if (rc != HC_OK)
        return rc;
    if (!c->steps || !c->data || c->ncols < 1)
        return hc_error_set(err, HC_EINVAL, "chunks", "chunks: empty arrays");
    for (size_t r = 0; r < c->nrows; r++) {
        if (r > 0 && c->steps[r] <= c->steps[r - 1])
            return hc_error_set(err, HC_EINVAL, "chunks",
                                "chunks: steps must increase");
        if (!isfinite(c->data[r * c->ncols]))
            return hc_error_set(err, HC_EINVAL, "chunks",
                                "chunks: t_us must be finite");
    }
    hc__query q;
    hc__q_open(&q, db, HC__STMT_STREAM_NEXT_SEQ, err);
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":stream", c->stream);
    if ((rc = hc__q_ready(&q)) != HC_OK)
        return rc;
    int step = sqlite3_step(q.st);
    int64_t ncols = step == SQLITE_ROW ? sqlite3_column_int64(q.st, 0) : -1;
    int64_t seq = step == SQLITE_ROW ? sqlite3_column_int64(q.st, 1) : 0;
    sqlite3_reset(q.st);
    if (step != SQLITE_ROW && step != SQLITE_DONE)
        return hc__sql_error(db, "read stream", err);
    if (ncols < 0)
        return hc_error_set(err, HC_STORE_ENOTFOUND, "chunks",
                            "job %lld has no declared %s stream",
                            (long long)job_id, stream_names[c->stream]);
    if ((size_t)ncols != c->ncols)
        return hc_error_set(err, HC_EINVAL, "chunks",
                            "chunks: %zu columns, the %s stream has %lld",
                            c->ncols, stream_names[c->stream],
                            (long long)ncols);
    /* 8 * nrows * ncols bytes must fit a size_t (and a blob). */
    if (c->nrows > SIZE_MAX / 8 / c->ncols)
        return hc_error_set(err, HC_EINVAL, "chunks",
                            "chunks: %zu rows of %zu columns is too large",
                            c->nrows, c->ncols);
    hc__chunk_blobs b;
    if ((rc = hc__chunk_encode(c->steps, c->data, c->nrows, c->ncols, &b, err))
        != HC_OK)
        return rc;
    hc__q_open(&q, db, HC__STMT_CHUNK_INSERT, err);
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":stream", c->stream);
    hc__q_i64(&q, ":seq", seq);
    hc__q_i64(&q, ":step_from", c->steps[0]);
    hc__q_i64(&q, ":step_to", c->steps[c->nrows - 1]);
    hc__q_f64(&q, ":t_from_us", c->data[0]);
    hc__q_f64(&q, ":t_to_us", c->data[(c->nrows - 1) * c->ncols]);
    hc__q_i64(&q, ":nrows", (int64_t)c->nrows);
    hc__q_blob(&q, ":steps", b.steps, b.steps_len, "chunks: steps");
    hc__q_blob(&q, ":data", b.data, b.data_len, "chunks: data");
    rc = hc__q_exec(&q, "append chunk");
    /* The blobs were bound SQLITE_STATIC: unbind before freeing. */
    if (q.st)
        sqlite3_clear_bindings(q.st);
    if (rc != HC_OK)
        goto out;
    sqlite3_int64 chunk_id = sqlite3_last_insert_rowid(db->db);
    hc__q_open(&q, db, HC__STMT_CHUNK_META_INSERT, err);
    hc__q_i64(&q, ":chunk_id", chunk_id);
    hc__q_i64(&q, ":format", HC__CHUNK_FORMAT_CURRENT);
    if (b.summary)
        hc__q_blob(&q, ":summary", b.summary, b.summary_len, "chunks: summary");
    else
        hc__q_null(&q, ":summary");
    if (b.coarse)
        hc__q_blob(&q, ":coarse", b.coarse, b.coarse_len, "chunks: coarse");
    else
        hc__q_null(&q, ":coarse");
    rc = hc__q_exec(&q, "append chunk summary");
    if (q.st)
        sqlite3_clear_bindings(q.st);
out:
    hc__chunk_blobs_free(&b);
    return rc;
}

int hc_store_append(hc_store *db, int64_t job_id,
                    const hc_store_chunk *chunks, size_t nchunks,
                    const hc_store_checkpoint *checkpoint, hc_error *err)
{
    if (nchunks > 0 && !chunks)
        return hc_error_set(err, HC_EINVAL, "chunks", "chunks: missing");
    if (checkpoint && (!checkpoint->data || checkpoint->size == 0
                       || checkpoint->step < 0))
        return hc_error_set(err, HC_EINVAL, "checkpoint",
                            "checkpoint: empty or negative step");
    /* The checkpoint may never be behind the rows it is stored with. */
    for (size_t i = 0; checkpoint && i < nchunks; i++)
        if (chunks[i].nrows > 0
            && chunks[i].steps[chunks[i].nrows - 1] > checkpoint->step)
            return hc_error_set(err, HC_EINVAL, "checkpoint",
                                "checkpoint: step %lld is before stored rows",
                                (long long)checkpoint->step);
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    for (size_t i = 0; i < nchunks; i++) {
        if (chunks[i].nrows == 0)
            continue;
        if ((rc = append_chunk(db, job_id, &chunks[i], err)) != HC_OK)
            goto fail;
    }
    if (checkpoint) {
        hc__query q;
        hc__q_open(&q, db, HC__STMT_CHECKPOINT_PUT, err);
        hc__q_i64(&q, ":job_id", job_id);
        hc__q_i64(&q, ":step", checkpoint->step);
        hc__q_i64(&q, ":now_us", hc_store_now_us());
        hc__q_blob(&q, ":data", checkpoint->data, checkpoint->size,
                   "checkpoint");
        rc = hc__q_exec(&q, "store checkpoint");
        if (q.st)
            sqlite3_clear_bindings(q.st);
        if (rc != HC_OK)
            goto fail;
        const hc_job_progress *p = checkpoint->progress;
        if (p) {
            hc__q_open(&q, db, HC__STMT_JOB_PROGRESS_SET, err);
            hc__q_i64(&q, ":id", job_id);
            hc__q_progress(&q, p);
            if ((rc = hc__q_exec(&q, "store progress")) != HC_OK)
                goto fail;
        }
    }
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_checkpoint_get(hc_store *db, int64_t job_id, void **data,
                            size_t *size, int64_t *step, hc_error *err)
{
    *data = NULL;
    *size = 0;
    *step = -1;
    hc__query q;
    int status = hc__q_open_id(&q, db, HC__STMT_CHECKPOINT_GET, ":job_id",
                               job_id, err);
    if (status != HC_OK)
        return status;
    sqlite3_stmt *st = q.st;
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        const void *blob = sqlite3_column_blob(st, 1);
        size_t n = (size_t)sqlite3_column_bytes(st, 1);
        void *copy = n ? malloc(n) : NULL;
        if (n && !copy) {
            status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        } else {
            memcpy(copy, blob, n);
            *data = copy;
            *size = n;
            *step = sqlite3_column_int64(st, 0);
        }
    } else if (rc != SQLITE_DONE) {
        status = hc__sql_error(db, "read checkpoint", err);
    }
    sqlite3_reset(st);
    return status;
}

int hc_store_truncate(hc_store *db, int64_t job_id, int64_t keep_step,
                      hc_error *err)
{
    if (keep_step < -1)
        return hc_error_set(err, HC_EINVAL, "keep_step",
                            "keep_step: must be >= -1");
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_CHUNKS_TRUNCATE, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":keep_step", keep_step);
    if ((rc = hc__q_exec(&q, "truncate")) != HC_OK)
        goto fail;
    /* The results and curves are remade by the resumed run; the
     * checkpoint goes only when nothing is kept. */
    static const struct {
        hc__stmt_id id;
        const char *name;
    } also[] = {{HC__STMT_CURVES_DELETE, ":job_id"},
                {HC__STMT_JOB_RESULTS_CLEAR, ":id"},
                {HC__STMT_JOB_CHECKPOINT_DELETE, ":job_id"}};
    size_t nalso = keep_step < 0 ? 3 : 2;
    for (size_t i = 0; i < nalso; i++) {
        hc__q_open(&q, db, also[i].id, err);
        hc__q_i64(&q, also[i].name, job_id);
        if ((rc = hc__q_exec(&q, "truncate")) != HC_OK)
            goto fail;
    }
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}
/* ------------------------------------------------------------------ */
/* Cursors                                                              */

struct hc_store_cursor {
    hc_store *db;
    hc__query q;            /* chunks of the stream by seq; own statement */
    hc__chunk_decoder *dec;
    int stream;
    size_t ncols;
    size_t nrows, row;      /* rows of the current chunk, next row */
    int64_t *steps;         /* decoded current chunk */
    double *data;
    size_t cap_rows;
    bool done;
};

/* Columns of a declared stream of a job: ncols, and the joined names when
 * names != NULL (malloc'ed).  HC_STORE_ENOTFOUND when not declared. */
static int stream_info(hc_store *db, int64_t job_id, int stream,
                       size_t *ncols, char **names, hc_error *err)
{
    hc__query q;
    hc__q_open(&q, db, HC__STMT_STREAM_INFO, err);
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":stream", stream);
    int status = hc__q_ready(&q);
    if (status != HC_OK)
        return status;
    sqlite3_stmt *st = q.st;
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *ncols = (size_t)sqlite3_column_int64(st, 0);
        if (names) {
            int oom = 0;
            *names = hc__column_strdup(st, 1, &oom);
            if (!*names)
                status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        }
    } else if (rc == SQLITE_DONE) {
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                              "job %lld has no %s stream", (long long)job_id,
                              stream_names[stream]);
    } else {
        status = hc__sql_error(db, "read stream", err);
    }
    sqlite3_reset(st);
    return status;
}

/* Room for nrows rows of ncols values in *data (and steps when steps is
 * not NULL); *cap counts rows.  A damaged nrows must not wrap the sizes. */
static int reserve_rows(int64_t **steps, double **data, size_t *cap,
                        size_t nrows, size_t ncols, hc_error *err)
{
    if (nrows <= *cap)
        return HC_OK;
    if (nrows > SIZE_MAX / 8 / ncols)
        return hc_error_set(err, HC_EIO, NULL,
                            "database: a chunk of %zu rows is damaged", nrows);
    if (steps) {
        int64_t *ns = realloc(*steps, nrows * sizeof *ns);
        if (!ns)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        *steps = ns;
    }
    double *nd = realloc(*data, nrows * ncols * sizeof *nd);
    if (!nd)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    *data = nd;
    *cap = nrows;
    return HC_OK;
}

/* Decode the current row of the cursor's query (nrows, steps, data,
 * format) into its buffers. */
static int decode_chunk(struct hc_store_cursor *c, hc_error *err)
{
    sqlite3_stmt *st = c->q.st;
    size_t nrows = (size_t)sqlite3_column_int64(st, 0);
    const void *steps = sqlite3_column_blob(st, 1);
    size_t nsteps = (size_t)sqlite3_column_bytes(st, 1);
    const void *data = sqlite3_column_blob(st, 2);
    size_t ndata = (size_t)sqlite3_column_bytes(st, 2);
    int format = sqlite3_column_int(st, 3);
    if (nrows == 0)
        return hc_error_set(err, HC_EIO, NULL, "database: an empty %s chunk",
                            stream_names[c->stream]);
    int rc = reserve_rows(&c->steps, &c->data, &c->cap_rows, nrows, c->ncols,
                          err);
    if (rc == HC_OK)
        rc = hc__chunk_decode_steps(c->dec, format, steps, nsteps, nrows,
                                    c->steps, err);
    if (rc == HC_OK)
        rc = hc__chunk_decode_rows(c->dec, format, data, ndata, nrows,
                                   c->ncols, c->data, err);
    if (rc != HC_OK)
        return rc;
    c->nrows = nrows;
    c->row = 0;
    return HC_OK;
}

hc_store_cursor *hc_store_cursor_new(hc_store *db, int64_t job_id, int stream,
                                     hc_error *err)
{
    if (check_stream(stream, err) != HC_OK)
        return NULL;
    hc_store_cursor *c = calloc(1, sizeof *c);
    if (!c || !(c->dec = hc__chunk_decoder_new())) {
        free(c);
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    c->db = db;
    c->stream = stream;
    if (stream_info(db, job_id, stream, &c->ncols, NULL, err) != HC_OK)
        goto fail;
    hc__q_prepare(&c->q, db, HC__STMT_CHUNKS_OF_STREAM, err);
    hc__q_i64(&c->q, ":job_id", job_id);
    hc__q_i64(&c->q, ":stream", stream);
    if (hc__q_ready(&c->q) != HC_OK)
        goto fail;
    return c;

fail:
    hc_store_cursor_free(c);
    return NULL;
}

int hc_store_cursor_next(hc_store_cursor *c, int64_t *step,
                         const double **row, size_t *ncols, hc_error *err)
{
    *row = NULL;
    *ncols = c->ncols;
    while (c->row >= c->nrows) {
        if (c->done)
            return HC_OK;
        int rc = sqlite3_step(c->q.st);
        if (rc == SQLITE_DONE) {
            c->done = true;
            return HC_OK;
        }
        if (rc != SQLITE_ROW)
            return hc__sql_error(c->db, "read chunks", err);
        if ((rc = decode_chunk(c, err)) != HC_OK)
            return rc;
    }
    *step = c->steps[c->row];
    *row = c->data + c->row * c->ncols;
    c->row++;
    return HC_OK;
}

void hc_store_cursor_free(hc_store_cursor *c)
{
    if (!c)
        return;
    hc__q_finalize(&c->q);
    hc__chunk_decoder_free(c->dec);
    free(c->steps);
    free(c->data);
    free(c);
}

int hc_store_stream_foreach(hc_store *db, int64_t job_id, int stream,
                            hc_store_row_fn fn, void *ctx, hc_error *err)
{
    hc_store_cursor *c = hc_store_cursor_new(db, job_id, stream, err);
    if (!c)
        return err ? err->code : HC_EIO;
    int rc;
    for (;;) {
        int64_t step;
        const double *row;
        size_t ncols;
        if ((rc = hc_store_cursor_next(c, &step, &row, &ncols, err)) != HC_OK)
            break;
        if (!row)
            break;
        if ((rc = fn(ctx, stream, step, row, ncols)) != 0)
            break;
    }
    hc_store_cursor_free(c);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Windows: the chunks of a stream that overlap [from, to]              */

/* One chunk as the window's list query gives it.  t_us increases within
 * a stream (rows are in step order), so a chunk whose first and last t
 * are in the window is inside it whole. */
typedef struct chunk_ref {
    int64_t id;
    size_t nrows;
    int format;
    const void *summary;    /* the list's summary (fine or coarse), valid
                               until the list statement moves on */
    size_t summary_len;
    bool has_coarse;        /* a coarse summary is stored (migration 9) */
    bool inside;
} chunk_ref;

/* Which list a pass walks: no summaries, the fine ones, the coarse ones. */
typedef enum { LIST_PLAIN, LIST_FINE, LIST_COARSE } list_kind;

/* The statements and buffers of reads over one window.  The statements
 * are the window's own (prepared, not cached): a reader keeps them across
 * the calls of a streamed reply. */
typedef struct window {
    hc_store *db;
    int64_t data_id;
    int stream;
    size_t ncols;
    double from, to;
    hc__query list;         /* chunks in the window, in seq order */
    hc__query list_sum;     /* the same with their summaries */
    hc__query list_coarse;  /* the same with their coarse summaries */
    size_t n_inside;        /* window_count: chunks inside the window */
    bool inside_coarse;     /* ... every one of them with a coarse summary */
    hc__query blob;         /* a chunk's steps and data by id */
    hc__chunk_decoder *dec;
    double *rows;           /* a decoded chunk, row-major */
    size_t cap_rows;
    double *col, *tcol;     /* one decoded column, and t_us */
    size_t cap_col;
} window;

static void window_close(window *w)
{
    hc__q_finalize(&w->list);
    hc__q_finalize(&w->list_sum);
    hc__q_finalize(&w->list_coarse);
    hc__q_finalize(&w->blob);
    hc__chunk_decoder_free(w->dec);
    free(w->rows);
    free(w->col);
    free(w->tcol);
    memset(w, 0, sizeof *w);
}

static int window_open(window *w, hc_store *db, int64_t data_id, int stream,
                       size_t ncols, double from, double to, hc_error *err)
{
    memset(w, 0, sizeof *w);
    w->db = db;
    w->data_id = data_id;
    w->stream = stream;
    w->ncols = ncols;
    w->from = from;
    w->to = to;
    if (!(w->dec = hc__chunk_decoder_new()))
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    /* SQLite compares REAL with ±inf correctly; clamp for safety. */
    hc__query *lists[] = {&w->list, &w->list_sum, &w->list_coarse};
    const int stmts[] = {HC__STMT_CHUNKS_IN_WINDOW,
                         HC__STMT_CHUNKS_IN_WINDOW_SUMMARIES,
                         HC__STMT_CHUNKS_IN_WINDOW_COARSE};
    for (int i = 0; i < 3; i++) {
        hc__q_prepare(lists[i], db, stmts[i], err);
        hc__q_i64(lists[i], ":job_id", data_id);
        hc__q_i64(lists[i], ":stream", stream);
        hc__q_f64(lists[i], ":from_us", from < -1e300 ? -1e300 : from);
        hc__q_f64(lists[i], ":to_us", to > 1e300 ? 1e300 : to);
        int rc = hc__q_ready(lists[i]);
        if (rc != HC_OK) {
            window_close(w);
            return rc;
        }
    }
    int rc = hc__q_prepare(&w->blob, db, HC__STMT_CHUNK_BLOBS, err);
    if (rc != HC_OK)
        window_close(w);
    return rc;
}

static void window_rewind(window *w)
{
    sqlite3_reset(w->list.st);
    sqlite3_reset(w->list_sum.st);
    sqlite3_reset(w->list_coarse.st);
}

/* The next chunk of the window (with the summary of that kind): *got
 * false at the end.  A pass uses one of the lists throughout. */
static int window_next_in(window *w, list_kind kind, chunk_ref *ch, bool *got,
                          hc_error *err)
{
    sqlite3_stmt *list = kind == LIST_FINE     ? w->list_sum.st
                         : kind == LIST_COARSE ? w->list_coarse.st
                                               : w->list.st;
    int rc = sqlite3_step(list);
    *got = false;
    if (rc == SQLITE_DONE)
        return HC_OK;
    if (rc != SQLITE_ROW)
        return hc__sql_error(w->db, "read chunks", err);
    ch->id = sqlite3_column_int64(list, 0);
    double t_from = sqlite3_column_double(list, 1);
    double t_to = sqlite3_column_double(list, 2);
    int64_t n = sqlite3_column_int64(list, 3);
    ch->format = sqlite3_column_int(list, 4);
    ch->summary = sqlite3_column_blob(list, 5);
    ch->summary_len = (size_t)sqlite3_column_bytes(list, 5);
    ch->has_coarse = sqlite3_column_int(list, 6) != 0;
    if (n < 1)
        return hc_error_set(err, HC_EIO, NULL, "database: a %s chunk has %lld "
                            "rows", stream_names[w->stream], (long long)n);
    ch->nrows = (size_t)n;
    ch->inside = t_from >= w->from && t_to <= w->to;
    *got = true;
    return HC_OK;
}

static int window_next(window *w, chunk_ref *ch, bool *got, hc_error *err)
{
    return window_next_in(w, LIST_PLAIN, ch, got, err);
}

/* Fetch a chunk's blobs (valid until the blob statement is reset). */
static int window_blobs(window *w, const chunk_ref *ch, const void **data,
                        size_t *len, hc_error *err)
{
    hc__q_rebind(&w->blob, err);
    hc__q_i64(&w->blob, ":id", ch->id);
    int rc = hc__q_ready(&w->blob);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = w->blob.st;
    rc = sqlite3_step(st);
    if (rc != SQLITE_ROW) {
        sqlite3_reset(st);
        return rc == SQLITE_DONE
                   ? hc_error_set(err, HC_EIO, NULL, "database: chunk %lld "
                                  "vanished", (long long)ch->id)
                   : hc__sql_error(w->db, "read chunk", err);
    }
    *data = sqlite3_column_blob(st, 1);
    *len = (size_t)sqlite3_column_bytes(st, 1);
    return HC_OK;
}

/* Decode every row of a chunk into w->rows. */
static int window_decode_rows(window *w, const chunk_ref *ch, hc_error *err)
{
    int rc = reserve_rows(NULL, &w->rows, &w->cap_rows, ch->nrows, w->ncols,
                          err);
    const void *data;
    size_t len;
    if (rc == HC_OK)
        rc = window_blobs(w, ch, &data, &len, err);
    if (rc == HC_OK)
        rc = hc__chunk_decode_rows(w->dec, ch->format, data, len, ch->nrows,
                                   w->ncols, w->rows, err);
    sqlite3_reset(w->blob.st);
    return rc;
}

/* Decode column col of a chunk into w->col and, when the chunk is not
 * inside the window, t_us into w->tcol. */
static int window_decode_col(window *w, const chunk_ref *ch, size_t col,
                             hc_error *err)
{
    if (ch->nrows > w->cap_col) {
        double *c = realloc(w->col, ch->nrows * sizeof *c);
        if (c)
            w->col = c;
        double *t = c ? realloc(w->tcol, ch->nrows * sizeof *t) : NULL;
        if (t)
            w->tcol = t;
        if (!t)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        w->cap_col = ch->nrows;
    }
    const void *data;
    size_t len;
    int rc = window_blobs(w, ch, &data, &len, err);
    if (rc == HC_OK)
        rc = hc__chunk_decode_column(w->dec, ch->format, data, len, ch->nrows,
                                     w->ncols, col, w->col, err);
    if (rc == HC_OK && !ch->inside)
        rc = hc__chunk_decode_column(w->dec, ch->format, data, len, ch->nrows,
                                     w->ncols, 0, w->tcol, err);
    sqlite3_reset(w->blob.st);
    return rc;
}

/* Rows of the window: every row of the chunks inside it, t_us tested in
 * the (at most two) chunks at its edges.  Also counts the chunks inside
 * and whether they all have coarse summaries (w->n_inside,
 * w->inside_coarse). */
static int window_count(window *w, size_t *total, hc_error *err)
{
    window_rewind(w);
    size_t n = 0;
    w->n_inside = 0;
    w->inside_coarse = true;
    for (;;) {
        chunk_ref ch;
        bool got;
        int rc = window_next(w, &ch, &got, err);
        if (rc != HC_OK)
            return rc;
        if (!got)
            break;
        if (ch.inside) {
            n += ch.nrows;
            w->n_inside++;
            w->inside_coarse = w->inside_coarse && ch.has_coarse &&
                               ch.format == HC__CHUNK_FORMAT_Z1;
            continue;
        }
        if ((rc = window_decode_col(w, &ch, 0, err)) != HC_OK)
            return rc;
        for (size_t r = 0; r < ch.nrows; r++)
            n += w->col[r] >= w->from && w->col[r] <= w->to;
    }
    window_rewind(w);
    *total = n;
    return HC_OK;
}

/* ------------------------------------------------------------------ */
/* Decimation over a window (decimate.h), from summaries where it can   */

/* A decimated read is refused above this many values (max_points times
 * columns): its rows are held in memory.  Per-column keys are used up to
 * this many max_points x keys (the decimator's units cost 64 bytes per
 * key and unit, at most 2 max_points + 1 units). */
#define HC__DECIM_VALUES_MAX ((size_t)1 << 22)
#define HC__DECIM_KEYS_MAX ((size_t)1 << 19)
/* Decompressed summaries kept from pass 1 for pass 2, up to this many
 * bytes (past it, pass 2 reads and decompresses them again). */
#define HC__DECIM_CACHE_MAX ((size_t)16 << 20)

/* A summary kept from pass 1: its decompressed blocks and header. */
typedef struct kept_summary {
    unsigned char *bytes;   /* NULL: not kept */
    hc__summary s;          /* p, end point into bytes */
} kept_summary;

/* Whether a chunk is fed to the decimator from its summary: it is inside
 * the window, has one with the keys wanted, and (fine summaries) its
 * blocks are no longer than a unit, so that units stay <= 2 unit_rows and
 * there are >= K/2 of them.  A coarse pass bins whole chunks: its units
 * are the chunks, and whether they suffice is what it finds out. */
static bool use_summary(const window *w, const chunk_ref *ch,
                        const hc__summary *s, bool percol, bool coarse,
                        uint64_t unit_rows)
{
    return ch->inside && ch->format == HC__CHUNK_FORMAT_Z1 && ch->summary
           && (coarse || s->block_rows <= unit_rows)
           && (!percol || s->nkeys == w->ncols - 1);
}

static int damaged_summary(const window *w, hc_error *err)
{
    return hc_error_set(err, HC_EIO, NULL, "database: a %s chunk's summary is "
                        "damaged", stream_names[w->stream]);
}

/* The smallest and largest finite value column of a summary row. */
static void row_extremes(const unsigned char *vals, size_t ncols, double *lo,
                         double *hi, bool *any)
{
    *any = false;
    for (size_t c = 1; c < ncols; c++) {
        double v = hc__get_f64(vals + 8 * c);
        if (!isfinite(v))
            continue;
        if (!*any || v < *lo)
            *lo = v;
        if (!*any || v > *hi)
            *hi = v;
        *any = true;
    }
}

/* Feed every block of a chunk's summary (rows base + r) to d. */
static int feed_summary(const window *w, hc__summary *s, uint64_t base,
                        hc__decim *d, double *minv, uint64_t *mini,
                        double *maxv, uint64_t *maxi, hc_error *err)
{
    size_t ncols = w->ncols, dk = hc__decim_nkeys(d);
    hc__summary_block b;
    uint32_t fed = 0;
    while (hc__summary_next(s, &b)) {
        uint32_t prev = 0;
        for (uint32_t i = 0; i < b.nd; i++) {
            uint32_t r = hc__get_le32(b.rows + 4 * i);
            if (r < b.first || r >= b.first + b.nrows || (i && r <= prev))
                return damaged_summary(w, err);
            prev = r;
        }
        for (size_t k = 0; k < dk; k++)
            mini[k] = maxi[k] = HC__DECIM_NONE;
        for (uint32_t k = 0; k < s->nkeys; k++) {
            for (int e = 0; e < 2; e++) {
                uint32_t slot = hc__get_le32(b.slots + 8 * k + 4 * e);
                if (slot == HC__SUMMARY_NONE)
                    continue;
                if (slot >= b.nd)
                    return damaged_summary(w, err);
                const unsigned char *vals = b.values + 8 * ncols * slot;
                uint64_t row = base + hc__get_le32(b.rows + 4 * slot);
                double v;
                if (s->nkeys == ncols - 1) {
                    v = hc__get_f64(vals + 8 * (k + 1));
                } else {
                    double lo = 0, hi = 0;
                    bool any;
                    row_extremes(vals, ncols, &lo, &hi, &any);
                    if (!any)
                        return damaged_summary(w, err);
                    v = e ? hi : lo;
                }
                size_t dkey = dk == 1 ? 0 : k;
                /* Lexicographic (value, row): the earliest row wins. */
                if (e == 0 && (mini[dkey] == HC__DECIM_NONE || v < minv[dkey]
                               || (v == minv[dkey] && row < mini[dkey]))) {
                    minv[dkey] = v;
                    mini[dkey] = row;
                }
                if (e == 1 && (maxi[dkey] == HC__DECIM_NONE || v > maxv[dkey]
                               || (v == maxv[dkey] && row < maxi[dkey]))) {
                    maxv[dkey] = v;
                    maxi[dkey] = row;
                }
            }
        }
        int rc = hc__decim_block(d, base + b.first, b.nrows, minv, mini, maxv,
                                 maxi, err);
        if (rc != HC_OK)
            return rc;
        fed += b.nrows;
    }
    if (s->left != 0)
        return damaged_summary(w, err);
    (void)fed;
    return HC_OK;
}

/* Copy the rows of keep[*ki..] that fall in [base, base + nrows) from a
 * chunk's summary into out (rows at *at); false when one is missing. */
static bool collect_summary(const window *w, hc__summary *s, uint64_t base,
                            const uint64_t *keep, size_t nkeep, size_t *ki,
                            double *out, size_t *at)
{
    size_t ncols = w->ncols;
    hc__summary_block b;
    while (*ki < nkeep && hc__summary_next(s, &b)) {
        uint64_t end = base + b.first + b.nrows;
        while (*ki < nkeep && keep[*ki] < end) {
            uint64_t r = keep[*ki] - base;
            bool found = false;
            for (uint32_t i = 0; i < b.nd && !found; i++) {
                if (hc__get_le32(b.rows + 4 * i) != r)
                    continue;
                const unsigned char *vals = b.values + 8 * ncols * i;
                for (size_t c = 0; c < ncols; c++)
                    out[*at * ncols + c] = hc__get_f64(vals + 8 * c);
                found = true;
            }
            if (!found)
                return false;
            (*at)++;
            (*ki)++;
        }
    }
    return true;
}

/* Pass 1: feed the window to a decimator; pass 2: fetch the kept rows.
 * coarse: from the chunks' coarse summaries, with per-column keys; when
 * their bins cannot keep ceil(K/2) rows, *reached is false and out is left
 * as it was (the caller decimates from the fine summaries instead). */
static int decimate_pass(window *w, size_t total, size_t K, bool percol,
                         bool coarse, hc_store_rows *out, bool *reached_out,
                         hc_error *err)
{
    size_t ncols = w->ncols, m = ncols - 1;
    list_kind kind = coarse ? LIST_COARSE : LIST_FINE;
    uint64_t unit_rows = total / K ? total / K : 1;
    hc__decim *d = hc__decim_new(ncols, !percol, unit_rows);
    size_t dk = percol ? m : 1;
    double *minv = malloc(dk * sizeof *minv), *maxv = malloc(dk * sizeof *maxv);
    uint64_t *mini = malloc(dk * sizeof *mini), *maxi = malloc(dk * sizeof *maxi);
    uint64_t *keep = NULL, *bins = NULL;
    size_t nkeep = 0, nbins = 0;
    kept_summary *kept = NULL;
    size_t nkept = 0, cap_kept = 0, kept_bytes = 0;
    int rc = HC_OK;
    if (!d || !minv || !maxv || !mini || !maxi) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto out;
    }
    window_rewind(w);
    uint64_t base = 0;
    bool missed = false;    /* a summary fed in pass 1 was not kept */
    for (;;) {
        chunk_ref ch;
        bool got;
        if ((rc = window_next_in(w, kind, &ch, &got, err)) != HC_OK)
            goto out;
        if (!got)
            break;
        if (nkept == cap_kept) {
            size_t cap = cap_kept ? 2 * cap_kept : 64;
            kept_summary *k = realloc(kept, cap * sizeof *k);
            if (!k) {
                rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
                goto out;
            }
            kept = k;
            cap_kept = cap;
        }
        kept_summary *ks = &kept[nkept++];
        ks->bytes = NULL;
        hc__summary s = {0};
        if (ch.inside && ch.format == HC__CHUNK_FORMAT_Z1 && ch.summary
            && (rc = hc__summary_open(w->dec, ch.summary, ch.summary_len,
                                      ch.nrows, ncols, &s, err)) != HC_OK)
            goto out;
        if (use_summary(w, &ch, &s, percol, coarse, unit_rows)) {
            size_t len = (size_t)(s.end - s.p);
            if (kept_bytes + len <= HC__DECIM_CACHE_MAX
                && (ks->bytes = malloc(len ? len : 1))) {
                memcpy(ks->bytes, s.p, len);
                ks->s = s;
                ks->s.p = ks->bytes;
                ks->s.end = ks->bytes + len;
                kept_bytes += len;
            } else {
                missed = true;
            }
            if ((rc = feed_summary(w, &s, base, d, minv, mini, maxv, maxi,
                                   err)) != HC_OK)
                goto out;
            base += ch.nrows;
            continue;
        }
        if ((rc = window_decode_rows(w, &ch, err)) != HC_OK)
            goto out;
        for (size_t r = 0; r < ch.nrows; r++) {
            const double *row = w->rows + r * ncols;
            if (!ch.inside && (row[0] < w->from || row[0] > w->to))
                continue;
            if ((rc = hc__decim_row(d, base++, row, err)) != HC_OK)
                goto out;
        }
    }
    bool reached;
    if ((rc = hc__decim_choose(d, K, false, &keep, &nkeep, &bins, &nbins,
                               &reached, err)) != HC_OK)
        goto out;
    if (reached_out)
        *reached_out = reached;
    if (coarse && !reached)
        goto out;
    out->wide = !percol;
    if (!reached && percol) {
        out->wide = true;
        free(keep);
        free(bins);
        if ((rc = hc__decim_choose(d, K, true, &keep, &nkeep, &bins, &nbins,
                                   &reached, err)) != HC_OK)
            goto out;
    }
    out->data = malloc((nkeep ? nkeep : 1) * ncols * sizeof *out->data);
    if (!out->data) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto out;
    }
    /* Pass 2, the same chunks in the same snapshot. */
    window_rewind(w);
    base = 0;
    size_t ki = 0, at = 0;
    for (size_t ci = 0; ki < nkeep; ci++) {
        chunk_ref ch;
        bool got;
        /* The summaries again only when pass 1 could not keep them all. */
        if ((rc = window_next_in(w, missed ? kind : LIST_PLAIN, &ch, &got,
                                 err)) != HC_OK)
            goto out;
        if (!got)
            break;
        if (ch.inside && keep[ki] >= base + ch.nrows) {
            base += ch.nrows;
            continue;
        }
        hc__summary s = {0};
        bool from_kept = ci < nkept && kept[ci].bytes;
        if (from_kept) {
            s = kept[ci].s;     /* fresh iteration state: p at the start */
        } else if (ch.inside && ch.format == HC__CHUNK_FORMAT_Z1 && ch.summary
                   && (rc = hc__summary_open(w->dec, ch.summary,
                                             ch.summary_len, ch.nrows, ncols,
                                             &s, err)) != HC_OK) {
            goto out;
        }
        if (from_kept || use_summary(w, &ch, &s, percol, coarse, unit_rows)) {
            size_t ki0 = ki, at0 = at;
            if (collect_summary(w, &s, base, keep, nkeep, &ki, out->data, &at)) {
                base += ch.nrows;
                continue;
            }
            ki = ki0;   /* not there (cannot happen): decode instead */
            at = at0;
        }
        if ((rc = window_decode_rows(w, &ch, err)) != HC_OK)
            goto out;
        for (size_t r = 0; r < ch.nrows && ki < nkeep; r++) {
            const double *row = w->rows + r * ncols;
            if (!ch.inside && (row[0] < w->from || row[0] > w->to))
                continue;
            if (keep[ki] == base) {
                memcpy(out->data + at * ncols, row, ncols * sizeof *row);
                at++;
                ki++;
            }
            base++;
        }
    }
    if (at != nkeep) {
        rc = hc_error_set(err, HC_EIO, NULL, "database: the %s stream changed "
                          "during a read", stream_names[w->stream]);
        goto out;
    }
    out->nrows = nkeep;
    out->decimated = true;
    out->coarse = coarse;
    out->bin_first = bins;
    out->nbins = nbins;
    bins = NULL;
out:
    for (size_t i = 0; i < nkept; i++)
        free(kept[i].bytes);
    free(kept);
    window_rewind(w);
    hc__decim_free(d);
    free(minv);
    free(maxv);
    free(mini);
    free(maxi);
    free(keep);
    free(bins);
    return rc;
}

/* A decimated read: from the coarse summaries when the window is long
 * enough for whole chunks to be the bins (10^6 rows to 2000 points: 245
 * chunks of 11 columns' extremes), which reads ~2 KiB per chunk instead
 * of its fine summary (~1/11 of its rows); else, or when the chunks' bins
 * fall short of ceil(K/2) rows, from the fine summaries as always.  Both
 * keep the promise of decimate.h: the bins differ, not the rule. */
static int window_decimate(window *w, size_t total, size_t K,
                           hc_store_rows *out, hc_error *err)
{
    size_t ncols = w->ncols, m = ncols - 1;
    if (K > HC__DECIM_VALUES_MAX / ncols)
        return hc_error_set(err, HC_EINVAL, "max_points",
                            "max_points: %zu points of %zu columns is over "
                            "the limit of %zu values for a decimated read; "
                            "ask for at most %zu, or max_points=0 for every "
                            "row (streamed)", K, ncols, HC__DECIM_VALUES_MAX,
                            HC__DECIM_VALUES_MAX / ncols);
    bool percol = m >= 1 && 2 * m <= K && K <= HC__DECIM_KEYS_MAX / m;
    /* Chunks as bins keep up to 2m rows each; ask for half of that. */
    if (percol && w->inside_coarse && w->n_inside * m >= K) {
        bool reached = false;
        int rc = decimate_pass(w, total, K, true, true, out, &reached, err);
        if (rc != HC_OK || reached)
            return rc;
    }
    return decimate_pass(w, total, K, percol, false, out, NULL, err);
}

/* Every row of the window into out->data (total rows). */
static int window_all(window *w, size_t total, hc_store_rows *out,
                      hc_error *err)
{
    size_t ncols = w->ncols;
    if (total > SIZE_MAX / 8 / ncols)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    out->data = malloc((total ? total : 1) * ncols * sizeof *out->data);
    if (!out->data)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    window_rewind(w);
    size_t at = 0;
    int rc = HC_OK;
    for (;;) {
        chunk_ref ch;
        bool got;
        if ((rc = window_next(w, &ch, &got, err)) != HC_OK || !got)
            break;
        if ((rc = window_decode_rows(w, &ch, err)) != HC_OK)
            break;
        for (size_t r = 0; r < ch.nrows && at < total; r++) {
            const double *row = w->rows + r * ncols;
            if (!ch.inside && (row[0] < w->from || row[0] > w->to))
                continue;
            memcpy(out->data + at++ * ncols, row, ncols * sizeof *row);
        }
    }
    window_rewind(w);
    out->nrows = at;
    return rc;
}

/* Split the joined column names into rows->columns. */
static int split_columns(hc_store_rows *rows, const char *joined,
                         hc_error *err)
{
    rows->columns = calloc(rows->ncols, sizeof *rows->columns);
    if (!rows->columns)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    const char *p = joined;
    for (size_t i = 0; i < rows->ncols; i++) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        rows->columns[i] = malloc(len + 1);
        if (!rows->columns[i])
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        memcpy(rows->columns[i], p, len);
        rows->columns[i][len] = '\0';
        p = nl ? nl + 1 : p + len;
    }
    return HC_OK;
}

void hc_store_rows_clear(hc_store_rows *rows)
{
    if (!rows)
        return;
    for (size_t i = 0; rows->columns && i < rows->ncols; i++)
        free(rows->columns[i]);
    free(rows->columns);
    free(rows->data);
    free(rows->bin_first);
    memset(rows, 0, sizeof *rows);
}

/* ------------------------------------------------------------------ */
/* Readers: one snapshot of one window                                  */

struct hc_store_reader {
    hc_store *db;
    sqlite3_int64 mmap_saved;   /* the connection's mmap_size, restored */
    window w;
    hc_store_rows info;     /* columns, counts; rows only when decimated */
    bool in_txn;
    bool rows_done;         /* decimated rows handed out */
    int col;                /* column being read, -1 none */
    bool col_done;
    double *batch;          /* a column of decimated rows */
};

/* Check the arguments of a windowed read. */
static int check_window(int stream, double from_us, double to_us,
                        hc_error *err)
{
    int rc = check_stream(stream, err);
    if (rc != HC_OK)
        return rc;
    if (isnan(from_us))
        return hc_error_set(err, HC_EINVAL, "from_us", "from_us: not a number");
    if (isnan(to_us))
        return hc_error_set(err, HC_EINVAL, "to_us", "to_us: not a number");
    if (from_us > to_us)
        return hc_error_set(err, HC_EINVAL, "from_us",
                            "from_us: %g is after to_us = %g", from_us, to_us);
    return HC_OK;
}

/* The connection's mmap_size (PRAGMA), or -1 when it cannot be read. */
static sqlite3_int64 mmap_size(hc_store *db)
{
    sqlite3_stmt *st = NULL;
    sqlite3_int64 v = -1;
    if (sqlite3_prepare_v2(db->db, "PRAGMA mmap_size", -1, &st, NULL)
            == SQLITE_OK
        && sqlite3_step(st) == SQLITE_ROW)
        v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
}

static void set_mmap_size(hc_store *db, sqlite3_int64 v)
{
    char sql[64];
    snprintf(sql, sizeof sql, "PRAGMA mmap_size = %lld", (long long)v);
    sqlite3_exec(db->db, sql, NULL, NULL, NULL);
}

void hc_store_reader_close(hc_store_reader *r)
{
    if (!r)
        return;
    window_close(&r->w);
    /* Ending a read transaction cannot lose data; if COMMIT fails anyway
     * the connection must still not stay inside it. */
    if (r->in_txn
        && sqlite3_exec(r->db->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK)
        hc__rollback(r->db);
    if (r->mmap_saved > 0)
        set_mmap_size(r->db, r->mmap_saved);
    hc_store_rows_clear(&r->info);
    free(r->batch);
    free(r);
}

hc_store_reader *hc_store_reader_open(hc_store *db, int64_t job_id, int stream,
                                      double from_us, double to_us,
                                      size_t max_points, bool keep_rows,
                                      hc_error *err)
{
    if (check_window(stream, from_us, to_us, err) != HC_OK)
        return NULL;
    hc_store_reader *r = calloc(1, sizeof *r);
    if (!r) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    r->db = db;
    r->col = -1;
    /* No memory map while a reader reads: the pages of a map that a
     * download walks stay resident in the daemon (RSS) until it is
     * unmapped, the whole window's worth of them, in every pooled
     * connection that served one.  Through the page cache instead, a
     * reader holds at most its cache (2 MiB) whatever it reads; setting the
     * size to 0 unmaps at once. */
    r->mmap_saved = mmap_size(db);
    if (r->mmap_saved > 0)
        set_mmap_size(db, 0);
    /* One read transaction from here to hc_store_reader_close: every pass
     * (count, decimation, each column of a JSON reply) sees the same rows,
     * even while the job appends or the job is deleted meanwhile. */
    if (sqlite3_exec(db->db, "BEGIN", NULL, NULL, NULL) != SQLITE_OK) {
        hc__sql_error(db, "begin read", err);
        free(r);
        return NULL;
    }
    r->in_txn = true;
    hc_store_rows *info = &r->info;
    char *joined = NULL;
    int64_t data_id;
    int rc;
    if ((rc = hc__data_job(db, job_id, &data_id, err)) != HC_OK)
        goto fail;
    info->job_id = data_id;
    info->stream = stream;
    if ((rc = stream_info(db, data_id, stream, &info->ncols, &joined, err))
        != HC_OK || (rc = split_columns(info, joined, err)) != HC_OK)
        goto fail;
    if (info->ncols < 1) {
        rc = hc_error_set(err, HC_EIO, NULL, "database: a stream without "
                          "columns");
        goto fail;
    }
    if ((rc = window_open(&r->w, db, data_id, stream, info->ncols, from_us,
                          to_us, err)) != HC_OK)
        goto fail;
    if ((rc = window_count(&r->w, &info->total_rows, err)) != HC_OK)
        goto fail;
    if (max_points > 0 && info->total_rows > max_points) {
        if (max_points < 2) {
            rc = hc_error_set(err, HC_EINVAL, "max_points",
                              "max_points: %zu is below the minimum of 2 (or "
                              "0 for every row)", max_points);
            goto fail;
        }
        if ((rc = window_decimate(&r->w, info->total_rows, max_points, info,
                                  err)) != HC_OK)
            goto fail;
    } else if (keep_rows) {
        if ((rc = window_all(&r->w, info->total_rows, info, err)) != HC_OK)
            goto fail;
    } else {
        info->nrows = info->total_rows;
    }
    free(joined);
    return r;

fail:
    free(joined);
    hc_store_reader_close(r);
    return NULL;
}

const hc_store_rows *hc_store_reader_info(const hc_store_reader *r)
{
    return &r->info;
}

int hc_store_reader_rows(hc_store_reader *r, const double **rows, size_t *n,
                         hc_error *err)
{
    *rows = NULL;
    *n = 0;
    if (r->info.data) {
        if (!r->rows_done) {
            *rows = r->info.data;
            *n = r->info.nrows;
            r->rows_done = true;
        }
        return HC_OK;
    }
    window *w = &r->w;
    r->col = -1;
    for (;;) {
        chunk_ref ch;
        bool got;
        int rc = window_next(w, &ch, &got, err);
        if (rc != HC_OK || !got)
            return rc;
        if ((rc = window_decode_rows(w, &ch, err)) != HC_OK)
            return rc;
        size_t k = 0, ncols = w->ncols;
        for (size_t i = 0; i < ch.nrows; i++) {
            const double *row = w->rows + i * ncols;
            if (!ch.inside && (row[0] < w->from || row[0] > w->to))
                continue;
            if (k != i)
                memmove(w->rows + k * ncols, row, ncols * sizeof *row);
            k++;
        }
        if (k > 0) {
            *rows = w->rows;
            *n = k;
            return HC_OK;
        }
    }
}

int hc_store_reader_column(hc_store_reader *r, size_t col,
                           const double **values, size_t *n, hc_error *err)
{
    *values = NULL;
    *n = 0;
    if (col >= r->info.ncols)
        return hc_error_set(err, HC_EINVAL, "col", "col: %zu of %zu columns",
                            col, r->info.ncols);
    if (r->col != (int)col) {
        window_rewind(&r->w);
        r->col = (int)col;
        r->col_done = false;
    }
    if (r->col_done)
        return HC_OK;
    if (r->info.data) {
        size_t nr = r->info.nrows, ncols = r->info.ncols;
        if (!r->batch && nr
            && !(r->batch = malloc(nr * sizeof *r->batch)))
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        for (size_t i = 0; i < nr; i++)
            r->batch[i] = r->info.data[i * ncols + col];
        *values = r->batch;
        *n = nr;
        r->col_done = true;
        return HC_OK;
    }
    window *w = &r->w;
    for (;;) {
        chunk_ref ch;
        bool got;
        int rc = window_next(w, &ch, &got, err);
        if (rc != HC_OK)
            return rc;
        if (!got) {
            r->col_done = true;
            return HC_OK;
        }
        if ((rc = window_decode_col(w, &ch, col, err)) != HC_OK)
            return rc;
        size_t k = ch.nrows;
        if (!ch.inside) {
            k = 0;
            for (size_t i = 0; i < ch.nrows; i++)
                if (w->tcol[i] >= w->from && w->tcol[i] <= w->to)
                    w->col[k++] = w->col[i];
        }
        if (k > 0) {
            *values = w->col;
            *n = k;
            return HC_OK;
        }
    }
}

int hc_store_rows_read(hc_store *db, int64_t job_id, int stream,
                       double from_us, double to_us, size_t max_points,
                       hc_store_rows *out, hc_error *err)
{
    memset(out, 0, sizeof *out);
    hc_store_reader *r = hc_store_reader_open(db, job_id, stream, from_us,
                                              to_us, max_points, true, err);
    if (!r)
        return err ? err->code : HC_EIO;
    *out = r->info;
    memset(&r->info, 0, sizeof r->info);
    hc_store_reader_close(r);
    return HC_OK;
}
