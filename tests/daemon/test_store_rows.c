/* Jobs table and recorded streams: bit-exact chunks, windows, min/max
 * decimation, checkpoints with truncation, cache references, listing, and
 * bad input that leaves the database unchanged. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/store.h"
#include "test_store_common.h"

typedef tsc_fixture fixture;

static const char *const COLS3[] = {"t_us", "a", "b"};

static int64_t chunks_count(fixture *f)
{
    return tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks");
}

static void test_roundtrip_bit_exact(void **state)
{
    fixture *f = *state;
    hc_error err;
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    /* Declaring again with the same columns is a no-op. */
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    double tricky[] = {0.0, -0.0, 1.0 / 3.0, 5e-324, -1.7976931348623157e308,
                       INFINITY, 0.1 + 0.2, -2.5e-17, 123456789.123456789};
    size_t nt = sizeof tricky / sizeof tricky[0];
    enum { ROWS = 10000 };
    int64_t *steps = malloc(ROWS * sizeof *steps);
    double *data = malloc(ROWS * 3 * sizeof *data);
    for (int r = 0; r < ROWS; r++) {
        steps[r] = 7 * (int64_t)r + 3;
        data[3 * r] = 0.25 * r;
        data[3 * r + 1] = tricky[(size_t)r % nt];
        data[3 * r + 2] = sin(r) * 1e-9;
    }
    /* Three chunks of unequal size, one of them empty (skipped). */
    hc_store_chunk c[3] = {
        {0, 3, 4096, steps, data},
        {0, 3, 0, steps, data},
        {0, 3, ROWS - 4096, steps + 4096, data + 3 * 4096},
    };
    assert_int_equal(hc_store_append(f->db, f->job, c, 3, NULL, &err), HC_OK);
    assert_int_equal(chunks_count(f), 2);

    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY, 0,
                                        &rows, &err), HC_OK);
    assert_int_equal(rows.nrows, ROWS);
    assert_int_equal(rows.total_rows, ROWS);
    assert_false(rows.decimated);
    assert_int_equal(rows.ncols, 3);
    assert_string_equal(rows.columns[0], "t_us");
    assert_string_equal(rows.columns[2], "b");
    assert_memory_equal(rows.data, data, ROWS * 3 * sizeof *data);
    hc_store_rows_clear(&rows);

    /* The replay cursor gives the steps and rows back, bit for bit. */
    hc_store_cursor *cur = hc_store_cursor_new(f->db, f->job, 0, &err);
    assert_non_null(cur);
    for (int r = 0; r <= ROWS; r++) {
        int64_t st;
        const double *row;
        size_t nc;
        assert_int_equal(hc_store_cursor_next(cur, &st, &row, &nc, &err), HC_OK);
        if (r == ROWS) {
            assert_null(row);
            break;
        }
        assert_non_null(row);
        assert_int_equal(st, steps[r]);
        assert_memory_equal(row, data + 3 * r, 3 * sizeof *row);
    }
    hc_store_cursor_free(cur);
    /* Both chunks are stored compressed (format 1, chunk_codec.h) with a
     * summary; test_store_chunks checks the formats themselves. */
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunk_meta"
                                          " WHERE format = 1"
                                          " AND summary IS NOT NULL"), 2);
    free(steps);
    free(data);
}

