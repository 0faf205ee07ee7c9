/* hertzchain — derived jobs: a job whose spec has the canonical form of a
 * run that succeeded (include/hertzchain/canonical.h) is served from that
 * run by exact rescaling instead of being integrated (issue 15).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * What is guaranteed.  Equal canonical keys mean equal step counts, equal
 * sample steps of every stored and analysed stream, and dimensionless
 * parameters (mass, radius and prefactor ratios, kicks, dt/T, t_end/T,
 * the analyses' options in units of T) equal to 10 significant digits.
 * The derived job is therefore the source's discretisation of the
 * requested system: the same number of steps per unit of its own time,
 * samples at the same points of its trajectory, so it is exactly as fine
 * and, up to the 5·10⁻¹⁰ of the key's rounding, as accurate as a direct
 * run of its spec; its dt_us and every interval are the source's × the
 * time factor (equal to the direct run's to that rounding).  It is NOT
 * bit-identical to a direct run: the two integrate the same dimensionless
 * equations with numbers of different magnitudes, so round-off differs
 * (≈ 10⁻¹⁶ per step), which the chaos of a long run amplifies exactly as
 * it amplifies any other round-off (a dt changed in its last digit); the
 * derived values are the source's × factor, each one correctly rounded
 * product.  Measured: tests/engine/test_canonical.c.
 *
 * When.  At pick time (worker_main): a queued job with a canonical key is
 * derived if a succeeded job holding its own run has that key; deferred
 * (parked) while a job of that key is being run, so that 18 materials ×
 * 5 replicas of one system cost 5 runs, not 90; otherwise run.  A job
 * that cannot be derived (its source deleted meanwhile, a read error) is
 * run — running is always correct.  "cache": false opts out (no key).
 *
 * What is copied.  The source's results.json, curves and every stored
 * stream, each number × the factor of its unit (hc_canonical_factor_of),
 * into the derived job's own rows: the derived job owns its data (quota,
 * deletion) and does not depend on the source afterwards.
 *
 * Ensembles.  The canonical form of an ensemble holds K, the replica mode
 * and eps (relative, so already a pure number): replica r of two
 * ensembles of one form are one system, with the base specs' factors
 * (canonical.h).  Each replica is a task and is decided and served on its
 * own, as the runner runs it: its results are the source's replica r ×
 * the factors, replica 0 also copies the job's rows and curves, and the
 * last replica's end builds the job's aggregate (hc__ensemble_maybe_finish)
 * over the derived replicas — each statistic the source's × its factor up
 * to the round-off of recomputing it (pure numbers: bit for bit).  The
 * same rules as a single job: a source must hold its own run (neither
 * derived nor a cache hit); a replica whose source went (deleted) or
 * cannot be read is handed back to the queue and run; a crash mid-way
 * leaves the replica running, which the restart re-queues and serves
 * again from scratch (replica 0 truncates the job's rows first); cancel
 * acts on replicas as on run ones (a derivation is short and not
 * interrupted; the queued ones are cancelled).  A replica of an ensemble
 * some of whose replicas this pool already runs is never parked.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <jansson.h>

#include "common/grow.h"
#include "common/unconst.h"
#include "hertzchain/canonical.h"
#include "hertzchain/system.h"
#include "jobs/jobs_internal.h"
#include "store/replicas.h"
#include "json/derive_json.h"
#include "json/json_build.h"
#include "json/spec_json.h"

#define DERIVE_CHUNK_ROWS 4096

hc__pick hc__derive_decide(hc__worker *w, int64_t task, int64_t *source)
{
    *source = 0;
    int64_t id = hc__task_job(task);
    hc_error err;
    hc_error_clear(&err);
    char key[65] = "";
    bool known = false;
    int k = 1, others = 0;
    pthread_mutex_lock(&w->pool->mu);
    hc__live *le = hc__live_find(w->pool, id);
    if (le && le->canon_known) {
        known = true;
        memcpy(key, le->canon, sizeof key);
    }
    if (le) {
        k = le->replicas;
        others = le->running - 1;   /* the pick counted this task */
    }
    pthread_mutex_unlock(&w->pool->mu);
    /* No key: run at once (no database read between the pick and the
     * runner's start, which the per-user queued count sees).  A single
     * job is its replica 0 alone. */
    if ((known && !key[0]) || (k <= 1 && hc__task_replica(task) != 0))
        return HC__PICK_RUN;
    if (!known) {
        hc_job job;
        if (hc_store_job_get(w->db, id, false, &job, &err) != HC_OK)
            return HC__PICK_RUN;
        snprintf(key, sizeof key, "%s", job.canonical_key);
        /* An ensemble is running from its first replica's start on; its
         * other replicas still wait to be run or derived. */
        bool waiting = job.state == HC_JOB_QUEUED ||
                       (k > 1 && job.state == HC_JOB_RUNNING);
        hc_job_clear(&job);
        if (!waiting)
            return HC__PICK_RUN;
    }
    if (strlen(key) != 64)
        return HC__PICK_RUN;
    int64_t src = 0, running = 0;
    if (hc_store_job_canonical_source(w->db, key, id, &src, &running, &err) !=
        HC_OK)
        return HC__PICK_RUN;
    if (src > 0) {
        *source = src;
        return HC__PICK_DERIVE;
    }
    /* An ensemble some of whose replicas this pool runs already runs them
     * all: none is parked behind another job (it would hold the others'
     * results back for nothing). */
    if (k > 1 && others > 0)
        return HC__PICK_RUN;
    /* Being run by another worker (the database may not say so yet: the
     * runner marks it running a moment after the pick). */
    hc_pool *pool = w->pool;
    pthread_mutex_lock(&pool->mu);
    bool busy = running > 0;
    for (size_t i = 0; i < pool->nlive && !busy; i++)
        busy = pool->live[i].id != id && pool->live[i].state == HC_JOB_RUNNING &&
               strcmp(pool->live[i].canon, key) == 0;
    if (!busy) {
        hc__live *e = hc__live_find(pool, id);
        if (e)
            memcpy(e->canon, key, sizeof e->canon);
    }
    pthread_mutex_unlock(&pool->mu);
    return busy ? HC__PICK_DEFER : HC__PICK_RUN;
}

