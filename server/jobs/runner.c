/* hertzchain — running one job on a worker: resume from a checkpoint,
 * stream the engine's samples into chunks and a collector, checkpoint,
 * honour cancel and stop, run the analyses and store the outcome.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Invariants:
 *  - Rows reach the database in step order, in chunks of at most
 *    chunk_rows(ncols) rows (memory stays bounded whatever the run length).
 *  - A checkpoint is written in the same transaction as every row pending
 *    at its step, so the stored rows are exactly those with step <= the
 *    checkpoint step (plus, after it, whole chunks that a resume deletes).
 *  - What is stored and what the analyses see are separate clocks of the
 *    engine (hc_sim_sample_purpose): the stored streams follow the spec's
 *    record section (a row budget by default), the collector gets the
 *    analyses' rate.  The stored series' vmax_mm_us is the envelope of
 *    every sample since the previous stored row (hc_series_envelope).
 *  - The stored rows cannot rebuild the collector, so a checkpoint holds
 *    the integrator, the collector's state and the envelope together
 *    (ckpt_header); a resume loads all three, and the run goes on exactly
 *    as an uninterrupted one: bit-identical results and rows.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/clock.h"
#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"
#include "json/json_build.h"
#include "json/spec_json.h"
#include "jobs/checkpoint.h"
#include "jobs/jobs_internal.h"
#include "json/ensemble_json.h"
#include "store/replicas.h"
#include "jobs/run_files.h"

/* Chunks hold at most this many rows and about this many bytes, but at
 * least HC__CHUNK_MIN_ROWS rows, so that a wide stream (ke_density of a
 * 100 000-grain chain) is not one durable transaction per row. */
#define HC__CHUNK_ROWS 4096
#define HC__CHUNK_MIN_ROWS 8
#define HC__CHUNK_BYTES (4u << 20)
/* Progress-interval re-tuning is allowed this many times per job. */
#define HC__MAX_RETUNES 8

/* The buffers below are indexed by the store's stream numbers, and the
 * engine's vector callback hands its hc_stream straight to them (and the
 * store's numbers back to the collector on resume): the two numberings
 * must be one.  The series, which the engine sends through its own
 * callback, is the store's stream 0 and no hc_stream. */
_Static_assert(HC_STORE_STREAM_SERIES == 0, "the series is stream 0");
_Static_assert(HC_STORE_STREAM_KE_DENSITY == (int)HC_STREAM_KE_DENSITY,
               "store and engine number the KE density alike");
_Static_assert(HC_STORE_STREAM_GRAIN_VELOCITIES ==
                   (int)HC_STREAM_GRAIN_VELOCITIES,
               "store and engine number the grain velocities alike");
_Static_assert(HC_STORE_STREAM_LATE_VELOCITIES ==
                   (int)HC_STREAM_LATE_VELOCITIES,
               "store and engine number the late velocities alike");
_Static_assert(HC_STORE_STREAM_GRAIN_ENERGIES == (int)HC_STREAM_GRAIN_ENERGIES,
               "store and engine number the grain energies alike");
_Static_assert(HC_STORE_STREAM_COUNT == (int)HC_STREAM_GRAIN_ENERGIES + 1,
               "every engine stream has a store stream, and no more");

/* Pending rows of one stream. */
typedef struct stream_buf {
    bool on;
    size_t ncols, cap_rows, nrows;
    int64_t *steps;
    double *data;
} stream_buf;

typedef struct run_ctx {
    hc_pool *pool;
    hc_store *db;
    int64_t id;
    int replica;            /* this task's replica of the job */
    bool ensemble;          /* the job has more than one replica */
    hc_job_progress job_progress; /* the job's, summed (an ensemble) */
    struct timespec cpu0;   /* the worker thread's CPU clock at the pick */
    bool cpu_added, started;
    int64_t owner_id;
    const char *owner;
    double next_limits_s;   /* when to check the quota and disk again */
    bool over_limit;        /* a check failed: write nothing more */
    const hc_sim *sim;      /* the run, for hc_sim_sample_purpose */
    hc_collector *col;
    hc_series_envelope env; /* vmax since the last stored series row */
    stream_buf bufs[HC_STORE_STREAM_COUNT];
    hc_job_ckpt ckpt;       /* the last checkpoint built (checkpoint.h) */
    double last_ckpt_s;
    double hz;
    int64_t every;          /* progress_every_steps in use */
    int64_t new_every;      /* what a re-tune asks for */
    int retunes;
    int calls;              /* progress calls in the current hc_sim_run */
    double run_started_s;
    bool retune, cancelled, stopped, failed;
    hc_error err;           /* why the sink failed */
    hc_job_progress progress;
} run_ctx;

/* Rows per chunk for a stream of ncols columns. */
static size_t chunk_rows(size_t ncols)
{
    size_t rows = HC__CHUNK_BYTES / (8 * ncols);
    if (rows > HC__CHUNK_ROWS)
        rows = HC__CHUNK_ROWS;
    return rows < HC__CHUNK_MIN_ROWS ? HC__CHUNK_MIN_ROWS : rows;
}

/* Allocate a stream's chunk buffer (owned by b until buf_free). */
static int buf_init(stream_buf *b, size_t ncols, hc_error *err)
{
    b->on = true;
    b->ncols = ncols;
    b->cap_rows = chunk_rows(ncols);
    b->nrows = 0;
    b->steps = malloc(b->cap_rows * sizeof *b->steps);
    b->data = malloc(b->cap_rows * ncols * sizeof *b->data);
    if (!b->steps || !b->data)
        return hc_error_set(err, HC_ENOMEM, NULL,
                            "out of memory for a %zu-column chunk buffer",
                            ncols);
    return HC_OK;
}

/* Free a buffer and mark its stream off; accepts an unused one. */
static void buf_free(stream_buf *b)
{
    free(b->steps);
    free(b->data);
    memset(b, 0, sizeof *b);
}

/* Before writing `bytes` more: the owner's storage quota and the disk's
 * free-space floor, checked at most once a second (a query and a statvfs).
 * A job that would cross either fails cleanly: c->err says which, nothing
 * more is written, and what it stored stays. */
