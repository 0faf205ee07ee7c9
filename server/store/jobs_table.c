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
#define JOB_COLUMNS                                                           \
    "j.id, j.owner_id, u.name, j.name, j.state, j.created_us, j.started_us, " \
    "j.finished_us, j.spec_hash, j.cache, j.size, j.cached_from, "            \
    "j.error_code, j.error, j.steps, j.steps_total, j.fraction, j.t_us, "     \
    "j.steps_per_s, j.eta_s, j.energy_rel_error, "                            \
    "coalesce((SELECT c.step FROM checkpoints c WHERE c.job_id = j.id), -1)"
#define JOB_FROM " FROM jobs j JOIN users u ON u.id = j.owner_id "

/* Fill out from a row of JOB_COLUMNS [+ spec_json]; HC_ENOMEM on failure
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
    if (with_spec)
        out->spec_json = hc__column_strdup(st, 22, &oom);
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
 * the arguments, run sql with ?1 owner_id, ?2 name, ?3 now, ?4 spec_hash,
 * ?5 size, ?6 spec_json and ?7 p7 bound, and return the new id.  When
 * copies (a cache hit: p7 is the source job) an insert of no row means
 * the source is not a succeeded job: HC_STORE_ECONFLICT.  The owner is
 * the caller's to check (once per transaction). */
static int insert_job_tx(hc_store *db, const char *sql, const char *context,
                         int64_t owner_id, const char *name,
                         const char *spec_json, const char *spec_hash,
                         double size, int64_t p7, bool copies,
                         int64_t *id_out, hc_error *err)
{
    int rc = check_insert_args(name, spec_json, spec_hash, size, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, owner_id);
    sqlite3_bind_int64(st, 3, hc_store_now_us());
    sqlite3_bind_double(st, 5, size);
    sqlite3_bind_int64(st, 7, p7);
    if ((rc = hc__bind_text(db, st, 2, name, "/name", err)) != HC_OK
        || (rc = hc__bind_text(db, st, 4, spec_hash, "spec_hash", err)) != HC_OK
        || (rc = hc__bind_text(db, st, 6, spec_json, "spec_json", err)) != HC_OK
        || (rc = hc__exec_stmt(db, st, context, err)) != HC_OK)
        return rc;
    if (copies && sqlite3_changes(db->db) != 1)
        return hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                            "job %lld is not a succeeded job", (long long)p7);
    *id_out = sqlite3_last_insert_rowid(db->db);
    return HC_OK;
}

/* insert_job_tx in a transaction of its own, with the owner checked; any
 * failure rolls it back. */
static int insert_job(hc_store *db, const char *sql, const char *context,
                      int64_t owner_id, const char *name,
                      const char *spec_json, const char *spec_hash,
                      double size, int64_t p7, bool copies,
                      int64_t *id_out, hc_error *err)
{
    int rc = check_insert_args(name, spec_json, spec_hash, size, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__begin(db, err)) != HC_OK)
        return rc;
    int64_t id = 0;
    if ((rc = check_owner(db, owner_id, err)) != HC_OK
        || (rc = insert_job_tx(db, sql, context, owner_id, name, spec_json,
                               spec_hash, size, p7, copies, &id, err))
               != HC_OK)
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

/* The two statements, shared by the one-job inserts and the in-transaction
 * ones a sweep uses. */
static const char sql_insert_queued[] =
    "INSERT INTO jobs(owner_id, name, state, created_us, spec_hash, cache,"
    " size, spec_json) VALUES (?1, ?2, 'queued', ?3, ?4, ?7, ?5, ?6)";
/* The results and the final progress are copied (small); the rows and
 * curves are read through cached_from. */
static const char sql_insert_cached[] =
    "INSERT INTO jobs(owner_id, name, state, created_us, started_us,"
    " finished_us, spec_hash, cache, size, cached_from, steps, steps_total,"
    " fraction, t_us, steps_per_s, eta_s, energy_rel_error, spec_json,"
    " results_json) "
    "SELECT ?1, ?2, 'succeeded', ?3, ?3, ?3, ?4, 1, ?5, id, steps,"
    " steps_total, fraction, t_us, 0, 0, energy_rel_error, ?6, results_json"
    " FROM jobs WHERE id = ?7 AND state = 'succeeded'";

int hc_store_job_insert(hc_store *db, int64_t owner_id, const char *name,
                        const char *spec_json, const char *spec_hash,
                        bool cache, double size, int64_t *id_out,
                        hc_error *err)
{
    return insert_job(db, sql_insert_queued, "insert job", owner_id, name,
                      spec_json, spec_hash, size, cache ? 1 : 0, false,
                      id_out, err);
}