/* The spec of a stored job, parsed (malloc'ed), and its canonical form. */
static hc_spec *job_spec(const hc_job *job, hc_canonical *canon, hc_error *err)
{
    hc_spec *spec = malloc(sizeof *spec);
    if (!spec) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a spec");
        return NULL;
    }
    if (!job->spec_json ||
        hc_spec_from_text(job->spec_json, strlen(job->spec_json), spec, err) !=
            HC_OK ||
        hc_canonical_of(spec, canon, err) != HC_OK) {
        free(spec);
        return NULL;
    }
    return spec;
}

/* JSON text of a rescaled copy; NULL with err filled. */
static char *rescaled_text(const char *src_text, bool curve,
                           const hc_canonical_factors *f, const hc_spec *spec,
                           const hc_system *sys, hc_error *err)
{
    json_error_t jerr;
    json_t *doc = json_loads(src_text, 0, &jerr);
    json_t *out = NULL;
    if (doc)
        out = curve ? hc_curve_rescale(doc, f, NULL)
                    : hc_results_rescale(doc, f, spec, sys, NULL);
    /* Results in the shortest round-trip spelling, as the runner writes
     * them; curves (tens of thousands of numbers) in %.17g, which reads
     * back as the same doubles at a third of the cost. */
    char *text = !out ? NULL
                 : curve ? json_dumps(out, JSON_COMPACT | JSON_REAL_PRECISION(17))
                         : hc__json_dumps_shortest(out, JSON_COMPACT);
    json_decref(out);
    json_decref(doc);
    if (!text)
        hc_error_set(err, HC_ENOMEM, NULL, "cannot rescale the source's %s",
                     curve ? "curve" : "results");
    return text;
}