static int check_limits(run_ctx *c, double bytes)
{
    if (c->over_limit)
        return c->err.code;
    double now = hc__now_monotonic();
    if (now < c->next_limits_s)
        return HC_OK;
    c->next_limits_s = now + 1.0;
    const hc_pool_config *cfg = &c->pool->cfg;
    char b1[64], b2[64], b3[64];
    double free_b = hc__free_disk_bytes(cfg->db_path);
    if (free_b >= 0 && free_b - bytes < cfg->min_free_disk_bytes) {
        c->over_limit = true;
        return hc_error_set(&c->err, HC_JOBS_EDISK, NULL,
                            "stopped: the database's disk has %s free, below "
                            "the floor of %s (--min-free-disk-mb); the rows "
                            "stored so far are kept",
                            hc__bytes_text(free_b, b1),
                            hc__bytes_text(cfg->min_free_disk_bytes, b2));
    }
    hc_user_usage u;
    hc_error e;
    if (hc_store_user_usage(c->db, c->owner_id, &u, &e) != HC_OK)
        return HC_OK; /* the write itself will report a database error */
    double quota = hc_pool_quota_of(c->pool, &u);
    if ((double)u.stored_bytes + bytes > quota) {
        c->over_limit = true;
        return hc_error_set(&c->err, HC_JOBS_EQUOTA, NULL,
                            "stopped: user '%s' holds %s, and %s more would "
                            "cross the storage quota of %s; the rows stored "
                            "so far are kept",
                            c->owner, hc__bytes_text((double)u.stored_bytes, b1),
                            hc__bytes_text(bytes, b2),
                            hc__bytes_text(quota, b3));
    }
    return HC_OK;
}

/* Write every pending row and, when ckpt_step >= 0, the checkpoint of sim
 * at that step, in one transaction. */
static int flush(run_ctx *c, const hc_sim *sim, int64_t ckpt_step,
                 hc_error *err)
{
    hc_store_chunk chunks[HC_STORE_STREAM_COUNT];
    size_t n = 0;
    for (int s = 0; s < HC_STORE_STREAM_COUNT; s++) {
        stream_buf *b = &c->bufs[s];
        if (!b->on || b->nrows == 0)
            continue;
        chunks[n].stream = s;
        chunks[n].ncols = b->ncols;
        chunks[n].nrows = b->nrows;
        chunks[n].steps = b->steps;
        chunks[n].data = b->data;
        n++;
    }
    hc_store_checkpoint cp;
    hc_store_checkpoint *cpp = NULL;
    if (ckpt_step >= 0) {
        int rc = hc_job_checkpoint_build(&c->ckpt, sim, c->col, &c->env, err);
        if (rc != HC_OK)
            return rc;
        cp.step = ckpt_step;
        cp.data = c->ckpt.data;
        cp.size = c->ckpt.used;
        cp.progress = &c->progress;
        cpp = &cp;
    }
    if (n == 0 && !cpp)
        return HC_OK;
    /* An ensemble's replica 0 stores the job's progress (the sum over its
     * replicas) with its checkpoint, as a single job stores its own. */
    if (cpp && c->ensemble)
        cp.progress = &c->job_progress;
    double bytes = cpp ? (double)cpp->size : 0;
    for (size_t i = 0; i < n; i++)
        bytes += 8.0 * (double)chunks[i].nrows * (double)(chunks[i].ncols + 1);
    if (check_limits(c, bytes) != HC_OK) {
        if (err != &c->err)
            *err = c->err;
        return c->err.code;
    }
    /* Replicas r >= 1 store no rows: only their checkpoint, in their row. */
    int rc = c->replica > 0
                 ? (cpp ? hc_store_replica_checkpoint_put(
                              c->db, c->id, c->replica, cpp->step, cpp->data,
                              cpp->size, &c->progress, err)
                        : HC_OK)
                 : hc_store_append(c->db, c->id, chunks, n, cpp, err);
    if (rc != HC_OK)
        return rc;
    for (int s = 0; s < HC_STORE_STREAM_COUNT; s++)
        c->bufs[s].nrows = 0;
    return HC_OK;
}

/* Room for one more row of a stream (flushing the buffer alone when it is
 * full); returns the row to fill, or NULL with c->err set. */
static double *reserve_row(run_ctx *c, int stream, int64_t step)
{
    stream_buf *b = &c->bufs[stream];
    if (b->nrows == b->cap_rows) {
        hc_store_chunk ch = {stream, b->ncols, b->nrows, b->steps, b->data};
        if (check_limits(c, 8.0 * (double)b->nrows * (double)(b->ncols + 1))
                != HC_OK
            || hc_store_append(c->db, c->id, &ch, 1, NULL, &c->err) != HC_OK)
            return NULL;
        b->nrows = 0;
    }
    b->steps[b->nrows] = step;
    return b->data + b->nrows++ * b->ncols;
}

/* The series row of a sample, in hc_sample_columns order. */
static void sample_row(const hc_sample *s, double *row)
{
    row[0] = s->t_us;
    row[1] = s->kinetic_j;
    row[2] = s->potential_j;
    row[3] = s->total_j;
    row[4] = s->vmax_mm_us;
    row[5] = (double)s->vmax_grain;
    row[6] = (double)s->contacts_grain_grain;
    row[7] = (double)s->contacts_grain_wall;
    row[8] = s->force_left;
    row[9] = s->force_right;
    row[10] = s->impulse_left;
    row[11] = s->impulse_right;
}

/* hc_sink.series: a stored row (with the vmax envelope) goes to the
 * store's buffer, an analysed one to the collector. */
static int sink_series(void *ctx, const hc_sample *s)
{
    run_ctx *c = ctx;
    unsigned why = hc_sim_sample_purpose(c->sim, HC_STREAM_SERIES, s->step);
    /* Replicas r >= 1 keep the record plan (so dt, which the plan's
     * intervals shape, is the one a single job of their spec would get)
     * but store nothing. */
    if (c->replica > 0)
        why &= ~HC_PURPOSE_STORE;
    hc_sample stored;
    if (c->bufs[HC_STORE_STREAM_SERIES].on &&
        hc_series_envelope_push(&c->env, s, (why & HC_PURPOSE_STORE) != 0,
                                &stored)) {
        double *row = reserve_row(c, HC_STORE_STREAM_SERIES, s->step);
        if (!row) {
            c->failed = true;
            return 1;
        }
        sample_row(&stored, row);
    }
    if ((why & HC_PURPOSE_ANALYSE) && hc_collector_series(c->col, s) != 0) {
        hc_error_set(&c->err, HC_ENOMEM, NULL,
                     "out of memory in the analyses' collector");
        c->failed = true;
        return 1;
    }
    return 0;
}