static void test_window(void **state)
{
    fixture *f = *state;
    hc_error err;
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    enum { ROWS = 1000 };
    int64_t steps[ROWS];
    double data[ROWS * 3];
    for (int r = 0; r < ROWS; r++) {
        steps[r] = r;
        data[3 * r] = r;
        data[3 * r + 1] = r * 2.0;
        data[3 * r + 2] = -r;
    }
    /* Ten chunks of 100 rows. */
    for (int k = 0; k < 10; k++) {
        hc_store_chunk c = {0, 3, 100, steps + 100 * k, data + 300 * k};
        assert_int_equal(hc_store_append(f->db, f->job, &c, 1, NULL, &err), HC_OK);
    }
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 100.5, 200, 0, &rows, &err),
                     HC_OK);
    assert_int_equal(rows.nrows, 100);
    assert_int_equal(rows.total_rows, 100);
    assert_true(rows.data[0] == 101.0);
    assert_true(rows.data[3 * 99] == 200.0);
    hc_store_rows_clear(&rows);
    /* Inclusive bounds on exact row times. */
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 300, 300, 0, &rows, &err),
                     HC_OK);
    assert_int_equal(rows.nrows, 1);
    assert_true(rows.data[1] == 600.0);
    hc_store_rows_clear(&rows);
    /* A window with no rows. */
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 5000, 6000, 10, &rows, &err),
                     HC_OK);
    assert_int_equal(rows.nrows, 0);
    hc_store_rows_clear(&rows);
    /* Bad windows and streams. */
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 10, 5, 0, &rows, &err),
                     HC_EINVAL);
    assert_string_equal(err.field, "from_us");
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, NAN, 5, 0, &rows, &err),
                     HC_EINVAL);
    assert_int_equal(hc_store_rows_read(f->db, f->job, 9, 0, 5, 0, &rows, &err),
                     HC_EINVAL);
    assert_int_equal(hc_store_rows_read(f->db, f->job, 1, 0, 5, 0, &rows, &err),
                     HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_rows_read(f->db, f->job + 99, 0, 0, 5, 0, &rows, &err),
                     HC_STORE_ENOTFOUND);
}

/* Is row (t, a, b) among the output rows? */
static int has_row(const hc_store_rows *rows, const double *row)
{
    for (size_t i = 0; i < rows->nrows; i++)
        if (memcmp(rows->data + i * rows->ncols, row,
                   rows->ncols * sizeof *row) == 0)
            return 1;
    return 0;
}

static void test_decimation_keeps_extremes(void **state)
{
    fixture *f = *state;
    hc_error err;
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    enum { ROWS = 100000 };
    int64_t *steps = malloc(ROWS * sizeof *steps);
    double *data = malloc(ROWS * 3 * sizeof *data);
    /* A smooth signal with one narrow spike up in a and one down in b, at
     * rows that no regular subsampling would hit. */
    for (int r = 0; r < ROWS; r++) {
        steps[r] = r;
        data[3 * r] = 0.5 * r;
        data[3 * r + 1] = sin(r * 1e-3);
        data[3 * r + 2] = cos(r * 7e-4);
    }
    data[3 * 31337 + 1] = 42.0;
    data[3 * 77777 + 2] = -17.0;
    for (size_t k = 0; k * 4096 < ROWS; k++) {
        size_t n = ROWS - k * 4096 < 4096 ? ROWS - k * 4096 : 4096;
        hc_store_chunk c = {0, 3, n, steps + 4096 * k, data + 3 * 4096 * k};
        assert_int_equal(hc_store_append(f->db, f->job, &c, 1, NULL, &err), HC_OK);
    }
    double gmin[3] = {INFINITY, INFINITY, INFINITY};
    double gmax[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int r = 0; r < ROWS; r++)
        for (int c = 1; c < 3; c++) {
            gmin[c] = fmin(gmin[c], data[3 * r + c]);
            gmax[c] = fmax(gmax[c], data[3 * r + c]);
        }
    size_t max_points[] = {2000, 100, 4};
    for (size_t k = 0; k < sizeof max_points / sizeof max_points[0]; k++) {
        hc_store_rows rows;
        assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY,
                                            max_points[k], &rows, &err), HC_OK);
        assert_true(rows.decimated);
        assert_int_equal(rows.total_rows, ROWS);
        assert_true(rows.nrows <= max_points[k]);
        assert_true(rows.nrows >= 1);
        /* The global extremes of every column survive... */
        for (size_t c = 1; c < 3; c++) {
            int saw_min = 0, saw_max = 0;
            for (size_t i = 0; i < rows.nrows; i++) {
                saw_min |= rows.data[3 * i + c] == gmin[c];
                saw_max |= rows.data[3 * i + c] == gmax[c];
            }
            assert_true(saw_min);
            assert_true(saw_max);
        }
        /* ...as whole, real rows, in time order, each once. */
        for (size_t i = 0; i < rows.nrows; i++) {
            double t = rows.data[3 * i];
            int r = (int)(t / 0.5);
            assert_memory_equal(rows.data + 3 * i, data + 3 * r, 3 * sizeof(double));
            if (i > 0)
                assert_true(t > rows.data[3 * (i - 1)]);
        }
        hc_store_rows_clear(&rows);
    }
    /* max_points below 2 per column: one bin keeping the rows of the
     * overall smallest and largest value (store.h). */
    hc_store_rows one;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY, 2,
                                        &one, &err), HC_OK);
    assert_int_equal(one.nrows, 2);
    assert_true(one.data[0] == 0.5 * 31337 && one.data[3] == 0.5 * 77777);
    hc_store_rows_clear(&one);
    /* The spike also survives inside a narrower window. */
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 10000, 20000, 50, &rows, &err),
                     HC_OK);
    assert_true(rows.decimated);
    assert_int_equal(rows.total_rows, 20001);
    assert_true(rows.nrows <= 50);
    assert_true(has_row(&rows, data + 3 * 31337));
    hc_store_rows_clear(&rows);
    free(steps);
    free(data);
}

