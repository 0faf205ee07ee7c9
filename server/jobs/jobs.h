/* hertzchain — the daemon's job execution: a pool of worker threads with
 * fair scheduling between users, cancellation, live progress, checkpoints,
 * crash-resume and the result cache.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Ownership of state: the database (server/store/store.h) is the truth for
 * every job; the pool keeps in memory only the queue of job ids per owner
 * and the live progress of running jobs.  Every worker thread opens its own
 * store connection.  The other calls below take the CALLER's connection
 * (an HTTP handler thread's) for their database work, and are thread-safe.
 *
 * Scheduling: round-robin over the owners that have queued jobs (ordered by
 * owner id, continuing after the owner served last), oldest job (lowest id)
 * first within an owner.  So one user's 500-job batch delays another user's
 * single job by at most one pick per worker.
 *
 * A job's life:
 *   submit → cache hit?  yes: a new job, succeeded at once, cached_from set
 *                        no:  queued (in the DB and in the owner's queue)
 *   pick   → running: the engine runs with a sink that streams rows into
 *            chunks (flushed when full), feeds an hc_collector, and every
 *            checkpoint_every_s writes the pending rows and a checkpoint in
 *            one transaction;
 *   end    → analyses, results JSON and curves stored, succeeded; or failed
 *            with the message; or cancelled (rows recorded so far kept).
 * Start-up (hc_pool_new): jobs left 'running' by a crash or a stop are
 * re-queued; when picked they resume from their checkpoint (rows after it
 * deleted, stored rows replayed into a fresh collector), and their results
 * are bit-identical to an uninterrupted run.
 */
