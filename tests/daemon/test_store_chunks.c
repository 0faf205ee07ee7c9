/* Stored chunks: the compressed format gives every bit back, a database
 * written before compression (format 0, schema version 2) still reads after
 * the migration, readers stream a snapshot, and decimation keeps its
 * promise (between ceil(K/2) and K rows, every bin's true minimum and
 * maximum of every column kept) over many row counts and K.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store/migrations.h"
#include "store/store.h"
#include "test_store_common.h"

typedef tsc_fixture fixture;

/* A small deterministic generator (the test's data must not depend on the
 * C library's rand). */
static uint64_t next_u64(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static double uniform(uint64_t *s)
{
    return (double)(next_u64(s) >> 11) * 0x1.0p-53;
}

static void test_compressed_roundtrip_every_bit(void **state)
{
    fixture *f = *state;
    hc_error err;
    static const char *const cols[] = {"t_us", "a", "b", "c"};
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, cols, 4, &err),
                     HC_OK);
    enum { ROWS = 9000, NC = 4 };
    int64_t *steps = malloc(ROWS * sizeof *steps);
    double *data = malloc(ROWS * NC * sizeof *data);
    uint64_t seed = 0x9e3779b97f4a7c15u;
    /* Steps near 2^62 with irregular gaps; values: random bit patterns
     * (NaN payloads, subnormals, infinities included), -0.0, a smooth
     * signal. */
    int64_t step = ((int64_t)1 << 62) - 100000;
    for (int r = 0; r < ROWS; r++) {
        step += 1 + (int64_t)(next_u64(&seed) % 7);
        steps[r] = step;
        data[NC * r] = 0.5 * r;
        uint64_t bits = next_u64(&seed);
        memcpy(&data[NC * r + 1], &bits, 8);
        data[NC * r + 2] = r % 3 ? -0.0 : 5e-324 * r;
        data[NC * r + 3] = 3.4665843045279285e-05 * cos(1e-3 * r);
    }
    hc_store_chunk c[3] = {
        {0, NC, 4096, steps, data},
        {0, NC, 1, steps + 4096, data + NC * 4096},
        {0, NC, ROWS - 4097, steps + 4097, data + NC * 4097},
    };
    assert_int_equal(hc_store_append(f->db, f->job, c, 3, NULL, &err), HC_OK);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunk_meta"
                                          " WHERE format = 1"), 3);
    /* Compressed: the smooth and constant columns shrink. */
    int64_t stored = tsc_sql_int(f->d.db, "SELECT sum(length(steps) +"
                                          " length(data)) FROM chunks");
    assert_true(stored < (int64_t)(ROWS * (NC + 1) * 8));

    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY,
                                        0, &rows, &err), HC_OK);
    assert_int_equal(rows.nrows, ROWS);
    assert_memory_equal(rows.data, data, (size_t)ROWS * NC * sizeof *data);
    hc_store_rows_clear(&rows);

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
        assert_int_equal(st, steps[r]);
        assert_memory_equal(row, data + NC * r, NC * sizeof *row);
    }
    hc_store_cursor_free(cur);

    /* A reader's column pass over a window cut inside chunks gives each
     * column's bits, the same as the row pass. */
    hc_store_reader *rd = hc_store_reader_open(f->db, f->job, 0, 1000.25, 3999.0,
                                               0, false, &err);
    assert_non_null(rd);
    const hc_store_rows *info = hc_store_reader_info(rd);
    size_t first = 2001, last = 7998;   /* t = 0.5 r */
    assert_int_equal(info->total_rows, last - first + 1);
    assert_int_equal(info->nrows, info->total_rows);
    assert_false(info->decimated);
    for (size_t col = 0; col < NC; col++) {
        size_t at = first;
        for (;;) {
            const double *v;
            size_t n;
            assert_int_equal(hc_store_reader_column(rd, col, &v, &n, &err), HC_OK);
            if (n == 0)
                break;
            for (size_t i = 0; i < n; i++, at++)
                assert_memory_equal(&v[i], &data[NC * at + col], 8);
        }
        assert_int_equal(at, last + 1);
    }
    size_t at = first;
    for (;;) {
        const double *v;
        size_t n;
        assert_int_equal(hc_store_reader_rows(rd, &v, &n, &err), HC_OK);
        if (n == 0)
            break;
        assert_memory_equal(v, data + NC * at, n * NC * sizeof *v);
        at += n;
    }
    assert_int_equal(at, last + 1);
    hc_store_reader_close(rd);

    /* Deleting chunks (a resume's truncation) deletes their meta rows:
     * no summary outlives its chunk. */
    assert_int_equal(hc_store_truncate(f->db, f->job, steps[4096], &err), HC_OK);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks"), 2);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunk_meta"), 2);
    assert_int_equal(hc_store_truncate(f->db, f->job, -1, &err), HC_OK);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunk_meta"), 0);
    free(steps);
    free(data);
}