int hc_store_job_insert_cached(hc_store *db, int64_t owner_id,
                               const char *name, const char *spec_json,
                               const char *spec_hash, double size,
                               int64_t from_id, int64_t *id_out,
                               hc_error *err)
{
    return insert_job(db, sql_insert_cached, "insert cached job", owner_id,
                      name, spec_json, spec_hash, size, from_id, true, id_out,
                      err);
}

int hc__job_insert_queued_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, bool cache, double size,
                             int64_t *id_out, hc_error *err)
{
    return insert_job_tx(db, sql_insert_queued, "insert job", owner_id, name,
                         spec_json, spec_hash, size, cache ? 1 : 0, false,
                         id_out, err);
}

int hc__job_insert_cached_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, double size,
                             int64_t from_id, int64_t *id_out, hc_error *err)
{
    return insert_job_tx(db, sql_insert_cached, "insert cached job", owner_id,
                         name, spec_json, spec_hash, size, from_id, true,
                         id_out, err);
}

int hc__check_owner(hc_store *db, int64_t owner_id, hc_error *err)
{
    return check_owner(db, owner_id, err);
}

int hc_store_job_find_cached(hc_store *db, const char *spec_hash,
                             int64_t *id_out, hc_error *err)
{
    static const char sql[] =
        "SELECT id FROM jobs WHERE spec_hash = ? AND state = 'succeeded'"
        " AND cached_from IS NULL ORDER BY id DESC LIMIT 1";
    *id_out = 0;
    if (!spec_hash)
        return hc_error_set(err, HC_EINVAL, "spec_hash", "spec_hash: missing");
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_text(st, 1, spec_hash, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(st);
    int status = HC_OK;
    if (rc == SQLITE_ROW)
        *id_out = sqlite3_column_int64(st, 0);
    else if (rc != SQLITE_DONE)
        status = hc__sql_error(db, "cache lookup", err);
    sqlite3_reset(st);
    return status;
}

int hc_store_job_get(hc_store *db, int64_t id, bool with_spec, hc_job *out,
                     hc_error *err)
{
    static const char sql_spec[] =
        "SELECT " JOB_COLUMNS ", j.spec_json" JOB_FROM "WHERE j.id = ?";
    static const char sql_nospec[] =
        "SELECT " JOB_COLUMNS JOB_FROM "WHERE j.id = ?";
    memset(out, 0, sizeof *out);
    sqlite3_stmt *st = hc__stmt(db, with_spec ? sql_spec : sql_nospec, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, id);
    int rc = sqlite3_step(st);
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
    /* Walks the rowid downwards from the cursor and filters: pages are
     * small and the newest jobs come first. */
    static const char sql[] =
        "SELECT " JOB_COLUMNS JOB_FROM
        "WHERE j.id < ?3 AND (?1 = 0 OR j.owner_id = ?1)"
        " AND (?2 IS NULL OR j.state = ?2) ORDER BY j.id DESC LIMIT ?4";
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
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, filter->owner_id);
    if (filter->state >= 0)
        sqlite3_bind_text(st, 2, state_names[filter->state], -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, filter->cursor > 0 ? filter->cursor : INT64_MAX);
    sqlite3_bind_int64(st, 4, (sqlite3_int64)limit + 1);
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
    static const char sql[] =
        "SELECT state, count(*) FROM jobs WHERE (?1 = 0 OR owner_id = ?1)"
        " GROUP BY state";
    for (int i = 0; i < HC_JOB_STATE_COUNT; i++)
        counts[i] = 0;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, owner_id);
    int rc;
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
    static const char sql[] =
        "SELECT count(*) FROM jobs WHERE owner_id = ? AND state = 'queued'";
    *count = 0;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, owner_id);
    int status = HC_OK;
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
    static const char sql[] =
        "SELECT id, owner_id FROM jobs WHERE state = ? ORDER BY id";
    *ids = NULL;
    if (owners)
        *owners = NULL;
    *count = 0;
    if ((int)state < 0 || state >= HC_JOB_STATE_COUNT)
        return hc_error_set(err, HC_EINVAL, "state", "state: unknown");
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_text(st, 1, state_names[state], -1, SQLITE_STATIC);
    int64_t *a = NULL, *b = NULL;
    size_t n = 0, cap = 0;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        if (n == cap) {
            size_t ncap = cap ? 2 * cap : 64;
            int64_t *na = realloc(a, ncap * sizeof *na);
            if (na)
                a = na;
            int64_t *nb = na ? realloc(b, ncap * sizeof *nb) : NULL;
            if (nb)
                b = nb;
            if (!na || !nb) {
                free(a);
                free(b);
                sqlite3_reset(st);
                return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            }
            cap = ncap;
        }
        a[n] = sqlite3_column_int64(st, 0);
        b[n] = sqlite3_column_int64(st, 1);
        n++;
    }
    sqlite3_reset(st);
    if (rc != SQLITE_DONE) {
        free(a);
        free(b);
        return hc__sql_error(db, "list job ids", err);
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

/* One guarded UPDATE in its own transaction: sql binds ?1 = id and ?2 =
 * now; no row changed means the job was not in state from. */
static int transition(hc_store *db, const char *sql, int64_t id,
                      const char *from, const char *to, hc_error *err)
{
    sqlite3_stmt *st;
    int rc = hc__begin_stmt(db, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_int64(st, 2, hc_store_now_us());
    if ((rc = hc__exec_stmt(db, st, to, err)) != HC_OK)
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
    static const char sql[] =
        "UPDATE jobs SET state = 'running', started_us = coalesce(started_us, ?2)"
        " WHERE id = ?1 AND state = 'queued'";
    return transition(db, sql, id, "queued", "running", err);
}

int hc_store_job_cancel_queued(hc_store *db, int64_t id, hc_error *err)
{
    static const char sql[] =
        "UPDATE jobs SET state = 'cancelled', finished_us = ?2"
        " WHERE id = ?1 AND state = 'queued'";
    return transition(db, sql, id, "queued", "cancelled", err);
}

int hc_store_job_requeue(hc_store *db, int64_t id, hc_error *err)
{
    static const char sql[] =
        "UPDATE jobs SET state = 'queued', steps_per_s = 0"
        " WHERE id = ?1 AND state = 'running'";
    return transition(db, sql, id, "running", "queued", err);
}

int hc_store_job_finish(hc_store *db, int64_t id, hc_job_state state,
                        const char *results_json, int error_code,
                        const char *error_message,
                        const hc_job_progress *progress, hc_error *err)
{
    static const char sql[] =
        "UPDATE jobs SET state = ?2, finished_us = ?3, results_json = ?4,"
        " error_code = ?5, error = ?6,"
        " steps = coalesce(?7, steps), steps_total = coalesce(?8, steps_total),"
        " fraction = coalesce(?9, fraction), t_us = coalesce(?10, t_us),"
        " steps_per_s = coalesce(?11, steps_per_s), eta_s = coalesce(?12, eta_s),"
        " energy_rel_error = coalesce(?13, energy_rel_error)"
        " WHERE id = ?1 AND state = 'running'";
    static const char sql_ckpt[] = "DELETE FROM checkpoints WHERE job_id = ?";
    if (!hc_job_state_final(state))
        return hc_error_set(err, HC_EINVAL, "state",
                            "state: %s is not a final state",
                            hc_job_state_name(state));
    if (state == HC_JOB_SUCCEEDED && !results_json)
        return hc_error_set(err, HC_EINVAL, "results_json",
                            "results_json: a succeeded job needs results");
    sqlite3_stmt *st;
    int rc = hc__begin_stmt(db, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_text(st, 2, state_names[state], -1, SQLITE_STATIC);
    sqlite3_bind_int64(st, 3, hc_store_now_us());
    sqlite3_bind_int(st, 5, state == HC_JOB_FAILED ? error_code : 0);
    if (state == HC_JOB_SUCCEEDED
        && (rc = hc__bind_text(db, st, 4, results_json, "results_json", err))
               != HC_OK)
        goto fail;
    if (state == HC_JOB_FAILED
        && (rc = hc__bind_text(db, st, 6,
                               error_message ? error_message : "failed",
                               "error_message", err)) != HC_OK)
        goto fail;
    if (progress && hc__bind_progress(st, 7, progress) != SQLITE_OK) {
        rc = hc__sql_error(db, "progress", err);
        goto fail;
    }
    if ((rc = hc__exec_stmt(db, st, "finish job", err)) != HC_OK)
        goto fail;
    if (sqlite3_changes(db->db) != 1) {
        rc = transition_refused(db, id, "running", hc_job_state_name(state),
                                err);
        goto fail;
    }
    st = hc__stmt(db, sql_ckpt, err);
    if (!st) {
        rc = err ? err->code : HC_EIO;
        goto fail;
    }
    sqlite3_bind_int64(st, 1, id);
    if ((rc = hc__exec_stmt(db, st, "delete checkpoint", err)) != HC_OK)
        goto fail;
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc__data_job(hc_store *db, int64_t job_id, int64_t *data_id,
                 hc_error *err)
{
    static const char sql[] =
        "SELECT coalesce(cached_from, id) FROM jobs WHERE id = ?";
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, job_id);
    int rc = sqlite3_step(st);
    int status = HC_OK;
    if (rc == SQLITE_ROW)
        *data_id = sqlite3_column_int64(st, 0);
    else if (rc == SQLITE_DONE)
        status = hc_error_set(err, HC_STORE_ENOTFOUND, NULL, "no job %lld",
                              (long long)job_id);
    else
        status = hc__sql_error(db, "read job", err);
    sqlite3_reset(st);
    return status;
}

int hc_store_curve_put(hc_store *db, int64_t job_id, const char *name,
                       const char *json, hc_error *err)
{
    static const char sql[] =
        "INSERT OR REPLACE INTO curves(job_id, name, json) VALUES (?, ?, ?)";
    if (!name || !*name)
        return hc_error_set(err, HC_EINVAL, "name", "name: must not be empty");
    if (!json)
        return hc_error_set(err, HC_EINVAL, "json", "json: missing");
    sqlite3_stmt *st;
    int rc = hc__begin_stmt(db, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    sqlite3_bind_int64(st, 1, job_id);
    if ((rc = hc__bind_text(db, st, 2, name, "name", err)) != HC_OK
        || (rc = hc__bind_text(db, st, 3, json, "json", err)) != HC_OK
        || (rc = hc__exec_stmt(db, st, "store curve", err)) != HC_OK)
        goto fail;
    return hc__commit(db, err);

fail:
    hc__rollback(db);
    return rc;
}

int hc_store_results_get(hc_store *db, int64_t job_id, char **json,
                         hc_error *err)
{
    static const char sql[] = "SELECT state, results_json FROM jobs WHERE id = ?";
    *json = NULL;
    sqlite3_stmt *st = hc__stmt(db, sql, err);
    if (!st)
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(st, 1, job_id);
    int rc = sqlite3_step(st);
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

/* The cached statement sql over a job's recorded data, with ?1 bound to
 * the job that holds it (job_id or its cached_from): the opening of every
 * curve read.  HC_STORE_ENOTFOUND when the job is missing. */
static int data_stmt(hc_store *db, int64_t job_id, const char *sql,
                     sqlite3_stmt **st, hc_error *err)
{
    int64_t data_id;
    int rc = hc__data_job(db, job_id, &data_id, err);
    if (rc != HC_OK)
        return rc;
    if (!(*st = hc__stmt(db, sql, err)))
        return err ? err->code : HC_EIO;
    sqlite3_bind_int64(*st, 1, data_id);
    return HC_OK;
}

int hc_store_curve_list(hc_store *db, int64_t job_id, char ***names,
                        size_t *count, hc_error *err)
{
    static const char sql[] =
        "SELECT name FROM curves WHERE job_id = ? ORDER BY name";
    *names = NULL;
    *count = 0;
    sqlite3_stmt *st;
    int rc = data_stmt(db, job_id, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    char **list = NULL;
    size_t n = 0, cap = 0;
    int oom = 0;
    while (!oom && (rc = sqlite3_step(st)) == SQLITE_ROW) {
        if (n == cap) {
            size_t ncap = cap ? 2 * cap : 16;
            char **grown = realloc(list, ncap * sizeof *grown);
            if (!grown) {
                oom = 1;
                break;
            }
            list = grown;
            cap = ncap;
        }
        list[n] = hc__column_strdup(st, 0, &oom);
        if (!oom)
            n++;
    }
    sqlite3_reset(st);
    if (oom) {
        hc_store_names_free(list, n);
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    }
    if (rc != SQLITE_DONE) {
        hc_store_names_free(list, n);
        return hc__sql_error(db, "list curves", err);
    }
    *names = list;
    *count = n;
    return HC_OK;
}

int hc_store_curve_get(hc_store *db, int64_t job_id, const char *name,
                       char **json, hc_error *err)
{
    static const char sql[] =
        "SELECT json FROM curves WHERE job_id = ? AND name = ?";
    *json = NULL;
    if (!name)
        return hc_error_set(err, HC_EINVAL, "name", "name: missing");
    sqlite3_stmt *st;
    int rc = data_stmt(db, job_id, sql, &st, err);
    if (rc != HC_OK)
        return rc;
    if ((rc = hc__bind_text(db, st, 2, name, "name", err)) != HC_OK)
        return rc;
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
