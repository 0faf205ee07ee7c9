/* The store's sweeps (server/store/sweeps.c) on a real SQLite file:
 * a sweep, its jobs and its run rows appear together in one transaction
 * (or nothing of them), runs record their job, cache hit or refusal in
 * order, the job's state and error are joined in, the list pages newest
 * first per owner, cancelling keeps its first time, and bad input changes
 * nothing.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include <sqlite3.h>

#include "store/store.h"
#include "store/sweeps.h"
#include "test_store_common.h"

typedef tsc_fixture fixture;

static const char k_hash[] = TSC_HASH;
static const char k_hash2[] =
    "fedcba9876543210fedcba9876543210fedcba9876543210fedcba9876543210";

/* Insert a sweep of points × replicas runs, all refused before storing
 * (no jobs): what the list and cancel tests need. */
static int64_t insert_sweep(fixture *f, int64_t owner, const char *name,
                            int64_t points, int replicas)
{
    size_t n = (size_t)(points * replicas);
    hc_sweep_job_in *jobs = calloc(n, sizeof *jobs);
    for (size_t r = 0; r < n; r++)
        jobs[r] = (hc_sweep_job_in){.error_code = HC_JOBS_ETOO_LARGE,
                                    .error = "too large"};
    int64_t id = 0;
    hc_error err;
    assert_int_equal(hc_store_sweep_insert(f->db, owner, name, "{\"req\":1}",
                                           "{\"ex\":1}", points, replicas,
                                           jobs, NULL, NULL, &id, &err),
                     HC_OK);
    free(jobs);
    assert_true(id > 0);
    return id;
}

/* The admission callback of the tests: refuses once `limit` jobs are
 * queued, and records the counts it was shown. */
typedef struct admit_log {
    int64_t limit;
    int64_t seen[16];
    size_t runs[16];
    size_t n;
} admit_log;

static int admit_upto(void *ctx, size_t run, int64_t queued, hc_error *refusal)
{
    admit_log *a = ctx;
    a->runs[a->n] = run;
    a->seen[a->n++] = queued;
    if (queued >= a->limit)
        return hc_error_set(refusal, HC_JOBS_ETOO_MANY, NULL,
                            "%lld queued, the limit is %lld", (long long)queued,
                            (long long)a->limit);
    return HC_OK;
}

/* Rows of a table, straight from the file. */
static int64_t count_rows(fixture *f, const char *table)
{
    (void)f;
    sqlite3 *raw;
    assert_int_equal(sqlite3_open(f->d.db, &raw), SQLITE_OK);
    char sql[64];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM %s", table);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(raw, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    int64_t n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(raw);
    return n;
}

/* One insert: per run, in order, a refusal decided before storing, a cache
 * hit, the admission rule, a queued job; the runs join their jobs' states
 * and errors. */