/* hc_sink.vector: the same for a vector stream (row = t_us, values). */
static int sink_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                       const double *values, size_t count)
{
    run_ctx *c = ctx;
    int s = (int)stream;
    unsigned why = hc_sim_sample_purpose(c->sim, s, step);
    if (c->replica > 0)
        why &= ~HC_PURPOSE_STORE;
    if (s < 1 || s >= HC_STORE_STREAM_COUNT
        || (c->bufs[s].on && c->bufs[s].ncols != count + 1)
        || ((why & HC_PURPOSE_STORE) && !c->bufs[s].on)) {
        hc_error_set(&c->err, HC_EINTERNAL, NULL,
                     "the engine sent %zu values on stream %d, which was "
                     "declared with %zu", count, s,
                     s >= 1 && s < HC_STORE_STREAM_COUNT && c->bufs[s].on
                         ? c->bufs[s].ncols - 1 : 0);
        c->failed = true;
        return 1;
    }
    if (why & HC_PURPOSE_STORE) {
        double *row = reserve_row(c, s, step);
        if (!row) {
            c->failed = true;
            return 1;
        }
        row[0] = t_us;
        memcpy(row + 1, values, count * sizeof *values);
    }
    if ((why & HC_PURPOSE_ANALYSE) &&
        hc_collector_vector(c->col, stream, step, t_us, values, count) != 0) {
        hc_error_set(&c->err, HC_ENOMEM, NULL,
                     "out of memory in the analyses' collector");
        c->failed = true;
        return 1;
    }
    return 0;
}

/* hc_sink.progress: publish live progress, honour cancel and stop,
 * checkpoint every checkpoint_every_s, and ask for a re-tune of the call
 * interval when the machine's speed makes it far from progress_hz. */
static int sink_progress(void *ctx, struct hc_sim *sim, const hc_progress *p)
{
    run_ctx *c = ctx;
    hc_pool *pool = c->pool;
    double now = hc__now_monotonic();
    c->calls++;
    c->progress.steps = p->step;
    c->progress.steps_total = p->steps_total;
    c->progress.fraction = p->fraction;
    c->progress.t_us = p->t_us;
    c->progress.steps_per_s = p->steps_per_second;
    c->progress.eta_s = p->eta_seconds;
    c->progress.energy_rel_error = p->energy_rel_error;

    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, c->id);
    bool cancel = e && e->cancel;
    if (e) {
        if (e->reps && c->replica < e->replicas) {
            e->reps[c->replica] = c->progress;
            hc__live_sum(e);
            c->job_progress = e->progress;
        } else {
            e->progress = c->progress;
        }
        hc__live_touch(pool, e);
    }
    bool stopping = pool->stopping;
    pthread_mutex_unlock(&pool->mu);

    if (cancel) {
        c->cancelled = true;
        return 1;
    }
    if (stopping || now - c->last_ckpt_s >= pool->cfg.checkpoint_every_s) {
        if (flush(c, sim, p->step, &c->err) != HC_OK) {
            c->failed = true;
            return 1;
        }
        c->last_ckpt_s = now;
        if (stopping) {
            c->stopped = true;
            return 1;
        }
        /* A revoke made by another process (`hertzchaind user revoke` on
         * the served database) reaches the running job here, within one
         * checkpoint interval; the daemon's own revoke flags it at once. */
        bool revoked = false;
        hc_error rerr;
        if (hc_store_job_owner_revoked(c->db, c->id, &revoked, &rerr) == HC_OK
            && revoked) {
            fprintf(stderr, "hertzchaind: job %lld: owner revoked; "
                            "cancelled\n", (long long)c->id);
            c->cancelled = true;
            return 1;
        }
    }
    /* Keep progress calls near hz whatever this machine's speed: the call
     * points do not affect the trajectory (sim.h), so the engine may be
     * stopped and re-entered with another interval. */
    if (c->retunes < HC__MAX_RETUNES && c->calls >= 2
        && now - c->run_started_s >= 0.2 && p->steps_per_second > 0
        && p->step < p->steps_total) {
        double want = p->steps_per_second / c->hz;
        if (want < 1)
            want = 1;
        if ((double)c->every > 2 * want || 2 * (double)c->every < want) {
            c->new_every = (int64_t)want;
            c->retune = true;
            return 1;
        }
    }
    return 0;
}

/* Column names of a vector stream: t_us, then prefix<i>suffix for each
 * grain i of grains (or 1..n when grains is NULL).  Malloc'ed array of
 * malloc'ed strings, count + 1 entries. */
static char **vector_columns(const char *prefix, const char *suffix,
                             const int *grains, size_t count)
{
    char **cols = calloc(count + 1, sizeof *cols);
    if (!cols)
        return NULL;
    cols[0] = malloc(5);
    if (!cols[0])
        goto fail;
    strcpy(cols[0], "t_us");
    for (size_t i = 0; i < count; i++) {
        char tmp[64];
        snprintf(tmp, sizeof tmp, "%s%d%s", prefix,
                 grains ? grains[i] : (int)i + 1, suffix);
        cols[i + 1] = malloc(strlen(tmp) + 1);
        if (!cols[i + 1])
            goto fail;
        strcpy(cols[i + 1], tmp);
    }
    return cols;
fail:
    hc_store_names_free(cols, count + 1);
    return NULL;
}

