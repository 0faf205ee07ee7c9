/* hertzchain — the jobs table: insertion, the cache lookup, reading and
 * listing, state transitions, results and curves.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Invariant: a job's state only moves along the transitions of store.h,
 * each one a BEGIN IMMEDIATE transaction guarded by "AND state = <from>",
 * so two threads racing on one job (a cancel and a worker's start) can
 * never both win.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/grow.h"
#include "store/store_internal.h"

static const char *const state_names[HC_JOB_STATE_COUNT] = {
    "queued", "running", "succeeded", "failed", "cancelled"};

const char *hc_job_state_name(int state)
{
    if (state < 0 || state >= HC_JOB_STATE_COUNT)
        return "unknown";
    return state_names[state];
}

int hc_job_state_from_name(const char *name)
{
    for (int i = 0; name && i < HC_JOB_STATE_COUNT; i++)
        if (strcmp(name, state_names[i]) == 0)
            return i;
    return -1;
}

bool hc_job_state_final(int state)
{
    return state == HC_JOB_SUCCEEDED || state == HC_JOB_FAILED
           || state == HC_JOB_CANCELLED;
}

void hc_job_clear(hc_job *job)
{
    if (!job)
        return;
    free(job->error);
    free(job->spec_json);
    memset(job, 0, sizeof *job);
}

void hc_job_list_free(hc_job *jobs, size_t count)
{
    for (size_t i = 0; jobs && i < count; i++)
        hc_job_clear(&jobs[i]);
    free(jobs);
}

/* Columns read by read_job, in order; spec_json last so the list query can
 * leave it out. */
/* read_job reads the columns of HC__JOB_COLUMNS (statements.h). */

/* Fill out from a row of HC__JOB_COLUMNS (statements.h) [+ spec_json]; HC_ENOMEM on failure
 * (out is then cleared). */
static int read_job(sqlite3_stmt *st, bool with_spec, hc_job *out,
                    hc_error *err)
{
    memset(out, 0, sizeof *out);
    int oom = 0;
    out->id = sqlite3_column_int64(st, 0);
    out->owner_id = sqlite3_column_int64(st, 1);
    const char *owner = (const char *)sqlite3_column_text(st, 2);
    snprintf(out->owner, sizeof out->owner, "%s", owner ? owner : "");
    const char *name = (const char *)sqlite3_column_text(st, 3);
    snprintf(out->name, sizeof out->name, "%s", name ? name : "");
    int state = hc_job_state_from_name((const char *)sqlite3_column_text(st, 4));
    out->state = state < 0 ? HC_JOB_FAILED : (hc_job_state)state;
    out->created_us = sqlite3_column_int64(st, 5);
    out->started_us = sqlite3_column_int64(st, 6);
    out->finished_us = sqlite3_column_int64(st, 7);
    const char *hash = (const char *)sqlite3_column_text(st, 8);
    snprintf(out->spec_hash, sizeof out->spec_hash, "%s", hash ? hash : "");
    out->cache = sqlite3_column_int(st, 9) != 0;
    out->size = sqlite3_column_double(st, 10);
    out->cached_from = sqlite3_column_int64(st, 11);
    out->error_code = sqlite3_column_int(st, 12);
    out->error = hc__column_strdup(st, 13, &oom);
    out->progress.steps = sqlite3_column_int64(st, 14);
    out->progress.steps_total = sqlite3_column_int64(st, 15);
    out->progress.fraction = sqlite3_column_double(st, 16);
    out->progress.t_us = sqlite3_column_double(st, 17);
    out->progress.steps_per_s = sqlite3_column_double(st, 18);
    out->progress.eta_s = sqlite3_column_double(st, 19);
    out->progress.energy_rel_error = sqlite3_column_double(st, 20);
    out->checkpoint_step = sqlite3_column_int64(st, 21);
    const char *ex = (const char *)sqlite3_column_text(st, 22);
    out->executor = ex && strcmp(ex, "slurm") == 0 ? HC_EXECUTOR_SLURM
                                                   : HC_EXECUTOR_LOCAL;
    const char *sid = (const char *)sqlite3_column_text(st, 23);
    snprintf(out->slurm_job_id, sizeof out->slurm_job_id, "%s",
             sid ? sid : "");
    const char *ckey = (const char *)sqlite3_column_text(st, 24);
    snprintf(out->canonical_key, sizeof out->canonical_key, "%s",
             ckey ? ckey : "");
    out->derived_from = sqlite3_column_int64(st, 25);
    const char *scales = (const char *)sqlite3_column_text(st, 26);
    snprintf(out->derived_scales, sizeof out->derived_scales, "%s",
             scales ? scales : "");
    if (with_spec)
        out->spec_json = hc__column_strdup(st, 27, &oom);
    if (oom) {
        hc_job_clear(out);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    return HC_OK;
}

/* Inside a transaction: the owner must exist and not be revoked. */
static int check_owner(hc_store *db, int64_t owner_id, hc_error *err)
{
    hc_user user;
    int rc = hc_store_user_get_by_id(db, owner_id, &user, err);
    if (rc != HC_OK)
        return rc;
    if (user.revoked)
        return hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                            "user '%s' is revoked", user.name);
    return HC_OK;
}

