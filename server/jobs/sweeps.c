/* hertzchain — sweeps in the jobs layer (see sweeps.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Submission was once one hc_pool_submit per run from the HTTP handler: a
 * BEGIN IMMEDIATE and an fsync per run (20 s for 10 000 runs), each run's
 * spec parsed twice, and a crash in the middle left the runs not yet
 * submitted looking "refused".  Now every run is prepared in memory first
 * (parsed once here; the expansion parsed each point once to check it),
 * and the sweep, its jobs and its run rows go in together in one
 * transaction: one fsync, and the whole sweep or nothing after a crash.
 * The admission rules are hc_pool_submit's own (jobs_internal.h), so a
 * run is treated exactly as the same job submitted alone.
 */
#include "jobs/sweeps.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jobs/jobs_internal.h"
#include "json/json_build.h"
#include "json/spec_json.h"
#include "sweep/sweep.h"

/* One run as prepared before the transaction. */
typedef struct prepared_run {
    hc__job_prepared job;        /* spec_json NULL when refused */
    char name[HC_SPEC_NAME_MAX];
    int code;                    /* the refusal, or HC_OK */
    char message[HC_ERROR_MESSAGE_MAX];
} prepared_run;

/* The store's admission callback: a run that is not a cache hit is
 * admitted as hc_pool_submit admits a job -- the per-job storage limit,
 * then the per-user queue limit. */
typedef struct admit_ctx {
    hc_pool *pool;
    const hc_user *user;
    const prepared_run *runs;
} admit_ctx;

static int admit_run(void *ctx, size_t run, int64_t queued, hc_error *refusal)
{
    admit_ctx *a = ctx;
    int rc = hc__job_storage_limit(a->pool, &a->runs[run].job.cost, "the job",
                                   refusal);
    return rc != HC_OK ? rc : hc__job_admit(a->pool, a->user, queued, refusal);
}

/* Prepare every run of ex into runs[] (calloc'ed by the caller): parse its
 * spec, predict its storage (costs[r]), apply the per-job size limit,
 * canonical text and hash.  A run over the size limit is kept with its
 * refusal; any other failure (a spec the prediction refuses, out of
 * memory) fails the whole sweep, as it would fail the job alone. */
static int prepare_runs(hc_pool *pool, const hc_sweep_expansion *ex,
                        prepared_run *runs, hc_job_cost *costs, hc_error *err)
{
    /* hc_spec is tens of KiB: one, on the heap, reused for every run. */
    hc_spec *spec = malloc(sizeof *spec);
    if (!spec)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    int rc = HC_OK;
    for (size_t r = 0; r < ex->n_runs && rc == HC_OK; r++) {
        prepared_run *p = &runs[r];
        hc_error rerr;
        hc_error_clear(&rerr);
        rc = hc_spec_from_json(ex->runs[r].spec, spec, err);
        if (rc != HC_OK)
            break;
        snprintf(p->name, sizeof p->name, "%s", spec->name);
        int src = hc__job_prepare(pool, spec, &p->job, &rerr);
        costs[r] = p->job.cost;
        if (src == HC_JOBS_ETOO_LARGE) {
            free(p->job.spec_json);
            p->job.spec_json = NULL;
            p->code = src;
            snprintf(p->message, sizeof p->message, "%s", rerr.message);
        } else if (src != HC_OK) {
            *err = rerr;
            rc = src;
        }
    }
    free(spec);
    return rc;
}

/* The texts the sweep row keeps: the request as sent and the expansion. */
static int sweep_texts(const json_t *request, const hc_sweep_expansion *ex,
                       char **req_text, char **ex_text, hc_error *err)
{
    json_t *stored = hc_sweep_expansion_to_json(ex);
    /* Shortest round-trip reals: the same doubles read back. */
    *req_text = hc__json_dumps_shortest(request, JSON_COMPACT);
    *ex_text = stored ? hc__json_dumps_shortest(stored, JSON_COMPACT) : NULL;
    json_decref(stored);
    if (*req_text && *ex_text)
        return HC_OK;
    free(*req_text);
    free(*ex_text);
    *req_text = *ex_text = NULL;
    return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
}

/* After the commit: the new queued jobs into the pool's memory, the cache
 * hits into its counters.  A job that cannot be queued in memory is
 * cancelled in the database too, so that nothing claims it will run. */
static void queue_stored(hc_pool *pool, hc_store *db, const hc_user *user,
                         int64_t sweep_id, const hc_sweep_job_in *jobs,
                         const prepared_run *runs, size_t n)
{
    int64_t hits = 0;
    for (size_t r = 0; r < n; r++) {
        if (jobs[r].outcome == HC_SWEEP_RUN_CACHED)
            hits++;
        if (jobs[r].outcome != HC_SWEEP_RUN_QUEUED ||
            hc__pool_enqueue(pool, user->id, jobs[r].job_id,
                             runs[r].job.replicas,
                             runs[r].job.canonical_key) == HC_OK)
            continue;
        hc_error e2;
        if (hc_store_job_cancel_queued(db, jobs[r].job_id, &e2) != HC_OK)
            fprintf(stderr, "hertzchaind: sweep %lld: job %lld: %s\n",
                    (long long)sweep_id, (long long)jobs[r].job_id,
                    e2.message);
    }
    if (hits)
        hc__pool_count_cache_hits(pool, hits);
}