/* Rows read and not yet written, across streams: one hc_store_append
 * (one durable transaction) for all of them, unless they pass
 * DERIVE_BATCH_BYTES (a long job's rows), when the batch is flushed. */
#define DERIVE_BATCH_BYTES ((size_t)32 << 20)
typedef struct batch {
    hc_store_chunk *chunks;
    size_t n, cap, bytes;
} batch;

static void batch_clear(batch *b)
{
    for (size_t i = 0; i < b->n; i++) {
        free((void *)hc__unconst(b->chunks[i].steps));
        free((void *)hc__unconst(b->chunks[i].data));
    }
    b->n = 0;
    b->bytes = 0;
}

static int batch_flush(hc_store *db, int64_t id, batch *b, hc_error *err)
{
    int rc = b->n ? hc_store_append(db, id, b->chunks, b->n, NULL, err) : HC_OK;
    batch_clear(b);
    return rc;
}

/* Take steps/data (malloc'ed, nrows rows) into the batch. */
static int batch_add(hc_store *db, int64_t id, batch *b, int stream,
                     size_t ncols, size_t nrows, int64_t *steps, double *data,
                     hc_error *err)
{
    if (b->n == b->cap) {
        hc_store_chunk *g = hc__grow(b->chunks, &b->cap, sizeof *g, 8);
        if (!g) {
            free(steps);
            free(data);
            return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        }
        b->chunks = g;
    }
    b->chunks[b->n++] = (hc_store_chunk){stream, ncols, nrows, steps, data};
    b->bytes += nrows * (ncols + 1) * 8;
    return b->bytes > DERIVE_BATCH_BYTES ? batch_flush(db, id, b, err) : HC_OK;
}

/* Every stored stream of source into id, each column × its factor; rows
 * are read on their own connection rd (the writes go through db). */
static int copy_streams(hc_store *db, hc_store *rd, int64_t id, int64_t source,
                        const hc_canonical_factors *f, hc_error *err)
{
    int rc = HC_OK;
    batch b = {0};
    for (int s = 0; s < HC_STORE_STREAM_COUNT && rc == HC_OK; s++) {
        hc_error e2;
        hc_store_reader *r = hc_store_reader_open(rd, source, s, -INFINITY,
                                                  INFINITY, 0, false, &e2);
        if (!r)
            continue;   /* never declared: the job did not store it */
        const hc_store_rows *info = hc_store_reader_info(r);
        size_t ncols = info->ncols;
        double *factor = malloc(ncols * sizeof *factor);
        if (!factor) {
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        } else {
            for (size_t c = 0; c < ncols; c++)
                factor[c] = hc_canonical_factor_of(info->columns[c], f, NULL);
            rc = hc_store_stream_declare(db, id, s,
                                         (const char *const *)info->columns,
                                         ncols, err);
        }
        hc_store_reader_close(r);
        hc_store_cursor *cur = rc == HC_OK ? hc_store_cursor_new(rd, source, s, err)
                                           : NULL;
        if (rc == HC_OK && !cur)
            rc = err->code ? err->code : HC_EIO;
        int64_t *steps = NULL;
        double *data = NULL;
        size_t nrows = 0;
        while (rc == HC_OK) {
            int64_t step;
            const double *row;
            size_t nc;
            if ((rc = hc_store_cursor_next(cur, &step, &row, &nc, err)) != HC_OK)
                break;
            if (row && nc != ncols) {
                rc = hc_error_set(err, HC_EINTERNAL, NULL,
                                  "stream %d: a row of %zu columns, %zu declared",
                                  s, nc, ncols);
                break;
            }
            if (row && !steps) {
                steps = malloc(DERIVE_CHUNK_ROWS * sizeof *steps);
                data = malloc(DERIVE_CHUNK_ROWS * ncols * sizeof *data);
                if (!steps || !data) {
                    rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
                    break;
                }
            }
            if (row) {
                steps[nrows] = step;
                for (size_t c = 0; c < ncols; c++)
                    data[nrows * ncols + c] = row[c] * factor[c];
                nrows++;
            }
            if (nrows > 0 && (!row || nrows == DERIVE_CHUNK_ROWS)) {
                rc = batch_add(db, id, &b, s, ncols, nrows, steps, data, err);
                steps = NULL;
                data = NULL;
                nrows = 0;
            }
            if (!row)
                break;
        }
        free(steps);
        free(data);
        hc_store_cursor_free(cur);
        free(factor);
    }
    if (rc == HC_OK)
        rc = batch_flush(db, id, &b, err);
    batch_clear(&b);
    free(b.chunks);
    return rc;
}