static void test_decimation_wide_stream(void **state)
{
    fixture *f = *state;
    hc_error err;
    enum { NC = 201, ROWS = 3000 };
    assert_int_equal(tsc_declare_wide(f->db, f->job, 1, NC), HC_OK);
    int64_t *steps = malloc(ROWS * sizeof *steps);
    double *data = malloc((size_t)ROWS * NC * sizeof *data);
    for (int r = 0; r < ROWS; r++) {
        steps[r] = r;
        data[(size_t)r * NC] = r;
        for (int c = 1; c < NC; c++)
            data[(size_t)(r * NC + c)] = 0.001 * ((r * 31 + c * 17) % 997);
    }
    data[(size_t)1234 * NC + 77] = 9.0;     /* the peak of the matrix */
    data[(size_t)2345 * NC + 5] = -3.0;     /* its minimum */
    hc_store_chunk ch = {1, NC, ROWS, steps, data};
    assert_int_equal(hc_store_append(f->db, f->job, &ch, 1, NULL, &err), HC_OK);
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 1, -INFINITY, INFINITY, 100,
                                        &rows, &err), HC_OK);
    assert_true(rows.decimated);
    assert_true(rows.nrows <= 100);
    int saw_peak = 0, saw_min = 0;
    for (size_t i = 0; i < rows.nrows; i++) {
        saw_peak |= rows.data[i * NC] == 1234.0;
        saw_min |= rows.data[i * NC] == 2345.0;
    }
    assert_true(saw_peak);
    assert_true(saw_min);
    assert_string_equal(rows.columns[77], "g77");
    hc_store_rows_clear(&rows);
    free(steps);
    free(data);
}

