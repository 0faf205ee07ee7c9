/* Benchmark of the daemon's SQLite store: what synchronous = FULL costs
 * (the store's setting) against NORMAL, for job-state transactions and for
 * chunk appends; a checkpoint transaction; a decimated read of a
 * million-row series; and a job read as GET /v1/jobs/{id} does it.
 * Prints figures only; run with `meson test --benchmark --suite store`.
 * Usage: store_bench [DIR]  (default $TMPDIR or /tmp; the file is removed) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "store/store.h"
#include "store/store_internal.h"

static const char HASH[] =
    "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

/* CPU time of this thread, in seconds. */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const hc_error *err)
{
    fprintf(stderr, "store_bench: %s: %s\n", what, err ? err->message : "");
    exit(1);
}

static void remove_db(const char *path)
{
    const char *suffix[] = {"", "-wal", "-shm"};
    for (int i = 0; i < 3; i++) {
        char p[600];
        snprintf(p, sizeof p, "%s%s", path, suffix[i]);
        unlink(p);
    }
}

/* Insert, start and finish `jobs` jobs: 3 durable transactions each. */
static double bench_states(hc_store *db, int64_t owner, int jobs)
{
    hc_error err;
    double t0 = hc__now_monotonic();
    for (int i = 0; i < jobs; i++) {
        int64_t id;
        if (hc_store_job_insert(db, owner, "b", "{}", HASH, false, 1, &id, &err)
            || hc_store_job_start(db, id, &err)
            || hc_store_job_finish(db, id, HC_JOB_CANCELLED, NULL, 0, NULL, NULL,
                                   &err))
            die("state transition", &err);
    }
    return (hc__now_monotonic() - t0) / (3.0 * jobs);
}

/* Append `chunks` series chunks of 4096 rows x 12 columns to job id. */
static double bench_chunks(hc_store *db, int64_t id, int chunks, int64_t *step)
{
    enum { ROWS = 4096, NC = 12 };
    static int64_t steps[ROWS];
    static double data[ROWS * NC];
    hc_error err;
    double t0 = hc__now_monotonic();
    for (int c = 0; c < chunks; c++) {
        for (int r = 0; r < ROWS; r++) {
            steps[r] = *step;
            data[r * NC] = (double)*step;
            for (int k = 1; k < NC; k++)
                data[r * NC + k] = sin(0.001 * (double)*step * k);
            (*step)++;
        }
        hc_store_chunk ch = {0, NC, ROWS, steps, data};
        if (hc_store_append(db, id, &ch, 1, NULL, &err))
            die("append", &err);
    }
    return (hc__now_monotonic() - t0) / chunks;
}

