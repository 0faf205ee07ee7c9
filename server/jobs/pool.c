/* hertzchain — the job pool: worker threads, submission with limits and
 * the result cache, cancellation, live progress and its subscription,
 * start-up recovery and the graceful stop.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Locking: pool->mu guards the queue, the live entries and the flags; it
 * is never held across database work or engine calls.  submit_mu only
 * serialises submissions so that the per-user queue limit is exact.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "hertzchain/canonical.h"
#include "hertzchain/sim.h"
#include "hertzchain/system.h"
#include "json/json_build.h"
#include "json/spec_json.h"
#include "jobs/jobs_internal.h"
#include "jobs/slurm.h"
#include "store/replicas.h"

/* Defaults of jobs.h; workers = online CPUs. */
void hc_pool_config_init(hc_pool_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    cfg->workers = cpus > 0 ? (int)cpus : 1;
    cfg->max_queued_per_user = 1000;
    cfg->max_job_size = 1e11;
    cfg->max_job_storage_bytes = 512.0 * 1024 * 1024;
    cfg->storage_quota_bytes = 10.0 * 1024 * 1024 * 1024;
    cfg->min_free_disk_bytes = 1024.0 * 1024 * 1024;
    cfg->checkpoint_every_s = 5.0;
    cfg->progress_hz = 20.0;
    cfg->start_paused = false;
    cfg->executor = HC_EXECUTOR_LOCAL;
    cfg->slurm.max_in_flight = 256;
    cfg->slurm.poll_s = 5.0;
    cfg->slurm.run_checkpoint_s = 30.0;
}

/* ------------------------------------------------------------------ */
/* Live entries                                                          */

hc__live *hc__live_find(hc_pool *pool, int64_t id)
{
    size_t lo = 0, hi = pool->nlive;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (pool->live[mid].id < id)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < pool->nlive && pool->live[lo].id == id ? &pool->live[lo] : NULL;
}

void hc__live_touch(hc_pool *pool, hc__live *e)
{
    e->version = ++pool->version;
    pthread_cond_broadcast(&pool->change_cv);
}

/* Under mu: add a queued entry for id (kept ascending) with room for the
 * progress of its k replicas. */
static int live_add(hc_pool *pool, int64_t id, int k)
{
    if (hc__live_find(pool, id))
        return HC_OK;
    if (pool->nlive == pool->cap_live) {
        size_t ncap = pool->cap_live ? 2 * pool->cap_live : 64;
        hc__live *grown = realloc(pool->live, ncap * sizeof *grown);
        if (!grown)
            return HC_ENOMEM;
        pool->live = grown;
        pool->cap_live = ncap;
    }
    hc_job_progress *reps = NULL;
    if (k > 1 && !(reps = calloc((size_t)k, sizeof *reps)))
        return HC_ENOMEM;
    size_t pos = pool->nlive;
    while (pos > 0 && pool->live[pos - 1].id > id)
        pos--;
    memmove(&pool->live[pos + 1], &pool->live[pos],
            (pool->nlive - pos) * sizeof *pool->live);
    memset(&pool->live[pos], 0, sizeof pool->live[pos]);
    pool->live[pos].id = id;
    pool->live[pos].state = HC_JOB_QUEUED;
    pool->live[pos].replicas = k > 1 ? k : 1;
    pool->live[pos].reps = reps;
    pool->nlive++;
    hc__live_touch(pool, &pool->live[pos]);
    return HC_OK;
}

void hc__live_sum(hc__live *e)
{
    if (!e->reps)
        return;
    /* Replicas that have not reported yet count with the largest known
     * total (they share dt and t_end; a nudge moves dt by ~1e-9 at most). */
    int64_t total_one = 0;
    for (int r = 0; r < e->replicas; r++)
        if (e->reps[r].steps_total > total_one)
            total_one = e->reps[r].steps_total;
    hc_job_progress p;
    memset(&p, 0, sizeof p);
    p.t_us = INFINITY;
    for (int r = 0; r < e->replicas; r++) {
        const hc_job_progress *q = &e->reps[r];
        p.steps += q->steps;
        p.steps_total += q->steps_total > 0 ? q->steps_total : total_one;
        p.steps_per_s += q->steps_per_s;
        if (q->t_us < p.t_us)
            p.t_us = q->t_us;
        if (q->energy_rel_error > p.energy_rel_error)
            p.energy_rel_error = q->energy_rel_error;
    }
    p.fraction = p.steps_total > 0 ? (double)p.steps / (double)p.steps_total
                                   : 0;
    p.eta_s = p.steps_per_s > 0
                  ? (double)(p.steps_total - p.steps) / p.steps_per_s : 0;
    e->progress = p;
}