static void test_checkpoint_and_truncate(void **state)
{
    fixture *f = *state;
    hc_error err;
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    int64_t steps[30];
    double data[90];
    for (int r = 0; r < 30; r++) {
        steps[r] = r;
        data[3 * r] = r;
        data[3 * r + 1] = data[3 * r + 2] = r;
    }
    unsigned char ck[100];
    for (int i = 0; i < 100; i++)
        ck[i] = (unsigned char)(i * 7);
    hc_job_progress prog = {19, 100, 0.19, 19.0, 1e6, 2.0, 3e-10};
    hc_store_chunk a = {0, 3, 10, steps, data};
    hc_store_chunk b = {0, 3, 10, steps + 10, data + 30};
    hc_store_chunk c = {0, 3, 10, steps + 20, data + 60};
    hc_store_checkpoint cp = {19, ck, sizeof ck, &prog};
    assert_int_equal(hc_store_append(f->db, f->job, &a, 1, NULL, &err), HC_OK);
    assert_int_equal(hc_store_append(f->db, f->job, &b, 1, &cp, &err), HC_OK);
    assert_int_equal(hc_store_append(f->db, f->job, &c, 1, NULL, &err), HC_OK);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, f->job, false, &job, &err), HC_OK);
    assert_int_equal(job.checkpoint_step, 19);
    assert_int_equal(job.progress.steps, 19);
    assert_true(job.progress.energy_rel_error == 3e-10);
    hc_job_clear(&job);

    /* A checkpoint behind the rows stored with it is refused, unchanged. */
    hc_store_checkpoint behind = {15, ck, sizeof ck, NULL};
    assert_int_equal(hc_store_append(f->db, f->job, &c, 1, &behind, &err), HC_EINVAL);
    assert_int_equal(chunks_count(f), 3);

    void *got;
    size_t size;
    int64_t step;
    assert_int_equal(hc_store_checkpoint_get(f->db, f->job, &got, &size, &step, &err),
                     HC_OK);
    assert_int_equal(step, 19);
    assert_int_equal(size, sizeof ck);
    assert_memory_equal(got, ck, sizeof ck);
    free(got);

    /* Resume: rows after the checkpoint go, the rest stays. */
    assert_int_equal(hc_store_truncate(f->db, f->job, 19, &err), HC_OK);
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY, 0,
                                        &rows, &err), HC_OK);
    assert_int_equal(rows.nrows, 20);
    assert_true(rows.data[3 * 19] == 19.0);
    hc_store_rows_clear(&rows);
    /* From scratch: no rows, no checkpoint. */
    assert_int_equal(hc_store_truncate(f->db, f->job, -1, &err), HC_OK);
    assert_int_equal(chunks_count(f), 0);
    assert_int_equal(hc_store_checkpoint_get(f->db, f->job, &got, &size, &step, &err),
                     HC_OK);
    assert_null(got);
    assert_int_equal(step, -1);
}

static void test_bad_appends_leave_db_unchanged(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t steps[4] = {1, 2, 3, 4};
    int64_t down[4] = {1, 3, 2, 4};
    double data[16] = {0};
    hc_store_chunk undeclared = {0, 3, 4, steps, data};
    assert_int_equal(hc_store_append(f->db, f->job, &undeclared, 1, NULL, &err),
                     HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    const char *const other[] = {"t_us", "x", "y"};
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, other, 3, &err),
                     HC_STORE_ECONFLICT);
    const char *const no_t[] = {"x", "y"};
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 2, no_t, 2, &err), HC_EINVAL);
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 7, COLS3, 3, &err), HC_EINVAL);

    /* A good chunk followed by a bad one in the same call: all or nothing. */
    hc_store_chunk pair[2] = {{0, 3, 4, steps, data}, {0, 4, 4, steps, data}};
    assert_int_equal(hc_store_append(f->db, f->job, pair, 2, NULL, &err), HC_EINVAL);
    hc_store_chunk decreasing = {0, 3, 4, down, data};
    assert_int_equal(hc_store_append(f->db, f->job, &decreasing, 1, NULL, &err),
                     HC_EINVAL);
    double nan_t[12] = {NAN};
    hc_store_chunk bad_t = {0, 3, 4, steps, nan_t};
    assert_int_equal(hc_store_append(f->db, f->job, &bad_t, 1, NULL, &err), HC_EINVAL);
    unsigned char ck[8] = {1};
    hc_store_checkpoint neg = {-5, ck, sizeof ck, NULL};
    assert_int_equal(hc_store_append(f->db, f->job, NULL, 0, &neg, &err), HC_EINVAL);
    hc_store_chunk wrong_job = {0, 3, 4, steps, data};
    assert_int_equal(hc_store_append(f->db, f->job + 50, &wrong_job, 1, NULL, &err),
                     HC_STORE_ENOTFOUND);

    assert_int_equal(chunks_count(f), 0);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM checkpoints"), 0);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM streams"), 1);

    /* Bad job inserts insert nothing. */
    int64_t id;
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "x", "", TSC_HASH, true, 1, &id,
                                         &err), HC_EINVAL);
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "x", "{}", "short", true, 1,
                                         &id, &err), HC_EINVAL);
    assert_int_equal(hc_store_job_insert(f->db, 9999, "x", "{}", TSC_HASH, true, 1, &id,
                                         &err), HC_STORE_ENOTFOUND);
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "x", "{}", TSC_HASH, true, NAN,
                                         &id, &err), HC_EINVAL);
    assert_int_equal(hc_store_user_revoke(f->db, "bob", NULL, NULL, &err), HC_OK);
    assert_int_equal(hc_store_job_insert(f->db, f->bob.id, "x", "{}", TSC_HASH, true, 1, &id,
                                         &err), HC_STORE_ECONFLICT);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM jobs"), 1);
}

