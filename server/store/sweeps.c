/* hertzchain — sweeps and their runs in the store (see sweeps.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Every write is one BEGIN IMMEDIATE transaction (hc__begin), so a sweep
 * and all its run rows appear together or not at all.  Statements are the
 * listed ones (statements.h, HC__SWEEPS_STATEMENTS) with every bind
 * checked (hc__q_*).
 */
#include "store/sweeps.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/store_internal.h"

/* Frees the strings of a sweep row and zeroes it; accepts NULL. */
void hc_sweep_row_clear(hc_sweep_row *row)
{
    if (!row)
        return;
    free(row->request_json);
    free(row->expansion_json);
    memset(row, 0, sizeof *row);
}

/* Frees an array of run rows and their messages; accepts NULL. */
void hc_sweep_runs_free(hc_sweep_run_row *runs, size_t count)
{
    if (!runs)
        return;
    for (size_t i = 0; i < count; i++)
        free(runs[i].error);
    free(runs);
}

/* Frees a page of sweep rows; accepts NULL. */
void hc_sweep_list_free(hc_sweep_row *rows, size_t count)
{
    if (!rows)
        return;
    for (size_t i = 0; i < count; i++)
        hc_sweep_row_clear(&rows[i]);
    free(rows);
}

/* The run row of run r (job_id 0: NULL, with the error). */
static int insert_run_row(hc_store *db, int64_t sweep_id, int64_t r,
                          int replicas, int64_t job_id, int error_code,
                          const char *error, hc_error *err)
{
    hc__query q;
    hc__q_open(&q, db, HC__STMT_SWEEP_RUN_INSERT, err);
    hc__q_i64(&q, ":sweep_id", sweep_id);
    hc__q_i64(&q, ":run", r);
    hc__q_i64(&q, ":point", r / replicas);
    hc__q_i64(&q, ":replica", r % replicas);
    if (job_id > 0)
        hc__q_i64(&q, ":job_id", job_id);
    else
        hc__q_null(&q, ":job_id");
    hc__q_i64(&q, ":error_code", error_code);
    hc__q_text(&q, ":error", error, "error");
    return hc__q_exec(&q, "insert sweep run");
}

/* The job of one run, inside the transaction; fills j->job_id and
 * j->outcome and, for a refusal, *code and msg (of HC_ERROR_MESSAGE_MAX). */
static int insert_run_job(hc_store *db, int64_t owner_id, size_t r,
                          hc_sweep_job_in *j, int64_t *queued,
                          hc_sweep_admit_fn admit, void *admit_ctx,
                          int *code, const char **msg, hc_error *refusal,
                          hc_error *err)
{
    j->job_id = 0;
    j->outcome = HC_SWEEP_RUN_REFUSED;
    if (!j->spec_json) {
        *code = j->error_code ? j->error_code : HC_EINTERNAL;
        *msg = j->error ? j->error : hc_server_status_message(*code);
        return HC_OK;
    }
    int rc;
    if (j->cache) {
        int64_t from = 0;
        if ((rc = hc_store_job_find_cached(db, j->spec_hash, &from, err)) != HC_OK)
            return rc;
        /* The source is a succeeded job read in this same transaction:
         * the copy cannot miss it. */
        if (from > 0) {
            rc = hc__job_insert_cached_tx(db, owner_id, j->name, j->spec_json,
                                          j->spec_hash, j->size, from,
                                          &j->job_id, err);
            if (rc == HC_OK)
                j->outcome = HC_SWEEP_RUN_CACHED;
            return rc;
        }
    }
    hc_error_clear(refusal);
    int arc = admit ? admit(admit_ctx, r, *queued, refusal) : HC_OK;
    if (arc != HC_OK) {
        *code = arc;
        *msg = refusal->message[0] ? refusal->message
                                   : hc_server_status_message(arc);
        return HC_OK;
    }
    rc = hc__job_insert_queued_tx(db, owner_id, j->name, j->spec_json,
                                  j->spec_hash, j->cache, j->size,
                                  j->predicted_bytes, &j->job_id, err);
    /* The key the same job alone gets (hc_pool_submit), in the same
     * transaction. */
    if (rc == HC_OK && j->canonical_key && j->canonical_key[0])
        rc = hc__job_canonical_set_tx(db, j->job_id, j->canonical_key, err);
    if (rc == HC_OK) {
        j->outcome = HC_SWEEP_RUN_QUEUED;
        (*queued)++;
    }
    return rc;
}