/* Declare every stream the run records and set up its buffer. */
static int declare_streams(run_ctx *c, const hc_sim *sim, hc_error *err)
{
    const hc_run_summary *sum = hc_sim_summary(sim);
    const hc_record_plan *plan = hc_sim_plan(sim);
    int n = hc_sim_system(sim)->n;
    size_t nser;
    const char *const *ser = hc_sample_columns(&nser);
    int rc = HC_OK;
    if (sum->series_every_us > 0) {
        rc = hc_store_stream_declare(c->db, c->id, HC_STORE_STREAM_SERIES, ser,
                                     nser, err);
        if (rc == HC_OK)
            rc = buf_init(&c->bufs[HC_STORE_STREAM_SERIES], nser, err);
        if (rc != HC_OK)
            return rc;
    }
    struct {
        int stream;
        bool on;
        const char *prefix, *suffix;
        const int *grains;
        size_t count;
    } vec[] = {
        /* K_i/E of each grain: a dimensionless share of the total energy,
         * named like energy_partition's ke_fraction (K/E). */
        {HC_STORE_STREAM_KE_DENSITY, sum->ke_density_every_us > 0, "g",
         "_ke_fraction", NULL, (size_t)n},
        {HC_STORE_STREAM_GRAIN_VELOCITIES,
         sum->grains_every_us > 0 && plan->n_grains > 0, "v", "_mm_us",
         plan->grains, (size_t)plan->n_grains},
        /* Stored only when the spec asks; the per-grain energies are the
         * analyses' alone (ergodicity). */
        {HC_STORE_STREAM_LATE_VELOCITIES,
         sum->late_every_us > 0 && plan->late_stored, "v", "_mm_us", NULL,
         (size_t)n},
    };
    for (size_t i = 0; i < sizeof vec / sizeof vec[0]; i++) {
        if (!vec[i].on)
            continue;
        char **cols = vector_columns(vec[i].prefix, vec[i].suffix,
                                     vec[i].grains, vec[i].count);
        if (!cols)
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        rc = hc_store_stream_declare(c->db, c->id, vec[i].stream,
                                     (const char *const *)cols,
                                     vec[i].count + 1, err);
        hc_store_names_free(cols, vec[i].count + 1);
        if (rc == HC_OK)
            rc = buf_init(&c->bufs[vec[i].stream], vec[i].count + 1, err);
        if (rc != HC_OK)
            return rc;
    }
    return HC_OK;
}

/* Analyses, results.json and curves of a finished run. */
static int store_results(run_ctx *c, const hc_spec *spec, const hc_sim *sim,
                         char **results_out, hc_error *err)
{
    hc_analysis_results *res = NULL;
    int rc = hc_analysis_run(c->col, hc_sim_summary(sim), &res, err);
    if (rc != HC_OK)
        return rc;
    json_t *doc = hc_results_to_json(spec, hc_sim_system(sim),
                                     hc_sim_summary(sim), res);
    /* results.json with each real as the shortest text that reads back as
     * the same double (json_build.h): no "99999.999999999985" noise when
     * the double is 1e5, every bit kept when it is not. */
    char *text = doc ? hc__json_dumps_shortest(doc, JSON_COMPACT) : NULL;
    json_decref(doc);
    if (!text) {
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory for results");
        goto out;
    }
    /* Replica 0's curves are the job's; other replicas keep results only. */
    size_t ncurves = c->replica == 0 ? hc_analysis_curve_count(res) : 0;
    for (size_t i = 0; i < ncurves && rc == HC_OK; i++) {
        const hc_curve *cv = hc_analysis_curve(res, i);
        json_t *cj = hc_curve_to_json(cv);
        char *ct = cj ? hc__json_dumps_shortest(cj, JSON_COMPACT) : NULL;
        json_decref(cj);
        if (!ct)
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a curve");
        else
            rc = hc_store_curve_put(c->db, c->id, cv->name, ct, err);
        free(ct);
    }
    if (rc == HC_OK)
        *results_out = text;
    else
        free(text);
out:
    hc_analysis_results_free(res);
    return rc;
}

/* The replicas' rows were just made (the job's first task): if the job
 * was queued as a single task (a submission path that did not know it is
 * an ensemble), queue the other replicas now, so that no replica row is
 * left queued with no task to run it (the job would never finish).  A
 * task queued twice is harmless: the second finds its replica no longer
 * queued and only checks the job's end. */
void hc__ensemble_ensure_tasks(hc_pool *pool, int64_t id, int64_t owner, int k)
{
    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, id);
    if (e && e->replicas < k) {
        hc_job_progress *reps = calloc((size_t)k, sizeof *reps);
        if (reps) {
            free(e->reps);
            e->reps = reps;
            e->replicas = k;
        }
        for (int r = 1; r < k; r++)
            if (hc__sched_push(&pool->sched, owner, hc__task(id, r)) != HC_OK)
                fprintf(stderr, "hertzchaind: job %lld: out of memory queueing "
                        "replica %d (it runs at the next start)\n",
                        (long long)id, r);
        pthread_cond_broadcast(&pool->work_cv);
    }
    pthread_mutex_unlock(&pool->mu);
}

/* The worker's CPU time on this attempt, for the owner's account: once,
 * before the job (or an ensemble's last replica) is recorded final, so a
 * job seen final has its whole cpu_seconds. */
static void add_cpu(run_ctx *c)
{
    if (c->cpu_added)
        return;
    c->cpu_added = true;
    struct timespec cpu1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu1);
    double cpu = (double)(cpu1.tv_sec - c->cpu0.tv_sec) +
                 1e-9 * (double)(cpu1.tv_nsec - c->cpu0.tv_nsec);
    hc_error cerr;
    if (hc_store_job_add_cpu(c->db, c->id, cpu, &cerr) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: cannot record %.3g CPU "
                "seconds: %s\n", (long long)c->id, cpu, cerr.message);
}

void hc__replica_end(hc_pool *pool, hc_store *db, int64_t id, int replica,
                     hc_job_state state, const char *results, int code,
                     const char *message, const hc_job_progress *progress)
{
    hc_error e;
    hc_error_clear(&e);
    if (hc_store_replica_finish(db, id, replica, state, results, code,
                                message, progress, &e) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld replica %d: cannot record "
                "state %s: %s\n", (long long)id, replica,
                hc_job_state_name(state), e.message);
    pthread_mutex_lock(&pool->mu);
    hc__live *le = hc__live_find(pool, id);
    if (le && le->reps && replica < le->replicas) {
        le->reps[replica] = *progress;
        le->reps[replica].steps_per_s = 0;
        hc__live_sum(le);
        hc__live_touch(pool, le);
    }
    pthread_mutex_unlock(&pool->mu);
    if (state == HC_JOB_FAILED)
        hc__ensemble_stop_rest(pool, db, id);
    hc__ensemble_maybe_finish(pool, db, id);
}

/* Record the final state; a failure here is logged (there is nowhere else
 * to put it) and the job is left for the next start to re-run. */
