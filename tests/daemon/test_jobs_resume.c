/* Crash safety of the pool: a run killed with SIGKILL (a real crash of a
 * forked daemon process) and a run stopped gracefully both resume from
 * their checkpoint in a fresh pool on the same database file, and end with
 * every stored row and the results bit-identical to a run never
 * interrupted (timing fields and the "resumed" flag aside). */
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

#include "test_jobs_common.h"
#include "test_store_common.h"

/* The job: the paper's 38-grain steel chain with two vector streams on,
 * long enough for several checkpoints and chunk flushes. */
static hc_spec *resume_spec(void)
{
    hc_spec *s = tj_spec(38, 40000);
    s->record.ke_density_every_us = 100;
    s->record.n_grain_velocities = 3;
    s->record.grain_velocities[0] = 1;
    s->record.grain_velocities[1] = 19;
    s->record.grain_velocities[2] = 38;
    s->record.grain_velocities_every_us = 5;
    return s;
}

typedef struct fixture {
    tsc_dir ref;            /* the uninterrupted run */
    int64_t ref_id;
    double ref_seconds;
} fixture;

/* A database with user alice; returns her. */
static hc_user make_user(const char *path)
{
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    assert_non_null(db);
    char t[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    assert_int_equal(hc_store_user_add(db, "alice", false, t, &u, &err), HC_OK);
    hc_store_close(db);
    return u;
}

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    tsc_dir_new(&f->ref);
    hc_user u = make_user(f->ref.db);
    hc_error err;
    hc_store *db = hc_store_open(f->ref.db, &err);
    hc_pool_config cfg = tj_config(f->ref.db, 1, false);
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!db || !pool)
        return -1;
    hc_spec *spec = resume_spec();
    double t0 = hc__now_monotonic();
    if (hc_pool_submit(pool, db, &u, spec, &f->ref_id, &err) != HC_OK
        || tj_wait_final(db, f->ref_id, 300) != HC_JOB_SUCCEEDED)
        return -1;
    f->ref_seconds = hc__now_monotonic() - t0;
    printf("# reference run: %.2f s\n", f->ref_seconds);
    hc_pool_free(pool);
    hc_store_close(db);
    free(spec);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    tsc_dir_free(&f->ref);
    free(f);
    return 0;
}

/* results.json without the fields that measure this process's time or
 * say whether it resumed, as canonical text. */
