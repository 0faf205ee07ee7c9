/* hertzchain — internals of the job pool: the fair queue, the pool
 * struct shared by pool.c and runner.c, and the runner's entry point.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_JOBS_INTERNAL_H
#define HC_JOBS_INTERNAL_H

#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>

#include "jobs/jobs.h"

struct hc__worker;

/* ------------------------------------------------------------------ */
/* Tasks: what a worker picks is one replica of one job, as one key
 * id * HC__TASK_SLOTS + replica (a single job is its replica 0).  Keys
 * keep the jobs' order (oldest first) and, within an ensemble, the
 * replicas' order, so the fair queue below needs no change: round-robin
 * over the owners decides between users whatever their ensembles' sizes
 * (one replica per pick). */
#define HC__TASK_SLOTS 128
_Static_assert(HC__TASK_SLOTS >= HC_ENSEMBLE_MAX_REPLICAS,
               "a task key has room for every replica of an ensemble");
static inline int64_t hc__task(int64_t id, int replica)
{
    return id * HC__TASK_SLOTS + replica;
}
static inline int64_t hc__task_job(int64_t task)
{
    return task / HC__TASK_SLOTS;
}
static inline int hc__task_replica(int64_t task)
{
    return (int)(task % HC__TASK_SLOTS);
}

/* ------------------------------------------------------------------ */
/* The fair queue (scheduler.c): per owner a FIFO of job ids kept in id
 * order (oldest first), owners in owner-id order, picked round-robin
 * starting after the owner served last.  Not thread-safe: the pool's
 * mutex guards it. */

typedef struct hc__owner_queue {
    int64_t owner;
    int64_t *ids;       /* ids[head .. head+len-1], ascending */
    size_t head, len, cap;
} hc__owner_queue;

typedef struct hc__sched {
    hc__owner_queue *owners;    /* ascending owner id */
    size_t nowners, cap;
    int64_t last_owner;         /* owner of the last pick, 0 = none yet */
    int64_t total;              /* queued ids over every owner */
    /* Parked: queued jobs set aside until a run of the same dimensionless
     * system finishes (derive.c); not in total, not picked. */
    int64_t (*parked)[2];       /* {owner, id} */
    size_t nparked, cap_parked;
} hc__sched;

void hc__sched_init(hc__sched *s);
void hc__sched_free(hc__sched *s);
/* Add id to owner's queue (kept ascending).  HC_ENOMEM on failure. */
int hc__sched_push(hc__sched *s, int64_t owner, int64_t id);
/* Take the next job by the fair rule; false when nothing is queued. */
bool hc__sched_pop(hc__sched *s, int64_t *id, int64_t *owner);
/* Remove a queued or parked id (a cancel); false when it is neither. */
bool hc__sched_remove(hc__sched *s, int64_t id);
/* Remove every queued id in [lo, hi] (every task of a job); returns how
 * many were removed. */
size_t hc__sched_remove_range(hc__sched *s, int64_t lo, int64_t hi);
/* Remove one queued (or parked) id of owner into *id (the newest parked
 * first, then the newest queued); false when the owner has none left. */
bool hc__sched_take_owner(hc__sched *s, int64_t owner, int64_t *id);
/* Set a popped job aside (HC_ENOMEM: the caller pushes it back). */
int hc__sched_park(hc__sched *s, int64_t owner, int64_t id);
/* Every parked job back into its owner's queue. */
void hc__sched_unpark(hc__sched *s);

/* ------------------------------------------------------------------ */
/* Derived jobs (derive.c; issue 15): a job whose canonical form is that of
 * a succeeded run is served from it by exact rescaling instead of run. */
typedef enum hc__pick {
    HC__PICK_RUN = 0,       /* integrate it */
    HC__PICK_DERIVE = 1,    /* *source holds the same system: rescale */
    HC__PICK_DEFER = 2      /* the same system is running now: wait for it */
} hc__pick;
/* Decide for a task just popped (a single job's, its state still queued
 * in the database, or one replica of an ensemble's): one read of the job
 * and one canonical lookup on the worker's connection.  Any failure says
 * HC__PICK_RUN (running is always right). */
hc__pick hc__derive_decide(struct hc__worker *w, int64_t task,
                           int64_t *source);