/* Arguments shared by the two inserts. */
static int check_insert_args(const char *name, const char *spec_json,
                             const char *spec_hash, double size, hc_error *err)
{
    if (!name)
        return hc_error_set(err, HC_EINVAL, "/name", "/name: missing");
    if (strlen(name) >= HC_SPEC_NAME_MAX)
        return hc_error_set(err, HC_EINVAL, "/name",
                            "/name: longer than %d bytes", HC_SPEC_NAME_MAX - 1);
    if (!spec_json || !*spec_json)
        return hc_error_set(err, HC_EINVAL, "spec_json",
                            "spec_json: must not be empty");
    if (!spec_hash || strlen(spec_hash) != 64)
        return hc_error_set(err, HC_EINVAL, "spec_hash",
                            "spec_hash: must be 64 hex characters");
    if (!(size >= 0))
        return hc_error_set(err, HC_EINVAL, "size", "size: must be >= 0");
    return HC_OK;
}

/* The two inserts' common part, inside the caller's transaction: check
 * the arguments, run JOB_INSERT (cache: the job's cache flag) or, when
 * from_id > 0, JOB_INSERT_CACHED (a cache hit copying job from_id), and
 * return the new id.  A cached insert of no row means the source is not a
 * succeeded job: HC_STORE_ECONFLICT.  The owner is the caller's to check
 * (once per transaction). */
static int insert_job_tx(hc_store *db, int64_t owner_id, const char *name,
                         const char *spec_json, const char *spec_hash,
                         double size, bool cache, int64_t from_id,
                         int64_t predicted_bytes, int64_t *id_out,
                         hc_error *err)
{
    bool copies = from_id > 0;
    int rc = check_insert_args(name, spec_json, spec_hash, size, err);
    if (rc != HC_OK)
        return rc;
    hc__query q;
    hc__q_open(&q, db, copies ? HC__STMT_JOB_INSERT_CACHED
                              : HC__STMT_JOB_INSERT, err);
    hc__q_i64(&q, ":owner_id", owner_id);
    hc__q_text(&q, ":name", name, "/name");
    hc__q_i64(&q, ":now_us", hc_store_now_us());
    hc__q_text(&q, ":spec_hash", spec_hash, "spec_hash");
    hc__q_f64(&q, ":size", size);
    hc__q_text(&q, ":spec_json", spec_json, "spec_json");
    if (copies) {
        hc__q_i64(&q, ":from_id", from_id);
    } else {
        hc__q_i64(&q, ":cache", cache ? 1 : 0);
        hc__q_i64(&q, ":predicted_bytes", predicted_bytes);
    }
    if ((rc = hc__q_exec(&q, copies ? "insert cached job" : "insert job"))
        != HC_OK)
        return rc;
    if (copies && sqlite3_changes(db->db) != 1)
        return hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                            "job %lld is not a succeeded job",
                            (long long)from_id);
    *id_out = sqlite3_last_insert_rowid(db->db);
    return HC_OK;
}

/* insert_job_tx in a transaction of its own, with the owner checked; any
 * failure rolls it back. */