static void test_insert_runs_and_join(void **state)
{
    fixture *f = *state;
    hc_error err;
    /* A succeeded job whose result the cache can serve (hash k_hash2). */
    int64_t src;
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "src", "{}",
                                         k_hash2, true, 10, &src, &err), HC_OK);
    assert_int_equal(hc_store_job_start(f->db, src, &err), HC_OK);
    assert_int_equal(hc_store_job_finish(f->db, src, HC_JOB_SUCCEEDED,
                                         "{\"r\":1}", 0, NULL, NULL, &err),
                     HC_OK);

    hc_sweep_job_in jobs[6] = {
        /* 0, 1: new hash, cacheable, nothing succeeded yet: both queued */
        {.name = "p0", .spec_json = "{\"p\":0}", .spec_hash = k_hash,
         .size = 10, .cache = true},
        {.name = "p0 r1", .spec_json = "{\"p\":0}", .spec_hash = k_hash,
         .size = 10, .cache = true},
        /* 2: refused by the size limit before the transaction */
        {.error_code = HC_JOBS_ETOO_LARGE, .error = "too large: limit 1e11"},
        /* 3: a cache hit (no admission asked) */
        {.name = "p1", .spec_json = "{\"p\":1}", .spec_hash = k_hash2,
         .size = 10, .cache = true},
        /* 4: the same spec with the cache off: queued */
        {.name = "p1 r1", .spec_json = "{\"p\":1}", .spec_hash = k_hash2,
         .size = 10, .cache = false},
        /* 5: over the queue limit of 3 */
        {.name = "p2", .spec_json = "{\"p\":2}", .spec_hash = k_hash,
         .size = 10, .cache = false},
    };
    admit_log log = {.limit = 3};
    int64_t id = 0;
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, "dw sweep",
                                           "{\"req\":1}", "{\"ex\":1}", 3, 2,
                                           jobs, admit_upto, &log, &id, &err),
                     HC_OK);
    /* Asked for runs 0, 1, 4, 5 with the queue growing by this sweep. */
    assert_int_equal(log.n, 4);
    const size_t want_runs[] = {0, 1, 4, 5};
    const int64_t want_seen[] = {0, 1, 2, 3};
    for (size_t i = 0; i < 4; i++) {
        assert_int_equal(log.runs[i], want_runs[i]);
        assert_int_equal(log.seen[i], want_seen[i]);
    }
    const hc_sweep_outcome want[] = {
        HC_SWEEP_RUN_QUEUED, HC_SWEEP_RUN_QUEUED, HC_SWEEP_RUN_REFUSED,
        HC_SWEEP_RUN_CACHED, HC_SWEEP_RUN_QUEUED, HC_SWEEP_RUN_REFUSED};
    for (size_t r = 0; r < 6; r++) {
        assert_int_equal(jobs[r].outcome, want[r]);
        assert_int_equal(jobs[r].job_id > 0, want[r] != HC_SWEEP_RUN_REFUSED);
    }

    hc_sweep_row row;
    assert_int_equal(hc_store_sweep_get(f->db, id, true, &row, &err), HC_OK);
    assert_string_equal(row.name, "dw sweep");
    assert_string_equal(row.owner, "alice");
    assert_int_equal(row.n_points, 3);
    assert_int_equal(row.n_runs, 6);
    assert_int_equal(row.cancelled_us, 0);
    assert_string_equal(row.request_json, "{\"req\":1}");
    assert_string_equal(row.expansion_json, "{\"ex\":1}");
    hc_sweep_row_clear(&row);
    assert_int_equal(hc_store_sweep_get(f->db, id, false, &row, &err), HC_OK);
    assert_null(row.request_json);
    hc_sweep_row_clear(&row);

    /* Run 0's job fails; the join shows it. */
    assert_int_equal(hc_store_job_start(f->db, jobs[0].job_id, &err), HC_OK);
    assert_int_equal(hc_store_job_finish(f->db, jobs[0].job_id, HC_JOB_FAILED,
                                         NULL, HC_EUNSTABLE, "blew up", NULL,
                                         &err),
                     HC_OK);
    hc_sweep_run_row *runs;
    size_t n;
    assert_int_equal(hc_store_sweep_runs(f->db, id, &runs, &n, &err), HC_OK);
    assert_int_equal(n, 6);
    for (size_t r = 0; r < n; r++) {
        assert_int_equal(runs[r].run, (int64_t)r);
        assert_int_equal(runs[r].point, (int64_t)(r / 2));
        assert_int_equal(runs[r].replica, (int)(r % 2));
        assert_int_equal(runs[r].job_id, jobs[r].job_id);
    }
    assert_int_equal(runs[0].job_state, HC_JOB_FAILED);
    assert_int_equal(runs[0].error_code, HC_EUNSTABLE);
    assert_string_equal(runs[0].error, "blew up");
    assert_int_equal(runs[1].job_state, HC_JOB_QUEUED);
    assert_null(runs[1].error);
    assert_int_equal(runs[2].job_state, -1);
    assert_int_equal(runs[2].error_code, HC_JOBS_ETOO_LARGE);
    assert_string_equal(runs[2].error, "too large: limit 1e11");
    assert_int_equal(runs[3].job_state, HC_JOB_SUCCEEDED);
    assert_int_equal(runs[4].job_state, HC_JOB_QUEUED);
    assert_int_equal(runs[5].job_state, -1);
    assert_int_equal(runs[5].error_code, HC_JOBS_ETOO_MANY);
    assert_string_equal(runs[5].error, "3 queued, the limit is 3");
    hc_sweep_runs_free(runs, n);

    /* The cache hit reads the source's results. */
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, jobs[3].job_id, false, &job, &err),
                     HC_OK);
    assert_int_equal(job.cached_from, src);
    hc_job_clear(&job);
    /* src + 4 jobs of the sweep. */
    assert_int_equal(count_rows(f, "jobs"), 5);
}

/* A run that fails inside the transaction (here a spec hash of the wrong
 * length, the last of three) leaves nothing: no sweep, no job, no run. */
static void test_failed_insert_leaves_nothing(void **state)
{
    fixture *f = *state;
    hc_error err;
    hc_sweep_job_in jobs[3] = {
        {.name = "a", .spec_json = "{}", .spec_hash = k_hash, .size = 1,
         .cache = false},
        {.name = "b", .spec_json = "{}", .spec_hash = k_hash, .size = 1,
         .cache = false},
        {.name = "c", .spec_json = "{}", .spec_hash = "short", .size = 1,
         .cache = false},
    };
    int64_t id = 0;
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, "x", "{}", "{}",
                                           3, 1, jobs, NULL, NULL, &id, &err),
                     HC_EINVAL);
    assert_int_equal(id, 0);
    for (size_t r = 0; r < 3; r++) {
        assert_int_equal(jobs[r].job_id, 0);
        assert_int_equal(jobs[r].outcome, HC_SWEEP_RUN_REFUSED);
    }
    assert_int_equal(count_rows(f, "sweeps"), 0);
    assert_int_equal(count_rows(f, "sweep_runs"), 0);
    assert_int_equal(count_rows(f, "jobs"), 0);
}