int hc_sweep_submit(hc_pool *pool, hc_store *db, const hc_user *user,
                    const json_t *request, int64_t *sweep_id,
                    hc_sweep_expansion **ex_out, hc_error *err)
{
    if (ex_out)
        *ex_out = NULL;
    if (!pool || !db || !user || !request)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "sweep submit: missing argument");
    hc_error_clear(err);
    hc_sweep_request *req = NULL;
    hc_sweep_expansion *ex = NULL;
    prepared_run *runs = NULL;
    hc_sweep_job_in *jobs = NULL;
    hc_job_cost *costs = NULL;
    char *req_text = NULL, *ex_text = NULL;
    size_t n_runs = 0;
    int rc = hc_sweep_request_from_json(request, &req, err);
    if (rc == HC_OK)
        rc = hc_sweep_expand(req, &ex, err);
    if (rc != HC_OK)
        goto out;
    /* A stopping pool would refuse every run: refuse the sweep instead of
     * storing one whose runs all failed. */
    if (hc__pool_stopping(pool)) {
        rc = hc_error_set(err, HC_JOBS_ESTOPPING, NULL,
                          "the server is shutting down; submit again later");
        goto out;
    }
    n_runs = ex->n_runs;
    runs = calloc(n_runs, sizeof *runs);
    jobs = calloc(n_runs, sizeof *jobs);
    costs = calloc(n_runs, sizeof *costs);
    if (!runs || !jobs || !costs) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto out;
    }
    if ((rc = prepare_runs(pool, ex, runs, costs, err)) != HC_OK ||
        (rc = sweep_texts(request, ex, &req_text, &ex_text, err)) != HC_OK)
        goto out;
    for (size_t r = 0; r < n_runs; r++) {
        const prepared_run *p = &runs[r];
        jobs[r] = (hc_sweep_job_in){
            .name = p->name,
            .spec_json = p->job.spec_json,
            .spec_hash = p->job.hash,
            .size = p->job.size,
            .cache = p->job.cache,
            .predicted_bytes = (int64_t)ceil(p->job.cost.total_bytes),
            .canonical_key = p->job.canonical_key,
            .error_code = p->code,
            .error = p->code ? p->message : NULL,
        };
    }
    char what[64];
    snprintf(what, sizeof what, "the sweep's %zu runs", n_runs);

    /* submit_mu: no single submission counts the queue between this
     * sweep's count and its inserts (the limit holds across both). */
    admit_ctx actx = {pool, user, runs};
    int64_t id = 0;
    pthread_mutex_lock(&pool->submit_mu);
    if (hc__pool_stopping(pool))
        rc = hc_error_set(err, HC_JOBS_ESTOPPING, NULL,
                          "the server is shutting down; submit again later");
    else
        /* The sweep's storage as a whole (the owner's quota, the free
         * disk) under submit_mu, against every reservation made so far;
         * its jobs' own reservations go in with them. */
        rc = hc_pool_storage_check(pool, db, user, costs, n_runs, what, err);
    if (rc == HC_OK)
        rc = hc_store_sweep_insert(db, user->id, ex->name, req_text, ex_text,
                                   (int64_t)ex->n_points, ex->replicas, jobs,
                                   admit_run, &actx, &id, err);
    if (rc == HC_OK)
        queue_stored(pool, db, user, id, jobs, runs, ex->n_runs);
    pthread_mutex_unlock(&pool->submit_mu);
    if (rc == HC_OK && sweep_id)
        *sweep_id = id;
    if (rc == HC_OK && ex_out) {
        *ex_out = ex;
        ex = NULL;
    }
out:
    for (size_t r = 0; runs && r < n_runs; r++)
        hc__job_prepared_clear(&runs[r].job);
    free(runs);
    free(jobs);
    free(costs);
    free(req_text);
    free(ex_text);
    hc_sweep_expansion_free(ex);
    hc_sweep_request_free(req);
    return rc;
}

int hc_sweep_runs_live(hc_pool *pool, hc_store *db, int64_t sweep_id,
                       hc_sweep_run_row **runs, size_t *count, hc_error *err)
{
    int rc = hc_store_sweep_runs(db, sweep_id, runs, count, err);
    if (rc != HC_OK)
        return rc;
    for (size_t i = 0; i < *count; i++) {
        hc_sweep_run_row *r = &(*runs)[i];
        hc_job_live live;
        if (r->job_id > 0 && r->job_state >= 0 &&
            !hc_job_state_final(r->job_state) &&
            hc_pool_live(pool, r->job_id, &live)) {
            r->job_state = live.state;
            r->fraction = live.progress.fraction;
        }
    }
    return HC_OK;
}