static void finish(run_ctx *c, hc_job_state state, const char *results,
                   int code, const char *message)
{
    hc_error e;
    hc_error_clear(&e);
    if (c->ensemble) {
        /* The CPU first, so that the job's cpu_seconds are whole when the
         * replica's end finishes it. */
        add_cpu(c);
        hc__replica_end(c->pool, c->db, c->id, c->replica, state, results,
                        code, message, &c->progress);
        return;
    }
    add_cpu(c);
    if (hc_store_job_finish(c->db, c->id, state, results, code, message,
                            &c->progress, &e) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: cannot record state %s: %s\n",
                (long long)c->id, hc_job_state_name(state), e.message);
    pthread_mutex_lock(&c->pool->mu);
    if (state == HC_JOB_SUCCEEDED)
        c->pool->counters.jobs_succeeded++;
    else if (state == HC_JOB_FAILED)
        c->pool->counters.jobs_failed++;
    else if (state == HC_JOB_CANCELLED)
        c->pool->counters.jobs_cancelled++;
    pthread_mutex_unlock(&c->pool->mu);
}

/* Open the sim and the collector, from the job's checkpoint when there
 * is a usable one; prepare the stored rows accordingly (those after the
 * checkpoint, or all of them, deleted).  *resumed tells which. */
static hc_sim *open_sim(run_ctx *c, const hc_spec *spec,
                        const hc_record_plan *plan, bool *resumed,
                        hc_error *err)
{
    *resumed = false;
    hc_series_envelope_init(&c->env);
    hc_sim *sim = hc_sim_new(spec, plan, err);
    if (!sim)
        return NULL;
    c->col = hc_collector_new(spec, hc_sim_system(sim), hc_sim_plan(sim), err);
    if (!c->col)
        goto fail;
    void *data = NULL;
    size_t size = 0;
    int64_t step = -1;
    if ((c->replica > 0
             ? hc_store_replica_checkpoint_get(c->db, c->id, c->replica, &data,
                                               &size, &step, err)
             : hc_store_checkpoint_get(c->db, c->id, &data, &size, &step, err))
        != HC_OK)
        goto fail;
    if (data) {
        hc_error lerr;
        hc_error_clear(&lerr);
        if (hc_job_checkpoint_load(sim, c->col, &c->env, data, size, &lerr)
            == HC_OK) {
            *resumed = true;
        } else {
            /* Another engine build or a damaged checkpoint: start over
             * (correct, only slower).  Both may be half-loaded. */
            fprintf(stderr, "hertzchaind: job %lld: checkpoint not usable (%s); "
                    "running it from the start\n", (long long)c->id,
                    lerr.message);
            hc_collector_free(c->col);
            c->col = NULL;
            hc_sim_free(sim);
            hc_series_envelope_init(&c->env);
            sim = hc_sim_new(spec, plan, err);
            if (!sim)
                goto fail_data;
            c->col = hc_collector_new(spec, hc_sim_system(sim),
                                      hc_sim_plan(sim), err);
            if (!c->col)
                goto fail_data;
        }
        free(data);
        data = NULL;
    }
    if (c->replica == 0 &&
        hc_store_truncate(c->db, c->id, *resumed ? step : -1, err) != HC_OK)
        goto fail;
    return sim;

fail_data:
    free(data);
fail:
    hc_collector_free(c->col);
    c->col = NULL;
    hc_sim_free(sim);
    return NULL;
}