/* Little-endian bytes of v at p. */
static void le64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static void exec_ok(sqlite3 *db, const char *sql)
{
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK)
        fail_msg("%s: %s", sql, msg ? msg : "?");
}

/* A database at schema version 2 with a job whose series was written the
 * way migration 1's code wrote it: raw little-endian int64 steps and
 * row-major doubles, no chunk_meta (the table did not exist).  The new
 * code migrates it and reads every bit; new chunks appended to the same
 * stream are compressed, and reads mix both formats. */
static void test_old_format_reads_after_migration(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    sqlite3 *raw;
    assert_int_equal(sqlite3_open(d.db, &raw), SQLITE_OK);
    exec_ok(raw, "PRAGMA journal_mode = WAL");
    exec_ok(raw, "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY,"
                 " name TEXT NOT NULL, applied_us INTEGER NOT NULL)");
    for (int v = 1; v <= 2; v++) {
        exec_ok(raw, hc__migrations[v - 1].text);
        char sql[256];
        snprintf(sql, sizeof sql, "INSERT INTO schema_migrations VALUES"
                 " (%d, '%s', 1)", v, hc__migrations[v - 1].name);
        exec_ok(raw, sql);
    }
    exec_ok(raw, "INSERT INTO users(id, name, created_us) VALUES (1, 'old', 1)");
    char sql[512];
    snprintf(sql, sizeof sql, "INSERT INTO jobs(id, owner_id, name, state,"
             " created_us, spec_hash, cache, size, spec_json) VALUES (1, 1, 'o',"
             " 'succeeded', 1, '%s', 1, 1, '{}')", TSC_HASH);
    exec_ok(raw, sql);
    exec_ok(raw, "INSERT INTO streams VALUES (1, 0, 3, 't_us' || char(10) ||"
                 " 'a' || char(10) || 'b')");
    enum { NC = 3, OLD = 5000, NEW = 3000, ROWS = OLD + NEW };
    int64_t steps[ROWS];
    static double data[ROWS * NC];
    for (int r = 0; r < ROWS; r++) {
        steps[r] = 10 * (int64_t)r;
        data[NC * r] = r;
        data[NC * r + 1] = sin(0.01 * r) + (r == 1234 ? 5.0 : 0.0);
        data[NC * r + 2] = r % 17 == 0 ? NAN : -1.0 / (1 + r);
    }
    sqlite3_stmt *ins;
    assert_int_equal(sqlite3_prepare_v2(raw, "INSERT INTO chunks(job_id, stream,"
                     " seq, step_from, step_to, t_from_us, t_to_us, nrows, steps,"
                     " data) VALUES (1, 0, ?, ?, ?, ?, ?, ?, ?, ?)", -1, &ins,
                     NULL), SQLITE_OK);
    int seq = 0;
    for (int from = 0; from < OLD; from += 4096, seq++) {
        int n = OLD - from < 4096 ? OLD - from : 4096;
        unsigned char *sb = malloc(8 * (size_t)n);
        unsigned char *db = malloc(8 * (size_t)n * NC);
        for (int r = 0; r < n; r++) {
            le64(sb + 8 * r, (uint64_t)steps[from + r]);
            for (int c = 0; c < NC; c++) {
                uint64_t bits;
                memcpy(&bits, &data[NC * (from + r) + c], 8);
                le64(db + 8 * (NC * r + c), bits);
            }
        }
        sqlite3_bind_int(ins, 1, seq);
        sqlite3_bind_int64(ins, 2, steps[from]);
        sqlite3_bind_int64(ins, 3, steps[from + n - 1]);
        sqlite3_bind_double(ins, 4, data[NC * from]);
        sqlite3_bind_double(ins, 5, data[NC * (from + n - 1)]);
        sqlite3_bind_int(ins, 6, n);
        sqlite3_bind_blob(ins, 7, sb, 8 * n, SQLITE_TRANSIENT);
        sqlite3_bind_blob(ins, 8, db, 8 * n * NC, SQLITE_TRANSIENT);
        assert_int_equal(sqlite3_step(ins), SQLITE_DONE);
        sqlite3_reset(ins);
        free(sb);
        free(db);
    }
    sqlite3_finalize(ins);
    sqlite3_close(raw);

    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    assert_non_null(db);
    assert_int_equal(hc_store_schema_version(db, &err), hc_store_schema_latest());
    assert_true(hc_store_schema_latest() >= 3);
    assert_int_equal(tsc_sql_int(d.db, "SELECT count(*) FROM chunk_meta"), 0);
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(db, 1, 0, -INFINITY, INFINITY, 0, &rows,
                                        &err), HC_OK);
    assert_int_equal(rows.nrows, OLD);
    assert_memory_equal(rows.data, data, (size_t)OLD * NC * sizeof *data);
    hc_store_rows_clear(&rows);

    /* Append compressed rows after the old ones; both read as one stream,
     * by cursor, by window and decimated. */
    hc_store_chunk c = {0, NC, NEW, steps + OLD, data + NC * OLD};
    assert_int_equal(hc_store_append(db, 1, &c, 1, NULL, &err), HC_OK);
    assert_int_equal(tsc_sql_int(d.db, "SELECT count(*) FROM chunk_meta"
                                       " WHERE format = 1"), 1);
    assert_int_equal(hc_store_rows_read(db, 1, 0, 4000, 6000, 0, &rows, &err),
                     HC_OK);
    assert_int_equal(rows.nrows, 2001);
    assert_memory_equal(rows.data, data + NC * 4000, 2001 * NC * sizeof *data);
    hc_store_rows_clear(&rows);
    hc_store_cursor *cur = hc_store_cursor_new(db, 1, 0, &err);
    assert_non_null(cur);
    for (int r = 0; r < ROWS; r++) {
        int64_t st;
        const double *row;
        size_t nc;
        assert_int_equal(hc_store_cursor_next(cur, &st, &row, &nc, &err), HC_OK);
        assert_non_null(row);
        assert_int_equal(st, steps[r]);
        assert_memory_equal(row, data + NC * r, NC * sizeof *row);
    }
    hc_store_cursor_free(cur);
    assert_int_equal(hc_store_rows_read(db, 1, 0, -INFINITY, INFINITY, 100,
                                        &rows, &err), HC_OK);
    assert_true(rows.decimated);
    assert_true(rows.nrows >= 50 && rows.nrows <= 100);
    bool spike = false;
    for (size_t i = 0; i < rows.nrows; i++)
        spike |= rows.data[NC * i] == 1234.0;
    assert_true(spike);
    hc_store_rows_clear(&rows);
    hc_store_close(db);
    tsc_dir_free(&d);
}

