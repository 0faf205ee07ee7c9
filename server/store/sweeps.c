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

/* Inserts the sweep row and its run rows in one transaction. */
int hc_store_sweep_insert(hc_store *db, int64_t owner_id, const char *name,
                          const char *request_json,
                          const char *expansion_json, int64_t n_points,
                          int replicas, int64_t *id_out, hc_error *err)
{
    if (!name || !*name || strlen(name) >= HC_SWEEP_ROW_NAME_MAX)
        return hc_error_set(err, HC_EINVAL, "/name",
                            "/name: 1 to %d bytes", HC_SWEEP_ROW_NAME_MAX - 1);
    if (!request_json || !expansion_json || n_points < 1 || replicas < 1)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "sweep insert: missing request or expansion");
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    hc_user user;
    if ((rc = hc_store_user_get_by_id(db, owner_id, &user, err)) != HC_OK)
        goto fail;
    if (user.revoked) {
        rc = hc_error_set(err, HC_STORE_ECONFLICT, NULL, "user '%s' is revoked",
                          user.name);
        goto fail;
    }
    sqlite3_stmt *st = prepare(
        db,
        "INSERT INTO sweeps(owner_id, name, created_us, n_points, n_runs,"
        " request_json, expansion_json) VALUES (?, ?, ?, ?, ?, ?, ?)",
        err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    int64_t n_runs = n_points * replicas;
    sqlite3_bind_int64(st, 1, owner_id);
    sqlite3_bind_text(st, 2, name, -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(st, 3, hc_store_now_us());
    sqlite3_bind_int64(st, 4, n_points);
    sqlite3_bind_int64(st, 5, n_runs);
    sqlite3_bind_text(st, 6, request_json, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 7, expansion_json, -1, SQLITE_TRANSIENT);
    if ((rc = exec_once(db, st, "insert sweep", err)) != HC_OK)
        goto fail;
    int64_t id = sqlite3_last_insert_rowid(db->db);

    st = prepare(db,
                 "INSERT INTO sweep_runs(sweep_id, run, point, replica)"
                 " VALUES (?, ?, ?, ?)",
                 err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    for (int64_t r = 0; r < n_runs; r++) {
        sqlite3_reset(st);
        sqlite3_bind_int64(st, 1, id);
        sqlite3_bind_int64(st, 2, r);
        sqlite3_bind_int64(st, 3, r / replicas);
        sqlite3_bind_int64(st, 4, r % replicas);
        if (sqlite3_step(st) != SQLITE_DONE) {
            rc = hc__sql_error(db, "insert sweep run", err);
            sqlite3_finalize(st);
            goto fail;
        }
    }
    sqlite3_finalize(st);
    if ((rc = hc__commit(db, err)) != HC_OK)
        return rc;
    if (id_out)
        *id_out = id;
    return HC_OK;
fail:
    hc__rollback(db);
    return rc;
}

/* Records a run's job id or the refusal of its submission. */
int hc_store_sweep_run_set(hc_store *db, int64_t sweep_id, int64_t run,
                           int64_t job_id, int error_code, const char *error,
                           hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = prepare(
        db,
        "UPDATE sweep_runs SET job_id = ?3, error_code = ?4, error = ?5"
        " WHERE sweep_id = ?1 AND run = ?2",
        err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, sweep_id);
    sqlite3_bind_int64(st, 2, run);
    if (job_id > 0)
        sqlite3_bind_int64(st, 3, job_id);
    else
        sqlite3_bind_null(st, 3);
    sqlite3_bind_int(st, 4, error_code);
    if (error)
        sqlite3_bind_text(st, 5, error, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, 5);
    if ((rc = exec_once(db, st, "set sweep run", err)) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                          "sweep %lld has no run %lld", (long long)sweep_id,
                          (long long)run);
        goto fail;
    }
    return hc__commit(db, err);
fail:
    hc__rollback(db);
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