void hc__run_task(hc__worker *w, int64_t task)
{
    hc_pool *pool = w->pool;
    int64_t id = hc__task_job(task);
    run_ctx c;
    memset(&c, 0, sizeof c);
    c.pool = pool;
    c.db = w->db;
    c.id = id;
    c.replica = hc__task_replica(task);
    c.hz = pool->cfg.progress_hz;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c.cpu0);
    hc_error err;
    hc_error_clear(&err);
    hc_job job;
    hc_spec *spec = NULL;
    hc_sim *sim = NULL;
    char *results = NULL;
    bool started = false;

    if (hc_store_job_get(c.db, id, true, &job, &err) != HC_OK) {
        /* Out of memory or a database error before anything started: say
         * so on the job rather than leave it queued with nobody to run it
         * (it left the in-memory queue).  If even that fails, the next
         * start finds it queued and runs it. */
        hc_error e2;
        if (err.code != HC_STORE_ENOTFOUND
            && hc_store_job_start(c.db, id, &e2) == HC_OK) {
            started = true;
            goto failed;
        }
        fprintf(stderr, "hertzchaind: job %lld: %s\n", (long long)id,
                err.message);
        goto out;
    }
    c.owner_id = job.owner_id;
    c.owner = job.owner;
    spec = malloc(sizeof *spec);
    if (!spec) {
        hc_error_set(&err, HC_ENOMEM, NULL, "out of memory for the spec");
        if (job.state == HC_JOB_QUEUED && hc_store_job_start(c.db, id, &err)
            == HC_OK)
            started = true;
        goto failed;
    }
    /* A spec that does not parse fails the job as a single run would. */
    hc_error perr;
    hc_error_clear(&perr);
    int prc = hc_spec_from_text(job.spec_json, strlen(job.spec_json), spec,
                                &perr);
    c.ensemble = prc == HC_OK && spec->ensemble.replicas > 1;
    if (!c.ensemble) {
        /* Already cancelled or finished behind the queue's back: skip. */
        if (c.replica != 0 || job.state != HC_JOB_QUEUED
            || hc_store_job_start(c.db, id, &err) != HC_OK)
            goto out;
        started = true;
        if (prc != HC_OK) {
            err = perr;
            goto failed;
        }
    } else {
        /* The first replica picked starts the job; the others find it
         * running.  A replica that is no longer queued (final before a
         * crash, or cancelled while queued) only checks whether the job
         * can be finished. */
        if (hc_job_state_final(job.state)) {
            hc__ensemble_maybe_finish(pool, c.db, id);
            goto out;
        }
        if (job.state == HC_JOB_QUEUED &&
            hc_store_job_start(c.db, id, &err) != HC_OK) {
            hc_job now;
            hc_error e2;
            bool running = hc_store_job_get(c.db, id, false, &now, &e2)
                               == HC_OK && now.state == HC_JOB_RUNNING;
            hc_job_clear(&now);
            if (!running)
                goto out;
        }
        bool created;
        if (hc_store_replicas_create(c.db, id, spec->ensemble.replicas,
                                     &created, &err) != HC_OK) {
            fprintf(stderr, "hertzchaind: job %lld: %s\n", (long long)id,
                    err.message);
            goto out;
        }
        hc_error_clear(&err);
        if (created)
            hc__ensemble_ensure_tasks(pool, id, c.owner_id,
                                      spec->ensemble.replicas);
        if (hc_store_replica_start(c.db, id, c.replica, &err) != HC_OK) {
            hc__ensemble_maybe_finish(pool, c.db, id);
            goto out;
        }
        started = true;
        if (hc_spec_replica(spec, spec->ensemble.mode, c.replica,
                            spec->ensemble.perturbation, spec, &err) != HC_OK)
            goto failed;
    }
    /* Handed to Slurm by an earlier daemon, run here now: the job object
     * says where it actually runs. */
    if (job.executor != HC_EXECUTOR_LOCAL &&
        hc_store_job_executor_local(c.db, id, &err) != HC_OK)
        goto failed;
    /* Until the first progress call, show what the database knows (a
     * resumed job starts from its checkpoint's figures, not from 0). */
    c.progress = job.progress;
    c.progress.steps_per_s = 0;
    if (c.ensemble)
        memset(&c.progress, 0, sizeof c.progress);
    pthread_mutex_lock(&pool->mu);
    hc__live *seed = hc__live_find(pool, id);
    if (seed && !c.ensemble) {
        seed->progress = c.progress;
        hc__live_touch(pool, seed);
    }
    pthread_mutex_unlock(&pool->mu);
    hc_record_plan plan;
    if (hc_record_plan_from_spec(spec, &plan, &err) != HC_OK)
        goto failed;
    hc_analysis_extend_plan(spec, &plan);
    bool resumed;
    sim = open_sim(&c, spec, &plan, &resumed, &err);
    if (!sim)
        goto failed;
    c.sim = sim;
    if (c.replica == 0 && declare_streams(&c, sim, &err) != HC_OK)
        goto failed;
    /* Cancelled while it was being prepared: do not integrate at all. */
    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, id);
    bool cancel_now = e && e->cancel;
    pthread_mutex_unlock(&pool->mu);
    if (cancel_now) {
        finish(&c, HC_JOB_CANCELLED, NULL, 0, NULL);
        goto out;
    }

    /* First guess of the progress interval: ~1 ns per grain-step plus
     * ~20 ns per step; sink_progress re-tunes it to the measured speed. */
    int n = hc_sim_system(sim)->n;
    c.every = (int64_t)(1e9 / c.hz / (20.0 + (double)n));
    if (c.every < 1)
        c.every = 1;
    c.last_ckpt_s = hc__now_monotonic();
    hc_sink sink = {&c, sink_series, sink_vector, sink_progress, 0};
    int rc;
    for (;;) {
        sink.progress_every_steps = c.every;
        c.calls = 0;
        c.run_started_s = hc__now_monotonic();
        c.retune = false;
        rc = hc_sim_run(sim, &sink, &err);
        if (rc == HC_ECANCELLED && c.retune && !c.cancelled && !c.stopped
            && !c.failed) {
            c.every = c.new_every;
            c.retunes++;
            continue;
        }
        break;
    }
    if (c.stopped) {
        /* Graceful stop: the checkpoint and every row are stored; the job
         * stays 'running' and the next start resumes it. */
        goto out;
    }
    if (c.failed) {
        err = c.err;
        goto failed;
    }
    if (rc == HC_ECANCELLED && c.cancelled) {
        hc_error ferr;
        if (flush(&c, sim, -1, &ferr) != HC_OK)
            fprintf(stderr, "hertzchaind: job %lld: rows lost on cancel: %s\n",
                    (long long)id, ferr.message);
        finish(&c, HC_JOB_CANCELLED, NULL, 0, NULL);
        goto out;
    }
    if (rc != HC_OK)
        goto failed;
    if (flush(&c, sim, -1, &err) != HC_OK)
        goto failed;
    if (store_results(&c, spec, sim, &results, &err) != HC_OK)
        goto failed;
    c.progress.fraction = 1.0;
    c.progress.eta_s = 0;
    finish(&c, HC_JOB_SUCCEEDED, results, 0, NULL);
    goto out;

failed:
    if (started) {
        /* Keep what was recorded: a failed run's rows are still useful. */
        hc_error ferr;
        if (sim && !c.failed && !c.over_limit)
            flush(&c, sim, -1, &ferr);
        finish(&c, HC_JOB_FAILED, NULL, err.code ? err.code : HC_EINTERNAL,
               err.message[0] ? err.message : "the job failed");
    }
out:
    if (started)
        add_cpu(&c);
    pthread_mutex_lock(&pool->mu);
    hc__live *done = hc__live_find(pool, id);
    if (done && done->running > 0)
        done->running--;
    /* A single job leaves the pool's memory here; an ensemble when it is
     * finished (hc__ensemble_maybe_finish), or now if it was stopped with
     * this its last running replica (the next start re-queues it). */
    if (!c.ensemble || (c.stopped && done && done->running == 0))
        hc__live_remove(pool, id);
    pthread_mutex_unlock(&pool->mu);
    free(results);
    hc_collector_free(c.col);
    hc_sim_free(sim);
    free(spec);
    hc_job_checkpoint_free(&c.ckpt);
    for (int s = 0; s < HC_STORE_STREAM_COUNT; s++)
        buf_free(&c.bufs[s]);
    hc_job_clear(&job);
}

/* ------------------------------------------------------------------ */
/* Ensembles: stopping the rest, finishing the job                      */

void hc__ensemble_stop_rest(hc_pool *pool, hc_store *db, int64_t id)
{
    pthread_mutex_lock(&pool->mu);
    hc__live *e = hc__live_find(pool, id);
    if (e) {
        e->cancel = true;
        hc__live_touch(pool, e);
    }
    size_t removed = hc__sched_remove_range(&pool->sched, hc__task(id, 0),
                                            hc__task(id, HC__TASK_SLOTS - 1));
    (void)removed;
    pthread_mutex_unlock(&pool->mu);
    /* A task popped just before the removal finds its replica cancelled
     * when it tries to start it, and only checks the job's end. */
    hc_error err;
    if (hc_store_replicas_cancel_queued(db, id, &err) != HC_OK)
        fprintf(stderr, "hertzchaind: job %lld: cannot cancel its queued "
                "replicas: %s\n", (long long)id, err.message);
}

/* The job's results: replica 0's document with the ensemble section over
 * every replica's (ensemble_json.h).  Malloc'ed text, or NULL with err. */