static void test_transitions_and_cache_reference(void **state)
{
    fixture *f = *state;
    hc_error err;
    /* Only the transitions of store.h apply. */
    assert_int_equal(hc_store_job_finish(f->db, f->job, HC_JOB_SUCCEEDED, "{}", 0, NULL,
                                         NULL, &err), HC_STORE_ECONFLICT);
    assert_non_null(strstr(err.message, "queued"));
    assert_int_equal(hc_store_job_requeue(f->db, f->job, &err), HC_STORE_ECONFLICT);
    assert_int_equal(hc_store_job_start(f->db, f->job, &err), HC_OK);
    assert_int_equal(hc_store_job_start(f->db, f->job, &err), HC_STORE_ECONFLICT);
    assert_int_equal(hc_store_job_cancel_queued(f->db, f->job, &err), HC_STORE_ECONFLICT);
    assert_int_equal(hc_store_job_finish(f->db, f->job, HC_JOB_RUNNING, NULL, 0, NULL,
                                         NULL, &err), HC_EINVAL);
    assert_int_equal(hc_store_job_finish(f->db, f->job, HC_JOB_SUCCEEDED, NULL, 0, NULL,
                                         NULL, &err), HC_EINVAL);
    char *r;
    assert_int_equal(hc_store_results_get(f->db, f->job, &r, &err), HC_STORE_ECONFLICT);

    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, COLS3, 3, &err), HC_OK);
    int64_t steps[2] = {0, 1};
    double data[6] = {0, 1, 2, 1, 3, 4};
    hc_store_chunk c = {0, 3, 2, steps, data};
    assert_int_equal(hc_store_append(f->db, f->job, &c, 1, NULL, &err), HC_OK);
    assert_int_equal(hc_store_curve_put(f->db, f->job, "ke_fluctuation", "{\"x\":1}",
                                        &err), HC_OK);
    hc_job_progress p = {100, 100, 1.0, 50.0, 0, 0, 1e-9};
    assert_int_equal(hc_store_job_finish(f->db, f->job, HC_JOB_SUCCEEDED,
                                         "{\"engine\":\"e\"}", 0, NULL, &p, &err), HC_OK);

    int64_t from;
    assert_int_equal(hc_store_job_find_cached(f->db, TSC_HASH, &from, &err), HC_OK);
    assert_int_equal(from, f->job);
    int64_t hit;
    assert_int_equal(hc_store_job_insert_cached(f->db, f->bob.id, "again", "{\"n\":5}",
                                                TSC_HASH, 100, from, &hit, &err), HC_OK);
    hc_job job;
    assert_int_equal(hc_store_job_get(f->db, hit, true, &job, &err), HC_OK);
    assert_int_equal(job.state, HC_JOB_SUCCEEDED);
    assert_int_equal(job.cached_from, f->job);
    assert_string_equal(job.owner, "bob");
    assert_string_equal(job.spec_json, "{\"n\":5}");
    assert_true(job.finished_us > 0);
    hc_job_clear(&job);
    /* Reads of the cache hit follow cached_from; nothing was copied. */
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks"), 1);
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, hit, 0, -INFINITY, INFINITY, 0, &rows,
                                        &err), HC_OK);
    assert_int_equal(rows.job_id, f->job);
    assert_int_equal(rows.nrows, 2);
    assert_memory_equal(rows.data, data, sizeof data);
    hc_store_rows_clear(&rows);
    assert_int_equal(hc_store_results_get(f->db, hit, &r, &err), HC_OK);
    assert_string_equal(r, "{\"engine\":\"e\"}");
    free(r);
    char **names;
    size_t n;
    assert_int_equal(hc_store_curve_list(f->db, hit, &names, &n, &err), HC_OK);
    assert_int_equal(n, 1);
    assert_string_equal(names[0], "ke_fluctuation");
    hc_store_names_free(names, n);
    assert_int_equal(hc_store_curve_get(f->db, hit, "ke_fluctuation", &r, &err), HC_OK);
    assert_string_equal(r, "{\"x\":1}");
    free(r);
    assert_int_equal(hc_store_curve_get(f->db, hit, "nope", &r, &err), HC_STORE_ENOTFOUND);
    /* A cache hit is never itself a cache source. */
    assert_int_equal(hc_store_job_find_cached(f->db, TSC_HASH, &from, &err), HC_OK);
    assert_int_equal(from, f->job);
    /* Only a succeeded job can be a source. */
    int64_t q;
    assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "q", "{}", TSC_HASH, true, 1, &q,
                                         &err), HC_OK);
    assert_int_equal(hc_store_job_insert_cached(f->db, f->alice.id, "x", "{}", TSC_HASH, 1, q,
                                                &hit, &err), HC_STORE_ECONFLICT);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM jobs"), 3);
}