/* Serve the task from source.  A single job: start it, copy the source's
 * rows, curves and results rescaled, mark it derived and succeeded.  A
 * replica r of an ensemble: start it (and the job), replica r's results
 * from the source's replica r rescaled (for r = 0 also the job's rows and
 * curves), mark the job derived, finish the replica and, with the last,
 * the job (its aggregate over the derived replicas).  Returns true when
 * the task is done (final, or found final); false when it could not be
 * derived and was left queued for hc__run_task (which then runs it from
 * scratch). */
bool hc__derive_task(struct hc__worker *w, int64_t task, int64_t source);

/* ------------------------------------------------------------------ */
/* Storage (storage.c) */

/* "1.15 GiB (1234567890 bytes)" into buf; returns buf. */
const char *hc__bytes_text(double b, char buf[64]);
/* Bytes free to unprivileged users on the file system of the database's
 * directory; -1 when it cannot be told (then no check is made). */
double hc__free_disk_bytes(const char *db_path);
/* The per-job storage limit alone: HC_OK, or HC_JOBS_ESTORAGE naming c's
 * largest stream, who ("the job") and the limit -- hc_pool_storage_check's
 * own message, so a sweep's run is refused exactly as the job alone. */
int hc__job_storage_limit(const struct hc_pool *pool, const hc_job_cost *c,
                          const char *who, hc_error *err);

/* ------------------------------------------------------------------ */
/* The pool (pool.c) */

/* A job the pool holds in memory: queued or running. */
typedef struct hc__live {
    int64_t id;
    hc_job_state state;
    hc_job_progress progress;   /* the job's: summed over its replicas */
    uint64_t version;
    bool cancel;            /* set by hc_pool_cancel on a running job (and
                               by a failed replica on its siblings) */
    int replicas;           /* K of an ensemble, 1 for a single job */
    int running;            /* its tasks picked and not yet done */
    hc_job_progress *reps;  /* [replicas] each replica's, malloc'ed; NULL
                               for a single job */
    char canon[65];         /* canonical key of the job, "" when it has
                               none (derive.c) */
    bool canon_known;       /* canon was set at submission (false for a
                               job re-queued at start-up: read the
                               database) */
} hc__live;

typedef struct hc__worker {
    struct hc_pool *pool;
    pthread_t thread;
    bool started;
    hc_store *db;           /* this worker's own connection */
    int index;
} hc__worker;

struct hc_pool {
    hc_pool_config cfg;
    char *db_path;

    pthread_mutex_t mu;             /* guards everything below */
    pthread_cond_t work_cv;         /* a job was queued, resume, stop */
    pthread_cond_t change_cv;       /* any live entry changed */
    pthread_mutex_t submit_mu;      /* serialises limit check + insert */

    hc__sched sched;
    hc__live *live;                 /* ascending id */
    size_t nlive, cap_live;
    uint64_t version;
    bool stopping, stopped, paused;
    int running;
    hc_pool_stats counters;         /* jobs_* and cache_hits */

    hc__worker *workers;
    int nworkers;

    /* --executor slurm: the dispatcher thread instead of the workers
     * (workers[0] exists only for its connection, used at start-up). */
    struct hc__slurm *slurm;
    pthread_t slurm_thread;
    bool slurm_started;
};

/* Under pool->mu: the live entry of id, or NULL. */
hc__live *hc__live_find(struct hc_pool *pool, int64_t id);
/* Under pool->mu: bump the version of an entry and wake the waiters. */
void hc__live_touch(struct hc_pool *pool, hc__live *e);
/* Under pool->mu: drop the entry of id (a final state) and wake waiters. */
void hc__live_remove(struct hc_pool *pool, int64_t id);
/* Under pool->mu: e->progress from its replicas' (an ensemble). */
void hc__live_sum(hc__live *e);

/* Ensembles (runner.c).  Both take a connection of the calling thread.
 * hc__ensemble_stop_rest: a replica failed or the job was cancelled —
 * flag the running replicas, take the queued ones out of the queue and
 * mark them cancelled in the database.  hc__ensemble_maybe_finish: when
 * every replica of job id is final, record the job's final state (its
 * aggregate results when all succeeded; failed when one failed; else
 * cancelled) and drop its live entry.  Called after every replica's end
 * and after a cancel, each after its own write, so whichever write makes
 * the last replica final is followed by a check that sees it (two
 * finishing at once: the second gets a conflict, ignored). */