void hc__live_remove(hc_pool *pool, int64_t id)
{
    hc__live *e = hc__live_find(pool, id);
    if (!e)
        return;
    size_t pos = (size_t)(e - pool->live);
    free(e->reps);
    memmove(&pool->live[pos], &pool->live[pos + 1],
            (pool->nlive - pos - 1) * sizeof *pool->live);
    pool->nlive--;
    pool->version++;
    pthread_cond_broadcast(&pool->change_cv);
}

/* Under mu: queue job id for owner in memory: its entry (for k replicas)
 * and the tasks of the replicas listed in reps[0 … n-1] (NULL: replica 0
 * alone, n ignored). */
static int enqueue_locked(hc_pool *pool, int64_t owner, int64_t id, int k,
                          const int *reps, size_t n)
{
    int rc = live_add(pool, id, k);
    size_t pushed = 0;
    if (!reps)
        n = 1;
    for (size_t i = 0; i < n && rc == HC_OK; i++, pushed++)
        rc = hc__sched_push(&pool->sched, owner,
                            hc__task(id, reps ? reps[i] : 0));
    if (rc != HC_OK) {
        hc__sched_remove_range(&pool->sched, hc__task(id, 0),
                               hc__task(id, HC__TASK_SLOTS - 1));
        hc__live_remove(pool, id);
    } else {
        pthread_cond_broadcast(&pool->work_cv);
    }
    return rc;
}

/* Replicas K of a stored canonical spec ("ensemble" is written only when
 * K > 1); 1 when it cannot be read (then the runner fails the job on its
 * spec). */
static int spec_replicas(const char *spec_json)
{
    json_t *root = spec_json ? json_loads(spec_json, 0, NULL) : NULL;
    json_t *k = json_object_get(json_object_get(root, "ensemble"), "replicas");
    int v = json_is_integer(k) ? (int)json_integer_value(k) : 1;
    json_decref(root);
    return v >= 1 && v <= HC_ENSEMBLE_MAX_REPLICAS ? v : 1;
}

/* ------------------------------------------------------------------ */
/* Workers                                                               */

/* A worker thread: pick jobs by the fair rule until the pool stops; the
 * worker owns its connection (opened by hc_pool_new, closed by
 * hc_pool_free after the join). */
static void *worker_main(void *arg)
{
    hc__worker *w = arg;
    hc_pool *pool = w->pool;
    for (;;) {
        pthread_mutex_lock(&pool->mu);
        while (!pool->stopping && (pool->paused || pool->sched.total == 0)) {
            if (pool->sched.nparked == 0) {
                pthread_cond_wait(&pool->work_cv, &pool->mu);
                continue;
            }
            /* Parked jobs wait for a run of their system, which a local
             * worker's finish normally announces; look again after a
             * while in any case (a run elsewhere, a cancelled source). */
            struct timespec until;
            clock_gettime(CLOCK_REALTIME, &until);
            until.tv_nsec += 500000000L;
            if (until.tv_nsec >= 1000000000L) {
                until.tv_sec++;
                until.tv_nsec -= 1000000000L;
            }
            if (pthread_cond_timedwait(&pool->work_cv, &pool->mu, &until) ==
                ETIMEDOUT)
                hc__sched_unpark(&pool->sched);
        }
        int64_t task = 0, owner = 0;
        bool got = !pool->stopping &&
                   hc__sched_pop(&pool->sched, &task, &owner);
        if (got) {
            hc__live *e = hc__live_find(pool, hc__task_job(task));
            if (e) {
                e->state = HC_JOB_RUNNING;
                e->running++;
                hc__live_touch(pool, e);
            }
            pool->running++;
            pool->counters.jobs_started++;
        }
        pthread_mutex_unlock(&pool->mu);
        if (!got)
            break;
        /* A task of a job with a canonical key (a single job, or one
         * replica of an ensemble) may be derived from a run of its
         * system, or wait for one being run (derive.c). */
        int64_t id = hc__task_job(task), source = 0;
        hc__pick pick = hc__derive_decide(w, task, &source);
        if (pick == HC__PICK_DEFER) {
            pthread_mutex_lock(&pool->mu);
            hc__live *e = hc__live_find(pool, id);
            if (e) {
                if (e->running > 0)
                    e->running--;
                /* (derive.c defers a replica only while none of its
                 * job's other replicas runs) */
                if (e->running == 0)
                    e->state = HC_JOB_QUEUED;
                hc__live_touch(pool, e);
            }
            pool->running--;
            pool->counters.jobs_started--;
            bool parked = hc__sched_park(&pool->sched, owner, task) == HC_OK;
            pthread_mutex_unlock(&pool->mu);
            if (parked)
                continue;
            pick = HC__PICK_RUN;   /* no memory to park it: just run it */
            pthread_mutex_lock(&pool->mu);
            e = hc__live_find(pool, id);
            if (e) {
                e->state = HC_JOB_RUNNING;
                e->running++;
            }
            pool->running++;
            pool->counters.jobs_started++;
            pthread_mutex_unlock(&pool->mu);
        }
        if (pick != HC__PICK_DERIVE || !hc__derive_task(w, task, source))
            hc__run_task(w, task);
        pthread_mutex_lock(&pool->mu);
        pool->running--;
        /* A finished run may be the source parked jobs wait for. */
        if (pool->sched.nparked > 0) {
            hc__sched_unpark(&pool->sched);
            pthread_cond_broadcast(&pool->work_cv);
        }
        pthread_mutex_unlock(&pool->mu);
    }
    return NULL;
}