#ifndef HC_JOBS_H
#define HC_JOBS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hertzchain/error.h"
#include "hertzchain/sim.h"
#include "hertzchain/spec.h"
#include "store/store.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes of the pool beyond hc_status and HC_STORE_E*, rows of the
 * one status table (common/status.h): HC_JOBS_ETOO_MANY (per-user
 * queued-jobs limit reached → 429 too_many_jobs), HC_JOBS_ETOO_LARGE
 * (grains × steps above the limit → 413 too_large), HC_JOBS_ESTOPPING (the
 * pool is shutting down → 503 unavailable), HC_JOBS_ESTORAGE (a job's
 * predicted storage above --max-job-storage-mb → 413 storage_limit),
 * HC_JOBS_EQUOTA (its owner's storage quota → 413 quota_exceeded),
 * HC_JOBS_EDISK (the free-disk floor → 413 insufficient_storage).  Their
 * messages state the limit, the predicted figure and what is at fault. */

/* The Slurm executor (jobs/slurm.h; README "Scaling out"): every job
 * becomes one batch job running `hertzchaind run` on a compute node, a
 * sweep's runs handed over together one job array. */
typedef struct hc_slurm_config {
    const char *spool_dir;       /* required: a directory the compute nodes
                                    share (job specs, outputs, checkpoints)
                                    */
    const char *partition;       /* NULL: the cluster's default */
    int max_in_flight;           /* jobs handed to Slurm at once (pending or
                                    running there), default 256; also each
                                    job array's throttle (%K) */
    double poll_s;               /* least seconds between two squeue calls,
                                    default 5 (the interval is also at
                                    least 5x the last call's duration) */
    const char *const *sbatch_args; /* extra sbatch arguments (the
                                    administrator's, never a user's) */
    size_t n_sbatch_args;
    bool account_per_user;       /* sbatch --account=<hertzchain user> */
    const char *server_name;     /* NULL: <short host>-<8 hex of the
                                    database path's hash>; jobs are named
                                    hc-<server>-<id> */
    const char *run_binary;      /* NULL: this executable */
    double run_checkpoint_s;     /* hertzchaind run --checkpoint-every,
                                    default 30 */
} hc_slurm_config;

typedef struct hc_pool_config {
    const char *db_path;         /* required; the pool copies it */
    int workers;                 /* >= 1; default: online CPUs */
    int64_t max_queued_per_user; /* default 1000 */
    double max_job_size;         /* grains × steps, default 1e11 */
    double max_job_storage_bytes;/* predicted bytes per job, default 512 MiB */
    double storage_quota_bytes;  /* per user unless set for the user
                                    (hc_store_user_set_quota), default
                                    10 GiB */
    double min_free_disk_bytes;  /* free space kept on the database's file
                                    system, default 1 GiB */
    double checkpoint_every_s;   /* wall seconds between checkpoints,
                                    default 5 */
    double progress_hz;          /* target progress callbacks per second
                                    (live progress and cancel latency),
                                    default 20 */
    bool start_paused;           /* do not pick jobs until hc_pool_resume
                                    (maintenance; lets tests queue a batch
                                    before scheduling starts) */
    hc_job_executor executor;    /* HC_EXECUTOR_LOCAL (default): workers
                                    run the jobs; HC_EXECUTOR_SLURM: one
                                    dispatcher thread hands them to Slurm,
                                    in the fair order, and workers is
                                    ignored */
    hc_slurm_config slurm;       /* used with HC_EXECUTOR_SLURM */
} hc_pool_config;

/* Fill cfg with the defaults above (db_path NULL). */
void hc_pool_config_init(hc_pool_config *cfg);

typedef struct hc_pool hc_pool;

/* The pool's configuration (its limits), valid until hc_pool_free. */
const hc_pool_config *hc_pool_config_of(const hc_pool *pool);

/* Open the pool: re-queue jobs left 'running', load every queued job into
 * the owners' queues, start the workers.  The caller holds the daemon lock
 * (hc_store_lock_new) when this is the serving daemon.  NULL with err
 * filled on failure (no thread left running). */
hc_pool *hc_pool_new(const hc_pool_config *cfg, hc_error *err);

/* Graceful stop: refuse new submissions (HC_JOBS_ESTOPPING), let every
 * running job write its pending rows and a checkpoint at its next progress
 * call (within ~1/progress_hz s), leave it 'running' in the database (the
 * next start re-queues and resumes it), leave queued jobs queued, and join
 * the workers.  Idempotent. */
void hc_pool_stop(hc_pool *pool);

/* Stop (if not stopped) and free.  Accepts NULL. */
void hc_pool_free(hc_pool *pool);

/* --executor slurm: the prefix of every Slurm job name of this server
 * ("hc-<server>-") and its directory in the spool; NULL for a local
 * pool.  Valid until hc_pool_free. */
const char *hc_pool_slurm_prefix(const hc_pool *pool);
const char *hc_pool_slurm_root(const hc_pool *pool);

/* Pause / resume picking new jobs (running ones go on). */
void hc_pool_pause(hc_pool *pool);
void hc_pool_resume(hc_pool *pool);

/* Submit a parsed, validated spec for user (db is the caller's
 * connection).  Checks, in this order, without changing anything on
 * failure: the spec (hc_spec_check, HC_EINVAL naming the field), the job
 * size (HC_JOBS_ETOO_LARGE), then — unless spec->cache is false — the
 * cache (a hit inserts a succeeded job with cached_from and skips the
 * queue limit), then the user's queued jobs (HC_JOBS_ETOO_MANY).  On
 * success *job_id receives the new id (read it back with
 * hc_store_job_get). */
int hc_pool_submit(hc_pool *pool, hc_store *db, const hc_user *user,
                   const hc_spec *spec, int64_t *job_id, hc_error *err);

/* Cancel a job (ownership is the caller's check).  A queued job becomes
 * 'cancelled' at once and never starts; a running one is flagged and
 * stops at its next progress call (well within a second), keeping the
 * rows recorded so far; a finished one is left unchanged (HC_OK).
 * HC_STORE_ENOTFOUND when no such job. */
int hc_pool_cancel(hc_pool *pool, hc_store *db, int64_t job_id,
                   hc_error *err);

/* Revoke user name (the admin check is the caller's): its tokens stop
 * working and its queued jobs are cancelled, in one transaction
 * (hc_store_user_revoke); then its running jobs are flagged as
 * hc_pool_cancel does.  *out (may be NULL) receives the user, *cancelled
 * (may be NULL) the number of jobs cancelled or flagged. */
int hc_pool_user_revoke(hc_pool *pool, hc_store *db, const char *name,
                        hc_user *out, int64_t *cancelled, hc_error *err);

/* Live view of a job the pool holds in memory (queued or running). */
typedef struct hc_job_live {
    int64_t job_id;
    hc_job_state state;          /* queued or running; final states are
                                    reported once, then the job leaves
                                    the pool's memory */
    hc_job_progress progress;
    uint64_t version;            /* bumps on every progress or state change */
} hc_job_live;

/* Copy the live view of job_id into *out; false when the pool does not
 * hold the job (finished, unknown): read the database instead. */
bool hc_pool_live(hc_pool *pool, int64_t job_id, hc_job_live *out);

/* For SSE: wait until job_id's version exceeds seen_version or timeout_ms
 * passes, then fill *out and return true; return false at once when the
 * pool does not hold the job (it finished: read its final state from the
 * database and end the stream).  On timeout returns true with the
 * unchanged view (out->version == seen_version). */
bool hc_pool_wait(hc_pool *pool, int64_t job_id, uint64_t seen_version,
                  int timeout_ms, hc_job_live *out);

/* Figures for /v1/health and /metrics. */
typedef struct hc_pool_stats {
    int workers;
    int running;
    int64_t queued;
    double steps_per_s;          /* summed over running jobs */
    int64_t jobs_started, jobs_succeeded, jobs_failed, jobs_cancelled,
        cache_hits;              /* since the pool started */
    bool stopping, paused;
    hc_job_executor executor;
    /* Slurm: client calls since the start, and the poll interval now. */
    int64_t slurm_sbatch_calls, slurm_squeue_calls, slurm_scancel_calls,
        slurm_sacct_calls;
    double slurm_poll_interval_s;
    int64_t slurm_in_flight;
} hc_pool_stats;
void hc_pool_stats_get(hc_pool *pool, hc_pool_stats *out);

/* What a job will cost, from its spec alone (hc_record_cost_predict with
 * the plan the analyses extend): the raw bytes of every stored stream, an
 * upper bound of its checkpoint (integrator + analyses' state) and of its
 * curves and results, their total, and the grain-steps.  largest is the
 * stored stream (an hc_stream) with the most bytes, field its spec field
 * ("/record/every_us"…), so a refusal names what to change. */
typedef struct hc_job_cost {
    hc_record_cost record;
    double checkpoint_bytes;
    double output_bytes;
    double total_bytes;
    int largest;
    const char *field;
} hc_job_cost;
int hc_job_cost_predict(const hc_spec *spec, hc_job_cost *out, hc_error *err);

/* Check n jobs (a sweep: together) against the storage limits before
 * anything is written: each job's total against max_job_storage_bytes
 * (HC_JOBS_ESTORAGE naming its largest stream), their sum against the
 * user's remaining quota (HC_JOBS_EQUOTA: stored + reserved + this > quota)
 * and against the free disk above the floor (HC_JOBS_EDISK).  Messages
 * name the stream, the predicted bytes and the limit.  what names the
 * thing checked in the messages ("the job", "the sweep's 50 runs").  With
 * n > 1 (a sweep), a run over a per-job limit (storage or grain-steps) is
 * left out: the pool refuses it alone when it is submitted (a failed run,
 * the others go on). */
int hc_pool_storage_check(hc_pool *pool, hc_store *db, const hc_user *user,
                          const hc_job_cost *costs, size_t n,
                          const char *what, hc_error *err);

/* The storage quota that applies to a user's usage (their own, or the
 * pool's default). */
double hc_pool_quota_of(const hc_pool *pool, const hc_user_usage *u);

/* Delete a job: a queued one is cancelled, a running one cancelled and
 * waited for (at most ~10 s), then hc_store_job_delete and the freed
 * pages returned.  HC_STORE_ENOTFOUND; HC_STORE_EBUSY when a running job
 * did not stop in time (nothing deleted). */
int hc_pool_delete(hc_pool *pool, hc_store *db, int64_t job_id,
                   hc_error *err);
/* The same for a sweep and every job of it. */
int hc_pool_sweep_delete(hc_pool *pool, hc_store *db, int64_t sweep_id,
                         hc_error *err);

/* Size of a job as the limit measures it: grains × steps, with the steps
 * from the time step the engine would choose (hc_dt_for_tolerance when
 * dt_us is 0).  HC_EINVAL / HC_ENOMEM with err filled. */
int hc_job_size(const hc_spec *spec, double *size, hc_error *err);

#ifdef __cplusplus
}
#endif
#endif