/* The extremes of key k (every value column when wide) over rows [a, b)
 * of data: finite values only, NONE when there is none. */
static bool key_extremes(const double *data, size_t nc, size_t a, size_t b,
                         size_t k, bool wide, double *lo, double *hi)
{
    bool any = false;
    for (size_t r = a; r < b; r++)
        for (size_t c = 1; c < nc; c++) {
            if (!wide && c != k + 1)
                continue;
            double v = data[r * nc + c];
            if (!isfinite(v))
                continue;
            if (!any || v < *lo)
                *lo = v;
            if (!any || v > *hi)
                *hi = v;
            any = true;
        }
    return any;
}

/* Check one decimated read of rows [0, n) of data against the promise:
 * count in [ceil(K/2), K]; bins partition the rows; every kept row is a
 * real row (bit for bit), in time order, once; every bin holds, among its
 * kept rows, each key's true minimum and maximum; a bin without a finite
 * value keeps its first row. */
static void check_promise(const hc_store_rows *rows, const double *all,
                          size_t first, size_t n, size_t K)
{
    const double *data = all + first * rows->ncols;
    size_t nc = rows->ncols;
    if (n <= K) {
        assert_false(rows->decimated);
        assert_int_equal(rows->nrows, n);
        return;
    }
    assert_true(rows->decimated);
    if (rows->nrows < (K + 1) / 2 || rows->nrows > K)
        fail_msg("%zu rows, max_points %zu: %zu points kept", n, K,
                 rows->nrows);
    assert_true(rows->nbins >= 1);
    assert_int_equal(rows->bin_first[0], 0);
    for (size_t b = 1; b < rows->nbins; b++)
        assert_true(rows->bin_first[b] > rows->bin_first[b - 1]);
    /* Row numbers of the kept rows: t_us = row number in these data. */
    size_t *idx = malloc(rows->nrows * sizeof *idx);
    for (size_t i = 0; i < rows->nrows; i++) {
        double t = rows->data[i * nc] - (double)first;
        assert_true(t >= 0 && t < (double)n && t == floor(t));
        idx[i] = (size_t)t;
        assert_memory_equal(rows->data + i * nc, data + idx[i] * nc,
                            nc * sizeof(double));
        if (i)
            assert_true(idx[i] > idx[i - 1]);
    }
    size_t nkeys = rows->wide ? 1 : nc - 1;
    size_t i = 0;
    for (size_t b = 0; b < rows->nbins; b++) {
        size_t a = rows->bin_first[b];
        size_t e = b + 1 < rows->nbins ? rows->bin_first[b + 1] : n;
        size_t i0 = i;
        while (i < rows->nrows && idx[i] < e)
            i++;
        assert_true(i > i0);    /* every bin keeps a row */
        bool any_finite = false;
        for (size_t k = 0; k < nkeys; k++) {
            double lo = 0, hi = 0;
            if (!key_extremes(data, nc, a, e, k, rows->wide, &lo, &hi))
                continue;
            any_finite = true;
            bool saw_lo = false, saw_hi = false;
            for (size_t j = i0; j < i; j++)
                for (size_t c = 1; c < nc; c++) {
                    if (!rows->wide && c != k + 1)
                        continue;
                    saw_lo |= rows->data[j * nc + c] == lo;
                    saw_hi |= rows->data[j * nc + c] == hi;
                }
            if (!saw_lo || !saw_hi)
                fail_msg("%zu rows, K %zu: bin %zu [%zu, %zu) lost key %zu's "
                         "%s", n, K, b, a, e, k, saw_lo ? "maximum" : "minimum");
        }
        if (!any_finite)
            assert_int_equal(idx[i0], a);
    }
    free(idx);
}

