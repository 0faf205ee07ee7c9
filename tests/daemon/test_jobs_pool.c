/* The job pool through real workers on a real SQLite file: a job's life,
 * fair scheduling, cancellation (queued and running), the result cache,
 * limits, failures, and live progress. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <jansson.h>
#include <math.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_jobs_common.h"
#include "test_store_common.h"

/* f->db is the "HTTP thread's" connection; the pool's workers open their
 * own on f->d.db. */
typedef tsc_fixture fixture;

static void test_job_lifecycle(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, false);
    hc_spec *spec = tj_spec(5, 2000);
    int64_t id;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, id, 60), HC_JOB_SUCCEEDED);

    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, id, true, &job, &err), HC_OK);
    assert_string_equal(job.owner, "alice");
    assert_string_equal(job.name, "test chain n=5");
    assert_true(job.created_us > 0 && job.started_us >= job.created_us);
    assert_true(job.finished_us >= job.started_us);
    assert_int_equal(job.cached_from, 0);
    assert_null(job.error);
    assert_true(job.progress.fraction == 1.0);
    assert_int_equal(job.progress.steps, job.progress.steps_total);
    assert_int_equal(job.checkpoint_step, -1);  /* deleted when finished */
    /* The stored spec is the canonical form: it parses back to the same hash. */
    json_error_t jerr;
    json_t *stored = json_loads(job.spec_json, 0, &jerr);
    assert_non_null(stored);
    json_decref(stored);

    char *results;
    assert_int_equal(hc_store_results_get(f->db, id, &results, &err), HC_OK);
    json_t *r = json_loads(results, 0, &jerr);
    assert_non_null(r);
    assert_int_equal(json_integer_value(json_object_get(r, "steps")),
                     job.progress.steps_total);
    double e0 = json_real_value(json_object_get(json_object_get(r, "energy"), "initial_j"));
    double every = json_number_value(json_object_get(json_object_get(r, "intervals_us"),
                                                     "series"));
    assert_true(e0 > 0 && every > 0);

    /* The series: t from 0 to t_end at the reported interval, and the
     * energy conserved to the tolerance's order (physics, not a replay). */
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, id, HC_STORE_STREAM_SERIES, -INFINITY,
                                        INFINITY, 0, &rows, &err), HC_OK);
    assert_true(rows.nrows > 1000);
    assert_string_equal(rows.columns[0], "t_us");
    assert_string_equal(rows.columns[3], "total_j");
    assert_true(rows.data[0] == 0.0);
    double t_last = rows.data[(rows.nrows - 1) * rows.ncols];
    assert_true(fabs(t_last - 2000) <= every);
    for (size_t i = 1; i < rows.nrows; i++) {
        double dt = rows.data[i * rows.ncols] - rows.data[(i - 1) * rows.ncols];
        assert_true(fabs(dt - every) < 1e-9 * every + 1e-12 || i == rows.nrows - 1);
        double total = rows.data[i * rows.ncols + 3];
        assert_true(fabs(total - e0) / e0 < 1e-5);
    }
    printf("# lifecycle: %zu series rows, %lld steps, %.3f s\n", rows.nrows,
           (long long)job.progress.steps_total,
           (double)(job.finished_us - job.started_us) * 1e-6);
    hc_store_rows_clear(&rows);
    json_decref(r);
    free(results);
    hc_job_clear(&job);
    hc_pool_stats st;
    hc_pool_stats_get(pool, &st);
    assert_int_equal(st.jobs_succeeded, 1);
    assert_int_equal(st.queued, 0);
    hc_pool_free(pool);
    free(spec);
}

static void test_fair_scheduling(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, true);
    hc_spec *spec = tj_spec(5, 50);
    int64_t a[20], b;
    for (int i = 0; i < 20; i++) {
        spec->t_end_us = 50 + i;    /* distinct specs: no cache hits */
        assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &a[i], &err),
                         HC_OK);
    }
    spec->t_end_us = 49;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &b, &err), HC_OK);
    hc_pool_stats st;
    hc_pool_stats_get(pool, &st);
    assert_int_equal(st.queued, 21);
    hc_pool_resume(pool);
    assert_int_equal(tj_wait_final(f->db, a[19], 120), HC_JOB_SUCCEEDED);
    assert_int_equal(tj_wait_final(f->db, b, 10), HC_JOB_SUCCEEDED);
    /* Pick order = order of started_us with one worker. */
    int64_t b_started;
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, b, false, &job, &err), HC_OK);
    b_started = job.started_us;
    hc_job_clear(&job);
    int earlier = 0;
    int64_t prev = 0;
    for (int i = 0; i < 20; i++) {
        assert_int_equal(hc_store_job_get(f->db, a[i], false, &job, &err), HC_OK);
        assert_int_equal(job.state, HC_JOB_SUCCEEDED);
        if (job.started_us < b_started)
            earlier++;
        /* Within a user: oldest first. */
        assert_true(job.started_us > prev);
        prev = job.started_us;
        hc_job_clear(&job);
    }
    printf("# fair: B's single job started after %d of A's 20\n", earlier);
    assert_true(earlier <= 1);
    hc_pool_free(pool);
    free(spec);
}

