/* hertzchain — the replicas of ensemble jobs (store/replicas.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "store/replicas.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/grow.h"
#include "store/store_internal.h"

int hc_store_replicas_create(hc_store *db, int64_t job_id, int k,
                             bool *created, hc_error *err)
{
    *created = false;
    if (k < 1)
        return hc_error_set(err, HC_EINVAL, "replicas",
                            "replicas: %d is not >= 1", k);
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_REPLICAS_COUNT, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    if ((rc = hc__q_ready(&q)) != HC_OK)
        goto fail;
    int step = sqlite3_step(q.st);
    int64_t have = step == SQLITE_ROW ? sqlite3_column_int64(q.st, 0) : -1;
    sqlite3_reset(q.st);
    if (step != SQLITE_ROW) {
        rc = hc__sql_error(db, "count replicas", err);
        goto fail;
    }
    if (have == 0) {
        for (int r = 0; r < k && rc == HC_OK; r++) {
            hc__q_open(&q, db, HC__STMT_REPLICA_INSERT, err);
            hc__q_i64(&q, ":job_id", job_id);
            hc__q_i64(&q, ":replica", r);
            rc = hc__q_exec(&q, "insert replica");
        }
        if (rc != HC_OK)
            goto fail;
    }
    if ((rc = hc__commit(db, err)) == HC_OK)
        *created = have == 0;
    return rc;
fail:
    hc__rollback(db);
    return rc;
}

void hc_replica_rows_free(hc_replica_row *rows, size_t n)
{
    for (size_t i = 0; rows && i < n; i++) {
        free(rows[i].error);
        free(rows[i].results_json);
    }
    free(rows);
}

int hc_store_replicas_get(hc_store *db, int64_t job_id, bool with_results,
                          hc_replica_row **rows, size_t *n, hc_error *err)
{
    *rows = NULL;
    *n = 0;
    hc__query q;
    /* A cache hit's replicas are its source's (as its streams are). */
    int64_t data_id;
    int rc = hc__data_job(db, job_id, &data_id, err);
    if (rc != HC_OK)
        return rc;
    rc = hc__q_open_id(&q, db, with_results ? HC__STMT_REPLICAS_GET
                                            : HC__STMT_REPLICAS_GET_LEAN,
                       ":job_id", data_id, err);
    if (rc != HC_OK)
        return rc;
    hc_replica_row *out = NULL;
    size_t len = 0, cap = 0;
    int step;
    int oom = 0;
    while ((step = sqlite3_step(q.st)) == SQLITE_ROW) {
        if (len == cap) {
            hc_replica_row *grown = hc__grow(out, &cap, sizeof *out, 8);
            if (!grown) {
                oom = 1;
                break;
            }
            out = grown;
        }
        hc_replica_row *r = &out[len++];
        memset(r, 0, sizeof *r);
        sqlite3_stmt *st = q.st;
        r->replica = sqlite3_column_int(st, 0);
        r->state = (hc_job_state)hc_job_state_from_name(
            (const char *)sqlite3_column_text(st, 1));
        r->error_code = sqlite3_column_int(st, 2);
        r->error = hc__column_strdup(st, 3, &oom);
        r->progress.steps = sqlite3_column_int64(st, 4);
        r->progress.steps_total = sqlite3_column_int64(st, 5);
        r->progress.fraction = sqlite3_column_double(st, 6);
        r->progress.t_us = sqlite3_column_double(st, 7);
        r->progress.steps_per_s = sqlite3_column_double(st, 8);
        r->progress.eta_s = sqlite3_column_double(st, 9);
        r->progress.energy_rel_error = sqlite3_column_double(st, 10);
        r->checkpoint_step = sqlite3_column_type(st, 11) == SQLITE_NULL
                                 ? -1 : sqlite3_column_int64(st, 11);
        r->results_json = hc__column_strdup(st, 12, &oom);
        if (oom)
            break;
    }
    if ((rc = hc__q_rows_end(&q, step, oom, "read replicas")) != HC_OK) {
        hc_replica_rows_free(out, len);
        return rc;
    }
    *rows = out;
    *n = len;
    return HC_OK;
}

/* Run the bound write q (its transaction begun by hc__q_begin); with
 * need_change, no row changed is HC_STORE_ECONFLICT "replica R of job
 * J<conflict>".  HC_OK with the transaction still open, or the failure
 * with it rolled back. */
static int replica_exec(hc__query *q, int64_t job_id, int replica,
                        bool need_change, const char *what,
                        const char *conflict)
{
    int rc = hc__q_exec(q, what);
    if (rc == HC_OK && need_change && sqlite3_changes(q->db->db) != 1)
        rc = hc_error_set(q->err, HC_STORE_ECONFLICT, NULL,
                          "replica %d of job %lld%s", replica,
                          (long long)job_id, conflict);
    if (rc != HC_OK)
        hc__rollback(q->db);
    return rc;
}

/* One guarded UPDATE of job_id's replicas in its own transaction;
 * replica < 0: the statement has no :replica.  need_change: no row changed
 * is HC_STORE_ECONFLICT. */
