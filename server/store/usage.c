/* hertzchain — storage accounting per user, quotas, deletion of jobs and
 * sweeps, pruning and the return of freed pages.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * jobs.stored_bytes is kept exact by the triggers of migration 4 in the
 * transaction of every write, so the sums here are the truth without
 * scanning BLOBs.  Deletion is one transaction per job (or per sweep): a
 * failure leaves everything as it was.
 *
 * Cache hits of a deleted job keep their results: a cache hit reads its
 * streams and curves through cached_from, so before its source goes, the
 * oldest hit inherits the source's rows (chunks, streams, curves and an
 * ensemble's replicas move to it; the triggers move their bytes to its owner's account) and the other
 * hits point at the heir.  No user ever loses data by another's delete.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/grow.h"
#include "store/store_internal.h"

int hc_store_user_usage(hc_store *db, int64_t user_id, hc_user_usage *out,
                        hc_error *err)
{
    memset(out, 0, sizeof *out);
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_USER_USAGE, ":user_id", user_id,
                           err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    int step = sqlite3_step(st);
    if (step != SQLITE_ROW) {
        rc = hc__sql_error(db, "read usage", err);
        sqlite3_reset(st);
        return rc;
    }
    out->stored_bytes = sqlite3_column_int64(st, 0);
    out->reserved_bytes = sqlite3_column_int64(st, 1);
    out->cpu_seconds = sqlite3_column_double(st, 2);
    out->queued = sqlite3_column_int64(st, 3);
    out->running = sqlite3_column_int64(st, 4);
    out->jobs = sqlite3_column_int64(st, 5);
    out->quota_bytes = sqlite3_column_type(st, 6) == SQLITE_NULL
                           ? -1 : sqlite3_column_int64(st, 6);
    bool exists = sqlite3_column_int64(st, 7) > 0;
    sqlite3_reset(st);
    if (!exists)
        return hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                            "no user with id %lld", (long long)user_id);
    return HC_OK;
}

int hc_store_total_bytes(hc_store *db, int64_t *bytes, hc_error *err)
{
    hc__query q;
    *bytes = 0;
    int rc = hc__q_open(&q, db, HC__STMT_TOTAL_BYTES, err);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    bool found;
    if ((rc = hc__q_scalar_i64(&q, "read usage", bytes, &found)) != HC_OK)
        return rc;
    /* An aggregate always has its row. */
    return found ? HC_OK : hc__sql_error(db, "read usage", err);
}

int hc_store_user_set_quota(hc_store *db, const char *name,
                            int64_t quota_bytes, hc_error *err)
{
    if (quota_bytes < -1)
        return hc_error_set(err, HC_EINVAL, "/storage_quota_bytes",
                            "/storage_quota_bytes: must be >= 0 (or -1 for "
                            "the daemon's default), got %lld",
                            (long long)quota_bytes);
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_USER_SET_QUOTA, err);
    if (rc != HC_OK)
        return rc;
    hc__q_text(&q, ":name", name ? name : "", "/name");
    if (quota_bytes < 0)
        hc__q_null(&q, ":quota_bytes");
    else
        hc__q_i64(&q, ":quota_bytes", quota_bytes);
    if ((rc = hc__q_exec(&q, "set quota")) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, "/name",
                          "no user named '%s'", name ? name : "");
        goto fail;
    }
    return hc__commit(db, err);
fail:
    hc__rollback(db);
    return rc;
}