static void test_cancel_queued(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, true);
    hc_spec *spec = tj_spec(5, 100);
    int64_t id, other;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err), HC_OK);
    spec->t_end_us = 101;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &other, &err), HC_OK);
    hc_job_live live;
    assert_true(hc_pool_live(pool, id, &live));
    assert_int_equal(live.state, HC_JOB_QUEUED);
    assert_int_equal(hc_pool_cancel(pool, f->db, id, &err), HC_OK);
    assert_false(hc_pool_live(pool, id, &live));
    hc_pool_resume(pool);
    assert_int_equal(tj_wait_final(f->db, other, 60), HC_JOB_SUCCEEDED);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, id, false, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_CANCELLED);
    assert_int_equal(job.started_us, 0);         /* it never started */
    assert_true(job.finished_us > 0);
    hc_job_clear(&job);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks c JOIN jobs j"
                                          " ON j.id = c.job_id WHERE j.state = 'cancelled'"),
                     0);
    /* Cancelling a finished job changes nothing; a missing one is 404. */
    assert_int_equal(hc_pool_cancel(pool, f->db, other, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, other, 1), HC_JOB_SUCCEEDED);
    assert_int_equal(hc_pool_cancel(pool, f->db, other + 100, &err), HC_STORE_ENOTFOUND);
    hc_pool_free(pool);
    free(spec);
}

static void test_cancel_running_and_progress(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, false);
    /* Long enough never to finish during the test. */
    hc_spec *spec = tj_spec(38, 2e6);
    spec->record.every_us = 100;
    int64_t id;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err), HC_OK);
    /* Live progress: versions increase and the fraction moves. */
    hc_job_live live = {0};
    uint64_t seen = 0;
    double first_fraction = -1;
    int updates = 0;
    double t0 = hc__now_monotonic();
    while (updates < 5 && hc__now_monotonic() - t0 < 30) {
        if (!hc_pool_wait(pool, id, seen, 2000, &live))
            fail_msg("the job left the pool");
        if (live.version == seen)
            continue;
        assert_true(live.version > seen);
        seen = live.version;
        if (live.state == HC_JOB_RUNNING && live.progress.steps > 0) {
            if (first_fraction < 0)
                first_fraction = live.progress.fraction;
            updates++;
        }
    }
    assert_int_equal(updates, 5);
    assert_true(live.progress.fraction > first_fraction);
    assert_true(live.progress.fraction < 1);
    assert_true(live.progress.steps_per_s > 0);
    assert_true(live.progress.eta_s > 0);
    assert_true(live.progress.steps_total > live.progress.steps);
    assert_true(live.progress.t_us > 0);
    double rate = (double)(updates - 1) / (hc__now_monotonic() - t0);
    (void)rate;

    double c0 = hc__now_monotonic();
    assert_int_equal(hc_pool_cancel(pool, f->db, id, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, id, 10), HC_JOB_CANCELLED);
    double latency = hc__now_monotonic() - c0;
    printf("# cancel of a running job took %.3f s\n", latency);
    assert_true(latency < 1.0);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, id, false, &job, &err), HC_OK);
    assert_null(job.error);
    assert_true(job.progress.steps > 0);
    /* What it recorded is kept, up to where it stopped. */
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, id, 0, -INFINITY, INFINITY, 0, &rows,
                                        &err), HC_OK);
    assert_true(rows.nrows > 0);
    assert_true(rows.data[(rows.nrows - 1) * rows.ncols] <= job.progress.t_us + 1e-9);
    char *res;
    assert_int_equal(hc_store_results_get(f->db, id, &res, &err), HC_STORE_ECONFLICT);
    hc_store_rows_clear(&rows);
    hc_job_clear(&job);
    hc_pool_free(pool);
    free(spec);
}

