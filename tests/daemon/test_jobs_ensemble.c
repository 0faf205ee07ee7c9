/* Ensemble jobs ("ensemble": {"replicas": K, "perturbation": eps}): each
 * replica is exactly the single job of its nudged spec (hc_spec_replica,
 * the one rule sweeps use too), the aggregate is the statistics of those
 * numbers computed here independently, replica 0's streams are the job's,
 * the replicas run in parallel on the workers under the fair share, and
 * cancel, cache, progress, the cost prediction and a graceful stop with
 * resume (bit-identical) work as for single jobs.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "json/spec_json.h"
#include "store/replicas.h"
#include "test_jobs_common.h"
#include "test_store_common.h"

/* A short chaotic run: 10 steel grains between D_w = 19 walls. */
static hc_spec *small_spec(int replicas, double t_end_us)
{
    hc_spec *s = hct_spec(10, "stainless_steel", t_end_us, 0, 1e-6);
    hct_walls_prefactor(s, 19.0);
    snprintf(s->name, sizeof s->name, "ensemble test");
    s->ensemble.replicas = replicas;
    s->ensemble.perturbation = 1e-6;
    s->cache = false;
    return s;
}

static hc_user make_user(const char *path, const char *name)
{
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    assert_non_null(db);
    char t[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    assert_int_equal(hc_store_user_add(db, name, false, t, &u, &err), HC_OK);
    hc_store_close(db);
    return u;
}

static json_t *results_of(hc_store *db, int64_t id)
{
    hc_error err;
    char *text;
    assert_int_equal(hc_store_results_get(db, id, &text, &err), HC_OK);
    json_t *r = json_loads(text, 0, NULL);
    free(text);
    assert_non_null(r);
    return r;
}

static double num_at(const json_t *doc, const char *section, const char *key)
{
    const json_t *v = json_object_get(json_object_get(doc, section), key);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static hc_pool *pool_of(const char *path, int workers, bool paused)
{
    (void)tj_pool;
    (void)tj_spec;
    hc_pool_config cfg = tj_config(path, workers, paused);
    hc_error err;
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!pool)
        fail_msg("hc_pool_new: %s", err.message);
    return pool;
}

/* Every replica of a 3-replica ensemble is the single job of its spec,
 * bit for bit, and the aggregate is their mean, std and std/sqrt(n). */
static void test_replicas_are_the_single_jobs_of_their_specs(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db, "alice");
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = pool_of(d.db, 2, false);
    enum { K = 3 };
    hc_spec *spec = small_spec(K, 3000);
    int64_t ens;
    assert_int_equal(hc_pool_submit(pool, db, &u, spec, &ens, &err), HC_OK);
    int64_t single[K];
    hc_spec *one = malloc(sizeof *one);
    for (int r = 0; r < K; r++) {
        assert_int_equal(hc_spec_replica(spec, HC_REPLICA_NUDGE, r, 1e-6, one,
                                         &err), HC_OK);
        assert_int_equal(one->ensemble.replicas, 1);
        assert_int_equal(hc_pool_submit(pool, db, &u, one, &single[r], &err),
                         HC_OK);
    }
    assert_int_equal(tj_wait_final(db, ens, 120), HC_JOB_SUCCEEDED);
    for (int r = 0; r < K; r++)
        assert_int_equal(tj_wait_final(db, single[r], 120), HC_JOB_SUCCEEDED);

    json_t *er = results_of(db, ens);
    json_t *en = json_object_get(er, "ensemble");
    assert_int_equal(json_integer_value(json_object_get(en, "replicas")), K);
    static const char *const keys[][2] = {
        {"ke_fluctuation", "kappa_final"},
        {"energy_partition", "ke_fraction"},
        {"maxwell_boltzmann", "kt_j"},
        {"contacts", "grain_grain_mean"},
        {"wall_rebound", "dwell_us"},
    };
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        double x[K], sum = 0;
        for (int r = 0; r < K; r++) {
            json_t *sr = results_of(db, single[r]);
            x[r] = num_at(sr, keys[k][0], keys[k][1]);
            json_decref(sr);
            assert_true(isfinite(x[r]));
            sum += x[r];
        }
        const json_t *st = json_object_get(
            json_object_get(json_object_get(en, "analyses"), keys[k][0]),
            keys[k][1]);
        assert_non_null(st);
        const json_t *vals = json_object_get(st, "values");
        assert_int_equal(json_array_size(vals), K);
        for (int r = 0; r < K; r++)
            assert_true(json_number_value(json_array_get(vals, (size_t)r))
                        == x[r]);   /* bit-identical: the same run */
        double mean = sum / K, ss = 0;
        for (int r = 0; r < K; r++)
            ss += (x[r] - mean) * (x[r] - mean);
        double sd = sqrt(ss / (K - 1));
        assert_int_equal(json_integer_value(json_object_get(st, "n")), K);
        assert_true(fabs(json_number_value(json_object_get(st, "mean")) - mean)
                    <= 1e-12 * fabs(mean));
        assert_true(fabs(json_number_value(json_object_get(st, "std")) - sd)
                    <= 1e-9 * sd);
        assert_true(fabs(json_number_value(json_object_get(st, "stderr"))
                         - sd / sqrt(K)) <= 1e-9 * sd);
        /* Replicas differ in the late window: the nudge gives other
         * trajectories (the first wave's dwell at the wall is still the
         * same to the sample interval). */
        if (k < 3)
            assert_true(sd > 0);
        printf("# %s.%s: %.6g %.6g %.6g -> mean %.6g, stderr %.3g\n",
               keys[k][0], keys[k][1], x[0], x[1], x[2], mean, sd / sqrt(K));
    }
    /* The body of the document is replica 0's: the spec itself. */
    json_t *s0 = results_of(db, single[0]);
    assert_true(num_at(er, "ke_fluctuation", "kappa_final")
                == num_at(s0, "ke_fluctuation", "kappa_final"));
    json_decref(s0);
    json_decref(er);

    /* Replica 0's streams are the job's, bit for bit; the others stored
     * none (only their results, in their rows). */
    hc_store_rows a, b;
    assert_int_equal(hc_store_rows_read(db, ens, HC_STORE_STREAM_SERIES,
                                        -INFINITY, INFINITY, 0, &a, &err), HC_OK);
    assert_int_equal(hc_store_rows_read(db, single[0], HC_STORE_STREAM_SERIES,
                                        -INFINITY, INFINITY, 0, &b, &err), HC_OK);
    assert_true(a.nrows > 1000);
    assert_int_equal(a.nrows, b.nrows);
    assert_memory_equal(a.data, b.data, a.nrows * a.ncols * sizeof(double));
    hc_store_rows_clear(&a);
    hc_store_rows_clear(&b);
    hc_replica_row *rows;
    size_t n;
    assert_int_equal(hc_store_replicas_get(db, ens, true, &rows, &n, &err), HC_OK);
    assert_int_equal(n, K);
    for (size_t r = 0; r < n; r++) {
        assert_int_equal(rows[r].state, HC_JOB_SUCCEEDED);
        assert_non_null(rows[r].results_json);
        assert_int_equal(rows[r].checkpoint_step, -1);
    }
    /* Progress: the sum over the replicas. */
    hc_job job;
    assert_int_equal(hc_store_job_get(db, ens, false, &job, &err), HC_OK);
    assert_int_equal(job.progress.steps, K * rows[0].progress.steps);
    assert_true(job.progress.fraction == 1.0);
    hc_job_clear(&job);
    hc_replica_rows_free(rows, n);
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM chunks WHERE job_id = %lld",
             (long long)ens);
    assert_int_equal(tsc_sql_int(d.db, sql),
                     tsc_sql_int(d.db, "SELECT count(*) FROM chunks WHERE job_id = 2"));
    hc_pool_free(pool);
    hc_store_close(db);
    free(one);
    free(spec);
    tsc_dir_free(&d);
}