/* The source's curves and stored streams into id, rescaled: what a
 * single job and an ensemble's replica 0 store as the job's. */
static int copy_job_data(hc__worker *w, hc_store *rd, int64_t id,
                         int64_t source, const hc_canonical_factors *f,
                         const hc_spec *sj, const hc_system *sys,
                         hc_error *err)
{
    char **names = NULL;
    size_t nnames = 0;
    int rc = hc_store_curve_list(rd, source, &names, &nnames, err);
    char **texts = nnames ? calloc(nnames, sizeof *texts) : NULL;
    if (rc == HC_OK && nnames && !texts)
        rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    for (size_t i = 0; i < nnames && rc == HC_OK; i++) {
        char *ct = NULL;
        rc = hc_store_curve_get(rd, source, names[i], &ct, err);
        if (rc == HC_OK && !(texts[i] = rescaled_text(ct, true, f, sj, sys, err)))
            rc = err->code;
        free(ct);
    }
    /* One transaction for every curve (each is a durable commit). */
    if (rc == HC_OK && nnames)
        rc = hc_store_curves_put(w->db, id, names, texts, nnames, err);
    for (size_t i = 0; texts && i < nnames; i++)
        free(texts[i]);
    free(texts);
    hc_store_names_free(names, nnames);
    if (rc == HC_OK)
        rc = copy_streams(w->db, rd, id, source, f, err);
    return rc;
}

/* The mark on the job: derived_from and the factors (job running). */
static int mark_derived(hc__worker *w, int64_t id, int64_t source,
                        const hc_canonical_factors *f, hc_error *err)
{
    json_t *fj = hc_canonical_factors_to_json(f);
    char *scales = fj ? hc__json_dumps_shortest(fj, JSON_COMPACT) : NULL;
    json_decref(fj);
    int rc = scales ? hc_store_job_derived_set(w->db, id, source, scales, err)
                    : hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    free(scales);
    return rc;
}

/* Both jobs' specs and canonical forms, checked to be one system; the
 * factors from source to job.  HC_OK or the failure (specs freed). */
static int one_system(const hc_job *job, const hc_job *src, int64_t id,
                      int64_t source, hc_spec **sj, hc_canonical_factors *f,
                      hc_error *err)
{
    hc_canonical cj, cs;
    *sj = job_spec(job, &cj, err);
    hc_spec *ss = *sj ? job_spec(src, &cs, err) : NULL;
    int rc = ss ? HC_OK : (err->code ? err->code : HC_EINVAL);
    if (rc == HC_OK && (!cj.defined || !cs.defined || strcmp(cj.key, cs.key) != 0))
        rc = hc_error_set(err, HC_STORE_ECONFLICT, NULL,
                          "job %lld is not of job %lld's system", (long long)id,
                          (long long)source);
    if (rc == HC_OK)
        hc_canonical_factors_between(&cs.scales, &cj.scales, f);
    free(ss);
    if (rc != HC_OK) {
        free(*sj);
        *sj = NULL;
    }
    return rc;
}