/* Rows of a series-like stream: a smooth oscillation, a monotone
 * cumulative sum, small integer counts, rare spikes, a constant stretch
 * and a stretch without any finite value. */
static void fill_like_series(double *data, size_t n, size_t nc, uint64_t seed)
{
    double acc = 0;
    for (size_t r = 0; r < n; r++) {
        double *row = data + r * nc;
        row[0] = (double)r;
        for (size_t c = 1; c < nc; c++) {
            double v;
            switch (c % 4) {
            case 0: v = sin(1e-3 * (double)r * (double)c) * 1e-5; break;
            case 1: acc += uniform(&seed); v = acc; break;
            case 2: v = (double)(next_u64(&seed) % 5); break;
            default: v = uniform(&seed) < 1e-3 ? 1e3 * uniform(&seed)
                                                : uniform(&seed); break;
            }
            if (r >= n / 3 && r < n / 3 + n / 20)
                v = 7.0;          /* constant: ties, the earliest wins */
            if (r >= n / 2 && r < n / 2 + n / 50 + 1)
                v = NAN;          /* nothing finite */
            row[c] = v;
        }
    }
}

/* Store data in chunks of irregular sizes, as a run with checkpoints
 * writes them (a few rows at a checkpoint, full chunks between). */
static void store_irregular(fixture *f, int stream, const double *data,
                            size_t n, size_t nc)
{
    hc_error err;
    int64_t *steps = malloc(n * sizeof *steps);
    for (size_t r = 0; r < n; r++)
        steps[r] = 3 * (int64_t)r;
    size_t sizes[] = {4096, 37, 4096, 1, 2500, 4096, 300};
    size_t at = 0;
    for (size_t k = 0; at < n; k++) {
        size_t m = sizes[k % (sizeof sizes / sizeof sizes[0])];
        if (m > n - at)
            m = n - at;
        hc_store_chunk c = {stream, nc, m, steps + at, data + at * nc};
        assert_int_equal(hc_store_append(f->db, f->job, &c, 1, NULL, &err),
                         HC_OK);
        at += m;
    }
    free(steps);
}