static void test_list_pages(void **state)
{
    fixture *f = *state;
    hc_error err;
    int64_t ids[7];
    ids[0] = f->job;
    for (int i = 1; i < 7; i++)
        assert_int_equal(hc_store_job_insert(f->db, i % 2 ? f->bob.id : f->alice.id,
                                             "j", "{}", TSC_HASH, true, 1, &ids[i], &err),
                         HC_OK);
    assert_int_equal(hc_store_job_cancel_queued(f->db, ids[3], &err), HC_OK);
    /* Everyone, pages of 3, newest first, covering every job once. */
    hc_job_filter flt = {0, -1, 3, 0};
    int64_t seen[7];
    size_t nseen = 0;
    for (int page = 0; page < 5; page++) {
        hc_job *jobs;
        size_t n;
        int64_t next;
        assert_int_equal(hc_store_job_list(f->db, &flt, &jobs, &n, &next, &err), HC_OK);
        for (size_t i = 0; i < n; i++) {
            assert_null(jobs[i].spec_json);
            seen[nseen++] = jobs[i].id;
        }
        hc_job_list_free(jobs, n);
        if (!next)
            break;
        flt.cursor = next;
    }
    assert_int_equal(nseen, 7);
    for (int i = 0; i < 7; i++)
        assert_int_equal(seen[i], ids[6 - i]);
    /* Owner and state filters. */
    hc_job_filter mine = {f->bob.id, HC_JOB_QUEUED, 50, 0};
    hc_job *jobs;
    size_t n;
    int64_t next;
    assert_int_equal(hc_store_job_list(f->db, &mine, &jobs, &n, &next, &err), HC_OK);
    assert_int_equal(n, 2);     /* bob has ids 1, 3, 5; 3 is cancelled */
    assert_int_equal(jobs[0].id, ids[5]);
    assert_int_equal(jobs[1].id, ids[1]);
    assert_string_equal(jobs[0].owner, "bob");
    assert_int_equal(next, 0);
    hc_job_list_free(jobs, n);
    int64_t counts[HC_JOB_STATE_COUNT];
    assert_int_equal(hc_store_job_counts(f->db, 0, counts, &err), HC_OK);
    assert_int_equal(counts[HC_JOB_QUEUED], 6);
    assert_int_equal(counts[HC_JOB_CANCELLED], 1);
    int64_t q;
    assert_int_equal(hc_store_job_queued_count(f->db, f->alice.id, &q, &err), HC_OK);
    assert_int_equal(q, 4);
    hc_job_filter bad = {0, -1, 500, 0};
    assert_int_equal(hc_store_job_list(f->db, &bad, &jobs, &n, &next, &err), HC_EINVAL);
    assert_string_equal(err.field, "limit");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_roundtrip_bit_exact, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_window, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_decimation_keeps_extremes, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_decimation_wide_stream, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_checkpoint_and_truncate, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_bad_appends_leave_db_unchanged, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_transitions_and_cache_reference, tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_list_pages, tsc_setup_users_job, tsc_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