void hc__ensemble_stop_rest(struct hc_pool *pool, hc_store *db, int64_t id);
/* The replicas' rows of job id were just made by its first task: queue
 * replicas 1 … k−1 if the job was queued as one task (runner.c). */
void hc__ensemble_ensure_tasks(struct hc_pool *pool, int64_t id,
                               int64_t owner, int k);
void hc__ensemble_maybe_finish(struct hc_pool *pool, hc_store *db,
                               int64_t id);

/* ------------------------------------------------------------------ */
/* Submission, shared by one job (hc_pool_submit) and a sweep's many
 * (hc_sweep_submit), so that a run of a sweep is admitted exactly as the
 * same job alone would be. */

/* What a submission computes once from a valid spec. */
typedef struct hc__job_prepared {
    char *spec_json;        /* canonical (shortest round-trip reals), malloc'd */
    char hash[65];          /* the cache key */
    double size;            /* grains × steps */
    bool cache;
    hc_job_cost cost;       /* the predicted storage (hc_job_cost_predict) */
    int replicas;           /* K of an ensemble, 1 for a single job */
    char canonical_key[65]; /* the dimensionless form's key (derive.c), or
                               "" (none, or "cache": false) */
} hc__job_prepared;

/* Predict spec's cost (hc_job_cost_predict: HC_EINVAL naming the field),
 * check it against the per-job size limit (over max_job_size:
 * HC_JOBS_ETOO_LARGE naming /t_end_us, or /ensemble/replicas for an
 * ensemble) and compute its canonical text and
 * hash into *out (cleared with hc__job_prepared_clear, also after a
 * failure).  The storage limits are hc_pool_storage_check's. */
int hc__job_prepare(struct hc_pool *pool, const hc_spec *spec,
                    hc__job_prepared *out, hc_error *err);
void hc__job_prepared_clear(hc__job_prepared *p);

/* The per-user queue limit: HC_OK, or HC_JOBS_ETOO_MANY with the message
 * stating it, for a user who has queued jobs queued now. */
int hc__job_admit(struct hc_pool *pool, const hc_user *user, int64_t queued,
                  hc_error *err);

/* Whether the pool is stopping (submissions are refused). */
bool hc__pool_stopping(struct hc_pool *pool);

/* Queue a stored queued job in memory with the tasks of its replicas
 * (K of an ensemble, 1 for a single job) and its canonical key (NULL or
 * "" for none; takes pool->mu); HC_ENOMEM. */
int hc__pool_enqueue(struct hc_pool *pool, int64_t owner, int64_t id,
                     int replicas, const char *canonical_key);

/* Count n cache hits in the pool's counters. */
void hc__pool_count_cache_hits(struct hc_pool *pool, int64_t n);

/* The runner (runner.c): run a task (one replica of a job) on a worker
 * from pick to its final state (or, on a graceful stop, to a checkpoint
 * left 'running'); the last replica of an ensemble to end finishes the
 * job.  Every failure is recorded on the job; nothing propagates to the
 * worker. */
void hc__run_task(hc__worker *w, int64_t task);

/* Import the outputs a run left in dir (`hertzchaind run --import-files`,
 * results.json present) as job id's rows, curves and results, through the
 * same chunk buffers, storage checks and store calls as a local run, so
 * that what is stored is byte for byte what a local run stores.  replica
 * -1: a single job, which (running) ends succeeded, or failed with the
 * reason (a missing or bad file, a storage limit).  replica r >= 0: that
 * replica of an ensemble job (`run --replica r`; running), which ends as a
 * local worker's replica does (hc__replica_end): replica 0 with the job's
 * rows and curves, every replica with its results; the last replica to end
 * finishes the job with the aggregate.  The run's CPU seconds (its
 * progress file) are added to the job.  Returns the (replica's) state. */
hc_job_state hc__import_job(struct hc_pool *pool, hc_store *db, int64_t id,
                            int replica, const char *dir);

/* One replica of ensemble job id ends (running → state, with its results
 * or error and its final progress): recorded, shown in the live view; a
 * failure stops the other replicas (hc__ensemble_stop_rest); then the job
 * is finished if this was its last replica (hc__ensemble_maybe_finish).
 * The local runner and the Slurm executor both end replicas here. */
void hc__replica_end(struct hc_pool *pool, hc_store *db, int64_t id,
                     int replica, hc_job_state state, const char *results,
                     int code, const char *message,
                     const hc_job_progress *progress);

#endif