int hc_store_job_set_predicted(hc_store *db, int64_t id, int64_t bytes,
                               hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__job_set_predicted_tx(db, id, bytes, err)) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_job_add_cpu(hc_store *db, int64_t id, double seconds,
                         hc_error *err)
{
    if (!(seconds > 0))
        return HC_OK;
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_ADD_CPU, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":id", id);
    hc__q_f64(&q, ":seconds", seconds);
    if ((rc = hc__q_exec(&q, "update job")) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

/* ------------------------------------------------------------------ */
/* Deletion                                                             */

/* Run statement id binding name = a and, when heir > 0, :heir_id = heir;
 * HC_OK or the SQL error. */
static int exec_id(hc_store *db, hc__stmt_id id, const char *name, int64_t a,
                   int64_t heir, const char *context, hc_error *err)
{
    hc__query q;
    hc__q_open(&q, db, id, err);
    hc__q_i64(&q, name, a);
    if (heir > 0)
        hc__q_i64(&q, ":heir_id", heir);
    return hc__q_exec(&q, context);
}

/* One integer of a one-row query keyed by name = v: *out (0 for NULL) and
 * whether a row came. */
static int one_int(hc_store *db, hc__stmt_id id, const char *name, int64_t v,
                   const char *context, int64_t *out, bool *row,
                   hc_error *err)
{
    hc__query q;
    *out = 0;
    *row = false;
    int rc = hc__q_open_id(&q, db, id, name, v, err);
    if (rc != HC_OK)
        return rc;
    int step = sqlite3_step(q.st);
    if (step == SQLITE_ROW) {
        *row = true;
        *out = sqlite3_column_int64(q.st, 0);
    }
    sqlite3_reset(q.st);
    return step == SQLITE_ROW || step == SQLITE_DONE
               ? HC_OK : hc__sql_error(db, context, err);
}

/* Inside a transaction: delete one job that is in a final state, after
 * handing its data to its oldest cache hit (see the head comment).
 * HC_STORE_ENOTFOUND, HC_STORE_ECONFLICT when it is queued or running. */
static int delete_job_locked(hc_store *db, int64_t id, hc_error *err)
{
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_STATE, ":id", id, err);
    if (rc != HC_OK)
        return rc;
    int step = sqlite3_step(q.st);
    int state = step == SQLITE_ROW
                    ? hc_job_state_from_name(
                          (const char *)sqlite3_column_text(q.st, 0))
                    : -1;
    sqlite3_reset(q.st);
    if (step != SQLITE_ROW && step != SQLITE_DONE)
        return hc__sql_error(db, "read job", err);
    if (step == SQLITE_DONE)
        return hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                            (long long)id);
    if (!hc_job_state_final(state))
        return hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                            "job %lld is %s: cancel it before deleting it",
                            (long long)id, hc_job_state_name(state));
    int64_t heir;
    bool row;
    if ((rc = one_int(db, HC__STMT_JOB_HEIR, ":id", id, "find cache hits",
                      &heir, &row, err)) != HC_OK)
        return rc;
    if (heir > 0) {
        static const hc__stmt_id moves[] = {
            HC__STMT_STREAMS_COPY, HC__STMT_CHUNKS_MOVE, HC__STMT_CURVES_MOVE,
            HC__STMT_REPLICAS_MOVE, HC__STMT_JOB_HEIR_SOURCE, HC__STMT_JOB_REPOINT};
        for (size_t i = 0; i < sizeof moves / sizeof moves[0]; i++)
            if ((rc = exec_id(db, moves[i], ":id", id, heir,
                              "move to the oldest cache hit", err)))
                return rc;
    }
    hc__q_open(&q, db, HC__STMT_SWEEP_RUNS_UNLINK, err);
    hc__q_i64(&q, ":id", id);
    hc__q_i64(&q, ":error_code", HC_STORE_ENOTFOUND);
    if ((rc = hc__q_exec(&q, "unlink sweep run")))
        return rc;
    static const struct {
        hc__stmt_id id;
        const char *name;
    } deletes[] = {
        {HC__STMT_JOB_CHECKPOINT_DELETE, ":job_id"},
        {HC__STMT_CHUNKS_DELETE, ":job_id"},
        {HC__STMT_CURVES_DELETE, ":job_id"},
        {HC__STMT_STREAMS_DELETE, ":job_id"},
        {HC__STMT_JOB_DELETE, ":id"},
    };
    for (size_t i = 0; i < sizeof deletes / sizeof deletes[0]; i++)
        if ((rc = exec_id(db, deletes[i].id, deletes[i].name, id, 0,
                          "delete job", err)))
            return rc;
    return HC_OK;
}

int hc_store_job_delete(hc_store *db, int64_t id, hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = delete_job_locked(db, id, err)) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

/* The ids of the rows of a one-column query keyed by name = v, in its
 * order: *ids malloc'ed (the caller frees it, also after a failure). */
static int list_ids(hc_store *db, hc__stmt_id id, const char *name, int64_t v,
                    const char *context, int64_t **ids, size_t *count,
                    hc_error *err)
{
    *ids = NULL;
    *count = 0;
    hc__query q;
    int rc = hc__q_open_id(&q, db, id, name, v, err);
    if (rc != HC_OK)
        return rc;
    size_t cap = 0;
    int step, oom = 0;
    while ((step = sqlite3_step(q.st)) == SQLITE_ROW) {
        if (*count == cap) {
            int64_t *g = hc__grow(*ids, &cap, sizeof *g, 64);
            if (!g) {
                oom = 1;
                break;
            }
            *ids = g;
        }
        (*ids)[(*count)++] = sqlite3_column_int64(q.st, 0);
    }
    /* On failure *ids stays the caller's to free. */
    return hc__q_rows_end(&q, step, oom, context);
}