static char *results_without_timing(const char *path, int64_t id, int *resumed)
{
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    assert_non_null(db);
    char *text;
    assert_int_equal(hc_store_results_get(db, id, &text, &err), HC_OK);
    hc_store_close(db);
    json_error_t jerr;
    json_t *r = json_loads(text, 0, &jerr);
    assert_non_null(r);
    free(text);
    *resumed = json_is_true(json_object_get(r, "resumed"));
    json_object_del(r, "wall_seconds");
    json_object_del(r, "ns_per_grain_step");
    json_object_del(r, "analysis_seconds");
    json_object_del(r, "resumed");
    char *out = json_dumps(r, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    json_decref(r);
    return out;
}

/* Every stream, row, step and curve of job a in db_a equals job b's. */
static void assert_same_data(const char *db_a, int64_t a, const char *db_b, int64_t b)
{
    hc_error err;
    hc_store *x = hc_store_open(db_a, &err);
    hc_store *y = hc_store_open(db_b, &err);
    assert_non_null(x);
    assert_non_null(y);
    int streams = 0;
    for (int s = 0; s < HC_STORE_STREAM_COUNT; s++) {
        hc_store_cursor *cx = hc_store_cursor_new(x, a, s, &err);
        hc_store_cursor *cy = hc_store_cursor_new(y, b, s, &err);
        assert_true((cx == NULL) == (cy == NULL));
        if (!cx)
            continue;
        streams++;
        size_t rows = 0;
        for (;;) {
            int64_t sx, sy;
            const double *rx, *ry;
            size_t nx, ny;
            assert_int_equal(hc_store_cursor_next(cx, &sx, &rx, &nx, &err), HC_OK);
            assert_int_equal(hc_store_cursor_next(cy, &sy, &ry, &ny, &err), HC_OK);
            assert_true((rx == NULL) == (ry == NULL));
            if (!rx)
                break;
            assert_int_equal(sx, sy);
            assert_int_equal(nx, ny);
            assert_memory_equal(rx, ry, nx * sizeof *rx);
            rows++;
        }
        printf("# stream %s: %zu rows identical\n", hc_store_stream_name(s), rows);
        assert_true(rows > 0);
        hc_store_cursor_free(cx);
        hc_store_cursor_free(cy);
    }
    assert_true(streams >= 3);  /* series, ke_density, grain_velocities */
    char **na, **nb;
    size_t ca, cb;
    assert_int_equal(hc_store_curve_list(x, a, &na, &ca, &err), HC_OK);
    assert_int_equal(hc_store_curve_list(y, b, &nb, &cb, &err), HC_OK);
    assert_int_equal(ca, cb);
    for (size_t i = 0; i < ca; i++) {
        assert_string_equal(na[i], nb[i]);
        char *ja, *jb;
        assert_int_equal(hc_store_curve_get(x, a, na[i], &ja, &err), HC_OK);
        assert_int_equal(hc_store_curve_get(y, b, nb[i], &jb, &err), HC_OK);
        assert_string_equal(ja, jb);
        free(ja);
        free(jb);
    }
    printf("# %zu curves identical\n", ca);
    hc_store_names_free(na, ca);
    hc_store_names_free(nb, cb);
    hc_store_close(x);
    hc_store_close(y);

    int ra, rb;
    char *res_a = results_without_timing(db_a, a, &ra);
    char *res_b = results_without_timing(db_b, b, &rb);
    size_t i = 0;
    while (res_a[i] && res_a[i] == res_b[i])
        i++;
    if (res_a[i] != res_b[i])
        fail_msg("results differ at byte %zu: ...%.80s vs ...%.80s", i,
                 res_a + (i > 40 ? i - 40 : 0), res_b + (i > 40 ? i - 40 : 0));
    printf("# results.json identical (%zu bytes without timing fields)\n", i);
    free(res_a);
    free(res_b);
}

/* Resume the job in a fresh pool and wait for it. */
static void resume_and_finish(const char *path, int64_t id)
{
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    hc_pool *pool = tj_pool(path, false);
    assert_int_equal(tj_wait_final(db, id, 300), HC_JOB_SUCCEEDED);
    hc_pool_free(pool);
    hc_store_close(db);
}

/* A child process (a daemon about to crash) that submits spec as u to a
 * pool on path checkpointing every checkpoint_every_s, then waits to be
 * killed; returns its pid.  No connection and no thread of ours crosses
 * the fork: the child opens its own. */
static pid_t fork_running_pool(const char *path, const hc_user *u,
                               const hc_spec *spec, double checkpoint_every_s)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        hc_error e;
        hc_store *db = hc_store_open(path, &e);
        hc_pool_config cfg = tj_config(path, 1, false);
        cfg.checkpoint_every_s = checkpoint_every_s;
        hc_pool *pool = hc_pool_new(&cfg, &e);
        int64_t id;
        if (!db || !pool || hc_pool_submit(pool, db, u, spec, &id, &e) != HC_OK)
            _exit(1);
        for (;;)
            pause();
    }
    return pid;
}