static void test_decimation_keeps_its_promise(void **state)
{
    fixture *f = *state;
    hc_error err;
    /* The series' 12 columns, and a 4-column stream. */
    static const char *const series[] = {"t_us", "c1", "c2", "c3", "c4", "c5",
                                         "c6", "c7", "c8", "c9", "c10", "c11"};
    static const size_t widths[] = {12, 4};
    static const size_t counts[] = {3, 5, 17, 100, 1000, 5001, 30000, 200000};
    static const size_t Ks[] = {2, 3, 4, 5, 7, 10, 22, 23, 44, 45, 50, 100,
                                678, 2000, 4999};
    for (size_t w = 0; w < 2; w++) {
        size_t nc = widths[w];
        size_t n_max = counts[sizeof counts / sizeof counts[0] - 1];
        double *data = malloc(n_max * nc * sizeof *data);
        for (size_t ci = 0; ci < sizeof counts / sizeof counts[0]; ci++) {
            size_t n = counts[ci];
            /* A fresh job per row count. */
            int64_t job;
            assert_int_equal(hc_store_job_insert(f->db, f->alice.id, "d", "{}",
                                                 TSC_HASH, true, 1, &job, &err),
                             HC_OK);
            f->job = job;
            assert_int_equal(hc_store_stream_declare(f->db, job, 0, series, nc,
                                                     &err), HC_OK);
            fill_like_series(data, n, nc, 0x1234567u + n);
            store_irregular(f, 0, data, n, nc);
            for (size_t ki = 0; ki < sizeof Ks / sizeof Ks[0]; ki++) {
                size_t K = Ks[ki];
                hc_store_rows rows;
                assert_int_equal(hc_store_rows_read(f->db, job, 0, -INFINITY,
                                                    INFINITY, K, &rows, &err),
                                 HC_OK);
                check_promise(&rows, data, 0, n, K);
                /* Per-column keys whenever K leaves room for them: with
                 * K >= 4 keys a split can never overshoot (decimate.h). */
                if (rows.decimated && K >= 4 * (nc - 1))
                    assert_false(rows.wide);
                hc_store_rows_clear(&rows);
            }
        }
        free(data);
    }
}

/* The case: 5001 rows, max_points = 2000 gave 678 points. */
static void test_decimation_5001_rows_2000_points(void **state)
{
    fixture *f = *state;
    hc_error err;
    static const char *const cols[] = {"t_us", "k", "p", "e", "v", "g", "cg",
                                       "cw", "fl", "fr", "il", "ir"};
    enum { N = 5001, NC = 12 };
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, cols, NC, &err),
                     HC_OK);
    static double data[N * NC];
    fill_like_series(data, N, NC, 42);
    store_irregular(f, 0, data, N, NC);
    size_t Ks[] = {2000, 100};
    for (int k = 0; k < 2; k++) {
        hc_store_rows rows;
        assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY,
                                            Ks[k], &rows, &err), HC_OK);
        check_promise(&rows, data, 0, N, Ks[k]);
        assert_false(rows.wide);
        hc_store_rows_clear(&rows);
    }
    /* max_points = 1 is refused, naming the minimum. */
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY, 1,
                                        &rows, &err), HC_EINVAL);
    assert_string_equal(err.field, "max_points");
    assert_non_null(strstr(err.message, "minimum of 2"));
}

/* A wide stream (more columns than a per-column summary takes) keeps the
 * promise in both modes, and a window cut inside chunks too. */