/* ------------------------------------------------------------------ */
/* Life cycle                                                            */

/* Queue a queued job found at start-up: a single job as its replica 0;
 * an ensemble with the replicas that are not final (each resumes from its
 * own checkpoint; running ones were left by a crash or a stop and go back
 * to queued), all K when it never started, or only replica 0 when every
 * replica is final (a crash between the last replica's end and the job's:
 * the runner finds replica 0 final and finishes the job). */
static int recover_one(hc_pool *pool, hc_store *db, int64_t id, int64_t owner,
                       hc_error *err)
{
    hc_job job;
    int rc = hc_store_job_get(db, id, true, &job, err);
    if (rc != HC_OK)
        return rc == HC_STORE_ENOTFOUND ? HC_OK : rc;
    int k = spec_replicas(job.spec_json);
    hc_job_clear(&job);
    int reps[HC_ENSEMBLE_MAX_REPLICAS];
    size_t nreps = 0;
    if (k > 1) {
        if ((rc = hc_store_replicas_requeue(db, id, err)) != HC_OK)
            return rc;
        hc_replica_row *rows = NULL;
        size_t nrows = 0;
        if ((rc = hc_store_replicas_get(db, id, false, &rows, &nrows, err))
            != HC_OK)
            return rc;
        for (size_t r = 0; r < nrows; r++)
            if (!hc_job_state_final(rows[r].state) &&
                rows[r].replica < HC_ENSEMBLE_MAX_REPLICAS)
                reps[nreps++] = rows[r].replica;
        if (nrows == 0)
            for (int r = 0; r < k; r++)
                reps[nreps++] = r;
        if (nreps == 0)
            reps[nreps++] = 0;
        hc_replica_rows_free(rows, nrows);
    } else {
        reps[nreps++] = 0;
    }
    pthread_mutex_lock(&pool->mu);
    if (enqueue_locked(pool, owner, id, k, reps, nreps) != HC_OK)
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    pthread_mutex_unlock(&pool->mu);
    return rc;
}

/* Start-up recovery: jobs a crash (or a stop) left 'running' go back to
 * the queue; they resume from their checkpoint when picked.  Then every
 * queued job enters the in-memory queue, oldest first. */
static int recover(hc_pool *pool, hc_store *db, hc_error *err)
{
    int64_t *ids = NULL, *owners = NULL;
    size_t n = 0;
    int rc = hc_store_job_ids_in_state(db, HC_JOB_RUNNING, &ids, NULL, &n, err);
    if (rc != HC_OK)
        return rc;
    for (size_t i = 0; i < n && rc == HC_OK; i++) {
        rc = hc_store_job_requeue(db, ids[i], err);
        /* Moved on since the listing (it cannot be running any more):
         * nothing to recover. */
        if (rc == HC_STORE_ECONFLICT)
            rc = HC_OK;
    }
    free(ids);
    if (rc != HC_OK)
        return rc;
    rc = hc_store_job_ids_in_state(db, HC_JOB_QUEUED, &ids, &owners, &n, err);
    if (rc != HC_OK)
        return rc;
    for (size_t i = 0; i < n && rc == HC_OK; i++)
        rc = recover_one(pool, db, ids[i], owners[i], err);
    free(ids);
    free(owners);
    return rc;
}