static void test_kill_9_and_resume(void **state)
{
    fixture *f = *state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db);
    hc_spec *spec = resume_spec();
    pid_t pid = fork_running_pool(d.db, &u, spec,
                                  f->ref_seconds / 10 > 0.05 ? f->ref_seconds / 10
                                                             : 0.05);
    /* Kill it once a checkpoint exists AND a chunk was flushed after it,
     * so that the resume has rows to delete. */
    char sql[400];
    snprintf(sql, sizeof sql,
             "SELECT (SELECT count(*) FROM chunks c WHERE c.job_id = k.job_id"
             " AND c.step_from > k.step) FROM checkpoints k WHERE k.job_id = 1"
             " AND k.step > 0");
    double t0 = hc__now_monotonic();
    int64_t beyond = -1;
    while (hc__now_monotonic() - t0 < 120) {
        if (access(d.db, F_OK) == 0
            && tsc_sql_int(d.db, "SELECT count(*) FROM sqlite_master"
                                 " WHERE name = 'checkpoints'") == 1
            && (beyond = tsc_sql_int(d.db, sql)) >= 1)
            break;
        tj_sleep_ms(2);
    }
    kill(pid, SIGKILL);
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFSIGNALED(status));
    assert_true(beyond >= 1);
    /* The crash left it running with a checkpoint short of the end. */
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_job job;
    assert_int_equal(hc_store_job_get(db, 1, false, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_RUNNING);
    assert_true(job.checkpoint_step > 0);
    assert_true(job.checkpoint_step < job.progress.steps_total);
    printf("# killed at checkpoint step %lld of %lld, %lld chunk(s) beyond it\n",
           (long long)job.checkpoint_step, (long long)job.progress.steps_total,
           (long long)beyond);
    hc_job_clear(&job);
    hc_store_close(db);

    resume_and_finish(d.db, 1);
    int resumed;
    free(results_without_timing(d.db, 1, &resumed));
    assert_true(resumed);   /* it really went through the checkpoint */
    assert_same_data(f->ref.db, f->ref_id, d.db, 1);
    free(spec);
    tsc_dir_free(&d);
}

static void test_kill_before_first_checkpoint(void **state)
{
    fixture *f = *state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db);
    hc_spec *spec = resume_spec();
    pid_t pid = fork_running_pool(d.db, &u, spec, 3600);   /* never, in this run */
    /* Rows flushed (full chunks) but no checkpoint yet. */
    double t0 = hc__now_monotonic();
    int64_t chunks = 0;
    while (hc__now_monotonic() - t0 < 120) {
        if (access(d.db, F_OK) == 0
            && tsc_sql_int(d.db, "SELECT count(*) FROM sqlite_master"
                                 " WHERE name = 'chunks'") == 1
            && (chunks = tsc_sql_int(d.db, "SELECT count(*) FROM chunks")) >= 2)
            break;
        tj_sleep_ms(2);
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    assert_true(chunks >= 2);
    assert_int_equal(tsc_sql_int(d.db, "SELECT count(*) FROM checkpoints"), 0);
    printf("# killed with %lld chunk(s) stored and no checkpoint\n", (long long)chunks);
    /* It starts over: the rows of the lost run are replaced, not doubled. */
    resume_and_finish(d.db, 1);
    int resumed;
    free(results_without_timing(d.db, 1, &resumed));
    assert_false(resumed);
    assert_same_data(f->ref.db, f->ref_id, d.db, 1);
    free(spec);
    tsc_dir_free(&d);
}

static void test_graceful_stop_and_resume(void **state)
{
    fixture *f = *state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_user u = make_user(d.db);
    hc_spec *spec = resume_spec();
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    hc_pool *pool = tj_pool(d.db, false);
    int64_t id;
    assert_int_equal(hc_pool_submit(pool, db, &u, spec, &id, &err), HC_OK);
    hc_job_live live = {0};
    double t0 = hc__now_monotonic();
    while (hc__now_monotonic() - t0 < 60) {
        assert_true(hc_pool_wait(pool, id, live.version, 1000, &live));
        if (live.state == HC_JOB_RUNNING && live.progress.fraction > 0.3)
            break;
    }
    double s0 = hc__now_monotonic();
    hc_pool_stop(pool);
    printf("# graceful stop took %.3f s\n", hc__now_monotonic() - s0);
    hc_pool_free(pool);
    /* Left running, checkpointed, with no row beyond the checkpoint. */
    hc_job job;
    assert_int_equal(hc_store_job_get(db, id, false, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_RUNNING);
    assert_true(job.checkpoint_step > 0);
    assert_int_equal(job.progress.steps, job.checkpoint_step);
    char sql[200];
    snprintf(sql, sizeof sql, "SELECT max(step_to) FROM chunks WHERE job_id = %lld",
             (long long)id);
    assert_true(tsc_sql_int(d.db, sql) <= job.checkpoint_step);
    hc_job_clear(&job);
    hc_store_close(db);

    resume_and_finish(d.db, id);
    assert_same_data(f->ref.db, f->ref_id, d.db, id);
    free(spec);
    tsc_dir_free(&d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kill_9_and_resume),
        cmocka_unit_test(test_kill_before_first_checkpoint),
        cmocka_unit_test(test_graceful_stop_and_resume),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