static void test_decimation_wide_and_windows(void **state)
{
    fixture *f = *state;
    hc_error err;
    enum { NC = 101, N = 20000 };
    assert_int_equal(tsc_declare_wide(f->db, f->job, 1, NC), HC_OK);
    double *data = malloc((size_t)N * NC * sizeof *data);
    fill_like_series(data, N, NC, 7);
    store_irregular(f, 1, data, N, NC);
    size_t Ks[] = {2, 9, 100, 202, 1000, 4000};
    for (size_t k = 0; k < sizeof Ks / sizeof Ks[0]; k++) {
        hc_store_rows rows;
        assert_int_equal(hc_store_rows_read(f->db, f->job, 1, -INFINITY, INFINITY,
                                            Ks[k], &rows, &err), HC_OK);
        check_promise(&rows, data, 0, N, Ks[k]);
        hc_store_rows_clear(&rows);
        /* A window [1234.5, 15000.25]: rows 1235..15000, numbered from 0. */
        assert_int_equal(hc_store_rows_read(f->db, f->job, 1, 1234.5, 15000.25,
                                            Ks[k], &rows, &err), HC_OK);
        assert_int_equal(rows.total_rows, 15000 - 1235 + 1);
        check_promise(&rows, data, 1235, rows.total_rows, Ks[k]);
        hc_store_rows_clear(&rows);
    }
    free(data);
}

/* The stored bytes of a job (the accounting triggers' figure) against the
 * bytes of its rows, fine and coarse summaries included. */
static void check_stored_bytes(const char *db, int64_t job)
{
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT stored_bytes FROM jobs WHERE id = %lld",
             (long long)job);
    int64_t counted = tsc_sql_int(db, sql);
    snprintf(sql, sizeof sql,
             "SELECT (SELECT sum(length(steps) + length(data)) FROM chunks"
             " WHERE job_id = %lld) + (SELECT coalesce(sum(coalesce("
             "length(m.summary), 0) + coalesce(length(m.coarse), 0)), 0)"
             " FROM chunk_meta m JOIN chunks c ON c.id = m.chunk_id"
             " WHERE c.job_id = %lld)", (long long)job, (long long)job);
    assert_int_equal(counted, tsc_sql_int(db, sql));
}

/* Long windows are decimated from the chunks' coarse summaries (whole
 * chunks as the smallest bins, migration 9), and keep the same promise,
 * checked against the raw rows; chunks without a coarse summary (written
 * before migration 9) make the read take the fine summaries, with the same
 * promise. */
static void test_decimation_from_coarse_summaries(void **state)
{
    fixture *f = *state;
    hc_error err;
    static const char *const cols[] = {"t_us", "c1", "c2", "c3", "c4", "c5",
                                       "c6", "c7", "c8", "c9", "c10", "c11"};
    enum { NC = 12, N = 120000 };
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, cols, NC, &err),
                     HC_OK);
    double *data = malloc((size_t)N * NC * sizeof *data);
    fill_like_series(data, N, NC, 99);
    store_irregular(f, 0, data, N, NC);
    int64_t nchunks = tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks");
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunk_meta"
                                          " WHERE coarse IS NOT NULL"),
                     nchunks);
    check_stored_bytes(f->d.db, f->job);
    /* 55 chunks of 11 keys: whole chunks suffice up to K = 605. */
    size_t Ks[] = {22, 23, 100, 301, 600};
    for (size_t k = 0; k < sizeof Ks / sizeof Ks[0]; k++) {
        hc_store_rows rows;
        assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY,
                                            INFINITY, Ks[k], &rows, &err),
                         HC_OK);
        check_promise(&rows, data, 0, N, Ks[k]);
        if (!rows.coarse || rows.wide)
            fail_msg("K %zu: not decimated from the coarse summaries", Ks[k]);
        hc_store_rows_clear(&rows);
        /* A window cut inside chunks: rows 1235..100000. */
        assert_int_equal(hc_store_rows_read(f->db, f->job, 0, 1234.5,
                                            100000.25, Ks[k], &rows, &err),
                         HC_OK);
        assert_int_equal(rows.total_rows, 100000 - 1235 + 1);
        check_promise(&rows, data, 1235, rows.total_rows, Ks[k]);
        /* Its 44 chunks inside: whole chunks are tried up to K = 484. */
        if (Ks[k] <= 301 && !rows.coarse)
            fail_msg("window, K %zu: not decimated from the coarse "
                     "summaries", Ks[k]);
        hc_store_rows_clear(&rows);
    }
    /* More points than whole chunks can give: the fine summaries. */
    hc_store_rows rows;
    assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY, INFINITY,
                                        2000, &rows, &err), HC_OK);
    check_promise(&rows, data, 0, N, 2000);
    assert_false(rows.coarse);
    hc_store_rows_clear(&rows);

    /* Every third chunk as written before migration 9: no coarse summary.
     * The accounting follows the update; reads take the fine summaries. */
    sqlite3 *raw = NULL;
    assert_int_equal(sqlite3_open(f->d.db, &raw), SQLITE_OK);
    sqlite3_busy_timeout(raw, 10000);
    exec_ok(raw, "UPDATE chunk_meta SET coarse = NULL WHERE chunk_id IN"
                 " (SELECT id FROM chunks WHERE seq % 3 = 0)");
    sqlite3_close(raw);
    check_stored_bytes(f->d.db, f->job);
    for (size_t k = 0; k < sizeof Ks / sizeof Ks[0]; k++) {
        assert_int_equal(hc_store_rows_read(f->db, f->job, 0, -INFINITY,
                                            INFINITY, Ks[k], &rows, &err),
                         HC_OK);
        check_promise(&rows, data, 0, N, Ks[k]);
        assert_false(rows.coarse);
        hc_store_rows_clear(&rows);
    }
    free(data);
}