static int insert_job(hc_store *db, int64_t owner_id, const char *name,
                      const char *spec_json, const char *spec_hash,
                      double size, bool cache, int64_t from_id,
                      int64_t *id_out, hc_error *err)
{
    int rc = check_insert_args(name, spec_json, spec_hash, size, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__begin(db, err)) != HC_OK)
        return rc;
    int64_t id = 0;
    if ((rc = check_owner(db, owner_id, err)) != HC_OK
        || (rc = insert_job_tx(db, owner_id, name, spec_json, spec_hash, size,
                               cache, from_id, 0, &id, err)) != HC_OK)
        goto fail;
    if ((rc = hc__commit(db, err)) != HC_OK)
        return rc;
    if (id_out)
        *id_out = id;
    return HC_OK;

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_job_insert(hc_store *db, int64_t owner_id, const char *name,
                        const char *spec_json, const char *spec_hash,
                        bool cache, double size, int64_t *id_out,
                        hc_error *err)
{
    return insert_job(db, owner_id, name, spec_json, spec_hash, size, cache,
                      0, id_out, err);
}

int hc_store_job_insert_cached(hc_store *db, int64_t owner_id,
                               const char *name, const char *spec_json,
                               const char *spec_hash, double size,
                               int64_t from_id, int64_t *id_out,
                               hc_error *err)
{
    if (from_id <= 0)
        return hc_error_set(err, HC_EINVAL, "from_id",
                            "from_id: %lld is not a job id",
                            (long long)from_id);
    return insert_job(db, owner_id, name, spec_json, spec_hash, size, true,
                      from_id, id_out, err);
}

int hc__job_insert_queued_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, bool cache, double size,
                             int64_t predicted_bytes, int64_t *id_out,
                             hc_error *err)
{
    return insert_job_tx(db, owner_id, name, spec_json, spec_hash, size,
                         cache, 0, predicted_bytes, id_out, err);
}

int hc__job_set_predicted_tx(hc_store *db, int64_t id, int64_t bytes,
                             hc_error *err)
{
    hc__query q;
    hc__q_open(&q, db, HC__STMT_JOB_SET_PREDICTED, err);
    hc__q_i64(&q, ":id", id);
    hc__q_i64(&q, ":predicted_bytes", bytes);
    return hc__q_exec(&q, "reserve job storage");
}

int hc__job_insert_cached_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, double size,
                             int64_t from_id, int64_t *id_out, hc_error *err)
{
    if (from_id <= 0)
        return hc_error_set(err, HC_EINVAL, "from_id",
                            "from_id: %lld is not a job id",
                            (long long)from_id);
    return insert_job_tx(db, owner_id, name, spec_json, spec_hash, size, true,
                         from_id, 0, id_out, err);
}

int hc__check_owner(hc_store *db, int64_t owner_id, hc_error *err)
{
    return check_owner(db, owner_id, err);
}

int hc_store_job_find_cached(hc_store *db, const char *spec_hash,
                             int64_t *id_out, hc_error *err)
{
    *id_out = 0;
    if (!spec_hash)
        return hc_error_set(err, HC_EINVAL, "spec_hash", "spec_hash: missing");
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_JOB_FIND_CACHED, err);
    hc__q_text(&q, ":spec_hash", spec_hash, "spec_hash");
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    return hc__q_scalar_i64(&q, "cache lookup", id_out, NULL);
}

int hc_store_job_get(hc_store *db, int64_t id, bool with_spec, hc_job *out,
                     hc_error *err)
{
    memset(out, 0, sizeof *out);
    hc__query q;
    int rc = hc__q_open_id(&q, db,
                           with_spec ? HC__STMT_JOB_GET_WITH_SPEC
                                     : HC__STMT_JOB_GET,
                           ":id", id, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    rc = sqlite3_step(st);
    int status;
    if (rc == SQLITE_ROW)
        status = read_job(st, with_spec, out, err);
    else if (rc == SQLITE_DONE)
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                              (long long)id);
    else
        status = hc__sql_error(db, "read job", err);
    sqlite3_reset(st);
    return status;
}