/* Everything but the final transition; HC_OK or the failure. */
static int derive(hc__worker *w, int64_t id, int64_t source, const hc_job *job,
                  const hc_job *src, char **results, hc_error *err)
{
    hc_spec *sj = NULL;
    hc_canonical_factors f;
    int rc = one_system(job, src, id, source, &sj, &f, err);
    hc_system *sys = rc == HC_OK ? hc_system_new(sj, err) : NULL;
    hc_store *rd = NULL;
    char *src_results = NULL;
    if (rc == HC_OK && !sys)
        rc = err->code ? err->code : HC_EINVAL;
    if (rc == HC_OK && !(rd = hc_store_open(w->pool->db_path, err)))
        rc = err->code ? err->code : HC_EIO;
    if (rc == HC_OK)
        rc = hc_store_results_get(rd, source, &src_results, err);
    if (rc == HC_OK && !(*results = rescaled_text(src_results, false, &f, sj,
                                                  sys, err)))
        rc = err->code;
    if (rc == HC_OK)
        rc = copy_job_data(w, rd, id, source, &f, sj, sys, err);
    if (rc == HC_OK)
        rc = mark_derived(w, id, source, &f, err);
    free(src_results);
    hc_store_close(rd);
    hc_system_free(sys);
    free(sj);
    return rc;
}

/* CPU seconds of this thread since *cpu0. */
static double cpu_since(const struct timespec *cpu0)
{
    struct timespec cpu1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu1);
    return (double)(cpu1.tv_sec - cpu0->tv_sec) +
           1e-9 * (double)(cpu1.tv_nsec - cpu0->tv_nsec);
}

/* Replica r of ensemble job id from replica r of source (one canonical
 * form, which holds K, the replica mode and eps: replica r of each is one
 * system, include/hertzchain/canonical.h).  Every read and the rescaling
 * come first, so that a source deleted meanwhile or a read error leaves
 * the replica untouched (queued) and it is run.  Then, as the runner
 * does: the job started (if queued), its replica rows, replica r started
 * (the one guard against two workers serving it), for r = 0 the job's
 * rows and curves from scratch, the mark, the replica's end and the
 * job's end check.  A failure after the start hands the replica back to
 * the queue (running is always correct).  Returns true when the task is
 * done. */