/* Inserts the sweep row, its jobs and its run rows in one transaction. */
int hc_store_sweep_insert(hc_store *db, int64_t owner_id, const char *name,
                          const char *request_json,
                          const char *expansion_json, int64_t n_points,
                          int replicas, hc_sweep_job_in *jobs,
                          hc_sweep_admit_fn admit, void *admit_ctx,
                          int64_t *id_out, hc_error *err)
{
    if (!name || !*name || strlen(name) >= HC_SWEEP_ROW_NAME_MAX)
        return hc_error_set(err, HC_EINVAL, "/name",
                            "/name: 1 to %d bytes", HC_SWEEP_ROW_NAME_MAX - 1);
    if (!request_json || !expansion_json || n_points < 1 || replicas < 1 ||
        !jobs)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "sweep insert: missing request, expansion or runs");
    int64_t n_runs = n_points * replicas;
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    int64_t queued = 0;
    if ((rc = hc__check_owner(db, owner_id, err)) != HC_OK ||
        (rc = hc_store_job_queued_count(db, owner_id, &queued, err)) != HC_OK)
        goto fail;
    hc__query q;
    hc__q_open(&q, db, HC__STMT_SWEEP_INSERT, err);
    hc__q_i64(&q, ":owner_id", owner_id);
    hc__q_text(&q, ":name", name, "/name");
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    hc__q_i64(&q, ":n_points", n_points);
    hc__q_i64(&q, ":n_runs", n_runs);
    hc__q_text(&q, ":request_json", request_json, "request_json");
    hc__q_text(&q, ":expansion_json", expansion_json, "expansion_json");
    if ((rc = hc__q_exec(&q, "insert sweep")) != HC_OK)
        goto fail;
    int64_t id = sqlite3_last_insert_rowid(db->db);

    hc_error refusal;
    for (int64_t r = 0; r < n_runs; r++) {
        int code = 0;
        const char *msg = NULL;
        if ((rc = insert_run_job(db, owner_id, (size_t)r, &jobs[r], &queued,
                                 admit, admit_ctx, &code, &msg, &refusal,
                                 err)) != HC_OK ||
            (rc = insert_run_row(db, id, r, replicas, jobs[r].job_id, code,
                                 msg, err)) != HC_OK)
            goto fail;
    }
    if ((rc = hc__commit(db, err)) != HC_OK)
        goto fail_outcomes;
    if (id_out)
        *id_out = id;
    return HC_OK;
fail:
    hc__rollback(db);
fail_outcomes:
    /* Nothing of the sweep exists: no outcome may claim a job. */
    for (int64_t r = 0; r < n_runs; r++) {
        jobs[r].job_id = 0;
        jobs[r].outcome = HC_SWEEP_RUN_REFUSED;
    }
    return rc;
}

/* Fills row from HC__SWEEP_COLUMNS (+ the two JSON texts when with_json). */
static int read_row(sqlite3_stmt *st, bool with_json, hc_sweep_row *row)
{
    memset(row, 0, sizeof *row);
    row->id = sqlite3_column_int64(st, 0);
    row->owner_id = sqlite3_column_int64(st, 1);
    const char *owner = (const char *)sqlite3_column_text(st, 2);
    snprintf(row->owner, sizeof row->owner, "%s", owner ? owner : "");
    const char *name = (const char *)sqlite3_column_text(st, 3);
    snprintf(row->name, sizeof row->name, "%s", name ? name : "");
    row->created_us = sqlite3_column_int64(st, 4);
    row->cancelled_us = sqlite3_column_int64(st, 5);
    row->n_points = sqlite3_column_int64(st, 6);
    row->n_runs = sqlite3_column_int64(st, 7);
    if (with_json) {
        int oom = 0;
        row->request_json = hc__column_strdup(st, 8, &oom);
        row->expansion_json = hc__column_strdup(st, 9, &oom);
        if (oom) {
            hc_sweep_row_clear(row);
            return HC_ENOMEM;
        }
    }
    return HC_OK;
}