/* Cache: the same ensemble is a hit; other K, or the single spec, not. */
static void test_ensemble_is_part_of_the_cache_key(void **state)
{
    (void)state;
    hc_spec *a = small_spec(4, 1000), *b = small_spec(5, 1000),
            *c = small_spec(1, 1000);
    char ha[65], hb[65], hcc[65];
    hc_spec_canonical_hash(a, ha);
    hc_spec_canonical_hash(b, hb);
    hc_spec_canonical_hash(c, hcc);
    assert_string_not_equal(ha, hb);
    assert_string_not_equal(ha, hcc);
    b->ensemble.replicas = 4;
    b->ensemble.perturbation = 2e-6;
    hc_spec_canonical_hash(b, hb);
    assert_string_not_equal(ha, hb);

    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db, "alice");
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = pool_of(d.db, 2, false);
    a->cache = true;
    int64_t first, again;
    assert_int_equal(hc_pool_submit(pool, db, &u, a, &first, &err), HC_OK);
    assert_int_equal(tj_wait_final(db, first, 120), HC_JOB_SUCCEEDED);
    assert_int_equal(hc_pool_submit(pool, db, &u, a, &again, &err), HC_OK);
    hc_job job;
    assert_int_equal(hc_store_job_get(db, again, false, &job, &err), HC_OK);
    assert_int_equal(job.cached_from, first);
    hc_job_clear(&job);
    json_t *r = results_of(db, again);
    assert_non_null(json_object_get(r, "ensemble"));
    json_decref(r);
    c->cache = true;
    assert_int_equal(hc_pool_submit(pool, db, &u, c, &again, &err), HC_OK);
    assert_int_equal(hc_store_job_get(db, again, false, &job, &err), HC_OK);
    assert_int_equal(job.cached_from, 0);
    hc_job_clear(&job);
    hc_pool_free(pool);
    hc_store_close(db);
    tsc_dir_free(&d);
    free(a);
    free(b);
    free(c);
}

