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
 * oldest hit inherits the source's rows (chunks, streams, curves move to
 * it; the triggers move their bytes to its owner's account) and the other
 * hits point at the heir.  No user ever loses data by another's delete.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/store_internal.h"

int hc_store_user_usage(hc_store *db, int64_t user_id, hc_user_usage *out,
                        hc_error *err)
{
    static const char sql[] =
        "SELECT coalesce(sum(stored_bytes), 0),"
        " coalesce(sum(CASE WHEN state IN ('queued', 'running')"
        "   AND predicted_bytes > stored_bytes"
        "   THEN predicted_bytes - stored_bytes ELSE 0 END), 0),"
        " coalesce(sum(cpu_seconds), 0),"
        " coalesce(sum(state = 'queued'), 0), coalesce(sum(state = 'running'), 0),"
        " count(*),"
        " (SELECT storage_quota_bytes FROM users WHERE id = ?1),"
        " (SELECT count(*) FROM users WHERE id = ?1)"
        " FROM jobs WHERE owner_id = ?1";
    memset(out, 0, sizeof *out);
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, user_id);
    int step = sqlite3_step(st);
    if (step != SQLITE_ROW) {
        int rc = hc__sql_error(db, "read usage", err);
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
    static const char sql[] = "SELECT coalesce(sum(stored_bytes), 0) FROM jobs";
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    int step = sqlite3_step(st);
    *bytes = step == SQLITE_ROW ? sqlite3_column_int64(st, 0) : 0;
    sqlite3_reset(st);
    return step == SQLITE_ROW ? HC_OK : hc__sql_error(db, "read usage", err);
}

int hc_store_user_set_quota(hc_store *db, const char *name,
                            int64_t quota_bytes, hc_error *err)
{
    static const char sql[] =
        "UPDATE users SET storage_quota_bytes = ?2 WHERE name = ?1";
    if (quota_bytes < -1)
        return hc_error_set(err, HC_EINVAL, "/storage_quota_bytes",
                            "/storage_quota_bytes: must be >= 0 (or -1 for "
                            "the daemon's default), got %lld",
                            (long long)quota_bytes);
    sqlite3_stmt *st;
    int rc = hc__begin_stmt(db, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__bind_text(db, st, 1, name ? name : "", "/name", err)) != HC_OK)
        goto fail;
    if (quota_bytes < 0)
        sqlite3_bind_null(st, 2);
    else
        sqlite3_bind_int64(st, 2, quota_bytes);
    if ((rc = hc__exec_stmt(db, st, "set quota", err)) != HC_OK)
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

/* One UPDATE of a job's column in its own transaction. */
static int job_update(hc_store *db, const char *sql, int64_t id, double v,
                      hc_error *err)
{
    sqlite3_stmt *st;
    int rc = hc__begin_stmt(db, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_double(st, 2, v);
    if ((rc = hc__exec_stmt(db, st, "update job", err)) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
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
    static const char sql[] =
        "UPDATE jobs SET cpu_seconds = cpu_seconds + ?2 WHERE id = ?1";
    if (!(seconds > 0))
        return HC_OK;
    return job_update(db, sql, id, seconds, err);
}

/* ------------------------------------------------------------------ */
/* Deletion                                                             */

/* Run a statement binding ?1 = a and, when it has one, ?2 = b; HC_OK or
 * the SQL error. */
static int exec2(hc_store *db, const char *sql, int64_t a, int64_t b,
                 const char *context, hc_error *err)
{
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, a);
    if (sqlite3_bind_parameter_count(st) >= 2)
        sqlite3_bind_int64(st, 2, b);
    return hc__exec_stmt(db, st, context, err);
}

/* Inside a transaction: delete one job that is in a final state, after
 * handing its data to its oldest cache hit (see the head comment).
 * HC_STORE_ENOTFOUND, HC_STORE_ECONFLICT when it is queued or running. */
static int delete_job_locked(hc_store *db, int64_t id, hc_error *err)
{
    static const char sql_state[] = "SELECT state FROM jobs WHERE id = ?";
    static const char sql_heir[] =
        "SELECT min(id) FROM jobs WHERE cached_from = ?";
    static const char sql_copy_streams[] =
        "INSERT INTO streams(job_id, stream, ncols, columns)"
        " SELECT ?2, stream, ncols, columns FROM streams WHERE job_id = ?1";
    static const char sql_move_chunks[] =
        "UPDATE chunks SET job_id = ?2 WHERE job_id = ?1";
    static const char sql_move_curves[] =
        "UPDATE curves SET job_id = ?2 WHERE job_id = ?1";
    static const char sql_heir_source[] =
        "UPDATE jobs SET cached_from = NULL WHERE id = ?2 AND cached_from = ?1";
    static const char sql_repoint[] =
        "UPDATE jobs SET cached_from = ?2 WHERE cached_from = ?1";
    static const char sql_runs[] =
        "UPDATE sweep_runs SET job_id = NULL, error_code = ?2,"
        " error = 'the job was deleted' WHERE job_id = ?1";
    static const char *const sql_delete[] = {
        "DELETE FROM checkpoints WHERE job_id = ?1",
        "DELETE FROM chunks WHERE job_id = ?1",
        "DELETE FROM curves WHERE job_id = ?1",
        "DELETE FROM streams WHERE job_id = ?1",
        "DELETE FROM jobs WHERE id = ?1",
    };
    sqlite3_stmt *st = hc__stmt(db, sql_state, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, id);
    int step = sqlite3_step(st);
    int state = step == SQLITE_ROW
                    ? hc_job_state_from_name((const char *)sqlite3_column_text(st, 0))
                    : -1;
    sqlite3_reset(st);
    if (step != SQLITE_ROW && step != SQLITE_DONE)
        return hc__sql_error(db, "read job", err);
    if (step == SQLITE_DONE)
        return hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                            (long long)id);
    if (!hc_job_state_final(state))
        return hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                            "job %lld is %s: cancel it before deleting it",
                            (long long)id, hc_job_state_name(state));
    st = hc__stmt(db, sql_heir, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, id);
    step = sqlite3_step(st);
    int64_t heir = step == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL
                       ? sqlite3_column_int64(st, 0) : 0;
    sqlite3_reset(st);
    if (step != SQLITE_ROW)
        return hc__sql_error(db, "find cache hits", err);
    int rc = HC_OK;
    if (heir > 0) {
        if ((rc = exec2(db, sql_copy_streams, id, heir, "move streams", err)) ||
            (rc = exec2(db, sql_move_chunks, id, heir, "move chunks", err)) ||
            (rc = exec2(db, sql_move_curves, id, heir, "move curves", err)) ||
            (rc = exec2(db, sql_heir_source, id, heir, "move cache", err)) ||
            (rc = exec2(db, sql_repoint, id, heir, "move cache", err)))
            return rc;
    }
    if ((rc = exec2(db, sql_runs, id, HC_STORE_ENOTFOUND, "unlink sweep run",
                    err)))
        return rc;
    for (size_t i = 0; i < sizeof sql_delete / sizeof sql_delete[0]; i++)
        if ((rc = exec2(db, sql_delete[i], id, 0, "delete job", err)))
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

