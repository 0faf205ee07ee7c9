/* The store's sweeps (server/store/sweeps.c) on a real SQLite file:
 * a sweep and its run rows appear together, runs record their job or the
 * refusal, the job's state and error are joined in, the list pages newest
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

#include "store/store.h"
#include "store/sweeps.h"

typedef struct fixture {
    char dir[64];
    char path[128];
    hc_store *db;
    hc_user alice, bob;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "/tmp/hc-sweeps-XXXXXX");
    if (!mkdtemp(f->dir))
        return -1;
    snprintf(f->path, sizeof f->path, "%s/t.db", f->dir);
    hc_error err;
    f->db = hc_store_open(f->path, &err);
    if (!f->db)
        return -1;
    char tok[HC_TOKEN_HEX_LEN + 1];
    if (hc_store_user_add(f->db, "alice", false, tok, &f->alice, &err) ||
        hc_store_user_add(f->db, "bob", false, tok, &f->bob, &err))
        return -1;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    hc_store_close(f->db);
    char p[192];
    const char *suffix[] = {"", "-wal", "-shm"};
    for (int i = 0; i < 3; i++) {
        snprintf(p, sizeof p, "%s%s", f->path, suffix[i]);
        unlink(p);
    }
    rmdir(f->dir);
    free(f);
    return 0;
}

static const char k_hash[] =
    "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

static int64_t insert_sweep(fixture *f, int64_t owner, const char *name,
                            int64_t points, int replicas)
{
    int64_t id = 0;
    hc_error err;
    assert_int_equal(hc_store_sweep_insert(f->db, owner, name, "{\"req\":1}",
                                           "{\"ex\":1}", points, replicas, &id,
                                           &err),
                     HC_OK);
    assert_true(id > 0);
    return id;
}

/* Insert, read back, record runs, join the jobs' states and errors. */
static void test_insert_runs_and_join(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t id = insert_sweep(f, f->alice.id, "dw sweep", 3, 2);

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

    /* Fresh runs: point = run / replicas, replica = run % replicas, no job. */
    hc_sweep_run_row *runs;
    size_t n;
    assert_int_equal(hc_store_sweep_runs(f->db, id, &runs, &n, &err), HC_OK);
    assert_int_equal(n, 6);
    for (size_t r = 0; r < n; r++) {
        assert_int_equal(runs[r].run, (int64_t)r);
        assert_int_equal(runs[r].point, (int64_t)(r / 2));
        assert_int_equal(runs[r].replica, (int)(r % 2));
        assert_int_equal(runs[r].job_id, 0);
        assert_int_equal(runs[r].job_state, -1);
        assert_null(runs[r].error);
    }
    hc_sweep_runs_free(runs, n);

    /* Run 0 gets a job that fails, run 1 a job that stays queued, run 2 is
     * refused by the pool. */
    int64_t j0, j1;
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "p0", "{}", k_hash,
                                         true, 10, &j0, &err), HC_OK);
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "p1", "{}", k_hash,
                                         true, 10, &j1, &err), HC_OK);
    assert_int_equal(hc_store_job_start(f->db, j0, &err), HC_OK);
    assert_int_equal(hc_store_job_finish(f->db, j0, HC_JOB_FAILED, NULL,
                                         HC_EUNSTABLE, "blew up", NULL, &err),
                     HC_OK);
    assert_int_equal(hc_store_sweep_run_set(f->db, id, 0, j0, 0, NULL, &err), HC_OK);
    assert_int_equal(hc_store_sweep_run_set(f->db, id, 1, j1, 0, NULL, &err), HC_OK);
    assert_int_equal(hc_store_sweep_run_set(f->db, id, 2, 0, 201,
                                            "too large: limit 1e11", &err),
                     HC_OK);
    assert_int_equal(hc_store_sweep_runs(f->db, id, &runs, &n, &err), HC_OK);
    assert_int_equal(runs[0].job_id, j0);
    assert_int_equal(runs[0].job_state, HC_JOB_FAILED);
    assert_int_equal(runs[0].error_code, HC_EUNSTABLE);
    assert_string_equal(runs[0].error, "blew up");
    assert_int_equal(runs[1].job_state, HC_JOB_QUEUED);
    assert_null(runs[1].error);
    assert_int_equal(runs[2].job_id, 0);
    assert_int_equal(runs[2].job_state, -1);
    assert_int_equal(runs[2].error_code, 201);
    assert_string_equal(runs[2].error, "too large: limit 1e11");
    hc_sweep_runs_free(runs, n);

    /* A run that does not exist is not silently ignored. */
    assert_int_equal(hc_store_sweep_run_set(f->db, id, 6, j0, 0, NULL, &err),
                     HC_STORE_ENOTFOUND);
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
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, longname, "{}", "{}",
                                           1, 1, &id, &err),
                     HC_EINVAL);
    assert_string_equal(err.field, "/name");
    assert_int_equal(hc_store_sweep_insert(f->db, f->alice.id, "x", "{}", "{}", 0, 1,
                                           &id, &err),
                     HC_EINVAL);
    assert_int_equal(hc_store_sweep_insert(f->db, 9999, "x", "{}", "{}", 1, 1, &id,
                                           &err),
                     HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_user_revoke(f->db, "bob", NULL, NULL, &err), HC_OK);
    assert_int_equal(hc_store_sweep_insert(f->db, f->bob.id, "x", "{}", "{}", 1, 1,
                                           &id, &err),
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
        cmocka_unit_test_setup_teardown(test_insert_runs_and_join, setup, teardown),
        cmocka_unit_test_setup_teardown(test_cancel_and_missing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_refusals_store_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_list_pages, setup, teardown),
    };
    return cmocka_run_group_tests_name("store_sweeps", tests, NULL, NULL);
}