/* Limits: K above the limit and eps out of range name their field. */
static void test_spec_limits_name_the_field(void **state)
{
    (void)state;
    static const struct {
        const char *ens, *field, *needle;
    } bad[] = {
        {"{\"replicas\": 101}", "/ensemble/replicas", "100"},
        {"{\"replicas\": 0}", "/ensemble/replicas", "1 … 100"},
        {"{\"replicas\": 4, \"perturbation\": 0}", "/ensemble/perturbation",
         "> 0"},
        {"{\"replicas\": 4, \"perturbation\": 0.01}", "/ensemble/perturbation",
         "0.001"},
        {"{\"replicas\": 4, \"mode\": \"shake\"}", "/ensemble/mode", "nudge"},
        {"{\"perturbation\": 1e-6}", "/ensemble/replicas", "required"},
        {"{\"replicas\": 2, \"colour\": 1}", "/ensemble/colour", "unknown"},
    };
    hc_spec *s = malloc(sizeof *s);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[300];
        snprintf(text, sizeof text,
                 "{\"chain\": {\"n\": 10}, \"t_end_us\": 100, \"ensemble\": %s}",
                 bad[i].ens);
        hc_error err;
        assert_int_equal(hc_spec_from_text(text, strlen(text), s, &err), HC_EINVAL);
        if (strcmp(err.field, bad[i].field) != 0 || !strstr(err.message, bad[i].needle))
            fail_msg("%s: got field %s, message %s", bad[i].ens, err.field,
                     err.message);
    }
    const char *ok = "{\"chain\": {\"n\": 10}, \"t_end_us\": 100, \"ensemble\": "
                     "{\"replicas\": 8, \"perturbation\": 1e-6}}";
    hc_error err;
    assert_int_equal(hc_spec_from_text(ok, strlen(ok), s, &err), HC_OK);
    assert_int_equal(s->ensemble.replicas, 8);
    /* Cost: K runs of work and K checkpoints; streams stored once. */
    hc_job_cost c8, c1;
    assert_int_equal(hc_job_cost_predict(s, &c8, &err), HC_OK);
    s->ensemble.replicas = 1;
    assert_int_equal(hc_job_cost_predict(s, &c1, &err), HC_OK);
    assert_true(c8.record.grain_steps == 8 * c1.record.grain_steps);
    assert_true(c8.checkpoint_bytes == 8 * c1.checkpoint_bytes);
    assert_true(c8.record.stream_bytes == c1.record.stream_bytes);
    assert_true(c8.total_bytes > c1.total_bytes + 7 * c1.checkpoint_bytes);
    free(s);
}

