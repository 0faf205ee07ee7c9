/* hertzchain — the job pool's storage side: a job's predicted cost, the
 * limits checked before anything is written (per job, the owner's quota,
 * the free disk), and deletion with the pages returned.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The prediction is an upper bound: raw bytes (the store may compress),
 * the largest checkpoint the run can write, the curves at their caps.  A
 * job admitted against it cannot store more unless a limit changes under
 * it; the runner checks the quota and the disk floor again as it writes
 * (runner.c) and fails the job cleanly, keeping what it stored.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/statvfs.h>
#include <time.h>

#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"
#include "jobs/jobs_internal.h"
#include "store/sweeps.h"

/* The spec field that sets each stored stream's size. */
static const char *const stream_fields[] = {
    "/record/every_us", "/record/ke_density_every_us",
    "/record/grain_velocities_every_us", "/record/late_velocities",
    "/record"};

int hc_job_cost_predict(const hc_spec *spec, hc_job_cost *out, hc_error *err)
{
    memset(out, 0, sizeof *out);
    hc_record_plan plan;
    int rc = hc_record_plan_from_spec(spec, &plan, err);
    if (rc != HC_OK)
        return rc;
    hc_analysis_extend_plan(spec, &plan);
    rc = hc_record_cost_predict(spec, &plan, &out->record, err);
    if (rc != HC_OK)
        return rc;
    double state, outputs;
    hc_analysis_storage_bound(spec, &out->record, &state, &outputs);
    /* The job's checkpoint: a header, the integrator's and the analyses'. */
    out->checkpoint_bytes = 64.0 + out->record.checkpoint_bytes + state;
    out->output_bytes = outputs;
    /* An ensemble of K replicas: K runs of work and K checkpoints at once
     * (each replica keeps its own while it runs); only replica 0 stores
     * streams and curves; every replica stores its results (the 64 KiB
     * results bound of hc_analysis_storage_bound each), and the aggregate
     * carries K values of every scalar (another 64 KiB per replica). */
    int k = spec->ensemble.replicas > 1 ? spec->ensemble.replicas : 1;
    if (k > 1) {
        out->record.grain_steps *= k;
        out->checkpoint_bytes *= k;
        out->output_bytes += (2.0 * k - 1.0) * 65536.0;
    }
    out->total_bytes = out->record.stream_bytes + out->checkpoint_bytes +
                       out->output_bytes;
    out->largest = HC_STREAM_SERIES;
    for (int s = 0; s < 5; s++)
        if (out->record.streams[s].bytes >
            out->record.streams[out->largest].bytes)
            out->largest = s;
    out->field = stream_fields[out->largest];
    return HC_OK;
}

int hc_job_size(const hc_spec *spec, double *size, hc_error *err)
{
    hc_job_cost c;
    int rc = hc_job_cost_predict(spec, &c, err);
    *size = rc == HC_OK ? c.record.grain_steps : 0;
    return rc;
}

double hc_pool_quota_of(const hc_pool *pool, const hc_user_usage *u)
{
    return u->quota_bytes >= 0 ? (double)u->quota_bytes
                               : pool->cfg.storage_quota_bytes;
}

const char *hc__bytes_text(double b, char buf[64])
{
    /* Binary units, as the flags (--max-job-storage-mb is MiB). */
    static const char *const unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
    double v = b;
    int u = 0;
    while (fabs(v) >= 1024.0 && u < 5) {
        v /= 1024.0;
        u++;
    }
    snprintf(buf, 64, "%.4g %s (%.0f bytes)", v, unit[u], b);
    return buf;
}

double hc__free_disk_bytes(const char *db_path)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", db_path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *(slash == dir ? slash + 1 : slash) = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    struct statvfs vf;
    if (statvfs(dir, &vf) != 0)
        return -1;
    return (double)vf.f_bavail * (double)vf.f_frsize;
}

int hc__job_storage_limit(const hc_pool *pool, const hc_job_cost *c,
                          const char *who, hc_error *err)
{
    if (!(c->total_bytes > pool->cfg.max_job_storage_bytes))
        return HC_OK;
    char b1[64], b2[64], b3[64];
    const hc_stream_cost *s = &c->record.streams[c->largest];
    return hc_error_set(
        err, HC_JOBS_ESTORAGE, c->field,
        "%s: %s would store %s, over the per-job storage limit of "
        "%s (--max-job-storage-mb); its %s stream alone is %s "
        "(%lld rows of %zu values)",
        c->field, who, hc__bytes_text(c->total_bytes, b1),
        hc__bytes_text(pool->cfg.max_job_storage_bytes, b2),
        hc_stream_name(c->largest), hc__bytes_text(s->bytes, b3),
        (long long)s->rows, s->ncols);
}