int hc_store_job_list(hc_store *db, const hc_job_filter *filter,
                      hc_job **out, size_t *count, int64_t *next_cursor,
                      hc_error *err)
{
    *out = NULL;
    *count = 0;
    *next_cursor = 0;
    size_t limit = filter->limit ? filter->limit : 50;
    if (limit > 200)
        return hc_error_set(err, HC_EINVAL, "limit", "limit: at most 200");
    if (filter->state < -1 || filter->state >= HC_JOB_STATE_COUNT)
        return hc_error_set(err, HC_EINVAL, "state", "state: unknown");
    if (filter->cursor < 0)
        return hc_error_set(err, HC_EINVAL, "cursor", "cursor: must be >= 0");
    hc__query q;
    int qrc = hc__q_open(&q, db, HC__STMT_JOB_LIST, err);
    hc__q_i64(&q, ":owner_id", filter->owner_id);
    hc__q_text(&q, ":state",
               filter->state >= 0 ? state_names[filter->state] : NULL, NULL);
    hc__q_i64(&q, ":cursor", filter->cursor > 0 ? filter->cursor : INT64_MAX);
    hc__q_i64(&q, ":limit", (int64_t)limit + 1);
    if (qrc == HC_OK)
        qrc = hc__q_ready(&q);
    if (qrc != HC_OK)
        return qrc;
    sqlite3_stmt *st = q.st;
    hc_job *jobs = calloc(limit + 1, sizeof *jobs);
    if (!jobs) {
        sqlite3_reset(st);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    size_t n = 0;
    int rc;
    int status = HC_OK;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW && n <= limit) {
        if ((status = read_job(st, false, &jobs[n], err)) != HC_OK)
            break;
        n++;
    }
    if (status == HC_OK && rc != SQLITE_ROW && rc != SQLITE_DONE)
        status = hc__sql_error(db, "list jobs", err);
    sqlite3_reset(st);
    if (status != HC_OK) {
        hc_job_list_free(jobs, n);
        return status;
    }
    if (n > limit) {
        hc_job_clear(&jobs[limit]);
        n = limit;
        *next_cursor = jobs[limit - 1].id;
    }
    if (n == 0) {
        free(jobs);
        jobs = NULL;
    }
    *out = jobs;
    *count = n;
    return HC_OK;
}

int hc_store_job_counts(hc_store *db, int64_t owner_id,
                        int64_t counts[HC_JOB_STATE_COUNT], hc_error *err)
{
    for (int i = 0; i < HC_JOB_STATE_COUNT; i++)
        counts[i] = 0;
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_COUNT_BY_STATE, ":owner_id",
                           owner_id, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        int s = hc_job_state_from_name((const char *)sqlite3_column_text(st, 0));
        if (s >= 0)
            counts[s] = sqlite3_column_int64(st, 1);
    }
    sqlite3_reset(st);
    if (rc != SQLITE_DONE)
        return hc__sql_error(db, "count jobs", err);
    return HC_OK;
}

int hc_store_job_queued_count(hc_store *db, int64_t owner_id,
                              int64_t *count, hc_error *err)
{
    *count = 0;
    hc__query q;
    int status = hc__q_open_id(&q, db, HC__STMT_JOB_QUEUED_COUNT, ":owner_id",
                               owner_id, err);
    if (status != HC_OK)
        return status;
    sqlite3_stmt *st = q.st;
    if (sqlite3_step(st) == SQLITE_ROW)
        *count = sqlite3_column_int64(st, 0);
    else
        status = hc__sql_error(db, "count queued jobs", err);
    sqlite3_reset(st);
    return status;
}

int hc_store_job_ids_in_state(hc_store *db, hc_job_state state,
                              int64_t **ids, int64_t **owners, size_t *count,
                              hc_error *err)
{
    *ids = NULL;
    if (owners)
        *owners = NULL;
    *count = 0;
    if ((int)state < 0 || state >= HC_JOB_STATE_COUNT)
        return hc_error_set(err, HC_EINVAL, "state", "state: unknown");
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_JOB_IDS_IN_STATE, err);
    hc__q_text(&q, ":state", state_names[state], "state");
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    int64_t *a = NULL, *b = NULL;
    size_t n = 0, cap_a = 0, cap_b = 0;
    int step, oom = 0;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        if (n == cap_a) {
            int64_t *na = hc__grow(a, &cap_a, sizeof *a, 64);
            int64_t *nb = na ? hc__grow(b, &cap_b, sizeof *b, 64) : NULL;
            a = na ? na : a;
            b = nb ? nb : b;
            if (!na || !nb) {
                oom = 1;
                break;
            }
        }
        a[n] = sqlite3_column_int64(st, 0);
        b[n] = sqlite3_column_int64(st, 1);
        n++;
    }
    if ((rc = hc__q_rows_end(&q, step, oom, "list job ids")) != HC_OK) {
        free(a);
        free(b);
        return rc;
    }
    *ids = a;
    if (owners)
        *owners = b;
    else
        free(b);
    *count = n;
    return HC_OK;
}