int hc_store_sweep_delete(hc_store *db, int64_t sweep_id, hc_error *err)
{
    static const char sql_exists[] = "SELECT count(*) FROM sweeps WHERE id = ?";
    static const char sql_jobs[] =
        "SELECT job_id FROM sweep_runs WHERE sweep_id = ? AND job_id IS NOT NULL"
        " ORDER BY run";
    static const char sql_runs[] = "DELETE FROM sweep_runs WHERE sweep_id = ?1";
    static const char sql_sweep[] = "DELETE FROM sweeps WHERE id = ?1";
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = hc__stmt(db, sql_exists, err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, sweep_id);
    int step = sqlite3_step(st);
    int64_t n = step == SQLITE_ROW ? sqlite3_column_int64(st, 0) : 0;
    sqlite3_reset(st);
    if (step != SQLITE_ROW) {
        rc = hc__sql_error(db, "read sweep", err);
        goto fail;
    }
    if (n == 0) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no sweep %lld",
                          (long long)sweep_id);
        goto fail;
    }
    /* The run ids first (deleting a job rewrites sweep_runs). */
    int64_t *ids = NULL;
    size_t count = 0, cap = 0;
    st = hc__stmt(db, sql_jobs, err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, sweep_id);
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        if (count == cap) {
            size_t nc = cap ? 2 * cap : 64;
            int64_t *g = realloc(ids, nc * sizeof *g);
            if (!g) {
                sqlite3_reset(st);
                free(ids);
                rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
                goto fail;
            }
            ids = g;
            cap = nc;
        }
        ids[count++] = sqlite3_column_int64(st, 0);
    }
    sqlite3_reset(st);
    if (step != SQLITE_DONE) {
        free(ids);
        rc = hc__sql_error(db, "read sweep runs", err);
        goto fail;
    }
    for (size_t i = 0; i < count && rc == HC_OK; i++) {
        rc = delete_job_locked(db, ids[i], err);
        /* A run's job already deleted on its own is gone: fine. */
        if (rc == HC_STORE_ENOTFOUND)
            rc = HC_OK;
    }
    free(ids);
    if (rc != HC_OK ||
        (rc = exec2(db, sql_runs, sweep_id, 0, "delete sweep", err)) ||
        (rc = exec2(db, sql_sweep, sweep_id, 0, "delete sweep", err)))
        goto fail;
    return hc__commit(db, err);
fail:
    hc__rollback(db);
    return rc;
}

int hc_store_job_ids_to_prune(hc_store *db, int64_t finished_before_us,
                              unsigned state_mask, int64_t **ids,
                              size_t *count, hc_error *err)
{
    static const char sql[] =
        "SELECT id, state FROM jobs WHERE state IN ('succeeded', 'failed',"
        " 'cancelled') AND coalesce(finished_us, created_us) < ? ORDER BY id";
    *ids = NULL;
    *count = 0;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, finished_before_us);
    size_t cap = 0;
    int step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        int state = hc_job_state_from_name((const char *)sqlite3_column_text(st, 1));
        if (state < 0 || !(state_mask & (1u << (unsigned)state)))
            continue;
        if (*count == cap) {
            size_t nc = cap ? 2 * cap : 256;
            int64_t *g = realloc(*ids, nc * sizeof *g);
            if (!g) {
                sqlite3_reset(st);
                free(*ids);
                *ids = NULL;
                *count = 0;
                return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            }
            *ids = g;
            cap = nc;
        }
        (*ids)[(*count)++] = sqlite3_column_int64(st, 0);
    }
    sqlite3_reset(st);
    if (step != SQLITE_DONE) {
        free(*ids);
        *ids = NULL;
        *count = 0;
        return hc__sql_error(db, "list jobs to prune", err);
    }
    return HC_OK;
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