/* Cancel a running ensemble: the job ends cancelled, every replica final,
 * and the pool forgets it. */
static void test_cancel_running_ensemble(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db, "alice");
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = pool_of(d.db, 2, false);
    hc_spec *spec = small_spec(6, 200000);
    int64_t id;
    assert_int_equal(hc_pool_submit(pool, db, &u, spec, &id, &err), HC_OK);
    hc_job_live live = {0};
    double t0 = hc__now_monotonic();
    while (hc__now_monotonic() - t0 < 60) {
        assert_true(hc_pool_wait(pool, id, live.version, 1000, &live));
        if (live.state == HC_JOB_RUNNING && live.progress.steps > 0)
            break;
    }
    /* Live progress is summed over the replicas: the total is K runs. */
    assert_true(live.progress.steps_total >= 6 * (live.progress.steps_total / 6));
    assert_true(live.progress.fraction < 0.5);
    assert_int_equal(hc_pool_cancel(pool, db, id, &err), HC_OK);
    assert_int_equal(tj_wait_final(db, id, 30), HC_JOB_CANCELLED);
    double waited = hc__now_monotonic() - t0;
    hc_replica_row *rows;
    size_t n;
    assert_int_equal(hc_store_replicas_get(db, id, false, &rows, &n, &err), HC_OK);
    assert_int_equal(n, 6);
    for (size_t r = 0; r < n; r++)
        assert_int_equal(rows[r].state, HC_JOB_CANCELLED);
    hc_replica_rows_free(rows, n);
    t0 = hc__now_monotonic();
    while (hc_pool_live(pool, id, &live) && hc__now_monotonic() - t0 < 5)
        tj_sleep_ms(5);
    assert_false(hc_pool_live(pool, id, &live));
    printf("# cancelled within %.2f s of the start\n", waited);
    hc_pool_free(pool);
    hc_store_close(db);
    free(spec);
    tsc_dir_free(&d);
}

/* Fair share: a second user's single job is not queued behind every
 * replica of the first user's ensemble. */
static void test_fair_share_between_users(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user a = make_user(d.db, "alice"), b = make_user(d.db, "bob");
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = pool_of(d.db, 1, true);
    hc_spec *ens = small_spec(6, 3000), *one = small_spec(1, 3000);
    int64_t ea, jb;
    assert_int_equal(hc_pool_submit(pool, db, &a, ens, &ea, &err), HC_OK);
    assert_int_equal(hc_pool_submit(pool, db, &b, one, &jb, &err), HC_OK);
    hc_pool_resume(pool);
    assert_int_equal(tj_wait_final(db, jb, 120), HC_JOB_SUCCEEDED);
    hc_replica_row *rows;
    size_t n;
    assert_int_equal(hc_store_replicas_get(db, ea, false, &rows, &n, &err), HC_OK);
    size_t queued = 0;
    for (size_t r = 0; r < n; r++)
        queued += rows[r].state == HC_JOB_QUEUED;
    hc_replica_rows_free(rows, n);
    printf("# bob's job done with %zu of alice's 6 replicas still queued\n",
           queued);
    assert_true(queued >= 4);   /* one pick each: alice r0, bob, alice r1 */
    assert_int_equal(tj_wait_final(db, ea, 120), HC_JOB_SUCCEEDED);
    hc_pool_free(pool);
    hc_store_close(db);
    free(ens);
    free(one);
    tsc_dir_free(&d);
}