/* A reader's snapshot outlives a deletion: a download that started before
 * its job's rows were deleted (another connection, as DELETE /v1/jobs/{id}
 * or a resume's truncation does it) still gets every row it counted, in
 * both passes of a JSON reply; a reader opened after the deletion sees
 * none. */
static void test_reader_snapshot_survives_deletion(void **state)
{
    fixture *f = *state;
    hc_error err;
    static const char *const cols[] = {"t_us", "a"};
    assert_int_equal(hc_store_stream_declare(f->db, f->job, 0, cols, 2, &err),
                     HC_OK);
    enum { N = 20000 };
    static double data[2 * N];
    for (int r = 0; r < N; r++) {
        data[2 * r] = r;
        data[2 * r + 1] = cos(r);
    }
    store_irregular(f, 0, data, N, 2);
    hc_store_reader *rd = hc_store_reader_open(f->db, f->job, 0, -INFINITY,
                                               INFINITY, 0, false, &err);
    assert_non_null(rd);
    const double *v;
    size_t n, got = 0;
    assert_int_equal(hc_store_reader_column(rd, 0, &v, &n, &err), HC_OK);
    assert_true(n > 0 && n < N);
    got += n;

    /* Another connection deletes every chunk of the job. */
    hc_store *other = hc_store_open(f->d.db, &err);
    assert_non_null(other);
    assert_int_equal(hc_store_truncate(other, f->job, -1, &err), HC_OK);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks"), 0);

    for (;;) {
        assert_int_equal(hc_store_reader_column(rd, 0, &v, &n, &err), HC_OK);
        if (n == 0)
            break;
        for (size_t i = 0; i < n; i++)
            assert_true(v[i] == (double)(got + i));
        got += n;
    }
    assert_int_equal(got, N);
    got = 0;
    for (;;) {
        assert_int_equal(hc_store_reader_column(rd, 1, &v, &n, &err), HC_OK);
        if (n == 0)
            break;
        assert_memory_equal(&v[0], &data[2 * got + 1], 8);
        got += n;
    }
    assert_int_equal(got, N);
    hc_store_reader_close(rd);

    hc_store_reader *after = hc_store_reader_open(other, f->job, 0, -INFINITY,
                                                  INFINITY, 0, false, &err);
    assert_non_null(after);
    assert_int_equal(hc_store_reader_info(after)->total_rows, 0);
    hc_store_reader_close(after);
    hc_store_close(other);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_compressed_roundtrip_every_bit,
                                        tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test(test_old_format_reads_after_migration),
        cmocka_unit_test_setup_teardown(test_decimation_keeps_its_promise,
                                        tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_decimation_5001_rows_2000_points,
                                        tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_decimation_from_coarse_summaries,
                                        tsc_setup_users_job, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_decimation_wide_and_windows, tsc_setup_users_job,
                                        tsc_teardown),
        cmocka_unit_test_setup_teardown(test_reader_snapshot_survives_deletion,
                                        tsc_setup_users_job, tsc_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