static int replica_update(hc_store *db, hc__stmt_id stmt, int64_t job_id,
                          int replica, bool need_change, const char *what,
                          hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, stmt, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    if (replica >= 0)
        hc__q_i64(&q, ":replica", replica);
    char conflict[64];
    snprintf(conflict, sizeof conflict, ": cannot %s from its state", what);
    if ((rc = replica_exec(&q, job_id, replica, need_change, what,
                           conflict)) != HC_OK)
        return rc;
    return hc__commit(db, err);
}

int hc_store_replica_start(hc_store *db, int64_t job_id, int replica,
                           hc_error *err)
{
    return replica_update(db, HC__STMT_REPLICA_START, job_id, replica, true,
                          "start", err);
}

int hc_store_replica_requeue(hc_store *db, int64_t job_id, int replica,
                             hc_error *err)
{
    return replica_update(db, HC__STMT_REPLICA_REQUEUE, job_id, replica, true,
                          "requeue", err);
}

int hc_store_replicas_requeue(hc_store *db, int64_t job_id, hc_error *err)
{
    return replica_update(db, HC__STMT_REPLICAS_REQUEUE, job_id, -1, false,
                          "requeue", err);
}

int hc_store_replicas_cancel_queued(hc_store *db, int64_t job_id,
                                    hc_error *err)
{
    return replica_update(db, HC__STMT_REPLICAS_CANCEL_QUEUED, job_id, -1,
                          false, "cancel", err);
}

int hc_store_replica_checkpoint_put(hc_store *db, int64_t job_id, int replica,
                                    int64_t step, const void *data,
                                    size_t size,
                                    const hc_job_progress *progress,
                                    hc_error *err)
{
    if (replica < 1 || !data || size == 0 || step < 0 || !progress)
        return hc_error_set(err, HC_EINVAL, "checkpoint",
                            "checkpoint: replica %d, %zu bytes at step %lld "
                            "(replica 0's is the job's)",
                            replica, size, (long long)step);
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_REPLICA_CHECKPOINT_PUT, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":replica", replica);
    hc__q_i64(&q, ":step", step);
    hc__q_blob(&q, ":data", data, size, "checkpoint");
    hc__q_progress(&q, progress);
    if ((rc = replica_exec(&q, job_id, replica, true,
                           "store replica checkpoint", " is not running"))
        != HC_OK)
        return rc;
    return hc__commit(db, err);
}

int hc_store_replica_checkpoint_get(hc_store *db, int64_t job_id, int replica,
                                    void **data, size_t *size, int64_t *step,
                                    hc_error *err)
{
    *data = NULL;
    *size = 0;
    *step = -1;
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_REPLICA_CHECKPOINT_GET, err);
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":replica", replica);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    int st = sqlite3_step(q.st);
    int status = HC_OK;
    if (st == SQLITE_ROW && sqlite3_column_type(q.st, 1) == SQLITE_BLOB) {
        int len = sqlite3_column_bytes(q.st, 1);
        const void *blob = sqlite3_column_blob(q.st, 1);
        void *copy = len > 0 ? malloc((size_t)len) : NULL;
        if (len > 0 && !copy) {
            status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        } else if (len > 0) {
            memcpy(copy, blob, (size_t)len);
            *data = copy;
            *size = (size_t)len;
            *step = sqlite3_column_int64(q.st, 0);
        }
    } else if (st != SQLITE_ROW && st != SQLITE_DONE) {
        status = hc__sql_error(db, "read replica checkpoint", err);
    }
    sqlite3_reset(q.st);
    return status;
}

int hc_store_replica_finish(hc_store *db, int64_t job_id, int replica,
                            hc_job_state state, const char *results_json,
                            int error_code, const char *error_message,
                            const hc_job_progress *progress, hc_error *err)
{
    if (!hc_job_state_final(state) || !progress)
        return hc_error_set(err, HC_EINVAL, "state",
                            "state: %s is not a final state (or no progress)",
                            hc_job_state_name(state));
    if (state == HC_JOB_SUCCEEDED && !results_json)
        return hc_error_set(err, HC_EINVAL, "results_json",
                            "results_json: a succeeded replica needs results");
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_REPLICA_FINISH, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_i64(&q, ":replica", replica);
    hc__q_text(&q, ":state", hc_job_state_name(state), "state");
    hc__q_text(&q, ":results_json",
               state == HC_JOB_SUCCEEDED ? results_json : NULL,
               "results_json");
    hc__q_i64(&q, ":error_code", state == HC_JOB_FAILED ? error_code : 0);
    hc__q_text(&q, ":error",
               state != HC_JOB_FAILED ? NULL
               : error_message        ? error_message
                                      : "failed",
               "error_message");
    hc__q_progress(&q, progress);
    if ((rc = replica_exec(&q, job_id, replica, true, "finish replica",
                           " is not running")) != HC_OK)
        return rc;
    if (replica == 0) {
        hc__q_open(&q, db, HC__STMT_JOB_CHECKPOINT_DELETE, err);
        hc__q_i64(&q, ":job_id", job_id);
        if ((rc = hc__q_exec(&q, "delete checkpoint")) != HC_OK)
            goto fail;
    }
    return hc__commit(db, err);
fail:
    hc__rollback(db);
    return rc;
}