void hc_sweep_view_clear(hc_sweep_view *v)
{
    for (size_t i = 0; v->results && i < v->n_runs; i++)
        json_decref(v->results[i]);
    free(v->results);
    hc_sweep_runs_free(v->runs, v->n_runs);
    hc_sweep_expansion_free(v->ex);
    hc_sweep_row_clear(&v->row);
    memset(v, 0, sizeof *v);
}

int hc_sweep_view_load(hc_pool *pool, hc_store *db, int64_t id, bool full,
                       hc_sweep_expansion *given, hc_sweep_view *v,
                       hc_error *err)
{
    memset(v, 0, sizeof *v);
    v->ex = given;
    bool read_ex = full && !given;
    int rc = hc_store_sweep_get(db, id, read_ex, &v->row, err);
    if (rc == HC_OK)
        rc = hc_sweep_runs_live(pool, db, id, &v->runs, &v->n_runs, err);
    if (rc != HC_OK || !full)
        return rc;
    if (read_ex) {
        json_error_t jerr;
        json_t *ej = json_loads(v->row.expansion_json ? v->row.expansion_json
                                                      : "",
                                0, &jerr);
        rc = ej ? hc_sweep_expansion_from_json(ej, &v->ex, err)
                : hc_error_set(err, HC_EINTERNAL, NULL,
                               "sweep %lld: stored expansion unreadable: %s",
                               (long long)id, jerr.text);
        json_decref(ej);
        /* The texts are read once; the view keeps the parsed form. */
        free(v->row.request_json);
        free(v->row.expansion_json);
        v->row.request_json = v->row.expansion_json = NULL;
        if (rc != HC_OK)
            return rc;
    }
    if (v->ex->n_runs != v->n_runs)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "sweep %lld: %zu runs stored, %zu expanded",
                            (long long)id, v->n_runs, v->ex->n_runs);
    v->results = calloc(v->n_runs ? v->n_runs : 1, sizeof *v->results);
    if (!v->results)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    for (size_t i = 0; i < v->n_runs; i++) {
        if (v->runs[i].job_state != HC_JOB_SUCCEEDED)
            continue;
        char *text = NULL;
        hc_error rerr;
        if (hc_store_results_get(db, v->runs[i].job_id, &text, &rerr) == HC_OK) {
            v->results[i] = json_loads(text, 0, NULL);
            free(text);
        }
    }
    return HC_OK;
}

hc_sweep_counts hc_sweep_count_runs(const hc_sweep_run_row *runs, size_t n)
{
    hc_sweep_counts c = {0};
    double done = 0.0;
    for (size_t i = 0; i < n; i++) {
        switch (runs[i].job_state) {
        case HC_JOB_QUEUED: c.queued++; break;
        case HC_JOB_RUNNING:
            c.running++;
            done += runs[i].fraction;
            break;
        case HC_JOB_SUCCEEDED: c.succeeded++; break;
        case HC_JOB_FAILED: c.failed++; break;
        case HC_JOB_CANCELLED: c.cancelled++; break;
        default: c.refused++; break;
        }
    }
    done += (double)(c.succeeded + c.failed + c.cancelled + c.refused);
    c.fraction = n ? done / (double)n : 1.0;
    return c;
}

const char *hc_sweep_state(const hc_sweep_counts *c, bool cancelled)
{
    if (c->queued || c->running) {
        if (cancelled)
            return "cancelling";
        return c->running || c->succeeded || c->failed ? "running" : "queued";
    }
    if (cancelled && c->cancelled)
        return "cancelled";
    if (!c->failed && !c->refused && !c->cancelled)
        return "succeeded";
    return c->succeeded ? "partial" : "failed";
}

const char *hc_sweep_run_state(const hc_sweep_run_row *run)
{
    return run->job_state >= 0 ? hc_job_state_name(run->job_state)
                               : "refused";
}

int hc_sweep_cancel(hc_pool *pool, hc_store *db, int64_t sweep_id,
                    hc_error *err)
{
    int rc = hc_store_sweep_mark_cancelled(db, sweep_id, err);
    hc_sweep_run_row *runs = NULL;
    size_t n = 0;
    if (rc == HC_OK)
        rc = hc_store_sweep_runs(db, sweep_id, &runs, &n, err);
    if (rc != HC_OK)
        return rc;
    /* Queued jobs become cancelled at once, running ones stop at their next
     * progress call; finished ones stay as they are. */
    for (size_t i = 0; i < n; i++) {
        if (runs[i].job_id <= 0 || runs[i].job_state < 0 ||
            hc_job_state_final(runs[i].job_state))
            continue;
        hc_error cerr;
        int crc = hc_pool_cancel(pool, db, runs[i].job_id, &cerr);
        if (crc != HC_OK && crc != HC_STORE_ECONFLICT)
            fprintf(stderr, "hertzchaind: cancel sweep %lld job %lld: %s\n",
                    (long long)sweep_id, (long long)runs[i].job_id,
                    cerr.message);
    }
    hc_sweep_runs_free(runs, n);
    return HC_OK;
}