static void set_sync(hc_store *db, const char *mode)
{
    char sql[64];
    snprintf(sql, sizeof sql, "PRAGMA synchronous = %s", mode);
    if (sqlite3_exec(db->db, sql, NULL, NULL, NULL) != SQLITE_OK)
        die("pragma", NULL);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : getenv("TMPDIR");
    if (!dir || !*dir)
        dir = "/tmp";
    char path[512];
    snprintf(path, sizeof path, "%s/hc_store_bench_%ld.db", dir, (long)getpid());
    remove_db(path);
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    if (!db)
        die("open", &err);
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    if (hc_store_user_add(db, "bench", false, token, &u, &err))
        die("user", &err);
    int64_t job;
    if (hc_store_job_insert(db, u.id, "series", "{}", HASH, false, 1, &job, &err))
        die("job", &err);
    size_t nser;
    const char *cols[12] = {"t_us", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8",
                            "c9", "c10", "c11"};
    nser = 12;
    if (hc_store_stream_declare(db, job, 0, cols, nser, &err))
        die("declare", &err);

    printf("store benchmark on %s (SQLite %s, WAL)\n", path, sqlite3_libversion());
    int64_t step = 0;
    const char *modes[] = {"FULL", "NORMAL"};
    for (int m = 0; m < 2; m++) {
        set_sync(db, modes[m]);
        double st = bench_states(db, u.id, 100);
        double ch = bench_chunks(db, job, 60, &step);
        printf("synchronous=%-6s  state transaction %7.3f ms   4096x12 chunk append "
               "%7.3f ms (%5.2f M rows/s)\n", modes[m], st * 1e3, ch * 1e3,
               4096 / ch / 1e6);
    }
    set_sync(db, "FULL");

    /* A checkpoint with its pending rows, as a running job writes it. */
    int ns[] = {38, 10000, 100000};
    for (int i = 0; i < 3; i++) {
        size_t size = 64 + 16 * (size_t)ns[i];
        unsigned char *ck = calloc(1, size);
        int64_t steps[100];
        double data[1200];
        for (int r = 0; r < 100; r++) {
            steps[r] = step;
            data[12 * r] = (double)step++;
            for (int k = 1; k < 12; k++)
                data[12 * r + k] = k;
        }
        hc_store_chunk ch = {0, 12, 100, steps, data};
        hc_store_checkpoint cp = {step, ck, size, NULL};
        double t0 = hc__now_monotonic();
        for (int k = 0; k < 5; k++) {
            cp.step = steps[99];
            if (hc_store_append(db, job, &ch, 1, &cp, &err))
                die("checkpoint", &err);
            for (int r = 0; r < 100; r++) {
                steps[r] = step;
                data[12 * r] = (double)step++;
            }
        }
        printf("checkpoint of n = %6d grains (%7zu bytes) + 100 rows: %7.3f ms\n",
               ns[i], size, (hc__now_monotonic() - t0) / 5 * 1e3);
        free(ck);
    }

    /* Fill the series to a million rows and read it back decimated. */
    while (step < 1000000)
        bench_chunks(db, job, 1, &step);
    hc_store_rows rows;
    /* The fastest of ten: the figure of an unloaded moment. */
    double t_dec = INFINITY, c_dec = INFINITY;
    size_t total = 0, points = 0;
    for (int rep = 0; rep < 10; rep++) {
        double c = cpu_s();
        double t = hc__now_monotonic();
        if (hc_store_rows_read(db, job, 0, -INFINITY, INFINITY, 2000, &rows,
                               &err))
            die("read", &err);
        t = hc__now_monotonic() - t;
        c = cpu_s() - c;
        t_dec = t < t_dec ? t : t_dec;
        c_dec = c < c_dec ? c : c_dec;
        total = rows.total_rows;
        points = rows.nrows;
        hc_store_rows_clear(&rows);
    }
    printf("decimated read of %zu rows to %zu points: %.1f ms wall, %.1f ms "
           "CPU (fastest of 10; the CPU time is what a loaded machine does "
           "not inflate)\n", total, points, t_dec * 1e3, c_dec * 1e3);
    double t0 = hc__now_monotonic();
    if (hc_store_rows_read(db, job, 0, 100000, 110000, 2000, &rows, &err))
        die("read", &err);
    printf("decimated read of a %zu-row window to %zu points: %.2f ms\n",
           rows.total_rows, rows.nrows, (hc__now_monotonic() - t0) * 1e3);
    hc_store_rows_clear(&rows);

    /* GET /v1/jobs/{id}: one job read with its spec. */
    int reps = 20000;
    t0 = hc__now_monotonic();
    for (int i = 0; i < reps; i++) {
        hc_job j;
        if (hc_store_job_get(db, job, true, &j, &err))
            die("get", &err);
        hc_job_clear(&j);
    }
    printf("hc_store_job_get: %.2f us per call (one connection)\n",
           (hc__now_monotonic() - t0) / reps * 1e6);
    t0 = hc__now_monotonic();
    for (int i = 0; i < reps; i++) {
        hc_user who;
        if (hc_store_authenticate(db, token, &who, &err))
            die("auth", &err);
    }
    printf("hc_store_authenticate: %.2f us per call\n", (hc__now_monotonic() - t0) / reps * 1e6);
    hc_store_close(db);
    remove_db(path);
    return 0;
}