static char *ensemble_results(hc_store *db, int64_t id,
                              const hc_replica_row *rows, size_t n,
                              hc_error *err)
{
    hc_job job;
    if (hc_store_job_get(db, id, true, &job, err) != HC_OK)
        return NULL;
    hc_spec *spec = malloc(sizeof *spec);
    json_t **docs = calloc(n ? n : 1, sizeof *docs);
    char *text = NULL;
    if (!spec || !docs) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory for the results");
        goto out;
    }
    if (hc_spec_from_text(job.spec_json, strlen(job.spec_json), spec, err)
        != HC_OK)
        goto out;
    for (size_t r = 0; r < n; r++)
        docs[r] = rows[r].results_json
                      ? json_loads(rows[r].results_json, 0, NULL) : NULL;
    json_t *doc = hc_ensemble_results_json(spec, docs, n);
    text = doc ? hc__json_dumps_shortest(doc, JSON_COMPACT) : NULL;
    json_decref(doc);
    if (!text)
        hc_error_set(err, HC_ENOMEM, NULL,
                     "cannot build the ensemble's results (out of memory, or "
                     "replica 0 has none)");
out:
    for (size_t r = 0; docs && r < n; r++)
        json_decref(docs[r]);
    free(docs);
    free(spec);
    hc_job_clear(&job);
    return text;
}

void hc__ensemble_maybe_finish(hc_pool *pool, hc_store *db, int64_t id)
{
    hc_error err;
    hc_error_clear(&err);
    hc_replica_row *rows = NULL;
    size_t n = 0;
    if (hc_store_replicas_get(db, id, true, &rows, &n, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind: job %lld: cannot read its replicas: "
                "%s\n", (long long)id, err.message);
        return;
    }
    bool all_final = n > 0;
    int failed = -1, cancelled = -1;
    hc_job_progress sum;
    memset(&sum, 0, sizeof sum);
    for (size_t r = 0; r < n; r++) {
        all_final &= hc_job_state_final(rows[r].state);
        if (rows[r].state == HC_JOB_FAILED && failed < 0)
            failed = (int)r;
        if (rows[r].state == HC_JOB_CANCELLED && cancelled < 0)
            cancelled = (int)r;
        sum.steps += rows[r].progress.steps;
        sum.steps_total += rows[r].progress.steps_total;
        sum.t_us = r == 0 || rows[r].progress.t_us < sum.t_us
                       ? rows[r].progress.t_us : sum.t_us;
        if (rows[r].progress.energy_rel_error > sum.energy_rel_error)
            sum.energy_rel_error = rows[r].progress.energy_rel_error;
    }
    if (!all_final) {
        /* Not this call's to finish; but a job already final (cancelled
         * while queued) leaves the pool's memory. */
        hc_job job;
        hc_error e2;
        bool final = hc_store_job_get(db, id, false, &job, &e2) == HC_OK &&
                     hc_job_state_final(job.state);
        hc_job_clear(&job);
        if (final) {
            pthread_mutex_lock(&pool->mu);
            hc__live_remove(pool, id);
            pthread_mutex_unlock(&pool->mu);
        }
        hc_replica_rows_free(rows, n);
        return;
    }
    sum.fraction = sum.steps_total > 0
                       ? (double)sum.steps / (double)sum.steps_total : 0;
    hc_job_state state = failed >= 0      ? HC_JOB_FAILED
                         : cancelled >= 0 ? HC_JOB_CANCELLED
                                          : HC_JOB_SUCCEEDED;
    char *results = NULL;
    int code = 0;
    char message[HC_ERROR_MESSAGE_MAX];
    message[0] = '\0';
    if (state == HC_JOB_FAILED) {
        code = rows[failed].error_code ? rows[failed].error_code
                                       : HC_EINTERNAL;
        snprintf(message, sizeof message, "replica %d of %zu failed: %s",
                 rows[failed].replica, n,
                 rows[failed].error ? rows[failed].error : "failed");
    } else if (state == HC_JOB_SUCCEEDED) {
        results = ensemble_results(db, id, rows, n, &err);
        if (!results) {
            state = HC_JOB_FAILED;
            code = err.code ? err.code : HC_ENOMEM;
            snprintf(message, sizeof message, "%s", err.message);
        }
    }
    hc_replica_rows_free(rows, n);
    hc_error_clear(&err);
    int rc = hc_store_job_finish(db, id, state, results, code,
                                 message[0] ? message : NULL, &sum, &err);
    free(results);
    if (rc != HC_OK && rc != HC_STORE_ECONFLICT)
        fprintf(stderr, "hertzchaind: job %lld: cannot record state %s: %s\n",
                (long long)id, hc_job_state_name(state), err.message);
    pthread_mutex_lock(&pool->mu);
    if (rc == HC_OK) {
        if (state == HC_JOB_SUCCEEDED)
            pool->counters.jobs_succeeded++;
        else if (state == HC_JOB_FAILED)
            pool->counters.jobs_failed++;
        else
            pool->counters.jobs_cancelled++;
    }
    if (rc == HC_OK || rc == HC_STORE_ECONFLICT)
        hc__live_remove(pool, id);
    pthread_mutex_unlock(&pool->mu);
}

/* ------------------------------------------------------------------ */
/* Import of a run done elsewhere (a Slurm job)                          */

/* Read DIR/name as JSON and dump it as the pool stores its own documents
 * (compact, shortest round-trip reals): text that parses to the same
 * doubles dumps to the same text, so what is stored is what a local run
 * would have stored.  NULL with err filled. */
static char *import_json(const char *dir, const char *name, json_t **doc_out,
                         hc_error *err)
{
    char path[4096];
    if (!hc_run_path(path, sizeof path, dir, name)) {
        hc_error_set(err, HC_EIO, NULL, "%s: path too long", dir);
        return NULL;
    }
    json_error_t je;
    json_t *doc = json_load_file(path, 0, &je);
    if (!doc) {
        hc_error_set(err, HC_EIO, NULL, "cannot read %s: %s", path, je.text);
        return NULL;
    }
    char *text = hc__json_dumps_shortest(doc, JSON_COMPACT);
    if (!text)
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory for %s", path);
    if (doc_out && text)
        *doc_out = doc;
    else
        json_decref(doc);
    return text;
}

/* Every record of DIR/rows.bin into the job's streams, through the same
 * chunk buffers (and storage checks) as a local run's sink. */