/* After an UPDATE guarded by the state changed nothing: say why. */
static int transition_refused(hc_store *db, int64_t id, const char *from,
                              const char *to, hc_error *err)
{
    hc_job job;
    int rc = hc_store_job_get(db, id, false, &job, err);
    if (rc != HC_OK)
        return rc;
    rc = hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                      "job %lld is %s, not %s: cannot make it %s",
                      (long long)id, hc_job_state_name(job.state), from, to);
    hc_job_clear(&job);
    return rc;
}

/* One guarded UPDATE in its own transaction: the statement takes :id and,
 * when stamped, :now_us; no row changed means the job was not in state
 * from. */
static int transition(hc_store *db, hc__stmt_id stmt, bool stamped,
                      int64_t id, const char *from, const char *to,
                      hc_error *err)
{
    hc__query q;
    int rc = hc__q_begin(&q, db, stmt, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":id", id);
    if (stamped)
        hc__q_i64(&q, ":now_us", hc_store_now_us());
    if ((rc = hc__q_exec(&q, to)) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = transition_refused(db, id, from, to, err);
        goto fail;
    }
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_job_start(hc_store *db, int64_t id, hc_error *err)
{
    return transition(db, HC__STMT_JOB_START, true, id, "queued", "running",
                      err);
}

int hc_store_job_cancel_queued(hc_store *db, int64_t id, hc_error *err)
{
    return transition(db, HC__STMT_JOB_CANCEL_QUEUED, true, id, "queued",
                      "cancelled", err);
}

int hc_store_job_requeue(hc_store *db, int64_t id, hc_error *err)
{
    return transition(db, HC__STMT_JOB_REQUEUE, false, id, "running",
                      "queued", err);
}

int hc_store_job_finish(hc_store *db, int64_t id, hc_job_state state,
                        const char *results_json, int error_code,
                        const char *error_message,
                        const hc_job_progress *progress, hc_error *err)
{
    if (!hc_job_state_final(state))
        return hc_error_set(err, HC_EINVAL, "state",
                            "state: %s is not a final state",
                            hc_job_state_name(state));
    if (state == HC_JOB_SUCCEEDED && !results_json)
        return hc_error_set(err, HC_EINVAL, "results_json",
                            "results_json: a succeeded job needs results");
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_JOB_FINISH, err);
    if (rc != HC_OK)
        return rc;
    /* Only a succeeded job keeps results, only a failed one an error. */
    hc__q_i64(&q, ":id", id);
    hc__q_text(&q, ":state", state_names[state], "state");
    hc__q_i64(&q, ":now_us", hc_store_now_us());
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
    if ((rc = hc__q_exec(&q, "finish job")) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = transition_refused(db, id, "running", hc_job_state_name(state),
                                err);
        goto fail;
    }
    hc__q_open(&q, db, HC__STMT_JOB_CHECKPOINT_DELETE, err);
    hc__q_i64(&q, ":job_id", id);
    if ((rc = hc__q_exec(&q, "delete checkpoint")) != HC_OK)
        goto fail;
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc__data_job(hc_store *db, int64_t job_id, int64_t *data_id,
                 hc_error *err)
{
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_DATA_ID, ":job_id",
                           job_id, err);
    if (rc != HC_OK)
        return rc;
    bool found;
    if ((rc = hc__q_scalar_i64(&q, "read job", data_id, &found)) != HC_OK)
        return rc;
    return found ? HC_OK
                 : hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                                (long long)job_id);
}

