/* hertzchain — recorded streams: declaration, chunked appends together
 * with checkpoints, truncation for a resume, replay cursors and windowed,
 * decimated reads.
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

/* Whether int64/double bytes in memory are little-endian (IEEE doubles
 * share the integers' byte order on every platform we build for). */
static bool host_is_little_endian(void)
{
    const uint16_t one = 1;
    unsigned char first;
    memcpy(&first, &one, 1);
    return first == 1;
}

/* The double stored little-endian at p. */
static double get_double(const unsigned char *p)
{
    uint64_t bits = hc__get_le64(p);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

/* Store d little-endian at p (8 bytes). */
static void put_double(unsigned char *p, double d)
{
    uint64_t bits;
    memcpy(&bits, &d, sizeof bits);
    hc__put_le64(p, bits);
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
    static const char sql_get[] =
        "SELECT columns FROM streams WHERE job_id = ? AND stream = ?";
    static const char sql_put[] =
        "INSERT INTO streams(job_id, stream, ncols, columns) VALUES (?, ?, ?, ?)";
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
    sqlite3_stmt *st;
    if ((rc = hc__begin_stmt(db, sql_get, &st, err)) != HC_OK)
        goto out;
    sqlite3_bind_int64(st, 1, job_id);
    sqlite3_bind_int(st, 2, stream);
    int step = sqlite3_step(st);
    if (step == SQLITE_ROW) {
        const char *have = (const char *)sqlite3_column_text(st, 0);
        int same = have && strcmp(have, joined) == 0;
        sqlite3_reset(st);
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
    sqlite3_reset(st);
    if (step != SQLITE_DONE) {
        rc = hc__sql_error(db, "read stream", err);
        goto fail;
    }
    st = hc__stmt(db, sql_put, err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, job_id);
    sqlite3_bind_int(st, 2, stream);
    sqlite3_bind_int64(st, 3, (sqlite3_int64)ncols);
    if ((rc = hc__bind_text(db, st, 4, joined, "columns", err)) != HC_OK
        || (rc = hc__exec_stmt(db, st, "declare stream", err)) != HC_OK)
        goto fail;
    rc = hc__commit(db, err);
    goto out;

fail:
    hc__rollback(db);
out:
    free(joined);
    return rc;
}

/* Inside a transaction: append one non-empty chunk. */
static int append_chunk(hc_store *db, int64_t job_id, const hc_store_chunk *c,
                        hc_error *err)
{
    static const char sql_ncols[] =
        "SELECT ncols, (SELECT coalesce(max(seq), -1) + 1 FROM chunks"
        " WHERE job_id = ?1 AND stream = ?2)"
        " FROM streams WHERE job_id = ?1 AND stream = ?2";
    static const char sql_ins[] =
        "INSERT INTO chunks(job_id, stream, seq, step_from, step_to, t_from_us,"
        " t_to_us, nrows, steps, data) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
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
    sqlite3_stmt *st = hc__stmt(db, sql_ncols, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, job_id);
    sqlite3_bind_int(st, 2, c->stream);
    int step = sqlite3_step(st);
    int64_t ncols = step == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -1;
    int64_t seq = step == SQLITE_ROW ? sqlite3_column_int64(st, 1) : 0;
    sqlite3_reset(st);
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
    size_t nvals = c->nrows * c->ncols;
    unsigned char *steps = malloc(8 * c->nrows);
    unsigned char *data = malloc(8 * nvals);
    if (!steps || !data) {
        free(steps);
        free(data);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    if (host_is_little_endian()) {
        memcpy(steps, c->steps, 8 * c->nrows);
        memcpy(data, c->data, 8 * nvals);
    } else {
        for (size_t r = 0; r < c->nrows; r++)
            hc__put_le64(steps + 8 * r, (uint64_t)c->steps[r]);
        for (size_t i = 0; i < nvals; i++)
            put_double(data + 8 * i, c->data[i]);
    }
    st = hc__stmt(db, sql_ins, err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
    } else {
        sqlite3_bind_int64(st, 1, job_id);
        sqlite3_bind_int(st, 2, c->stream);
        sqlite3_bind_int64(st, 3, seq);
        sqlite3_bind_int64(st, 4, c->steps[0]);
        sqlite3_bind_int64(st, 5, c->steps[c->nrows - 1]);
        sqlite3_bind_double(st, 6, c->data[0]);
        sqlite3_bind_double(st, 7, c->data[(c->nrows - 1) * c->ncols]);
        sqlite3_bind_int64(st, 8, (sqlite3_int64)c->nrows);
        if ((rc = hc__bind_blob(db, st, 9, steps, 8 * c->nrows, "chunks: steps",
                                err)) == HC_OK
            && (rc = hc__bind_blob(db, st, 10, data, 8 * nvals, "chunks: data",
                                   err)) == HC_OK)
            rc = hc__exec_stmt(db, st, "append chunk", err);
        /* The blobs were bound SQLITE_STATIC: unbind before freeing. */
        sqlite3_clear_bindings(st);
    }
    free(steps);
    free(data);
    return rc;
}

int hc_store_append(hc_store *db, int64_t job_id,
                    const hc_store_chunk *chunks, size_t nchunks,
                    const hc_store_checkpoint *checkpoint, hc_error *err)
{
    static const char sql_ckpt[] =
        "INSERT OR REPLACE INTO checkpoints(job_id, step, saved_us, data)"
        " VALUES (?, ?, ?, ?)";
    static const char sql_prog[] =
        "UPDATE jobs SET steps = ?2, steps_total = ?3, fraction = ?4, t_us = ?5,"
        " steps_per_s = ?6, eta_s = ?7, energy_rel_error = ?8 WHERE id = ?1";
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
        sqlite3_stmt *st = hc__stmt(db, sql_ckpt, err);
        if (!st) {
            rc = err ? err->code : HC_EIO;
            goto fail;
        }
        sqlite3_bind_int64(st, 1, job_id);
        sqlite3_bind_int64(st, 2, checkpoint->step);
        sqlite3_bind_int64(st, 3, hc_store_now_us());
        rc = hc__bind_blob(db, st, 4, checkpoint->data, checkpoint->size,
                           "checkpoint", err);
        if (rc == HC_OK)
            rc = hc__exec_stmt(db, st, "store checkpoint", err);
        sqlite3_clear_bindings(st);
        if (rc != HC_OK)
            goto fail;
        const hc_job_progress *p = checkpoint->progress;
        if (p) {
            st = hc__stmt(db, sql_prog, err);
            if (!st) {
                rc = err ? err->code : HC_EIO;
                goto fail;
            }
            sqlite3_bind_int64(st, 1, job_id);
            if (hc__bind_progress(st, 2, p) != SQLITE_OK) {
                rc = hc__sql_error(db, "progress", err);
                goto fail;
            }
            if ((rc = hc__exec_stmt(db, st, "store progress", err)) != HC_OK)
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
    static const char sql[] =
        "SELECT step, data FROM checkpoints WHERE job_id = ?";
    *data = NULL;
    *size = 0;
    *step = -1;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, job_id);
    int rc = sqlite3_step(st);
    int status = HC_OK;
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
    static const char sql_chunks[] =
        "DELETE FROM chunks WHERE job_id = ? AND step_from > ?";
    static const char sql_curves[] = "DELETE FROM curves WHERE job_id = ?";
    static const char sql_results[] =
        "UPDATE jobs SET results_json = NULL WHERE id = ?";
    static const char sql_ckpt[] = "DELETE FROM checkpoints WHERE job_id = ?";
    if (keep_step < -1)
        return hc_error_set(err, HC_EINVAL, "keep_step",
                            "keep_step: must be >= -1");
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    const char *sqls[] = {sql_chunks, sql_curves, sql_results, sql_ckpt};
    size_t nsql = keep_step < 0 ? 4 : 3;
    for (size_t i = 0; i < nsql; i++) {
        sqlite3_stmt *st = hc__stmt(db, sqls[i], err);
        if (!st) {
            rc = err ? err->code : HC_EIO;
            goto fail;
        }
        sqlite3_bind_int64(st, 1, job_id);
        if (i == 0)
            sqlite3_bind_int64(st, 2, keep_step);
        if ((rc = hc__exec_stmt(db, st, "truncate", err)) != HC_OK)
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
    sqlite3_stmt *st;       /* chunks of the stream by seq; own statement */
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
    static const char sql[] =
        "SELECT ncols, columns FROM streams WHERE job_id = ? AND stream = ?";
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, job_id);
    sqlite3_bind_int(st, 2, stream);
    int rc = sqlite3_step(st);
    int status = HC_OK;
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

/* Decode the current row of a chunk query (columns nrows, steps, data) into
 * the cursor's buffers; HC_EIO when the blobs do not match nrows. */
static int decode_chunk(struct hc_store_cursor *c, sqlite3_stmt *st,
                        int col_nrows, hc_error *err)
{
    size_t nrows = (size_t)sqlite3_column_int64(st, col_nrows);
    const unsigned char *steps = sqlite3_column_blob(st, col_nrows + 1);
    size_t nsteps = (size_t)sqlite3_column_bytes(st, col_nrows + 1);
    const unsigned char *data = sqlite3_column_blob(st, col_nrows + 2);
    size_t ndata = (size_t)sqlite3_column_bytes(st, col_nrows + 2);
    /* A damaged nrows must not wrap the size products below. */
    if (nrows == 0 || nrows > SIZE_MAX / 8 / c->ncols || nsteps != 8 * nrows
        || ndata != 8 * nrows * c->ncols)
        return hc_error_set(err, HC_EIO, NULL,
                            "database: a %s chunk is damaged (%zu rows, %zu "
                            "and %zu bytes)", stream_names[c->stream], nrows,
                            nsteps, ndata);
    if (nrows > c->cap_rows) {
        int64_t *ns = realloc(c->steps, nrows * sizeof *ns);
        if (ns)
            c->steps = ns;
        double *nd = ns ? realloc(c->data, nrows * c->ncols * sizeof *nd) : NULL;
        if (nd)
            c->data = nd;
        if (!ns || !nd)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        c->cap_rows = nrows;
    }
    if (host_is_little_endian()) {
        /* The stored layout is the host's: one copy, no per-value work. */
        memcpy(c->steps, steps, 8 * nrows);
        memcpy(c->data, data, 8 * nrows * c->ncols);
    } else {
        for (size_t r = 0; r < nrows; r++)
            c->steps[r] = (int64_t)hc__get_le64(steps + 8 * r);
        for (size_t i = 0; i < nrows * c->ncols; i++)
            c->data[i] = get_double(data + 8 * i);
    }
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
    if (!c) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    c->db = db;
    c->stream = stream;
    if (stream_info(db, job_id, stream, &c->ncols, NULL, err) != HC_OK)
        goto fail;
    if (sqlite3_prepare_v2(db->db,
                           "SELECT nrows, steps, data FROM chunks"
                           " WHERE job_id = ? AND stream = ? ORDER BY seq",
                           -1, &c->st, NULL) != SQLITE_OK) {
        hc__sql_error(db, "read chunks", err);
        goto fail;
    }
    sqlite3_bind_int64(c->st, 1, job_id);
    sqlite3_bind_int(c->st, 2, stream);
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
        int rc = sqlite3_step(c->st);
        if (rc == SQLITE_DONE) {
            c->done = true;
            return HC_OK;
        }
        if (rc != SQLITE_ROW)
            return hc__sql_error(c->db, "read chunks", err);
        if ((rc = decode_chunk(c, c->st, 0, err)) != HC_OK)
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
    sqlite3_finalize(c->st);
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
/* Windowed, decimated reads                                            */

/* A scan over the rows of a stream with from <= t <= to, in time order.
 * Chunks entirely inside the window are counted from their metadata
 * without decoding when only counting. */
typedef struct window_scan {
    struct hc_store_cursor cur;   /* decode buffers (cur.st unused) */
    sqlite3_stmt *st;
    int64_t data_id;
    double from, to;
} window_scan;

typedef int (*row_visit)(void *ctx, size_t index, const double *row);
/* For a chunk entirely inside the window holding rows [first, first+n):
 * whether the visit needs any of them (NULL: always). */
typedef bool (*chunk_need)(void *ctx, size_t first, size_t n);

/* Visit every row in the window; index counts rows in the window from 0.
 * With visit == NULL only count (*count) and find the first and last t. */
static int scan_window(hc_store *db, window_scan *w, row_visit visit,
                       chunk_need need, void *ctx, size_t *count,
                       double *t_first, double *t_last, hc_error *err)
{
    sqlite3_stmt *st = w->st;
    sqlite3_reset(st);
    size_t index = 0;
    bool any = false;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        double t_from = sqlite3_column_double(st, 0);
        double t_to = sqlite3_column_double(st, 1);
        size_t nrows = (size_t)sqlite3_column_int64(st, 2);
        bool inside = t_from >= w->from && t_to <= w->to;
        if (visit && inside && need && !need(ctx, index, nrows)) {
            index += nrows;
            continue;
        }
        if (!visit && inside) {
            if (!any && t_first)
                *t_first = t_from;
            if (t_last)
                *t_last = t_to;
            any = true;
            index += nrows;
            continue;
        }
        int status = decode_chunk(&w->cur, st, 2, err);
        if (status != HC_OK)
            return status;
        size_t ncols = w->cur.ncols;
        for (size_t r = 0; r < w->cur.nrows; r++) {
            const double *row = w->cur.data + r * ncols;
            if (row[0] < w->from || row[0] > w->to)
                continue;
            if (visit) {
                if ((status = visit(ctx, index, row)) != HC_OK)
                    return status;
            } else {
                if (!any && t_first)
                    *t_first = row[0];
                if (t_last)
                    *t_last = row[0];
                any = true;
            }
            index++;
        }
    }
    if (rc != SQLITE_DONE)
        return hc__sql_error(db, "read chunks", err);
    if (count)
        *count = index;
    return HC_OK;
}

/* Per-bin extremes: for each tracked key k of each bin, the value and
 * index of the row holding the minimum and the maximum. */
typedef struct extremes {
    size_t nbins, nkeys;        /* nkeys = ncols - 1, or 1 when wide */
    bool wide;
    double t0, span;
    size_t ncols;
    double *minv, *maxv;        /* [nbins * nkeys] */
    size_t *mini, *maxi;        /* SIZE_MAX: no finite value yet */
} extremes;

/* The bin of time t: equal-time bins over [t0, t0 + span], clamped. */
static size_t bin_of(const extremes *x, double t)
{
    if (!(x->span > 0))
        return 0;
    double f = (t - x->t0) / x->span * (double)x->nbins;
    if (!(f >= 0))
        return 0;
    size_t b = (size_t)f;
    return b >= x->nbins ? x->nbins - 1 : b;
}

/* Note row index as the slot's minimum / maximum when v beats them
 * (strictly: the earliest row wins ties); non-finite values never do. */
static void track(extremes *x, size_t slot, double v, size_t index)
{
    if (!isfinite(v))
        return;
    if (x->mini[slot] == SIZE_MAX || v < x->minv[slot]) {
        x->minv[slot] = v;
        x->mini[slot] = index;
    }
    if (x->maxi[slot] == SIZE_MAX || v > x->maxv[slot]) {
        x->maxv[slot] = v;
        x->maxi[slot] = index;
    }
}

/* Pass 2 of a decimated read: track the extremes of every value column
 * of the row in its bin (wide streams: one key, any column). */
static int visit_extremes(void *ctx, size_t index, const double *row)
{
    extremes *x = ctx;
    size_t b = bin_of(x, row[0]);
    if (x->wide) {
        for (size_t c = 1; c < x->ncols; c++)
            track(x, b, row[c], index);
    } else {
        for (size_t c = 1; c < x->ncols; c++)
            track(x, b * x->nkeys + (c - 1), row[c], index);
    }
    return HC_OK;
}

/* Output collector: rows whose index is in the sorted list keep[]. */
typedef struct collect {
    const size_t *keep;         /* NULL: keep every row */
    size_t nkeep, next;
    size_t ncols;
    double *out;
    size_t nrows;
} collect;

/* Pass 3: copy the row into the output when it is kept. */
static int visit_collect(void *ctx, size_t index, const double *row)
{
    collect *c = ctx;
    if (c->keep) {
        while (c->next < c->nkeep && c->keep[c->next] < index)
            c->next++;
        if (c->next >= c->nkeep || c->keep[c->next] != index)
            return HC_OK;
        c->next++;
    }
    memcpy(c->out + c->nrows * c->ncols, row, c->ncols * sizeof *row);
    c->nrows++;
    return HC_OK;
}

/* Whether a keep index falls in [first, first+n) (keep[] is sorted). */
static bool collect_need(void *ctx, size_t first, size_t n)
{
    collect *c = ctx;
    if (!c->keep)
        return true;
    size_t lo = c->next, hi = c->nkeep;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (c->keep[mid] < first)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < c->nkeep && c->keep[lo] < first + n;
}

/* qsort order of size_t. */
static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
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
    memset(rows, 0, sizeof *rows);
}

/* The decimation proper, inside the read transaction. */
static int read_rows(hc_store *db, window_scan *w, size_t max_points,
                     hc_store_rows *out, hc_error *err)
{
    size_t total = 0;
    double t_first = 0, t_last = 0;
    int rc = scan_window(db, w, NULL, NULL, NULL, &total, &t_first, &t_last,
                         err);
    if (rc != HC_OK)
        return rc;
    out->total_rows = total;
    size_t ncols = out->ncols;
    collect col = {.ncols = ncols};
    extremes x = {0};
    size_t *keep = NULL;
    size_t cap = total;
    if (max_points > 0 && total > max_points) {
        x.ncols = ncols;
        x.t0 = t_first;
        x.span = t_last - t_first;
        size_t m = ncols > 1 ? ncols - 1 : 1;
        x.wide = 2 * m > max_points;
        x.nkeys = x.wide ? 1 : m;
        x.nbins = x.wide ? max_points / 2 : max_points / (2 * m);
        if (x.nbins < 1)
            x.nbins = 1;
        size_t slots = x.nbins * x.nkeys;
        x.minv = malloc(slots * sizeof *x.minv);
        x.maxv = malloc(slots * sizeof *x.maxv);
        x.mini = malloc(slots * sizeof *x.mini);
        x.maxi = malloc(slots * sizeof *x.maxi);
        keep = malloc(2 * slots * sizeof *keep);
        if (!x.minv || !x.maxv || !x.mini || !x.maxi || !keep) {
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            goto out;
        }
        for (size_t i = 0; i < slots; i++)
            x.mini[i] = x.maxi[i] = SIZE_MAX;
        if ((rc = scan_window(db, w, visit_extremes, NULL, &x, NULL, NULL,
                              NULL, err)) != HC_OK)
            goto out;
        size_t nkeep = 0;
        for (size_t i = 0; i < slots; i++) {
            if (x.mini[i] != SIZE_MAX)
                keep[nkeep++] = x.mini[i];
            if (x.maxi[i] != SIZE_MAX)
                keep[nkeep++] = x.maxi[i];
        }
        qsort(keep, nkeep, sizeof *keep, cmp_size);
        size_t u = 0;
        for (size_t i = 0; i < nkeep; i++)
            if (u == 0 || keep[u - 1] != keep[i])
                keep[u++] = keep[i];
        col.keep = keep;
        col.nkeep = u;
        cap = u;
        out->decimated = true;
    }
    if (cap > 0) {
        col.out = malloc(cap * ncols * sizeof *col.out);
        if (!col.out) {
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            goto out;
        }
        if ((rc = scan_window(db, w, visit_collect, collect_need, &col, NULL,
                              NULL, NULL, err)) != HC_OK) {
            free(col.out);
            goto out;
        }
    }
    out->data = col.out;
    out->nrows = col.nrows;
out:
    free(x.minv);
    free(x.maxv);
    free(x.mini);
    free(x.maxi);
    free(keep);
    return rc;
}

int hc_store_rows_read(hc_store *db, int64_t job_id, int stream,
                       double from_us, double to_us, size_t max_points,
                       hc_store_rows *out, hc_error *err)
{
    static const char sql_window[] =
        "SELECT t_from_us, t_to_us, nrows, steps, data FROM chunks"
        " WHERE job_id = ? AND stream = ? AND t_to_us >= ? AND t_from_us <= ?"
        " ORDER BY seq";
    memset(out, 0, sizeof *out);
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
    /* One read transaction: the three passes see the same rows even while
     * the job appends. */
    if (sqlite3_exec(db->db, "BEGIN", NULL, NULL, NULL) != SQLITE_OK)
        return hc__sql_error(db, "begin read", err);
    window_scan w = {0};
    char *joined = NULL;
    if ((rc = hc__data_job(db, job_id, &w.data_id, err)) != HC_OK)
        goto out;
    out->job_id = w.data_id;
    out->stream = stream;
    if ((rc = stream_info(db, w.data_id, stream, &out->ncols, &joined, err))
        != HC_OK)
        goto out;
    if ((rc = split_columns(out, joined, err)) != HC_OK)
        goto out;
    w.cur.ncols = out->ncols;
    w.cur.stream = stream;
    w.from = from_us;
    w.to = to_us;
    w.st = hc__stmt(db, sql_window, err);
    if (!w.st) {
        rc = err ? err->code : HC_EIO;
        goto out;
    }
    /* SQLite compares REAL with ±inf correctly; clamp for safety. */
    sqlite3_bind_int64(w.st, 1, w.data_id);
    sqlite3_bind_int(w.st, 2, stream);
    sqlite3_bind_double(w.st, 3, from_us < -1e300 ? -1e300 : from_us);
    sqlite3_bind_double(w.st, 4, to_us > 1e300 ? 1e300 : to_us);
    rc = read_rows(db, &w, max_points, out, err);
    sqlite3_reset(w.st);
out:
    /* Ending a read transaction cannot lose data; if COMMIT fails anyway
     * the connection must still not stay inside it. */
    if (sqlite3_exec(db->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK)
        hc__rollback(db);
    free(joined);
    free(w.cur.steps);
    free(w.cur.data);
    if (rc != HC_OK)
        hc_store_rows_clear(out);
    return rc;
}