/* Reads one sweep (with its JSON texts when asked); the caller clears *out. */
int hc_store_sweep_get(hc_store *db, int64_t id, bool with_json,
                       hc_sweep_row *out, hc_error *err)
{
    memset(out, 0, sizeof *out);
    hc__query q;
    int rc = hc__q_open_id(&q, db, with_json ? HC__STMT_SWEEP_GET_WITH_JSON
                                             : HC__STMT_SWEEP_GET,
                           ":id", id, err);
    if (rc != HC_OK)
        return rc;
    int step = sqlite3_step(q.st), status;
    if (step == SQLITE_ROW) {
        status = read_row(q.st, with_json, out);
        if (status == HC_ENOMEM)
            hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    } else if (step == SQLITE_DONE) {
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no sweep %lld",
                              (long long)id);
    } else {
        status = hc__sql_error(db, "read sweep", err);
    }
    sqlite3_reset(q.st);
    return status;
}

/* Reads a sweep's runs with their jobs' states; the caller frees *out. */
int hc_store_sweep_runs(hc_store *db, int64_t sweep_id,
                        hc_sweep_run_row **out, size_t *count, hc_error *err)
{
    *out = NULL;
    *count = 0;
    hc__query q;
    int status = hc__q_open_id(&q, db, HC__STMT_SWEEP_RUNS, ":sweep_id",
                               sweep_id, err);
    if (status != HC_OK)
        return status;
    sqlite3_stmt *st = q.st;
    size_t cap = 0, n = 0;
    hc_sweep_run_row *rows = NULL;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 64;
            hc_sweep_run_row *g = realloc(rows, nc * sizeof *g);
            if (!g) {
                status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
                break;
            }
            rows = g;
            cap = nc;
        }
        hc_sweep_run_row *r = &rows[n];
        memset(r, 0, sizeof *r);
        r->run = sqlite3_column_int64(st, 0);
        r->point = sqlite3_column_int64(st, 1);
        r->replica = sqlite3_column_int(st, 2);
        r->job_id = sqlite3_column_int64(st, 3);
        r->error_code = sqlite3_column_int(st, 4);
        int oom = 0;
        r->error = hc__column_strdup(st, 5, &oom);
        const char *state = (const char *)sqlite3_column_text(st, 6);
        r->job_state = state ? hc_job_state_from_name(state) : -1;
        r->fraction = sqlite3_column_double(st, 7);
        n++;
        if (oom) {
            status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            break;
        }
    }
    if (status == HC_OK && rc != SQLITE_DONE)
        status = hc__sql_error(db, "read sweep runs", err);
    sqlite3_reset(st);
    if (status != HC_OK) {
        hc_sweep_runs_free(rows, n);
        return status;
    }
    *out = rows;
    *count = n;
    return HC_OK;
}

/* Reads a page of sweeps newest first; the caller frees *out. */
int hc_store_sweep_list(hc_store *db, int64_t owner_id, size_t limit,
                        int64_t cursor, hc_sweep_row **out, size_t *count,
                        int64_t *next_cursor, hc_error *err)
{
    *out = NULL;
    *count = 0;
    *next_cursor = 0;
    if (limit == 0)
        limit = 50;
    if (limit > 200)
        return hc_error_set(err, HC_EINVAL, "limit", "limit: 1 to 200");
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_SWEEP_LIST, err);
    hc__q_i64(&q, ":owner_id", owner_id);
    hc__q_i64(&q, ":cursor", cursor);
    /* One more than asked tells whether another page follows. */
    hc__q_i64(&q, ":limit", (int64_t)limit + 1);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    hc_sweep_row *rows = calloc(limit + 1, sizeof *rows);
    if (!rows) {
        sqlite3_reset(q.st);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    size_t n = 0;
    int step;
    while ((step = sqlite3_step(q.st)) == SQLITE_ROW && n < limit + 1)
        read_row(q.st, false, &rows[n++]);
    int status = step == SQLITE_DONE || step == SQLITE_ROW
                     ? HC_OK
                     : hc__sql_error(db, "list sweeps", err);
    sqlite3_reset(q.st);
    if (status != HC_OK) {
        hc_sweep_list_free(rows, n);
        return status;
    }
    if (n > limit) {
        n = limit;
        *next_cursor = rows[limit - 1].id;
        hc_sweep_row_clear(&rows[limit]);
    }
    *out = rows;
    *count = n;
    return HC_OK;
}

/* Records the first cancel time of a sweep, in one transaction. */
int hc_store_sweep_mark_cancelled(hc_store *db, int64_t id, hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_SWEEP_MARK_CANCELLED, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":id", id);
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    if ((rc = hc__q_exec(&q, "cancel sweep")) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no sweep %lld",
                          (long long)id);
        goto fail;
    }
    return hc__commit(db, err);
fail:
    hc__rollback(db);
    return rc;
}