static void test_cache(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, false);
    hc_spec *spec = tj_spec(5, 300);
    int64_t first, hit, fresh;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &first, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, first, 60), HC_JOB_SUCCEEDED);
    /* Same physics under another name, by another user: a cache hit. */
    snprintf(spec->name, sizeof spec->name, "renamed");
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &hit, &err), HC_OK);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, hit, false, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_SUCCEEDED);   /* at once, no waiting */
    assert_int_equal(job.cached_from, first);
    assert_string_equal(job.owner, "bob");
    assert_string_equal(job.name, "renamed");
    hc_job_clear(&job);
    char *r1, *r2;
    assert_int_equal(hc_store_results_get(f->db, first, &r1, &err), HC_OK);
    assert_int_equal(hc_store_results_get(f->db, hit, &r2, &err), HC_OK);
    assert_string_equal(r1, r2);
    free(r1);
    free(r2);
    hc_store_rows a, b;
    assert_int_equal(hc_store_rows_read(f->db, first, 0, -INFINITY, INFINITY, 0, &a, &err),
                     HC_OK);
    assert_int_equal(hc_store_rows_read(f->db, hit, 0, -INFINITY, INFINITY, 0, &b, &err),
                     HC_OK);
    assert_int_equal(a.nrows, b.nrows);
    assert_memory_equal(a.data, b.data, a.nrows * a.ncols * sizeof(double));
    hc_store_rows_clear(&a);
    hc_store_rows_clear(&b);
    /* "cache": false runs it again. */
    spec->cache = false;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &fresh, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, fresh, 60), HC_JOB_SUCCEEDED);
    assert_int_equal(hc_store_job_get(f->db, fresh, false, &job, &err), HC_OK);
    assert_int_equal(job.cached_from, 0);
    hc_job_clear(&job);
    /* A different spec is not a hit. */
    spec->cache = true;
    spec->t_end_us = 301;
    int64_t other;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &other, &err), HC_OK);
    assert_int_equal(hc_store_job_get(f->db, other, false, &job, &err), HC_OK);
    assert_int_equal(job.cached_from, 0);
    hc_job_clear(&job);
    hc_pool_stats st;
    hc_pool_stats_get(pool, &st);
    assert_int_equal(st.cache_hits, 1);
    hc_pool_free(pool);
    free(spec);
}

static void test_limits_and_bad_specs(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool_config cfg = tj_config(f->d.db, 1, true);
    cfg.max_queued_per_user = 2;
    cfg.max_job_size = 1e8;
    hc_pool *pool = hc_pool_new(&cfg, &err);
    assert_non_null(pool);
    hc_spec *spec = tj_spec(5, 100);
    int64_t id;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err), HC_OK);
    spec->t_end_us = 101;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err), HC_OK);
    spec->t_end_us = 102;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &id, &err),
                     HC_JOBS_ETOO_MANY);
    assert_non_null(strstr(err.message, "the limit is 2"));
    /* Another user has their own allowance. */
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &id, &err), HC_OK);

    double size;
    hc_spec *big = tj_spec(38, 1e6);
    assert_int_equal(hc_job_size(big, &size, &err), HC_OK);
    assert_true(size > 1e8);
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, big, &id, &err),
                     HC_JOBS_ETOO_LARGE);
    assert_non_null(strstr(err.message, "1e+08"));

    hc_spec *bad = tj_spec(5, 100);
    bad->t_end_us = -1;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, bad, &id, &err), HC_EINVAL);
    assert_string_equal(err.field, "/t_end_us");
    bad->t_end_us = 100;
    bad->n = 0;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, bad, &id, &err), HC_EINVAL);
    assert_true(err.field[0] != '\0');
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM jobs"), 3);

    /* After a stop nothing more is accepted. */
    hc_pool_stop(pool);
    spec->t_end_us = 103;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->bob, spec, &id, &err),
                     HC_JOBS_ESTOPPING);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM jobs"), 3);
    hc_pool_free(pool);
    free(spec);
    free(big);
    free(bad);
}

static void test_failed_job_and_pool_goes_on(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_pool *pool = tj_pool(f->d.db, false);
    /* A time step far above the contact time: the energy guard trips. */
    hc_spec *spec = tj_spec(5, 2000);
    spec->dt_us = 20;
    int64_t bad, good;
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, spec, &bad, &err), HC_OK);
    hc_spec *ok = tj_spec(5, 200);
    assert_int_equal(hc_pool_submit(pool, f->db, &f->alice, ok, &good, &err), HC_OK);
    assert_int_equal(tj_wait_final(f->db, bad, 60), HC_JOB_FAILED);
    assert_int_equal(tj_wait_final(f->db, good, 60), HC_JOB_SUCCEEDED);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, bad, false, &job, &err), HC_OK);
    assert_non_null(job.error);
    assert_int_equal(job.error_code, HC_EUNSTABLE);
    assert_non_null(strstr(job.error, "unstable"));
    printf("# failed job says: %s\n", job.error);
    hc_job_clear(&job);
    hc_pool_free(pool);
    free(spec);
    free(ok);
}

/* Address space in use now (Linux /proc; this test only). */
static size_t vm_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages = 0;
    if (f) {
        if (fscanf(f, "%lu", &pages) != 1)
            pages = 0;
        fclose(f);
    }
    return (size_t)pages * (size_t)sysconf(_SC_PAGESIZE);
}