int hc_store_curve_put(hc_store *db, int64_t job_id, const char *name,
                       const char *json, hc_error *err)
{
    if (!name || !*name)
        return hc_error_set(err, HC_EINVAL, "name", "name: must not be empty");
    if (!json)
        return hc_error_set(err, HC_EINVAL, "json", "json: missing");
    hc__query q;
    int rc = hc__q_begin(&q, db, HC__STMT_CURVE_PUT, err);
    if (rc != HC_OK)
        return rc;
    hc__q_i64(&q, ":job_id", job_id);
    hc__q_text(&q, ":name", name, "name");
    hc__q_text(&q, ":json", json, "json");
    if ((rc = hc__q_exec(&q, "store curve")) != HC_OK)
        goto fail;
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_results_get(hc_store *db, int64_t job_id, char **json,
                         hc_error *err)
{
    *json = NULL;
    hc__query q;
    int rc = hc__q_open_id(&q, db, HC__STMT_JOB_RESULTS_GET, ":job_id",
                           job_id, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    rc = sqlite3_step(st);
    int status = HC_OK;
    if (rc == SQLITE_ROW) {
        const char *state = (const char *)sqlite3_column_text(st, 0);
        int oom = 0;
        *json = hc__column_strdup(st, 1, &oom);
        if (oom)
            status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        else if (!*json)
            status = hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                                  "job %lld has no results (it is %s)",
                                  (long long)job_id, state ? state : "?");
    } else if (rc == SQLITE_DONE) {
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                              (long long)job_id);
    } else {
        status = hc__sql_error(db, "read results", err);
    }
    sqlite3_reset(st);
    return status;
}

void hc_store_names_free(char **names, size_t count)
{
    for (size_t i = 0; names && i < count; i++)
        free(names[i]);
    free(names);
}

/* The statement stmt over a job's recorded data, with :job_id bound to
 * the job that holds it (job_id or its cached_from): the opening of every
 * curve read.  HC_STORE_ENOTFOUND when the job is missing. */
static int data_query(hc_store *db, int64_t job_id, hc__stmt_id stmt,
                      hc__query *q, hc_error *err)
{
    int64_t data_id;
    int rc = hc__data_job(db, job_id, &data_id, err);
    if (rc != HC_OK)
        return rc;
    rc = hc__q_open(q, db, stmt, err);
    hc__q_i64(q, ":job_id", data_id);
    return rc;
}

int hc_store_curve_list(hc_store *db, int64_t job_id, char ***names,
                        size_t *count, hc_error *err)
{
    *names = NULL;
    *count = 0;
    hc__query q;
    int rc = data_query(db, job_id, HC__STMT_CURVE_LIST, &q, err);
    if (rc == HC_OK)
        rc = hc__q_ready(&q);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    char **list = NULL;
    size_t n = 0, cap = 0;
    int oom = 0;
    int step = SQLITE_ROW;
    while (!oom && (step = sqlite3_step(st)) == SQLITE_ROW) {
        if (n == cap) {
            char **grown = hc__grow(list, &cap, sizeof *list, 16);
            if (!grown) {
                oom = 1;
                break;
            }
            list = grown;
        }
        list[n] = hc__column_strdup(st, 0, &oom);
        if (!oom)
            n++;
    }
    if ((rc = hc__q_rows_end(&q, step, oom, "list curves")) != HC_OK) {
        hc_store_names_free(list, n);
        return rc;
    }
    *names = list;
    *count = n;
    return HC_OK;
}

int hc_store_curve_get(hc_store *db, int64_t job_id, const char *name,
                       char **json, hc_error *err)
{
    *json = NULL;
    if (!name)
        return hc_error_set(err, HC_EINVAL, "name", "name: missing");
    hc__query q;
    int rc = data_query(db, job_id, HC__STMT_CURVE_GET, &q, err);
    if (rc != HC_OK)
        return rc;
    hc__q_text(&q, ":name", name, "name");
    if ((rc = hc__q_ready(&q)) != HC_OK)
        return rc;
    sqlite3_stmt *st = q.st;
    rc = sqlite3_step(st);
    int status = HC_OK;
    if (rc == SQLITE_ROW) {
        int oom = 0;
        *json = hc__column_strdup(st, 0, &oom);
        if (oom || !*json)
            status = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    } else if (rc == SQLITE_DONE) {
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL,
                              "job %lld has no curve '%s'", (long long)job_id,
                              name);
    } else {
        status = hc__sql_error(db, "read curve", err);
    }
    sqlite3_reset(st);
    return status;
}