/* Cancelling marks the first time only; a missing sweep is not found. */
static void test_cancel_and_missing(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t id = insert_sweep(f, f->alice.id, "c", 1, 1);
    assert_int_equal(hc_store_sweep_mark_cancelled(f->db, id, &err), HC_OK);
    hc_sweep_row row;
    assert_int_equal(hc_store_sweep_get(f->db, id, false, &row, &err), HC_OK);
    int64_t first = row.cancelled_us;
    assert_true(first > 0);
    struct timespec ts = {0, 2000000};
    nanosleep(&ts, NULL);
    assert_int_equal(hc_store_sweep_mark_cancelled(f->db, id, &err), HC_OK);
    assert_int_equal(hc_store_sweep_get(f->db, id, false, &row, &err), HC_OK);
    assert_int_equal(row.cancelled_us, first);
    assert_int_equal(hc_store_sweep_mark_cancelled(f->db, id + 100, &err),
                     HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_sweep_get(f->db, id + 100, true, &row, &err),
                     HC_STORE_ENOTFOUND);
}

/* Bad input and a revoked or missing owner insert nothing. */
static void test_refusals_store_nothing(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t id = 0;
    char longname[200];
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    hc_sweep_job_in one = {.error_code = HC_JOBS_ETOO_LARGE, .error = "x"};
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, longname, "{}", "{}",
                                           1, 1, &one, NULL, NULL, &id, &err),
                     HC_EINVAL);
    assert_string_equal(err.field, "/name");
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, "x", "{}", "{}", 0, 1,
                                           &one, NULL, NULL, &id, &err),
                     HC_EINVAL);
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, "x", "{}", "{}", 1, 1,
                                           NULL, NULL, NULL, &id, &err),
                     HC_EINVAL);
    assert_int_equal(hc_store_sweep_insert(f->db, 9999, "x", "{}", "{}", 1, 1, &one,
                                           NULL, NULL, &id, &err),
                     HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_user_revoke(f->db, "bob", NULL, NULL, &err), HC_OK);
    assert_int_equal(hc_store_sweep_insert(f->db, f->bob.id, "x", "{}", "{}", 1, 1,
                                           &one, NULL, NULL, &id, &err),
                     HC_STORE_ECONFLICT);
    hc_sweep_row *rows;
    size_t n;
    int64_t next;
    assert_int_equal(hc_store_sweep_list(f->db, 0, 50, 0, &rows, &n, &next, &err),
                     HC_OK);
    assert_int_equal(n, 0);
    hc_sweep_list_free(rows, n);
}

/* Newest first, per owner, in pages that end with next_cursor 0. */
static void test_list_pages(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t ids[5];
    for (int i = 0; i < 5; i++)
        ids[i] = insert_sweep(f, i == 2 ? f->bob.id : f->alice.id, "s", 1, 1);
    hc_sweep_row *rows;
    size_t n;
    int64_t next;
    assert_int_equal(hc_store_sweep_list(f->db, f->alice.id, 3, 0, &rows, &n, &next,
                                         &err),
                     HC_OK);
    assert_int_equal(n, 3);
    assert_int_equal(rows[0].id, ids[4]);
    assert_int_equal(rows[1].id, ids[3]);
    assert_int_equal(rows[2].id, ids[1]);   /* bob's ids[2] is not alice's */
    assert_int_equal(next, ids[1]);
    hc_sweep_list_free(rows, n);
    assert_int_equal(hc_store_sweep_list(f->db, f->alice.id, 3, next, &rows, &n,
                                         &next, &err),
                     HC_OK);
    assert_int_equal(n, 1);
    assert_int_equal(rows[0].id, ids[0]);
    assert_int_equal(next, 0);
    hc_sweep_list_free(rows, n);
    /* Everyone's (admins). */
    assert_int_equal(hc_store_sweep_list(f->db, 0, 50, 0, &rows, &n, &next, &err),
                     HC_OK);
    assert_int_equal(n, 5);
    assert_string_equal(rows[2].owner, "bob");
    hc_sweep_list_free(rows, n);
    assert_int_equal(hc_store_sweep_list(f->db, 0, 201, 0, &rows, &n, &next, &err),
                     HC_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_insert_runs_and_join, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_failed_insert_leaves_nothing,
                                        tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_cancel_and_missing, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_refusals_store_nothing, tsc_setup_users, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_list_pages, tsc_setup_users, tsc_teardown),
    };
    return cmocka_run_group_tests_name("store_sweeps", tests, NULL, NULL);
}