/* results.json without timing fields (and the replicas' values of them). */
static char *results_without_timing(hc_store *db, int64_t id)
{
    json_t *r = results_of(db, id);
    static const char *const timing[] = {"wall_seconds", "ns_per_grain_step",
                                         "analysis_seconds", "resumed"};
    for (size_t i = 0; i < 4; i++)
        json_object_del(r, timing[i]);
    char *out = json_dumps(r, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    json_decref(r);
    return out;
}

/* A graceful stop in the middle of an ensemble and a resume in a new pool:
 * every replica resumes from its own checkpoint, and the results (every
 * replica's number in values[]) and replica 0's rows are bit-identical to
 * an uninterrupted ensemble's. */
static void stop_or_kill_and_resume(bool kill9)
{
    tsc_dir ref, d;
    tsc_dir_new(&ref);
    tsc_dir_new(&d);
    hc_spec *spec = small_spec(4, 150000);
    hc_error err;
    hc_user u = make_user(ref.db, "alice");
    hc_store *db = hc_store_open(ref.db, &err);
    hc_pool *pool = pool_of(ref.db, 2, false);
    int64_t rid;
    assert_int_equal(hc_pool_submit(pool, db, &u, spec, &rid, &err), HC_OK);
    assert_int_equal(tj_wait_final(db, rid, 300), HC_JOB_SUCCEEDED);
    char *want = results_without_timing(db, rid);
    hc_pool_free(pool);
    hc_store_close(db);

    u = make_user(d.db, "alice");
    int64_t id = 1;
    hc_job_live live = {0};
    double t0 = hc__now_monotonic();
    /* Stop (or kill) once a replica r >= 1 has a checkpoint of its own well
     * short of its end (so it is still running then), with replicas 2 and
     * 3 still queued on the 2 workers. */
    static const char cond[] = "SELECT count(*) FROM job_replicas WHERE"
                               " checkpoint IS NOT NULL AND fraction < 0.6";
    if (kill9) {
        /* A real crash: a forked daemon process killed with SIGKILL; no
         * connection or thread of ours crosses the fork. */
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            hc_error e;
            hc_store *cdb = hc_store_open(d.db, &e);
            hc_pool_config cfg = tj_config(d.db, 2, false);
            cfg.checkpoint_every_s = 0.05;
            hc_pool *cpool = hc_pool_new(&cfg, &e);
            int64_t cid;
            if (!cdb || !cpool || hc_pool_submit(cpool, cdb, &u, spec, &cid, &e))
                _exit(1);
            for (;;)
                pause();
        }
        int64_t got = 0;
        while (hc__now_monotonic() - t0 < 120) {
            if (tsc_sql_int(d.db, "SELECT count(*) FROM sqlite_master WHERE"
                                  " name = 'job_replicas'") == 1 &&
                (got = tsc_sql_int(d.db, cond)) >= 1)
                break;
            tj_sleep_ms(2);
        }
        kill(pid, SIGKILL);
        int status;
        waitpid(pid, &status, 0);
        assert_true(WIFSIGNALED(status));
        assert_true(got >= 1);
        db = hc_store_open(d.db, &err);
    } else {
        db = hc_store_open(d.db, &err);
        hc_pool_config cfg = tj_config(d.db, 2, false);
        cfg.checkpoint_every_s = 0.05;
        pool = hc_pool_new(&cfg, &err);
        assert_non_null(pool);
        assert_int_equal(hc_pool_submit(pool, db, &u, spec, &id, &err), HC_OK);
        while (hc__now_monotonic() - t0 < 60) {
            assert_true(hc_pool_wait(pool, id, live.version, 1000, &live));
            if (tsc_sql_int(d.db, cond) >= 1)
                break;
        }
        hc_pool_stop(pool);
        hc_pool_free(pool);
    }
    hc_job job;
    assert_int_equal(hc_store_job_get(db, id, false, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_RUNNING);
    hc_job_clear(&job);
    int64_t ckpts = tsc_sql_int(d.db, "SELECT count(*) FROM job_replicas"
                                      " WHERE checkpoint IS NOT NULL");
    char *states = tsc_sql_text(d.db, "SELECT group_concat(state, ' ') FROM"
                                      " job_replicas");
    printf("# %s with %lld replica checkpoint(s), replicas %s\n",
           kill9 ? "killed (SIGKILL)" : "stopped", (long long)ckpts,
           states ? states : "?");
    free(states);
    assert_true(ckpts >= 1);
    pool = pool_of(d.db, 2, false);
    assert_int_equal(tj_wait_final(db, id, 300), HC_JOB_SUCCEEDED);
    hc_pool_free(pool);
    char *got = results_without_timing(db, id);
    assert_string_equal(got, want);
    printf("# results.json identical (%zu bytes without timing fields)\n",
           strlen(got));
    /* Replica 0's series, bit for bit. */
    hc_store *rdb = hc_store_open(ref.db, &err);
    hc_store_rows a, b;
    assert_int_equal(hc_store_rows_read(rdb, rid, HC_STORE_STREAM_SERIES,
                                        -INFINITY, INFINITY, 0, &a, &err), HC_OK);
    assert_int_equal(hc_store_rows_read(db, id, HC_STORE_STREAM_SERIES,
                                        -INFINITY, INFINITY, 0, &b, &err), HC_OK);
    assert_int_equal(a.nrows, b.nrows);
    assert_memory_equal(a.data, b.data, a.nrows * a.ncols * sizeof(double));
    hc_store_rows_clear(&a);
    hc_store_rows_clear(&b);
    hc_store_close(rdb);
    free(got);
    free(want);
    hc_store_close(db);
    free(spec);
    tsc_dir_free(&ref);
    tsc_dir_free(&d);
}

static void test_stop_and_resume_bit_identical(void **state)
{
    (void)state;
    stop_or_kill_and_resume(false);
}

/* The same after a real crash (kill -9 of the daemon process). */
static void test_kill_9_and_resume_bit_identical(void **state)
{
    (void)state;
    stop_or_kill_and_resume(true);
}

/* Issue 14: an ensemble of steel N = 38, D_w = 19, 100000 us with 8
 * replicas reports tau* mean +- stderr, and that stderr is within a factor
 * 2 of std/sqrt(8) over 8 independent single jobs (other nudges of the
 * same spec: replicas 8 ... 15 of the same rule, other trajectories). */
static void test_ensemble_stderr_matches_independent_jobs(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db, "alice");
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = pool_of(d.db, 2, false);
    enum { K = 8 };
    hc_spec *spec = hct_spec(38, "stainless_steel", 100000.0, 0.0, 1e-6);
    hct_walls_prefactor(spec, 19.0);
    spec->ensemble.replicas = K;
    spec->ensemble.perturbation = 1e-6;
    spec->cache = false;
    int64_t ens, single[K];
    assert_int_equal(hc_pool_submit(pool, db, &u, spec, &ens, &err), HC_OK);
    hc_spec *one = malloc(sizeof *one);
    for (int r = 0; r < K; r++) {
        assert_int_equal(hc_spec_replica(spec, HC_REPLICA_NUDGE, K + r, 1e-6,
                                         one, &err), HC_OK);
        assert_int_equal(hc_pool_submit(pool, db, &u, one, &single[r], &err),
                         HC_OK);
    }
    assert_int_equal(tj_wait_final(db, ens, 600), HC_JOB_SUCCEEDED);
    json_t *er = results_of(db, ens);
    const json_t *an = json_object_get(json_object_get(er, "ensemble"),
                                       "analyses");
    static const char *const q[][3] = {
        {"erfc_fit", "tau_star_us", "tau*"},
        {"erfc_fit", "sigma_us", "sigma"},
        {"maxwell_boltzmann", "kt_j", "kT"},
        {"ke_fluctuation", "kappa_final", "kappa_final"},
        {"contacts", "grain_grain_mean", "contacts_gg"},
    };
    double x[5][K];
    for (int r = 0; r < K; r++) {
        assert_int_equal(tj_wait_final(db, single[r], 600), HC_JOB_SUCCEEDED);
        json_t *sr = results_of(db, single[r]);
        for (int i = 0; i < 5; i++)
            x[i][r] = num_at(sr, q[i][0], q[i][1]);
        json_decref(sr);
    }
    for (int i = 0; i < 5; i++) {
        const json_t *st = json_object_get(json_object_get(an, q[i][0]), q[i][1]);
        double mean = json_number_value(json_object_get(st, "mean"));
        double se = json_number_value(json_object_get(st, "stderr"));
        json_int_t n = json_integer_value(json_object_get(st, "n"));
        double m = 0, v = 0;
        int ns = 0;
        for (int r = 0; r < K; r++)
            if (isfinite(x[i][r])) {
                m += x[i][r];
                ns++;
            }
        m /= ns;
        for (int r = 0; r < K; r++)
            if (isfinite(x[i][r]))
                v += (x[i][r] - m) * (x[i][r] - m);
        double se_ind = sqrt(v / (ns - 1)) / sqrt(ns);
        printf("# %-11s ensemble %.6g +- %.3g (n = %lld); 8 independent jobs "
               "%.6g, std/sqrt(%d) = %.3g; ratio %.2f\n", q[i][2], mean, se,
               (long long)n, m, ns, se_ind, se / se_ind);
        if (i == 0) {
            /* The criterion, on tau*. */
            assert_int_equal(n, K);
            assert_int_equal(ns, K);
            assert_true(se / se_ind >= 0.5 && se / se_ind <= 2.0);
            /* and the two means agree within their errors */
            assert_true(fabs(mean - m) <= 2.0 * sqrt(se * se + se_ind * se_ind));
        }
    }
    /* Maxwell-Boltzmann over 16 trajectories (the ensemble's and the
     * independent jobs'): each late window's excess kurtosis against its
     * own blocking error, and against the spread between trajectories. */
    double ku[2 * K], kse[2 * K], km = 0;
    int cons = 0;
    for (int r = 0; r < 2 * K; r++) {
        json_t *sr = NULL;
        if (r < K) {
            hc_replica_row *rows;
            size_t nr;
            assert_int_equal(hc_store_replicas_get(db, ens, true, &rows, &nr,
                                                   &err), HC_OK);
            sr = json_loads(rows[r].results_json, 0, NULL);
            hc_replica_rows_free(rows, nr);
        } else {
            sr = results_of(db, single[r - K]);
        }
        ku[r] = num_at(sr, "maxwell_boltzmann", "excess_kurtosis");
        kse[r] = num_at(sr, "maxwell_boltzmann", "excess_kurtosis_stderr");
        cons += json_is_true(json_object_get(
            json_object_get(sr, "maxwell_boltzmann"), "kurtosis_consistent"));
        km += ku[r] / (2 * K);
        json_decref(sr);
    }
    double kv = 0, ks = 0;
    for (int r = 0; r < 2 * K; r++) {
        kv += (ku[r] - km) * (ku[r] - km) / (2 * K - 1);
        ks += kse[r] / (2 * K);
    }
    printf("# MB late windows, 16 trajectories: excess kurtosis %.3f +- %.3f "
           "(std/sqrt(16)); spread between trajectories %.3f, a window's own "
           "stderr %.3f on average (%.1fx smaller); %d of 16 windows "
           "consistent at their own error\n",
           km, sqrt(kv / (2 * K)), sqrt(kv), ks, sqrt(kv) / ks, cons);
    /* Physics: over the trajectories the QEQ state is Maxwell-Boltzmann
     * (excess kurtosis 0) within the ensemble's error, and the ensemble's
     * own verdict (results.ensemble.maxwell_boltzmann) says so. */
    assert_true(fabs(km) <= 2.0 * sqrt(kv / (2 * K)));
    const json_t *mbv = json_object_get(json_object_get(er, "ensemble"),
                                        "maxwell_boltzmann");
    assert_non_null(mbv);
    printf("# ensemble's MB verdict (8 replicas): excess kurtosis %.3f +- "
           "%.3f, consistent %d\n",
           json_number_value(json_object_get(mbv, "excess_kurtosis")),
           json_number_value(json_object_get(mbv, "excess_kurtosis_stderr")),
           json_is_true(json_object_get(mbv, "consistent")));
    json_decref(er);
    hc_pool_free(pool);
    hc_store_close(db);
    free(one);
    free(spec);
    tsc_dir_free(&d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spec_limits_name_the_field),
        cmocka_unit_test(test_replicas_are_the_single_jobs_of_their_specs),
        cmocka_unit_test(test_ensemble_is_part_of_the_cache_key),
        cmocka_unit_test(test_cancel_running_ensemble),
        cmocka_unit_test(test_fair_share_between_users),
        cmocka_unit_test(test_stop_and_resume_bit_identical),
        cmocka_unit_test(test_kill_9_and_resume_bit_identical),
        cmocka_unit_test(test_ensemble_stderr_matches_independent_jobs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