static bool derive_replica(hc__worker *w, int64_t id, int r, int64_t source,
                           const hc_job *job, const hc_job *src,
                           const struct timespec *cpu0)
{
    hc_pool *pool = w->pool;
    hc_error err;
    hc_error_clear(&err);
    hc_spec *sj = NULL, *rep = NULL;
    hc_canonical_factors f;
    hc_system *sys = NULL;
    hc_store *rd = NULL;
    hc_replica_row *rows = NULL;
    size_t nrows = 0;
    char *results = NULL;
    bool done = false, started = false;
    int rc = one_system(job, src, id, source, &sj, &f, &err);
    if (rc == HC_OK && (sj->ensemble.replicas <= 1 || r >= sj->ensemble.replicas))
        rc = hc_error_set(&err, HC_EINVAL, NULL, "replica %d of a job of %d",
                          r, sj->ensemble.replicas);
    if (rc == HC_OK && !(rep = malloc(sizeof *rep)))
        rc = hc_error_set(&err, HC_ENOMEM, NULL, "out of memory for a spec");
    if (rc == HC_OK)
        rc = hc_spec_replica(sj, sj->ensemble.mode, r, sj->ensemble.perturbation,
                             rep, &err);
    if (rc == HC_OK && !(sys = hc_system_new(rep, &err)))
        rc = err.code ? err.code : HC_EINVAL;
    /* Replica 0 reads the source's rows on a connection of its own while
     * it writes the job's (copy_streams); the others read only results. */
    if (rc == HC_OK && r == 0 && !(rd = hc_store_open(pool->db_path, &err)))
        rc = err.code ? err.code : HC_EIO;
    if (rc == HC_OK)
        rc = hc_store_replicas_get(w->db, source, true, &rows, &nrows, &err);
    const hc_replica_row *from = NULL;
    for (size_t i = 0; rc == HC_OK && i < nrows && !from; i++)
        if (rows[i].replica == r)
            from = &rows[i];
    if (rc == HC_OK && (!from || from->state != HC_JOB_SUCCEEDED ||
                        !from->results_json))
        rc = hc_error_set(&err, HC_STORE_ENOTFOUND, NULL,
                          "job %lld has no results of replica %d",
                          (long long)source, r);
    if (rc == HC_OK &&
        !(results = rescaled_text(from->results_json, false, &f, rep, sys, &err)))
        rc = err.code ? err.code : HC_ENOMEM;
    if (rc != HC_OK)
        goto out;

    if (job->state == HC_JOB_QUEUED &&
        hc_store_job_start(w->db, id, &err) != HC_OK) {
        hc_job now;
        hc_error e2;
        bool running = hc_store_job_get(w->db, id, false, &now, &e2) == HC_OK &&
                       now.state == HC_JOB_RUNNING;
        hc_job_clear(&now);
        if (!running) {   /* cancelled or finished meanwhile */
            done = true;
            goto out;
        }
    }
    bool created;
    if (hc_store_replicas_create(w->db, id, sj->ensemble.replicas, &created,
                                 &err) != HC_OK)
        goto out;
    if (created)
        hc__ensemble_ensure_tasks(pool, id, job->owner_id,
                                  sj->ensemble.replicas);
    if (hc_store_replica_start(w->db, id, r, &err) != HC_OK) {
        /* Final already (cancelled while queued, or served before a
         * crash): only the job's end to check, as the runner does. */
        hc__ensemble_maybe_finish(pool, w->db, id);
        done = true;
        goto out;
    }
    started = true;
    hc_job_progress p = from->progress;
    p.t_us *= f.time;
    p.fraction = 1.0;
    p.steps_per_s = 0;
    p.eta_s = 0;
    rc = HC_OK;
    /* Replica 0 stores the job's rows: none from an earlier attempt. */
    if (r == 0 && (rc = hc_store_truncate(w->db, id, -1, &err)) == HC_OK)
        rc = copy_job_data(w, rd, id, source, &f, rep, sys, &err);
    /* The mark once (a durable commit each): by the first replica served,
     * whichever it is, so that the job says so even when another of its
     * replicas had to be run (its source deleted meanwhile). */
    if (rc == HC_OK && job->derived_from != source)
        rc = mark_derived(w, id, source, &f, &err);
    if (rc == HC_OK)
        rc = hc_store_replica_finish(w->db, id, r, HC_JOB_SUCCEEDED, results, 0,
                                     NULL, &p, &err);
    if (rc != HC_OK)
        goto out;
    done = true;
    pthread_mutex_lock(&pool->mu);
    hc__live *le = hc__live_find(pool, id);
    if (le && le->reps && r < le->replicas) {
        le->reps[r] = p;
        hc__live_sum(le);
        hc__live_touch(pool, le);
    }
    pthread_mutex_unlock(&pool->mu);
    hc_error cerr;
    hc_store_job_add_cpu(w->db, id, cpu_since(cpu0), &cerr);
    hc__ensemble_maybe_finish(pool, w->db, id);

out:
    if (!done && started) {
        fprintf(stderr, "hertzchaind: job %lld replica %d: not derived from job "
                "%lld (%s); running it\n", (long long)id, r, (long long)source,
                err.message);
        hc_error e2;
        if (hc_store_replica_requeue(w->db, id, r, &e2) != HC_OK)
            done = true;   /* not ours to run any more */
    }
    if (done) {
        /* The task is over, as the runner's end says (the job's entry goes
         * when the job is final: hc__ensemble_maybe_finish). */
        pthread_mutex_lock(&pool->mu);
        hc__live *e = hc__live_find(pool, id);
        if (e && e->running > 0)
            e->running--;
        pthread_mutex_unlock(&pool->mu);
    }
    free(results);
    hc_replica_rows_free(rows, nrows);
    hc_store_close(rd);
    hc_system_free(sys);
    free(rep);
    free(sj);
    return done;
}