int hc_store_sweep_delete(hc_store *db, int64_t sweep_id, hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    int64_t n, *ids = NULL;
    size_t count = 0;
    bool row;
    if ((rc = one_int(db, HC__STMT_SWEEP_EXISTS, ":id", sweep_id,
                      "read sweep", &n, &row, err)) != HC_OK)
        goto fail;
    if (n == 0) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no sweep %lld",
                          (long long)sweep_id);
        goto fail;
    }
    /* The run ids first (deleting a job rewrites sweep_runs). */
    if ((rc = list_ids(db, HC__STMT_SWEEP_JOB_IDS, ":sweep_id", sweep_id,
                       "read sweep runs", &ids, &count, err)) != HC_OK)
        goto fail;
    for (size_t i = 0; i < count && rc == HC_OK; i++) {
        rc = delete_job_locked(db, ids[i], err);
        /* A run's job already deleted on its own is gone: fine. */
        if (rc == HC_STORE_ENOTFOUND)
            rc = HC_OK;
    }
    if (rc != HC_OK ||
        (rc = exec_id(db, HC__STMT_SWEEP_RUNS_DELETE, ":sweep_id", sweep_id, 0,
                      "delete sweep", err)) ||
        (rc = exec_id(db, HC__STMT_SWEEP_DELETE, ":id", sweep_id, 0,
                      "delete sweep", err)))
        goto fail;
    free(ids);
    return hc__commit(db, err);
fail:
    free(ids);
    hc__rollback(db);
    return rc;
}

int hc_store_job_ids_to_prune(hc_store *db, int64_t finished_before_us,
                              unsigned state_mask, int64_t **ids,
                              size_t *count, hc_error *err)
{
    *ids = NULL;
    *count = 0;
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOBS_TO_PRUNE, ":before_us",
                           finished_before_us, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    size_t cap = 0;
    int step, oom = 0;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        int state = hc_job_state_from_name((const char *)sqlite3_column_text(st, 1));
        if (state < 0 || !(state_mask & (1u << (unsigned)state)))
            continue;
        if (*count == cap) {
            int64_t *g = hc__grow(*ids, &cap, sizeof *g, 256);
            if (!g) {
                oom = 1;
                break;
            }
            *ids = g;
        }
        (*ids)[(*count)++] = sqlite3_column_int64(st, 0);
    }
    if ((rc = hc__q_rows_end(&q, step, oom, "list jobs to prune")) != HC_OK) {
        free(*ids);
        *ids = NULL;
        *count = 0;
    }
    return rc;
}

/* ------------------------------------------------------------------ */
/* Freed pages                                                          */

/* The value of a one-row integer PRAGMA. */
static int pragma_int(hc_store *db, const char *sql, int64_t *v,
                      hc_error *err)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db->db, sql, -1, &st, NULL) != SQLITE_OK)
        return hc__sql_error(db, sql, err);
    int step;
    *v = 0;
    while ((step = sqlite3_step(st)) == SQLITE_ROW)
        *v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return step == SQLITE_DONE ? HC_OK : hc__sql_error(db, sql, err);
}

int hc_store_vacuum_setup(hc_store *db, bool *vacuumed, hc_error *err)
{
    int64_t mode = 0;
    *vacuumed = false;
    int rc = pragma_int(db, "PRAGMA auto_vacuum", &mode, err);
    if (rc != HC_OK || mode == 2)
        return rc;
    /* A database made before migration 4 (or by an old sqlite3 shell)
     * has auto_vacuum NONE; the mode only changes with a VACUUM, which
     * rewrites the file once (it needs as much free space as the file). */
    int64_t dummy;
    if ((rc = pragma_int(db, "PRAGMA auto_vacuum = INCREMENTAL", &dummy, err)))
        return rc;
    if (sqlite3_exec(db->db, "VACUUM", NULL, NULL, NULL) != SQLITE_OK)
        return hc__sql_error(db, "VACUUM (switching to incremental auto-vacuum)",
                             err);
    if ((rc = pragma_int(db, "PRAGMA auto_vacuum", &mode, err)))
        return rc;
    if (mode != 2)
        return hc_error_set(err, HC_EIO, NULL,
                            "the database did not switch to incremental "
                            "auto-vacuum (mode %lld)", (long long)mode);
    *vacuumed = true;
    return HC_OK;
}

int hc_store_reclaim(hc_store *db, int64_t *freed_pages, hc_error *err)
{
    int64_t before = 0, after = 0;
    int rc = pragma_int(db, "PRAGMA freelist_count", &before, err);
    if (rc == HC_OK)
        rc = pragma_int(db, "PRAGMA incremental_vacuum", &after, err);
    if (rc == HC_OK)
        rc = pragma_int(db, "PRAGMA freelist_count", &after, err);
    if (freed_pages)
        *freed_pages = rc == HC_OK ? before - after : 0;
    return rc;
}