int hc_pool_storage_check(hc_pool *pool, hc_store *db, const hc_user *user,
                          const hc_job_cost *costs, size_t n,
                          const char *what, hc_error *err)
{
    char b1[64], b2[64], b3[64], b4[64];
    double total = 0;
    size_t worst = n;
    for (size_t i = 0; i < n; i++) {
        const hc_job_cost *c = &costs[i];
        bool alone_too_big = c->total_bytes > pool->cfg.max_job_storage_bytes ||
                             c->record.grain_steps > pool->cfg.max_job_size;
        /* A sweep's run over a per-job limit is refused on its own when
         * the sweep is stored (a failed run; the others go on), so it
         * neither counts towards the sweep's total nor sinks the sweep. */
        if (n > 1 && alone_too_big)
            continue;
        total += c->total_bytes;
        if (worst == n || c->total_bytes > costs[worst].total_bytes)
            worst = i;
        if (c->total_bytes > pool->cfg.max_job_storage_bytes) {
            char who[96];
            if (n > 1)
                snprintf(who, sizeof who, "run %zu of %s", i, what);
            else
                snprintf(who, sizeof who, "%s", what);
            return hc__job_storage_limit(pool, c, who, err);
        }
    }
    if (worst == n)
        return HC_OK;
    const hc_job_cost *w = &costs[worst];
    hc_user_usage u;
    int rc = hc_store_user_usage(db, user->id, &u, err);
    if (rc != HC_OK)
        return rc;
    double quota = hc_pool_quota_of(pool, &u);
    double held = (double)u.stored_bytes + (double)u.reserved_bytes;
    if (held + total > quota)
        return hc_error_set(
            err, HC_JOBS_EQUOTA, w->field,
            "%s: %s would store up to %s, and user '%s' already holds or "
            "reserves %s of a storage quota of %s; delete jobs "
            "(hertzchain delete ID) or ask an admin for more (the largest "
            "stream: %s, %s)",
            w->field, what, hc__bytes_text(total, b1), user->name,
            hc__bytes_text(held, b2), hc__bytes_text(quota, b3),
            hc_stream_name(w->largest),
            hc__bytes_text(w->record.streams[w->largest].bytes, b4));
    double free_b = hc__free_disk_bytes(pool->cfg.db_path);
    if (free_b >= 0 && free_b - total < pool->cfg.min_free_disk_bytes)
        return hc_error_set(
            err, HC_JOBS_EDISK, w->field,
            "%s: %s would store up to %s, and the database's disk has %s "
            "free, which would leave less than the floor of %s "
            "(--min-free-disk-mb)",
            w->field, what, hc__bytes_text(total, b1), hc__bytes_text(free_b, b2),
            hc__bytes_text(pool->cfg.min_free_disk_bytes, b3));
    return HC_OK;
}

/* ------------------------------------------------------------------ */
/* Deletion                                                              */

/* Whether the pool still holds job id (queued or running) in memory. */
static bool pool_holds(hc_pool *pool, int64_t id)
{
    hc_job_live l;
    return hc_pool_live(pool, id, &l);
}

/* Cancel job id and wait until it is final in the database (a running
 * job stops within ~1/progress_hz s; give it 10 s). */
static int cancel_and_wait(hc_pool *pool, hc_store *db, int64_t id,
                           hc_error *err)
{
    int rc = hc_pool_cancel(pool, db, id, err);
    if (rc != HC_OK)
        return rc;
    for (int i = 0; i < 1000; i++) {
        hc_job job;
        rc = hc_store_job_get(db, id, false, &job, err);
        if (rc != HC_OK)
            return rc;
        bool final = hc_job_state_final(job.state);
        hc_job_clear(&job);
        if (final && !pool_holds(pool, id))
            return HC_OK;
        struct timespec ts = {0, 10 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    return hc_error_set(err, HC_STORE_EBUSY, NULL,
                        "job %lld did not stop within 10 s; try again",
                        (long long)id);
}

/* Return the freed pages; a failure here loses nothing (the pages stay
 * free for reuse), so it is only logged. */
static void reclaim(hc_store *db)
{
    hc_error e;
    hc_error_clear(&e);
    if (hc_store_reclaim(db, NULL, &e) != HC_OK)
        fprintf(stderr, "hertzchaind: incremental vacuum: %s\n", e.message);
}

int hc_pool_delete(hc_pool *pool, hc_store *db, int64_t job_id, hc_error *err)
{
    int rc = cancel_and_wait(pool, db, job_id, err);
    if (rc == HC_OK)
        rc = hc_store_job_delete(db, job_id, err);
    if (rc == HC_OK)
        reclaim(db);
    return rc;
}

int hc_pool_sweep_delete(hc_pool *pool, hc_store *db, int64_t sweep_id,
                         hc_error *err)
{
    hc_sweep_run_row *runs = NULL;
    size_t n = 0;
    int rc = hc_store_sweep_runs(db, sweep_id, &runs, &n, err);
    if (rc != HC_OK)
        return rc;
    /* Cancel every run first (queued ones at once), then wait for each. */
    for (size_t i = 0; i < n && rc == HC_OK; i++)
        if (runs[i].job_id > 0 && !hc_job_state_final(runs[i].job_state))
            rc = hc_pool_cancel(pool, db, runs[i].job_id, err);
    for (size_t i = 0; i < n && rc == HC_OK; i++)
        if (runs[i].job_id > 0 && !hc_job_state_final(runs[i].job_state))
            rc = cancel_and_wait(pool, db, runs[i].job_id, err);
    hc_sweep_runs_free(runs, n);
    if (rc == HC_OK)
        rc = hc_store_sweep_delete(db, sweep_id, err);
    if (rc == HC_OK)
        reclaim(db);
    return rc;
}