static bool derive_job(hc__worker *w, int64_t id, int64_t source)
{
    hc_pool *pool = w->pool;
    hc_error err;
    hc_error_clear(&err);
    hc_job job, src;
    memset(&job, 0, sizeof job);
    memset(&src, 0, sizeof src);
    char *results = NULL;
    bool done = false;
    struct timespec cpu0;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0);
    if (hc_store_job_get(w->db, id, true, &job, &err) != HC_OK ||
        hc_store_job_get(w->db, source, true, &src, &err) != HC_OK ||
        job.state != HC_JOB_QUEUED || src.state != HC_JOB_SUCCEEDED ||
        hc_store_job_start(w->db, id, &err) != HC_OK)
        goto out;
    /* An earlier attempt cut short (a crash, a kill -9) may have left
     * rows: start from none, as a run from scratch does. */
    int rc = hc_store_truncate(w->db, id, -1, &err);
    if (rc == HC_OK)
        rc = derive(w, id, source, &job, &src, &results, &err);
    if (rc == HC_OK) {
        hc_job_progress p = src.progress;
        p.fraction = 1.0;
        p.steps_per_s = 0;
        p.eta_s = 0;
        json_t *r = json_loads(results, 0, NULL);
        p.t_us = json_number_value(json_object_get(r, "t_end_us"));
        json_decref(r);
        rc = hc_store_job_finish(w->db, id, HC_JOB_SUCCEEDED, results, 0, NULL,
                                 &p, &err);
    }
    if (rc == HC_OK) {
        done = true;
        pthread_mutex_lock(&pool->mu);
        pool->counters.jobs_succeeded++;
        hc__live_remove(pool, id);
        pthread_mutex_unlock(&pool->mu);
        hc_error cerr;
        hc_store_job_add_cpu(w->db, id, cpu_since(&cpu0), &cerr);
    } else {
        /* Back to the queue's state, everything it wrote goes when the
         * runner starts it from scratch (hc_store_truncate). */
        fprintf(stderr, "hertzchaind: job %lld: not derived from job %lld (%s); "
                "running it\n", (long long)id, (long long)source, err.message);
        hc_error e2;
        hc_store_job_requeue(w->db, id, &e2);
    }
out:
    free(results);
    hc_job_clear(&job);
    hc_job_clear(&src);
    return done;
}

bool hc__derive_task(hc__worker *w, int64_t task, int64_t source)
{
    int64_t id = hc__task_job(task);
    int r = hc__task_replica(task);
    int k = 1;
    pthread_mutex_lock(&w->pool->mu);
    hc__live *le = hc__live_find(w->pool, id);
    if (le)
        k = le->replicas;
    pthread_mutex_unlock(&w->pool->mu);
    if (k <= 1)
        return r == 0 && derive_job(w, id, source);
    struct timespec cpu0;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0);
    hc_error err;
    hc_job job, src;
    memset(&job, 0, sizeof job);
    memset(&src, 0, sizeof src);
    bool done = false;
    if (hc_store_job_get(w->db, id, true, &job, &err) == HC_OK &&
        hc_store_job_get(w->db, source, true, &src, &err) == HC_OK &&
        !hc_job_state_final(job.state) && src.state == HC_JOB_SUCCEEDED)
        done = derive_replica(w, id, r, source, &job, &src, &cpu0);
    hc_job_clear(&job);
    hc_job_clear(&src);
    return done;
}