hc_pool *hc_pool_new(const hc_pool_config *cfg, hc_error *err)
{
    if (!cfg || !cfg->db_path || !*cfg->db_path) {
        hc_error_set(err, HC_EINVAL, "db_path", "db_path: missing");
        return NULL;
    }
    if (cfg->executor == HC_EXECUTOR_SLURM &&
        (cfg->slurm.max_in_flight < 1 || cfg->slurm.max_in_flight > 100000 ||
         !(cfg->slurm.poll_s >= 0.1) || !(cfg->slurm.run_checkpoint_s > 0))) {
        hc_error_set(err, HC_EINVAL, "slurm",
                     "--slurm-max-in-flight must be in 1..100000, "
                     "--slurm-poll-s at least 0.1 and the run checkpoint "
                     "interval > 0");
        return NULL;
    }
    if (cfg->executor != HC_EXECUTOR_SLURM &&
        (cfg->workers < 1 || cfg->workers > 1024)) {
        hc_error_set(err, HC_EINVAL, "workers",
                     "workers: %d is not in 1..1024", cfg->workers);
        return NULL;
    }
    if (!(cfg->max_job_size > 0) || cfg->max_queued_per_user < 1
        || !(cfg->max_job_storage_bytes > 0) || !(cfg->storage_quota_bytes >= 0)
        || !(cfg->min_free_disk_bytes >= 0)
        || !(cfg->checkpoint_every_s > 0) || !(cfg->progress_hz > 0)) {
        hc_error_set(err, HC_EINVAL, "limits",
                     "max_job_size, max_queued_per_user, checkpoint_every_s "
                     "and progress_hz must be > 0");
        return NULL;
    }
    hc_pool *pool = calloc(1, sizeof *pool);
    if (!pool) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    pool->cfg = *cfg;
    /* The Slurm executor: one dispatcher thread; one worker slot only for
     * the start-up connection. */
    if (cfg->executor == HC_EXECUTOR_SLURM)
        pool->cfg.workers = 1;
    cfg = &pool->cfg;
    pool->db_path = malloc(strlen(cfg->db_path) + 1);
    pool->workers = calloc((size_t)cfg->workers, sizeof *pool->workers);
    if (!pool->db_path || !pool->workers) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail_alloc;
    }
    strcpy(pool->db_path, cfg->db_path);
    pool->cfg.db_path = pool->db_path;
    pool->paused = cfg->start_paused;
    hc__sched_init(&pool->sched);
    /* change_cv runs on CLOCK_MONOTONIC (hc_pool_wait's deadlines); each
     * primitive is checked and unwound in reverse order, because
     * hc_pool_free may only destroy what exists. */
    pthread_condattr_t ca;
    if (pthread_condattr_init(&ca) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create a condition attribute");
        goto fail_alloc;
    }
    int bad = pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    if (bad || pthread_mutex_init(&pool->mu, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create the pool mutex");
        goto fail_attr;
    }
    if (pthread_mutex_init(&pool->submit_mu, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create the submit mutex");
        goto fail_mu;
    }
    if (pthread_cond_init(&pool->work_cv, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create work_cv");
        goto fail_submit_mu;
    }
    if (pthread_cond_init(&pool->change_cv, &ca) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create change_cv");
        goto fail_work_cv;
    }
    pthread_condattr_destroy(&ca);

    /* Every worker's connection is opened here, so that a bad path or
     * schema fails the start, not a thread later. */
    for (int i = 0; i < cfg->workers; i++) {
        pool->workers[i].pool = pool;
        pool->workers[i].index = i;
        pool->workers[i].db = hc_store_open(pool->db_path, err);
        if (!pool->workers[i].db)
            goto fail_workers;
    }
    if (recover(pool, pool->workers[0].db, err) != HC_OK)
        goto fail_workers;
    if (cfg->executor == HC_EXECUTOR_SLURM) {
        if (!(pool->slurm = hc__slurm_new(pool, err)))
            goto fail_workers;
        if (pthread_create(&pool->slurm_thread, NULL, hc__slurm_main,
                           pool->slurm) != 0) {
            hc_error_set(err, HC_ENOMEM, NULL,
                         "cannot start the Slurm dispatcher");
            goto fail_workers;
        }
        pool->slurm_started = true;
        pool->nworkers = cfg->workers;
        return pool;
    }
    for (int i = 0; i < cfg->workers; i++) {
        if (pthread_create(&pool->workers[i].thread, NULL, worker_main,
                           &pool->workers[i]) != 0) {
            hc_error_set(err, HC_ENOMEM, NULL, "cannot start worker %d", i);
            goto fail_workers;
        }
        pool->workers[i].started = true;
    }
    pool->nworkers = cfg->workers;
    return pool;

fail_workers:
    pool->nworkers = cfg->workers;
    hc_pool_free(pool);
    return NULL;

fail_work_cv:
    pthread_cond_destroy(&pool->work_cv);
fail_submit_mu:
    pthread_mutex_destroy(&pool->submit_mu);
fail_mu:
    pthread_mutex_destroy(&pool->mu);
fail_attr:
    pthread_condattr_destroy(&ca);
fail_alloc:
    free(pool->db_path);
    free(pool->workers);
    free(pool);
    return NULL;
}

void hc_pool_stop(hc_pool *pool)
{
    if (!pool)
        return;
    pthread_mutex_lock(&pool->mu);
    bool already = pool->stopped;
    pool->stopping = true;
    pool->stopped = true;
    pthread_cond_broadcast(&pool->work_cv);
    pthread_cond_broadcast(&pool->change_cv);
    pthread_mutex_unlock(&pool->mu);
    if (already)
        return;
    for (int i = 0; i < pool->nworkers; i++)
        if (pool->workers[i].started) {
            pthread_join(pool->workers[i].thread, NULL);
            pool->workers[i].started = false;
        }
    if (pool->slurm_started) {
        pthread_join(pool->slurm_thread, NULL);
        pool->slurm_started = false;
    }
}

void hc_pool_free(hc_pool *pool)
{
    if (!pool)
        return;
    hc_pool_stop(pool);
    for (int i = 0; i < pool->nworkers; i++)
        hc_store_close(pool->workers[i].db);
    hc__slurm_free(pool->slurm);
    hc__sched_free(&pool->sched);
    free(pool->live);
    pthread_cond_destroy(&pool->work_cv);
    pthread_cond_destroy(&pool->change_cv);
    pthread_mutex_destroy(&pool->submit_mu);
    pthread_mutex_destroy(&pool->mu);
    free(pool->workers);
    free(pool->db_path);
    free(pool);
}

const hc_pool_config *hc_pool_config_of(const hc_pool *pool)
{
    return &pool->cfg;
}

void hc_pool_pause(hc_pool *pool)
{
    pthread_mutex_lock(&pool->mu);
    pool->paused = true;
    pthread_mutex_unlock(&pool->mu);
}

void hc_pool_resume(hc_pool *pool)
{
    pthread_mutex_lock(&pool->mu);
    pool->paused = false;
    pthread_cond_broadcast(&pool->work_cv);
    pthread_mutex_unlock(&pool->mu);
}

/* ------------------------------------------------------------------ */
/* Submission                                                            */

void hc__job_prepared_clear(hc__job_prepared *p)
{
    if (!p)
        return;
    free(p->spec_json);
    memset(p, 0, sizeof *p);
}

int hc__job_prepare(hc_pool *pool, const hc_spec *spec, hc__job_prepared *out,
                    hc_error *err)
{
    memset(out, 0, sizeof *out);
    int rc = hc_job_cost_predict(spec, &out->cost, err);
    if (rc != HC_OK)
        return rc;
    out->size = out->cost.record.grain_steps;
    int k = spec->ensemble.replicas > 1 ? spec->ensemble.replicas : 1;
    out->replicas = k;
    if (out->size > pool->cfg.max_job_size && k > 1)
        return hc_error_set(err, HC_JOBS_ETOO_LARGE, "/ensemble/replicas",
                            "the job has %.3g grain-steps (n = %d grains x "
                            "%.3g steps x %d replicas), over the limit of "
                            "%.3g per job",
                            out->size, spec->n, out->size / spec->n / k, k,
                            pool->cfg.max_job_size);
    if (out->size > pool->cfg.max_job_size)
        return hc_error_set(err, HC_JOBS_ETOO_LARGE, "/t_end_us",
                            "the job has %.3g grain-steps (n = %d grains x "
                            "%.3g steps), over the limit of %.3g per job",
                            out->size, spec->n, out->size / spec->n,
                            pool->cfg.max_job_size);
    /* The stored text (reals in their shortest round-trip spelling,
     * "1e-6": the same doubles, and what a reader of the job's spec
     * expects to see) and the cache hash, from one printing. */
    if (hc_spec_canonical_text(spec, &out->spec_json, out->hash) != HC_OK)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    /* The dimensionless form (issue 15): a job of a system that has run,
     * or runs, in other units is served from that run (derive.c).  A
     * spec without one, or one that says "cache": false, just runs. */
    hc_canonical dimless;
    hc_error cerr;
    if (spec->cache && hc_canonical_of(spec, &dimless, &cerr) == HC_OK &&
        dimless.defined)
        snprintf(out->canonical_key, sizeof out->canonical_key, "%s",
                 dimless.key);
    out->cache = spec->cache;
    return HC_OK;
}

int hc__job_admit(hc_pool *pool, const hc_user *user, int64_t queued,
                  hc_error *err)
{
    if (queued >= pool->cfg.max_queued_per_user)
        return hc_error_set(err, HC_JOBS_ETOO_MANY, NULL,
                            "user '%s' has %lld queued jobs, the limit is %lld",
                            user->name, (long long)queued,
                            (long long)pool->cfg.max_queued_per_user);
    return HC_OK;
}

bool hc__pool_stopping(hc_pool *pool)
{
    pthread_mutex_lock(&pool->mu);
    bool stopping = pool->stopping;
    pthread_mutex_unlock(&pool->mu);
    return stopping;
}

int hc__pool_enqueue(hc_pool *pool, int64_t owner, int64_t id, int replicas,
                     const char *canonical_key)
{
    int k = replicas > 1 ? replicas : 1;
    int reps[HC_ENSEMBLE_MAX_REPLICAS];
    for (int r = 0; r < k; r++)
        reps[r] = r;
    pthread_mutex_lock(&pool->mu);
    int rc = enqueue_locked(pool, owner, id, k, reps, (size_t)k);
    /* Its canonical key, so that the pick needs no database read for a
     * job without one (derive.c). */
    hc__live *le = rc == HC_OK ? hc__live_find(pool, id) : NULL;
    if (le) {
        le->canon_known = true;
        if (canonical_key && canonical_key[0])
            snprintf(le->canon, sizeof le->canon, "%s", canonical_key);
    }
    pthread_mutex_unlock(&pool->mu);
    return rc;
}

void hc__pool_count_cache_hits(hc_pool *pool, int64_t n)
{
    pthread_mutex_lock(&pool->mu);
    pool->counters.cache_hits += n;
    pthread_mutex_unlock(&pool->mu);
}

int hc_pool_submit(hc_pool *pool, hc_store *db, const hc_user *user,
                   const hc_spec *spec, int64_t *job_id, hc_error *err)
{
    if (!user || !spec || !db)
        return hc_error_set(err, HC_EINVAL, NULL, "submit: missing argument");
    hc__job_prepared job;
    int rc = hc__job_prepare(pool, spec, &job, err);
    if (rc != HC_OK)
        return rc;

    pthread_mutex_lock(&pool->submit_mu);
    int64_t id = 0;
    if (hc__pool_stopping(pool)) {
        rc = hc_error_set(err, HC_JOBS_ESTOPPING, NULL,
                          "the server is shutting down; submit again later");
        goto out;
    }
    if (job.cache) {
        int64_t from = 0;
        if ((rc = hc_store_job_find_cached(db, job.hash, &from, err)) != HC_OK)
            goto out;
        if (from > 0) {
            rc = hc_store_job_insert_cached(db, user->id, spec->name,
                                            job.spec_json, job.hash, job.size,
                                            from, &id, err);
            if (rc == HC_OK) {
                hc__pool_count_cache_hits(pool, 1);
                goto done;
            }
            /* The source vanished between lookup and insert: run it. */
            if (rc != HC_STORE_ECONFLICT)
                goto out;
        }
    }
    /* Before anything is written: the storage it would take (a cache hit
     * above stores only its results copy). */
    if ((rc = hc_pool_storage_check(pool, db, user, &job.cost, 1, "the job",
                                    err)) != HC_OK)
        goto out;
    int64_t queued = 0;
    if ((rc = hc_store_job_queued_count(db, user->id, &queued, err)) != HC_OK ||
        (rc = hc__job_admit(pool, user, queued, err)) != HC_OK)
        goto out;
    if ((rc = hc_store_job_insert(db, user->id, spec->name, job.spec_json,
                                  job.hash, job.cache, job.size, &id, err))
        != HC_OK)
        goto out;
    /* Reserved against the quota from now on (under submit_mu, so the
     * next submission's check sees it). */
    /* Without its key the job still runs correctly, only directly. */
    hc_error cerr;
    if (job.canonical_key[0] &&
        hc_store_job_canonical_set(db, id, job.canonical_key, &cerr) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: canonical key not stored: %s\n",
                (long long)id, cerr.message);
    if ((rc = hc_store_job_set_predicted(db, id,
                                         (int64_t)ceil(job.cost.total_bytes),
                                         err)) != HC_OK) {
        hc_error e2;
        hc_store_job_cancel_queued(db, id, &e2);
        goto out;
    }
    if ((rc = hc__pool_enqueue(pool, user->id, id, job.replicas,
                               job.canonical_key)) != HC_OK) {
        /* Not in memory: take it out of the queue in the database too, so
         * that nothing claims it will run. */
        hc_error e2;
        hc_store_job_cancel_queued(db, id, &e2);
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto out;
    }
done:
    if (job_id)
        *job_id = id;
    rc = HC_OK;
out:
    pthread_mutex_unlock(&pool->submit_mu);
    hc__job_prepared_clear(&job);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Cancel, live view, stats                                              */

int hc_pool_cancel(hc_pool *pool, hc_store *db, int64_t job_id, hc_error *err)
{
    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, job_id);
    if (e && e->replicas > 1) {
        pthread_mutex_unlock(&pool->mu);
        hc_job job;
        int rc = hc_store_job_get(db, job_id, false, &job, err);
        if (rc != HC_OK)
            return rc;
        hc_job_state st = job.state;
        hc_job_clear(&job);
        /* An ensemble none of whose replicas started is cancelled as a
         * queued job; otherwise its queued replicas are cancelled, the
         * running ones stop at their next progress call, and the last to
         * end (or this call, when none runs) finishes the job. */
        hc__ensemble_stop_rest(pool, db, job_id);
        if (st == HC_JOB_QUEUED) {
            rc = hc_store_job_cancel_queued(db, job_id, err);
            if (rc == HC_OK) {
                pthread_mutex_lock(&pool->mu);
                hc__live_remove(pool, job_id);
                pool->counters.jobs_cancelled++;
                pthread_mutex_unlock(&pool->mu);
                return HC_OK;
            }
            if (rc != HC_STORE_ECONFLICT)
                return rc;
            /* A replica started meanwhile: it stops (flagged above). */
        }
        hc__ensemble_maybe_finish(pool, db, job_id);
        return HC_OK;
    }
    bool was_queued = hc__sched_remove(&pool->sched, hc__task(job_id, 0));
    if (was_queued) {
        hc__live_remove(pool, job_id);
        pool->counters.jobs_cancelled++;
    } else if (e && e->state == HC_JOB_RUNNING) {
        e->cancel = true;
        hc__live_touch(pool, e);
        pthread_mutex_unlock(&pool->mu);
        return HC_OK;
    }
    pthread_mutex_unlock(&pool->mu);
    hc_job job;
    int rc = hc_store_job_get(db, job_id, false, &job, err);
    if (rc != HC_OK)
        return rc;
    /* Queued in the database (and now out of the in-memory queue, or never
     * in it): cancelled before it ever starts.  A final job is unchanged. */
    if (job.state == HC_JOB_QUEUED)
        rc = hc_store_job_cancel_queued(db, job_id, err);
    hc_job_clear(&job);
    return rc;
}

int hc_pool_user_revoke(hc_pool *pool, hc_store *db, const char *name,
                        hc_user *out, int64_t *cancelled, hc_error *err)
{
    hc_user u;
    int64_t n = 0;
    int rc = hc_store_user_revoke(db, name, &u, &n, err);
    if (rc != HC_OK)
        return rc;
    /* The queued ones are 'cancelled' in the database now: out of the
     * in-memory queue with them (one the queue missed would be skipped by
     * the runner anyway: it starts only jobs still queued).  The running
     * ones stop at their next progress call, keeping their rows, as a
     * cancel by their owner would. */
    pthread_mutex_lock(&pool->mu);
    int64_t task;
    while (hc__sched_take_owner(&pool->sched, u.id, &task)) {
        /* A task is one replica (jobs_internal.h): a job that has not
         * started leaves memory once; the queued replicas of a running
         * ensemble only leave the queue (hc_pool_cancel below ends it). */
        hc__live *e = hc__live_find(pool, hc__task_job(task));
        if (e && e->state == HC_JOB_QUEUED) {
            hc__live_remove(pool, hc__task_job(task));
            pool->counters.jobs_cancelled++;
        }
    }
    pthread_mutex_unlock(&pool->mu);
    hc_job_filter f = {.owner_id = u.id, .state = HC_JOB_RUNNING,
                       .limit = 200};
    do {
        hc_job *jobs = NULL;
        size_t count = 0;
        int64_t next = 0;
        rc = hc_store_job_list(db, &f, &jobs, &count, &next, err);
        for (size_t i = 0; rc == HC_OK && i < count; i++) {
            rc = hc_pool_cancel(pool, db, jobs[i].id, err);
            if (rc == HC_STORE_ENOTFOUND)
                rc = HC_OK;   /* deleted meanwhile */
            else if (rc == HC_OK)
                n++;
        }
        hc_job_list_free(jobs, count);
        f.cursor = next;
    } while (rc == HC_OK && f.cursor);
    if (out)
        *out = u;
    if (cancelled)
        *cancelled = n;
    return rc;
}

/* Copy a live entry into the public view. */
static void live_view(const hc__live *e, hc_job_live *out)
{
    out->job_id = e->id;
    out->state = e->state;
    out->progress = e->progress;
    out->version = e->version;
}

bool hc_pool_live(hc_pool *pool, int64_t job_id, hc_job_live *out)
{
    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, job_id);
    if (e)
        live_view(e, out);
    pthread_mutex_unlock(&pool->mu);
    return e != NULL;
}

bool hc_pool_wait(hc_pool *pool, int64_t job_id, uint64_t seen_version,
                  int timeout_ms, hc_job_live *out)
{
    struct timespec deadline;
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    if (timeout_ms < 0)
        timeout_ms = 0;
    deadline.tv_sec += timeout_ms / 1000;
    deadline.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
    if (deadline.tv_nsec >= 1000000000L) {
        deadline.tv_sec++;
        deadline.tv_nsec -= 1000000000L;
    }
    pthread_mutex_lock(&pool->mu);
    hc__live *e;
    for (;;) {
        e = hc__live_find(pool, job_id);
        if (!e || e->version > seen_version)
            break;
        if (pthread_cond_timedwait(&pool->change_cv, &pool->mu, &deadline)
            == ETIMEDOUT) {
            e = hc__live_find(pool, job_id);
            break;
        }
    }
    if (e)
        live_view(e, out);
    pthread_mutex_unlock(&pool->mu);
    return e != NULL;
}

void hc_pool_stats_get(hc_pool *pool, hc_pool_stats *out)
{
    pthread_mutex_lock(&pool->mu);
    *out = pool->counters;
    out->workers = pool->nworkers;
    out->running = pool->running;
    /* Jobs, not tasks: an ensemble queued is one job however many of its
     * replicas wait. */
    int64_t queued = 0;
    for (size_t i = 0; i < pool->nlive; i++)
        queued += pool->live[i].state == HC_JOB_QUEUED;
    out->queued = queued;
    out->stopping = pool->stopping;
    out->paused = pool->paused;
    out->executor = pool->cfg.executor;
    double sps = 0;
    for (size_t i = 0; i < pool->nlive; i++)
        if (pool->live[i].state == HC_JOB_RUNNING)
            sps += pool->live[i].progress.steps_per_s;
    out->steps_per_s = sps;
    pthread_mutex_unlock(&pool->mu);
}