static int import_rows(run_ctx *c, const char *dir, hc_error *err)
{
    char path[4096];
    if (!hc_run_path(path, sizeof path, dir, HC_RUN_ROWS_FILE))
        return hc_error_set(err, HC_EIO, NULL, "%s: path too long", dir);
    FILE *f = fopen(path, "rb");
    if (!f)
        return hc_error_set(err, HC_EIO, NULL, "cannot open %s: %s", path,
                            strerror(errno));
    setvbuf(f, NULL, _IOFBF, 1u << 20);
    char magic[8];
    uint32_t bom = 0;
    int rc = HC_OK;
    if (fread(magic, 1, 8, f) != 8 || memcmp(magic, HC_RUN_ROWS_MAGIC, 8) ||
        fread(&bom, sizeof bom, 1, f) != 1 || bom != HC_RUN_BOM) {
        rc = hc_error_set(err, HC_EIO, NULL,
                          "%s is not a rows file of this format and byte "
                          "order", path);
        goto out;
    }
    for (uint64_t n = 0;; n++) {
        hc_run_row_header h;
        size_t got = fread(&h, 1, sizeof h, f);
        if (got == 0 && feof(f))
            break;
        int s = h.stream;
        if (got != sizeof h || s < 0 || s >= HC_STORE_STREAM_COUNT ||
            !c->bufs[s].on || h.ncols != c->bufs[s].ncols) {
            rc = hc_error_set(err, HC_EIO, NULL,
                              "%s: record %llu (stream %d, %u columns) does "
                              "not fit the job's streams", path,
                              (unsigned long long)n, s, (unsigned)h.ncols);
            goto out;
        }
        double *row = reserve_row(c, s, h.step);
        if (!row) {
            *err = c->err;
            rc = c->err.code ? c->err.code : HC_EIO;
            goto out;
        }
        if (fread(row, sizeof *row, h.ncols, f) != h.ncols) {
            rc = hc_error_set(err, HC_EIO, NULL, "%s is truncated in record "
                              "%llu", path, (unsigned long long)n);
            goto out;
        }
    }
    if (ferror(f))
        rc = hc_error_set(err, HC_EIO, NULL, "cannot read %s: %s", path,
                          strerror(errno));
    else
        rc = flush(c, NULL, -1, err);
out:
    fclose(f);
    return rc;
}

/* Curves of DIR/curves.json ({name: curve}) into the store. */
static int import_curves(run_ctx *c, const char *dir, hc_error *err)
{
    json_t *doc = NULL;
    char *all = import_json(dir, HC_RUN_CURVES_FILE, &doc, err);
    if (!all)
        return err->code ? err->code : HC_EIO;
    free(all);
    int rc = HC_OK;
    if (!json_is_object(doc))
        rc = hc_error_set(err, HC_EIO, NULL, "%s/%s is not an object", dir,
                          HC_RUN_CURVES_FILE);
    const char *name;
    json_t *cv;
    json_object_foreach(doc, name, cv) {
        if (rc != HC_OK)
            break;
        char *ct = hc__json_dumps_shortest(cv, JSON_COMPACT);
        if (!ct)
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a curve");
        else
            rc = hc_store_curve_put(c->db, c->id, name, ct, err);
        free(ct);
    }
    json_decref(doc);
    return rc;
}

hc_job_state hc__import_job(hc_pool *pool, hc_store *db, int64_t id,
                            int replica, const char *dir)
{
    run_ctx c;
    memset(&c, 0, sizeof c);
    c.pool = pool;
    c.db = db;
    c.id = id;
    /* An ensemble's replica ends as a local worker's does (finish →
     * hc__replica_end); its CPU is the run's, from its progress file, never
     * this thread's. */
    c.ensemble = replica >= 0;
    c.replica = replica > 0 ? replica : 0;
    c.cpu_added = true;
    hc_error err;
    hc_error_clear(&err);
    hc_job job;
    hc_spec *spec = NULL;
    hc_sim *sim = NULL;
    char *results = NULL;
    hc_job_state state = HC_JOB_FAILED;
    if (hc_store_job_get(db, id, true, &job, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind: job %lld: cannot import %s: %s\n",
                (long long)id, dir, err.message);
        return HC_JOB_FAILED;
    }
    c.owner_id = job.owner_id;
    c.owner = job.owner;
    c.progress = job.progress;
    hc_run_progress rp;
    hc_error perr;
    if (hc_run_progress_read(dir, &rp, &perr) == HC_OK) {
        c.progress = rp.p;
        hc_error cerr;
        if (rp.cpu_s > 0 &&
            hc_store_job_add_cpu(db, id, rp.cpu_s, &cerr) != HC_OK)
            fprintf(stderr, "hertzchaind: job %lld: cannot record %.3g CPU "
                    "seconds: %s\n", (long long)id, rp.cpu_s, cerr.message);
    }
    if (!(spec = malloc(sizeof *spec))) {
        hc_error_set(&err, HC_ENOMEM, NULL, "out of memory for the spec");
        goto failed;
    }
    hc_record_plan plan;
    if (hc_spec_from_text(job.spec_json, strlen(job.spec_json), spec, &err)
            != HC_OK ||
        hc_record_plan_from_spec(spec, &plan, &err) != HC_OK)
        goto failed;
    hc_analysis_extend_plan(spec, &plan);
    /* The sim only names the streams and their columns (as for a local
     * run); it is never advanced. */
    if (!(sim = hc_sim_new(spec, &plan, &err)))
        goto failed;
    c.sim = sim;
    /* Replica r >= 1 stores its results only, as a local worker's
     * replica does; a single job and replica 0 store the job's streams and
     * curves. */
    if ((c.replica == 0 &&
         (hc_store_truncate(db, id, -1, &err) != HC_OK ||
          declare_streams(&c, sim, &err) != HC_OK ||
          import_rows(&c, dir, &err) != HC_OK ||
          import_curves(&c, dir, &err) != HC_OK)) ||
        !(results = import_json(dir, HC_RUN_RESULTS_FILE, NULL, &err)))
        goto failed;
    c.progress.fraction = 1.0;
    c.progress.eta_s = 0;
    finish(&c, HC_JOB_SUCCEEDED, results, 0, NULL);
    state = HC_JOB_SUCCEEDED;
    goto out;

failed:
    finish(&c, HC_JOB_FAILED, NULL, err.code ? err.code : HC_EIO,
           err.message[0] ? err.message : "the import failed");
out:
    free(results);
    hc_sim_free(sim);
    free(spec);
    for (int s = 0; s < HC_STORE_STREAM_COUNT; s++)
        buf_free(&c.bufs[s]);
    hc_job_clear(&job);
    return state;
}