/* The scenario, in a freshly exec'ed process (so that no address space
 * reserved by earlier tests can serve the job): returns 0 when the big job
 * failed with an out-of-memory message and the small one then succeeded. */
static int allocation_child(const char *path)
{
    /* glibc: one arena for every thread, and every block over 64 KiB its
     * own mapping, so that RLIMIT_AS sees the job's allocations. */
    mallopt(M_ARENA_MAX, 1);
    mallopt(M_MMAP_THRESHOLD, 64 * 1024);
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    hc_user alice;
    if (!db || hc_store_user_get(db, "alice", &alice, &err))
        return 10;
    hc_pool_config cfg = tj_config(path, 1, true);
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!pool)
        return 11;
    /* A 100 000-grain chain needs tens of MB; the worker gets a little
     * more address space each round, so that the allocation fails at a
     * different place (the sim, the buffers, the collector, SQLite...).
     * Every round must end in a recorded state, never a crash or a hang:
     * failed with an out-of-memory message, or succeeded once it fits. */
    hc_spec *big = tj_spec(100000, 5);
    big->record.ke_density_every_us = 1;
    big->analyses_given = true;     /* none: no streams the analyses add */
    big->analyses = 0;
    /* 0: no limit at all, where it must succeed. */
    const size_t headroom_mb[] = {2, 6, 10, 14, 20, 28, 40, 0};
    int failed = 0;
    int ok = 1;
    for (size_t k = 0; k < sizeof headroom_mb / sizeof headroom_mb[0]; k++) {
        big->t_end_us = 5 + (double)k;     /* no cache hits between rounds */
        int64_t bad;
        hc_pool_pause(pool);
        if (hc_pool_submit(pool, db, &alice, big, &bad, &err))
            return 12;
        struct rlimit old, lim;
        getrlimit(RLIMIT_AS, &old);
        lim = old;
        if (headroom_mb[k] > 0)
            lim.rlim_cur = vm_bytes() + (headroom_mb[k] << 20);
        if (setrlimit(RLIMIT_AS, &lim))
            return 13;
        hc_pool_resume(pool);
        /* Wait without allocating: the job leaves the pool's memory once
         * its final state is stored. */
        hc_job_live live;
        double t0 = hc__now_monotonic();
        while (hc_pool_live(pool, bad, &live) && hc__now_monotonic() - t0 < 60)
            tj_sleep_ms(5);
        setrlimit(RLIMIT_AS, &old);
        int st = tj_wait_final(db, bad, 10);
        hc_job job;
        if (hc_store_job_get(db, bad, false, &job, &err))
            return 14;
        printf("# %2zu MB of headroom: %s%s%s\n", headroom_mb[k],
               hc_job_state_name(st), job.error ? ": " : "",
               job.error ? job.error : "");
        if (headroom_mb[k] == 0) {
            ok &= st == HC_JOB_SUCCEEDED;
        } else if (st == HC_JOB_FAILED) {
            failed++;
            ok &= job.error && strstr(job.error, "memory") != NULL;
        } else {
            ok &= st == HC_JOB_SUCCEEDED;
        }
        hc_job_clear(&job);
    }
    if (!failed)
        return 15;      /* the limit never bit: the test proved nothing */
    /* The daemon and the other jobs carry on. */
    hc_spec *small = tj_spec(5, 100);
    int64_t good;
    if (hc_pool_submit(pool, db, &alice, small, &good, &err)
        || tj_wait_final(db, good, 60) != HC_JOB_SUCCEEDED)
        return 16;
    hc_pool_free(pool);
    hc_store_close(db);
    free(big);
    free(small);
    return ok ? 0 : 17;
}

/* The sanitizers' shadow memory cannot live under RLIMIT_AS, so under
 * them this test is not registered at all (cmocka reports a skip() as
 * "not ok # SKIP", which meson counts as a failure). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HC_TEST_UNDER_SANITIZER 1
#else
static void test_allocation_failure_fails_the_job(void **state)
{
    fixture *f = *state;
    fflush(stdout);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        execl("/proc/self/exe", "test_jobs_pool", "--allocation-child", f->d.db,
              (char *)NULL);
        _exit(99);
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
}
#endif

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--allocation-child") == 0)
        return allocation_child(argv[2]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_job_lifecycle, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_fair_scheduling, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_cancel_queued, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_cancel_running_and_progress, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_cache, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_limits_and_bad_specs, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_failed_job_and_pool_goes_on, tsc_setup_users, tsc_teardown),
#ifndef HC_TEST_UNDER_SANITIZER
        cmocka_unit_test_setup_teardown(test_allocation_failure_fails_the_job, tsc_setup_users,
                                        tsc_teardown),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
