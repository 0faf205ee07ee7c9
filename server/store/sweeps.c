/* hertzchain — sweeps and their runs in the store (see sweeps.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Every write is one BEGIN IMMEDIATE transaction (hc__begin), so a sweep
 * and all its run rows appear together or not at all.
 */
#include "store/sweeps.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/store_internal.h"

/* Prepare a statement for one call; NULL with err filled. */
static sqlite3_stmt *prepare(hc_store *db, const char *sql, hc_error *err)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db->db, sql, -1, &st, NULL) != SQLITE_OK) {
        hc__sql_error(db, "prepare", err);
        sqlite3_finalize(st);
        return NULL;
    }
    return st;
}

/* Step a statement that returns no rows, then finalize it. */
static int exec_once(hc_store *db, sqlite3_stmt *st, const char *context,
                     hc_error *err)
{
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW)
        ;
    int status = rc == SQLITE_DONE ? HC_OK : hc__sql_error(db, context, err);
    sqlite3_finalize(st);
    return status;
}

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

/* Binds and steps the run row of run r (job_id 0: NULL, with the error). */
static int insert_run_row(hc_store *db, sqlite3_stmt *st, int64_t sweep_id,
                          int64_t r, int replicas, int64_t job_id,
                          int error_code, const char *error, hc_error *err)
{
    sqlite3_reset(st);
    int brc = sqlite3_bind_int64(st, 1, sweep_id);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 2, r);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 3, r / replicas);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 4, r % replicas);
    if (brc == SQLITE_OK)
        brc = job_id > 0 ? sqlite3_bind_int64(st, 5, job_id)
                         : sqlite3_bind_null(st, 5);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int(st, 6, error_code);
    if (brc != SQLITE_OK)
        return hc__sql_error(db, "bind sweep run", err);
    int rc = hc__bind_text(db, st, 7, error, "error", err);
    if (rc != HC_OK)
        return rc;
    if (sqlite3_step(st) != SQLITE_DONE)
        return hc__sql_error(db, "insert sweep run", err);
    return HC_OK;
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
                                  j->spec_hash, j->cache, j->size, &j->job_id,
                                  err);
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
    sqlite3_stmt *st = NULL;
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    int64_t queued = 0;
    if ((rc = hc__check_owner(db, owner_id, err)) != HC_OK ||
        (rc = hc_store_job_queued_count(db, owner_id, &queued, err)) != HC_OK)
        goto fail;
    if (!(st = prepare(db,
                       "INSERT INTO sweeps(owner_id, name, created_us,"
                       " n_points, n_runs, request_json, expansion_json)"
                       " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                       err))) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    int brc = sqlite3_bind_int64(st, 1, owner_id);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 3, hc_store_now_us());
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 4, n_points);
    if (brc == SQLITE_OK)
        brc = sqlite3_bind_int64(st, 5, n_runs);
    if (brc != SQLITE_OK) {
        rc = hc__sql_error(db, "bind sweep", err);
        goto fail;
    }
    if ((rc = hc__bind_text(db, st, 2, name, "/name", err)) != HC_OK ||
        (rc = hc__bind_text(db, st, 6, request_json, "request_json", err)) != HC_OK ||
        (rc = hc__bind_text(db, st, 7, expansion_json, "expansion_json", err)) != HC_OK)
        goto fail;
    rc = exec_once(db, st, "insert sweep", err);
    st = NULL;
    if (rc != HC_OK)
        goto fail;
    int64_t id = sqlite3_last_insert_rowid(db->db);

    if (!(st = prepare(db,
                       "INSERT INTO sweep_runs(sweep_id, run, point, replica,"
                       " job_id, error_code, error)"
                       " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                       err))) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    hc_error refusal;
    for (int64_t r = 0; r < n_runs; r++) {
        int code = 0;
        const char *msg = NULL;
        if ((rc = insert_run_job(db, owner_id, (size_t)r, &jobs[r], &queued,
                                 admit, admit_ctx, &code, &msg, &refusal,
                                 err)) != HC_OK ||
            (rc = insert_run_row(db, st, id, r, replicas, jobs[r].job_id, code,
                                 msg, err)) != HC_OK)
            goto fail;
    }
    sqlite3_finalize(st);
    st = NULL;
    if ((rc = hc__commit(db, err)) != HC_OK)
        goto fail_outcomes;
    if (id_out)
        *id_out = id;
    return HC_OK;
fail:
    sqlite3_finalize(st);
    hc__rollback(db);
fail_outcomes:
    /* Nothing of the sweep exists: no outcome may claim a job. */
    for (int64_t r = 0; r < n_runs; r++) {
        jobs[r].job_id = 0;
        jobs[r].outcome = HC_SWEEP_RUN_REFUSED;
    }
    return rc;
}

#define SWEEP_COLUMNS                                                         \
    "s.id, s.owner_id, u.name, s.name, s.created_us, s.cancelled_us,"         \
    " s.n_points, s.n_runs"

/* Fills row from the SWEEP_COLUMNS (+ the two JSON texts when with_json). */
static int read_row(sqlite3_stmt *st, bool with_json, hc_sweep_row *row)
{
    memset(row, 0, sizeof *row);
    row->id = sqlite3_column_int64(st, 0);
    row->owner_id = sqlite3_column_int64(st, 1);
    snprintf(row->owner, sizeof row->owner, "%s",
             (const char *)sqlite3_column_text(st, 2));
    snprintf(row->name, sizeof row->name, "%s",
             (const char *)sqlite3_column_text(st, 3));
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
    sqlite3_stmt *st = prepare(
        db,
        with_json ? "SELECT " SWEEP_COLUMNS ", s.request_json, s.expansion_json"
                    " FROM sweeps s JOIN users u ON u.id = s.owner_id"
                    " WHERE s.id = ?"
                  : "SELECT " SWEEP_COLUMNS
                    " FROM sweeps s JOIN users u ON u.id = s.owner_id"
                    " WHERE s.id = ?",
        err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, id);
    int rc = sqlite3_step(st), status;
    if (rc == SQLITE_ROW) {
        status = read_row(st, with_json, out);
        if (status == HC_ENOMEM)
            hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    } else if (rc == SQLITE_DONE) {
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no sweep %lld",
                              (long long)id);
    } else {
        status = hc__sql_error(db, "read sweep", err);
    }
    sqlite3_finalize(st);
    return status;
}

/* Reads a sweep's runs with their jobs' states; the caller frees *out. */
int hc_store_sweep_runs(hc_store *db, int64_t sweep_id,
                        hc_sweep_run_row **out, size_t *count, hc_error *err)
{
    *out = NULL;
    *count = 0;
    sqlite3_stmt *st = prepare(
        db,
        "SELECT r.run, r.point, r.replica, r.job_id,"
        " CASE WHEN r.job_id IS NULL THEN r.error_code ELSE j.error_code END,"
        " CASE WHEN r.job_id IS NULL THEN r.error ELSE j.error END,"
        " j.state, j.fraction"
        " FROM sweep_runs r LEFT JOIN jobs j ON j.id = r.job_id"
        " WHERE r.sweep_id = ? ORDER BY r.run",
        err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, sweep_id);
    size_t cap = 0, n = 0;
    hc_sweep_run_row *rows = NULL;
    int rc, status = HC_OK;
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
    sqlite3_finalize(st);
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
    sqlite3_stmt *st = prepare(
        db,
        "SELECT " SWEEP_COLUMNS " FROM sweeps s JOIN users u ON u.id = s.owner_id"
        " WHERE (?1 = 0 OR s.owner_id = ?1) AND (?2 = 0 OR s.id < ?2)"
        " ORDER BY s.id DESC LIMIT ?3",
        err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, owner_id);
    sqlite3_bind_int64(st, 2, cursor);
    /* One more than asked tells whether another page follows. */
    sqlite3_bind_int64(st, 3, (int64_t)limit + 1);
    hc_sweep_row *rows = calloc(limit + 1, sizeof *rows);
    if (!rows) {
        sqlite3_finalize(st);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    size_t n = 0;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW && n < limit + 1)
        read_row(st, false, &rows[n++]);
    int status = rc == SQLITE_DONE || rc == SQLITE_ROW
                     ? HC_OK
                     : hc__sql_error(db, "list sweeps", err);
    sqlite3_finalize(st);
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
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = prepare(
        db,
        "UPDATE sweeps SET cancelled_us = coalesce(cancelled_us, ?2)"
        " WHERE id = ?1",
        err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_int64(st, 2, hc_store_now_us());
    if ((rc = exec_once(db, st, "cancel sweep", err)) != HC_OK)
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
