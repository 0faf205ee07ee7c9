/* hertzchain — where a job runs: the executor columns of migration 5.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The Slurm executor (jobs/slurm.c) records a job's Slurm name before it
 * calls sbatch and Slurm's id after; both survive a daemon crash, so that a
 * restart re-attaches to every job in flight instead of submitting it
 * again.
 */
#include <stdio.h>
#include <string.h>

#include "store/store_internal.h"

int hc_store_job_slurm_get(hc_store *db, int64_t id, hc_job_slurm *out,
                           hc_error *err)
{
    memset(out, 0, sizeof *out);
    out->task = -1;
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_JOB_SLURM_GET, err);
    hc__q_i64(&q, ":id", id);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    int step = sqlite3_step(st);
    if (step == SQLITE_ROW) {
        const char *ex = (const char *)sqlite3_column_text(st, 0);
        out->executor = ex && strcmp(ex, "slurm") == 0 ? HC_EXECUTOR_SLURM
                                                       : HC_EXECUTOR_LOCAL;
        const char *name = (const char *)sqlite3_column_text(st, 1);
        snprintf(out->name, sizeof out->name, "%s", name ? name : "");
        if (sqlite3_column_type(st, 2) != SQLITE_NULL)
            out->task = sqlite3_column_int(st, 2);
        const char *jid = (const char *)sqlite3_column_text(st, 3);
        snprintf(out->job_id, sizeof out->job_id, "%s", jid ? jid : "");
        rc = HC_OK;
    } else if (step == SQLITE_DONE) {
        rc = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                          (long long)id);
    } else {
        rc = hc__sql_error(db, "read a job's executor", err);
    }
    sqlite3_reset(st);
    return rc;
}

/* One guarded UPDATE of job id in its own transaction; no row changed is
 * HC_STORE_ECONFLICT with why_not. */
static int update_one(hc__query *q, hc_store *db, int64_t id,
                      const char *context, const char *why_not, hc_error *err)
{
    hc__q_i64(q, ":id", id);
    int rc = hc__q_exec(q, context);
    if (rc == HC_OK && sqlite3_changes(db->db) != 1)
        rc = hc_error_set(err, HC_STORE_ECONFLICT, NULL, "job %lld: %s",
                          (long long)id, why_not);
    if (rc != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_job_slurm_handover(hc_store *db, int64_t id, const char *name,
                                int task, hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_SLURM_HANDOVER, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    hc__q_text(&q, ":slurm_name", name, "slurm_name");
    if (task >= 0)
        hc__q_i64(&q, ":slurm_task", task);
    else
        hc__q_null(&q, ":slurm_task");
    return update_one(&q, db, id, "hand a job over to Slurm",
                      "not queued: cannot hand it over to Slurm", err);
}

int hc_store_job_slurm_attach(hc_store *db, int64_t id, hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_SLURM_ATTACH, err);
    if (rc != HC_OK)
        return rc;
    return update_one(&q, db, id, "re-attach a Slurm job",
                      "not a queued job handed over to Slurm", err);
}

int hc_store_job_slurm_set_id(hc_store *db, int64_t id, const char *job_id,
                              hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_SLURM_SET_ID, err);
    if (rc != HC_OK)
        return rc;
    hc__q_text(&q, ":slurm_job_id", job_id, "slurm_job_id");
    return update_one(&q, db, id, "record a Slurm job id",
                      "not handed over to Slurm", err);
}

int hc_store_job_executor_local(hc_store *db, int64_t id, hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_EXECUTOR_LOCAL, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":id", id);
    if ((rc = hc__q_exec(&q, "make a job local")) != HC_OK) {
        hc__rollback(db);
        return rc;
    }
    return hc__commit(db, err);
}

int hc_store_job_sweep_of(hc_store *db, int64_t id, int64_t *sweep_id,
                          hc_error *err)
{
    *sweep_id = 0;
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_SWEEP_OF, ":job_id", id, err);
    if (rc != HC_OK)
        return rc;
    return hc__q_scalar_i64(&q, "find a job's sweep", sweep_id, NULL);
}
