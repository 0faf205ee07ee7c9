/* Injected faults, SQLite-style: the N-th read, write or sync of the
 * database files fails (SQLITE_IOERR_* or SQLITE_FULL, once or from then
 * on), or the N-th allocation of SQLite or jansson does, for every N along
 * a job's life (submit, run, checkpoints, finish), along a sweep submission
 * through the real HTTP handler, and over the spec parser.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * After each fault, on the database reopened without faults:
 *   - PRAGMA integrity_check is "ok";
 *   - what was stored before the fault is intact: the user, and a job that
 *     had succeeded before (state, results text, every series row);
 *   - every job is, or after one restart of the pool becomes, final:
 *     succeeded with exactly the rows of an undisturbed run of the same
 *     spec (as many rows, the last one bit for bit: runs are
 *     deterministic), or failed with a message;
 *   - a refused submission said why, and left no job behind it that does
 *     not finish;
 *   - a sweep is stored whole (every run with its job or its refusal) or
 *     not at all, and a refused one said why.
 * N runs from 1 to the number of calls an undisturbed life makes (counted
 * first) with a stride, 8 positions per kind and mode by default so that
 * the file takes well under a minute on a quiet machine; HC_FAULT_POSITIONS
 * sets the number, 0 every N.  The pool's checkpoints are by wall time, so the calls' order
 * differs a little between runs; N still sweeps the whole life.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <curl/curl.h>
#include <jansson.h>
#include <sqlite3.h>

#include "common/clock.h"
#include "fault_vfs.h"
#include "hc_config.h"
#include "hc_test_util.h"
#include "test_jobs_common.h"
#include "http/http_server.h"
#include "jobs/jobs.h"
#include "json/spec_json.h"
#include "store/store.h"
#include "store/sweeps.h"

/* Fault positions per kind and mode: at most this many, evenly strided
 * over the life's calls (fewer under the sanitizers, which make each life
 * 3-10x slower); HC_FAULT_POSITIONS=N in the environment changes it, 0
 * tries every single N (the long run: tens of minutes). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FX_DEFAULT_POSITIONS 3
#else
#define FX_DEFAULT_POSITIONS 8
#endif

static long stride_for(long total)
{
    const char *e = getenv("HC_FAULT_POSITIONS");
    long max = e ? atol(e) : FX_DEFAULT_POSITIONS;
    if (max <= 0)
        return 1;
    return (total + max - 1) / max;
}

typedef struct fx {
    char dir[64];
    char base[128];             /* the database before any fault */
    char path[128];             /* this iteration's copy */
    int64_t job_a;              /* succeeded before any fault */
    char *results_a;
    size_t rows_a;
    /* Undisturbed runs by canonical spec hash: row count and last row. */
    struct ref {
        char hash[65];
        size_t rows, ncols;
        double *last;
    } refs[8];
    size_t nrefs;
    long calls;                 /* calls of the armed kind until disarmed */
} fx;

/* Outcomes of one kind's sweep over N, for the printed summary. */
typedef struct tally {
    int positions, injected, refused, failed, succeeded, resumed;
    char sample[160];           /* one failed job's message */
} tally;

/* Job B: 5 steel grains for 1500 µs (≈ 7e5 steps, a few ms), series
 * every 1 µs, so it writes chunks at several checkpoints. */
static hc_spec *spec_b(void)
{
    hc_spec *s = hct_spec(5, "stainless_steel", 1500, 0, 0);
    snprintf(s->name, sizeof s->name, "fault job");
    s->cache = false;
    return s;
}

static hc_pool *pool_on(const char *path)
{
    hc_pool_config cfg;
    hc_pool_config_init(&cfg);
    cfg.db_path = path;
    cfg.workers = 1;
    cfg.checkpoint_every_s = 0.001;     /* a checkpoint at every progress call */
    cfg.progress_hz = 200;
    hc_error err;
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!pool)
        fail_msg("hc_pool_new(%s): %s", path, err.message);
    return pool;
}

static hc_store *open_db(const char *path)
{
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    if (!db)
        fail_msg("hc_store_open(%s): %s", path, err.message);
    return db;
}

static size_t series_rows(hc_store *db, int64_t id, double **last, size_t *ncols)
{
    hc_store_rows rows;
    hc_error err;
    if (hc_store_rows_read(db, id, HC_STORE_STREAM_SERIES, -INFINITY, INFINITY,
                           0, &rows, &err) != HC_OK)
        fail_msg("series of job %lld: %s", (long long)id, err.message);
    size_t n = rows.nrows;
    if (last) {
        *ncols = rows.ncols;
        *last = malloc(rows.ncols * sizeof **last);
        memcpy(*last, rows.data + (n - 1) * rows.ncols, rows.ncols * sizeof **last);
    }
    hc_store_rows_clear(&rows);
    return n;
}

static void remove_db(const char *path)
{
    char p[512];
    unlink(path);
    snprintf(p, sizeof p, "%s-wal", path);
    unlink(p);
    snprintf(p, sizeof p, "%s-shm", path);
    unlink(p);
}

static void copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0)
        assert_int_equal(fwrite(buf, 1, n, b), n);
    fclose(a);
    assert_int_equal(fclose(b), 0);
}

/* Run job B on a fresh database at path to completion; the user "alice". */
static int64_t run_b(const char *path, hc_store *db)
{
    hc_user alice;
    hc_error err;
    if (hc_store_user_get(db, "alice", &alice, &err) != HC_OK)
        fail_msg("alice: %s", err.message);
    hc_pool *pool = pool_on(path);
    hc_spec *s = spec_b();
    int64_t id = 0;
    if (hc_pool_submit(pool, db, &alice, s, &id, &err) != HC_OK)
        fail_msg("submit: %s", err.message);
    assert_int_equal(tj_wait_final(db, id, 60), HC_JOB_SUCCEEDED);
    hc_pool_free(pool);
    free(s);
    return id;
}

static int group_setup(void **state)
{
    fx *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "/tmp/hc-fault-XXXXXX");
    if (!mkdtemp(f->dir))
        return -1;
    snprintf(f->base, sizeof f->base, "%s/base.db", f->dir);
    snprintf(f->path, sizeof f->path, "%s/it.db", f->dir);
    hc_error err;
    hc_store *db = open_db(f->base);
    char token[HC_TOKEN_HEX_LEN + 1];
    if (hc_store_user_add(db, "alice", true, token, NULL, &err) != HC_OK)
        fail_msg("user: %s", err.message);
    f->job_a = run_b(f->base, db);
    if (hc_store_results_get(db, f->job_a, &f->results_a, &err) != HC_OK)
        fail_msg("results: %s", err.message);
    /* Job A has job B's spec: B's undisturbed rows are A's. */
    struct ref *r = &f->refs[f->nrefs++];
    r->rows = f->rows_a = series_rows(db, f->job_a, &r->last, &r->ncols);
    hc_job a;
    assert_int_equal(hc_store_job_get(db, f->job_a, false, &a, &err), HC_OK);
    memcpy(r->hash, a.spec_hash, sizeof r->hash);
    hc_job_clear(&a);
    hc_store_close(db);     /* the last connection: WAL folded into base.db */
    *state = f;
    return 0;
}

static int group_teardown(void **state)
{
    fx *f = *state;
    remove_db(f->base);
    remove_db(f->path);
    rmdir(f->dir);
    free(f->results_a);
    for (size_t i = 0; i < f->nrefs; i++)
        free(f->refs[i].last);
    free(f);
    return 0;
}

/* integrity_check through a plain connection (no store code involved). */
static void assert_integrity(const char *path)
{
    sqlite3 *db = NULL;
    assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE, NULL),
                     SQLITE_OK);
    sqlite3_stmt *st = NULL;
    assert_int_equal(sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st,
                                        NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    const char *r = (const char *)sqlite3_column_text(st, 0);
    if (!r || strcmp(r, "ok") != 0)
        fail_msg("integrity_check of %s: %s", path, r ? r : "(null)");
    sqlite3_finalize(st);
    sqlite3_close(db);
}

/* The undisturbed run of job id's spec: found by its canonical hash, or
 * made now (its stored spec run again on a fresh database, no fault
 * armed). */
static const struct ref *ref_for(fx *f, hc_store *db, int64_t id)
{
    hc_job job;
    hc_error err;
    assert_int_equal(hc_store_job_get(db, id, true, &job, &err), HC_OK);
    for (size_t i = 0; i < f->nrefs; i++)
        if (strcmp(f->refs[i].hash, job.spec_hash) == 0) {
            hc_job_clear(&job);
            return &f->refs[i];
        }
    assert_true(f->nrefs < sizeof f->refs / sizeof f->refs[0]);
    hc_spec *s = malloc(sizeof *s);
    if (hc_spec_from_text(job.spec_json, strlen(job.spec_json), s, &err) != HC_OK)
        fail_msg("stored spec of job %lld: %s", (long long)id, err.message);
    char path[160];
    snprintf(path, sizeof path, "%s/ref.db", f->dir);
    remove_db(path);
    hc_store *rdb = open_db(path);
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_user alice;
    assert_int_equal(hc_store_user_add(rdb, "alice", true, token, &alice, &err), HC_OK);
    hc_pool *pool = pool_on(path);
    int64_t rid = 0;
    if (hc_pool_submit(pool, rdb, &alice, s, &rid, &err) != HC_OK)
        fail_msg("reference submit: %s", err.message);
    assert_int_equal(tj_wait_final(rdb, rid, 60), HC_JOB_SUCCEEDED);
    hc_pool_free(pool);
    struct ref *r = &f->refs[f->nrefs++];
    memcpy(r->hash, job.spec_hash, sizeof r->hash);
    r->rows = series_rows(rdb, rid, &r->last, &r->ncols);
    hc_store_close(rdb);
    remove_db(path);
    free(s);
    hc_job_clear(&job);
    return r;
}

/* A job other than A: final after at most one restart; succeeded with B's
 * exact rows, or failed with a message. */
static void check_job(fx *f, hc_store *db, int64_t id, bool *restarted,
                      tally *t)
{
    hc_job job;
    hc_error err;
    if (hc_store_job_get(db, id, false, &job, &err) != HC_OK)
        fail_msg("job %lld: %s", (long long)id, err.message);
    if (!hc_job_state_final((int)job.state)) {
        /* Left queued or running by the fault: a restart resumes it. */
        hc_job_clear(&job);
        hc_pool *pool = pool_on(f->path);
        int st = tj_wait_final(db, id, 60);
        hc_pool_free(pool);
        if (st < 0)
            fail_msg("job %lld did not finish after a restart", (long long)id);
        *restarted = true;
        if (hc_store_job_get(db, id, false, &job, &err) != HC_OK)
            fail_msg("job %lld: %s", (long long)id, err.message);
    }
    if (job.state == HC_JOB_SUCCEEDED) {
        double *last = NULL;
        size_t ncols = 0;
        size_t n = series_rows(db, id, &last, &ncols);
        const struct ref *r = ref_for(f, db, id);
        if (n != r->rows || ncols != r->ncols
            || memcmp(last, r->last, ncols * sizeof *last) != 0)
            fail_msg("job %lld succeeded with %zu rows (undisturbed: %zu) or "
                     "other bits", (long long)id, n, r->rows);
        free(last);
        if (*restarted)
            t->resumed++;
        else
            t->succeeded++;
    } else if (job.state == HC_JOB_FAILED) {
        if (!job.error || !job.error[0])
            fail_msg("job %lld failed without a message", (long long)id);
        if (!t->sample[0])
            snprintf(t->sample, sizeof t->sample, "%s", job.error);
        t->failed++;
    } else {
        fail_msg("job %lld ended %s", (long long)id, hc_job_state_name((int)job.state));
    }
    hc_job_clear(&job);
}

/* What was there before the fault still is: alice, job A and its rows. */
static void check_before(fx *f, hc_store *db)
{
    hc_user u;
    hc_error err;
    assert_int_equal(hc_store_user_get(db, "alice", &u, &err), HC_OK);
    hc_job a;
    assert_int_equal(hc_store_job_get(db, f->job_a, false, &a, &err), HC_OK);
    assert_int_equal(a.state, HC_JOB_SUCCEEDED);
    hc_job_clear(&a);
    char *res = NULL;
    assert_int_equal(hc_store_results_get(db, f->job_a, &res, &err), HC_OK);
    assert_string_equal(res, f->results_a);
    free(res);
    assert_int_equal(series_rows(db, f->job_a, NULL, NULL), f->rows_a);
}

/* Every job but A, checked; returns how many there were. */
static size_t check_other_jobs(fx *f, hc_store *db, tally *t, bool *restarted)
{
    hc_job_filter filter = {.owner_id = 0, .state = -1, .limit = 200};
    hc_job *jobs = NULL;
    size_t n = 0, others = 0;
    int64_t next;
    hc_error err;
    assert_int_equal(hc_store_job_list(db, &filter, &jobs, &n, &next, &err), HC_OK);
    for (size_t i = 0; i < n; i++) {
        if (jobs[i].id == f->job_a)
            continue;
        others++;
        check_job(f, db, jobs[i].id, restarted, t);
    }
    hc_job_list_free(jobs, n);
    return others;
}

/* ---- a job's life ---------------------------------------------------- */

/* One iteration: fault kind at position n during submit → finish of job B.
 * Returns the number of faults injected (0: n is past the life's end). */
static long job_life(fx *f, hcf_kind kind, long n, bool persistent, int rc,
                     tally *t)
{
    remove_db(f->path);
    copy_file(f->base, f->path);
    hc_store *db = open_db(f->path);
    hc_user alice;
    hc_error err;
    assert_int_equal(hc_store_user_get(db, "alice", &alice, &err), HC_OK);
    hc_pool *pool = pool_on(f->path);
    hc_spec *s = spec_b();
    hcf_arm(kind, n, persistent, rc);
    int64_t id = 0;
    int src = hc_pool_submit(pool, db, &alice, s, &id, &err);
    if (src == HC_OK) {
        hc_job_live live;
        double end = hc__now_monotonic() + 30;
        while (hc_pool_live(pool, id, &live) && hc__now_monotonic() < end)
            tj_sleep_ms(1);
    } else if (!err.message[0]) {
        fail_msg("%s fault %ld: submission refused without a message",
                 hcf_kind_name(kind), n);
    }
    long injected = hcf_injected();
    hcf_disarm();
    f->calls = hcf_count(kind);
    hc_pool_free(pool);
    hc_store_close(db);
    free(s);

    assert_integrity(f->path);
    db = open_db(f->path);
    check_before(f, db);
    bool restarted = false;
    size_t others = check_other_jobs(f, db, t, &restarted);
    if (src == HC_OK && others != 1)
        fail_msg("%s fault %ld: %zu jobs besides A after an accepted submit",
                 hcf_kind_name(kind), n, others);
    if (src != HC_OK) {
        t->refused++;
        if (others > 1)
            fail_msg("refused submit left %zu jobs", others);
    }
    hc_store_close(db);
    return injected;
}

/* Count one undisturbed life's calls of kind. */
static long life_calls(fx *f, hcf_kind kind, tally *t)
{
    (void)job_life(f, kind, 0, false, 0, t);
    return f->calls;
}

static void sweep_kind(fx *f, hcf_kind kind, bool persistent, int rc,
                       const char *rc_name)
{
    tally t = {0};
    long total = life_calls(f, kind, &t);
    memset(&t, 0, sizeof t);
    assert_true(total > 0);
    long stride = stride_for(total);
    double t0 = hc__now_monotonic();
    for (long n = 1; n <= total; n += stride) {
        double ti = hc__now_monotonic();
        long inj = job_life(f, kind, n, persistent, rc, &t);
        if (getenv("HC_FAULT_VERBOSE"))
            fprintf(stderr, "%s %ld/%ld: %ld injected, %.3f s\n",
                    hcf_kind_name(kind), n, total, inj, hc__now_monotonic() - ti);
        t.positions++;
        t.injected += inj > 0;
    }
    printf("# job life, %s %s %s: %ld calls, %d positions (stride %ld), "
           "%d faulted: %d refused at submit, %d failed, %d succeeded, "
           "%d resumed after a restart; %.1f s%s%s\n",
           hcf_kind_name(kind), rc_name, persistent ? "from N on" : "once",
           total, t.positions, stride, t.injected, t.refused, t.failed,
           t.succeeded, t.resumed, hc__now_monotonic() - t0, t.sample[0] ? "; e.g. " : "",
           t.sample);
    /* The faults really bit somewhere. */
    assert_true(t.injected > 0);
}

static void test_job_life_write_faults(void **state)
{
    sweep_kind(*state, HCF_WRITE, false, SQLITE_FULL, "SQLITE_FULL");
    sweep_kind(*state, HCF_WRITE, true, SQLITE_IOERR_WRITE, "SQLITE_IOERR_WRITE");
}

static void test_job_life_sync_faults(void **state)
{
    sweep_kind(*state, HCF_SYNC, false, 0, "SQLITE_IOERR_FSYNC");
    sweep_kind(*state, HCF_SYNC, true, 0, "SQLITE_IOERR_FSYNC");
}

static void test_job_life_read_faults(void **state)
{
    sweep_kind(*state, HCF_READ, false, 0, "SQLITE_IOERR_READ");
    sweep_kind(*state, HCF_READ, true, 0, "SQLITE_IOERR_READ");
}

static void test_job_life_sqlite_allocation_failures(void **state)
{
    sweep_kind(*state, HCF_SQLITE_MALLOC, false, 0, "NULL");
    sweep_kind(*state, HCF_SQLITE_MALLOC, true, 0, "NULL");
}

static void test_job_life_json_allocation_failures(void **state)
{
    sweep_kind(*state, HCF_JSON_MALLOC, false, 0, "NULL");
}

/* ---- a sweep submission through the real handler --------------------- */

/* Wait, without touching the database, until the pool holds no job. */
static void wait_pool_idle(hc_pool *pool, double timeout_s)
{
    double end = hc__now_monotonic() + timeout_s;
    while (hc__now_monotonic() < end) {
        hc_pool_stats st;
        hc_pool_stats_get(pool, &st);
        if (st.running == 0 && st.queued == 0)
            return;
        tj_sleep_ms(2);
    }
}

typedef struct body_buf {
    char data[65536];
    size_t len;
} body_buf;

static size_t on_body(char *p, size_t size, size_t nmemb, void *ud)
{
    body_buf *b = ud;
    size_t n = size * nmemb;
    size_t room = sizeof b->data - 1 - b->len;
    memcpy(b->data + b->len, p, n < room ? n : room);
    b->len += n < room ? n : room;
    b->data[b->len] = '\0';
    return n;
}

/* POST body to url with the token: the status (0 when no reply came),
 * the reply in *out, *complete whether it arrived whole (a streamed reply
 * cut by a fault after its status line is not). */
static long post(const char *url, const char *token, const char *body,
                 body_buf *out, bool *complete)
{
    CURL *c = curl_easy_init();
    char auth[128];
    snprintf(auth, sizeof auth, "Authorization: Bearer %s", token);
    struct curl_slist *h = curl_slist_append(NULL, auth);
    h = curl_slist_append(h, "Content-Type: application/json");
    out->len = 0;
    out->data[0] = '\0';
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, h);
    curl_easy_setopt(c, CURLOPT_POSTFIELDS, body);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_body);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, out);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 60L);
    long status = 0;
    *complete = curl_easy_perform(c) == CURLE_OK;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &status);
    curl_slist_free_all(h);
    curl_easy_cleanup(c);
    return status;
}

/* Two points of job B's chain, so that both runs store rows. */
static const char k_sweep[] =
    "{\"name\": \"fault sweep\", \"base\": {\"chain\": {\"n\": 5, \"material\": "
    "\"stainless_steel\"}, \"t_end_us\": 1500, \"cache\": false}, \"axes\": "
    "[{\"paths\": [\"walls.left.d_prefactor\", \"walls.right.d_prefactor\"], "
    "\"values\": [5, 19]}]}";
#define K_SWEEP_RUNS 2

/* How many rows of table the database at path holds (a plain
 * connection). */
static int64_t count_rows(const char *path, const char *table)
{
    sqlite3 *db = NULL;
    assert_int_equal(sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL),
                     SQLITE_OK);
    char sql[96];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM %s", table);
    sqlite3_stmt *st = NULL;
    assert_int_equal(sqlite3_prepare_v2(db, sql, -1, &st, NULL), SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    int64_t n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(db);
    return n;
}

/* One iteration: fault kind at position n during POST /v1/sweeps (and the
 * runs it queues).  The sweep is stored whole or not at all: a 201 (whole
 * or cut after its status line) means one sweep whose every run has its
 * job or its refusal; any other answer is an error that says why and
 * leaves no sweep and no job.  Returns the faults injected. */
static long sweep_submit(fx *f, hcf_kind kind, long n, bool persistent, int rc,
                         tally *t)
{
    remove_db(f->path);
    copy_file(f->base, f->path);
    int64_t jobs_before = count_rows(f->path, "jobs");
    hc_store *db = open_db(f->path);
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_error err;
    assert_int_equal(hc_store_token_new(db, "alice", token, &err), HC_OK);
    hc_pool *pool = pool_on(f->path);
    hc_http_config cfg = {.listen = "127.0.0.1:0", .db_path = f->path,
                          .pool = pool};
    hc_http_server *srv = hc_http_server_new(&cfg, &err);
    if (!srv)
        fail_msg("server: %s", err.message);
    char url[512];
    snprintf(url, sizeof url, "%s/v1/sweeps", hc_http_server_url(srv));
    body_buf reply;
    bool complete;
    hcf_arm(kind, n, persistent, rc);
    long status = post(url, token, k_sweep, &reply, &complete);
    wait_pool_idle(pool, 30);
    long injected = hcf_injected();
    hcf_disarm();
    f->calls = hcf_count(kind);
    hc_http_server_free(srv);
    hc_pool_free(pool);
    hc_store_close(db);

    /* No reply at all (0): an allocation failed where only closing the
     * connection was left; the sweep may or may not have been stored. */
    if (status != 201 && status != 0) {
        json_t *j = json_loads(reply.data, 0, NULL);
        const char *msg = json_string_value(
            json_object_get(json_object_get(j, "error"), "message"));
        if (status < 400 || !complete || !msg || !msg[0])
            fail_msg("%s fault %ld: POST /v1/sweeps answered %ld%s: %s",
                     hcf_kind_name(kind), n, status,
                     complete ? "" : " (cut)", reply.data);
        json_decref(j);
        t->refused++;
    }
    assert_integrity(f->path);
    int64_t sweeps = count_rows(f->path, "sweeps");
    if (sweeps == 0 &&
        (count_rows(f->path, "sweep_runs") != 0 ||
         count_rows(f->path, "jobs") != jobs_before))
        fail_msg("%s fault %ld: no sweep (POST answered %ld) but %lld runs, "
                 "%lld jobs (%lld before) stored", hcf_kind_name(kind), n,
                 status, (long long)count_rows(f->path, "sweep_runs"),
                 (long long)count_rows(f->path, "jobs"),
                 (long long)jobs_before);
    if ((status == 201 && sweeps != 1) || (status != 201 && status != 0 &&
                                           sweeps != 0) || sweeps > 1)
        fail_msg("%s fault %ld: POST answered %ld and %lld sweeps are stored",
                 hcf_kind_name(kind), n, status, (long long)sweeps);
    db = open_db(f->path);
    check_before(f, db);
    bool restarted = false;
    check_other_jobs(f, db, t, &restarted);
    /* The stored sweep: every run has its job or its refusal. */
    hc_sweep_row *rows = NULL;
    size_t nrows = 0;
    int64_t next;
    assert_int_equal(hc_store_sweep_list(db, 0, 200, 0, &rows, &nrows, &next, &err),
                     HC_OK);
    for (size_t i = 0; i < nrows; i++) {
        hc_sweep_run_row *runs = NULL;
        size_t nr = 0;
        assert_int_equal(hc_store_sweep_runs(db, rows[i].id, &runs, &nr, &err), HC_OK);
        assert_int_equal(nr, K_SWEEP_RUNS);
        for (size_t r = 0; r < nr; r++)
            if (runs[r].job_id == 0 && !(runs[r].error && runs[r].error[0]))
                fail_msg("%s fault %ld: sweep %lld run %zu has neither a job "
                         "nor a refusal (POST answered %ld)", hcf_kind_name(kind),
                         n, (long long)rows[i].id, r, status);
        hc_sweep_runs_free(runs, nr);
    }
    hc_sweep_list_free(rows, nrows);
    hc_store_close(db);
    return injected;
}

static void sweep_submit_kind(fx *f, hcf_kind kind, bool persistent, int rc,
                              const char *rc_name)
{
    tally t = {0};
    (void)sweep_submit(f, kind, 0, false, 0, &t);
    long total = f->calls;
    memset(&t, 0, sizeof t);
    assert_true(total > 0);
    long stride = stride_for(total);
    double t0 = hc__now_monotonic();
    for (long n = 1; n <= total; n += stride) {
        t.injected += sweep_submit(f, kind, n, persistent, rc, &t) > 0;
        t.positions++;
    }
    printf("# sweep submission, %s %s %s: %ld calls, %d positions (stride "
           "%ld), %d faulted: %d refused, runs %d failed, %d succeeded, %d "
           "resumed; %.1f s\n", hcf_kind_name(kind), rc_name,
           persistent ? "from N on" : "once", total, t.positions, stride,
           t.injected, t.refused, t.failed, t.succeeded, t.resumed,
           hc__now_monotonic() - t0);
    assert_true(t.injected > 0);
}

static void test_sweep_submission_io_faults(void **state)
{
    sweep_submit_kind(*state, HCF_WRITE, false, SQLITE_FULL, "SQLITE_FULL");
    sweep_submit_kind(*state, HCF_SYNC, false, 0, "SQLITE_IOERR_FSYNC");
    sweep_submit_kind(*state, HCF_READ, false, 0, "SQLITE_IOERR_READ");
    sweep_submit_kind(*state, HCF_READ, true, 0, "SQLITE_IOERR_READ");
}

static void test_sweep_submission_allocation_failures(void **state)
{
    sweep_submit_kind(*state, HCF_SQLITE_MALLOC, false, 0, "NULL");
    sweep_submit_kind(*state, HCF_JSON_MALLOC, false, 0, "NULL");
}

/* ---- the spec parser under an allocation countdown -------------------- */

/* Every jansson allocation of parsing every example spec fails in turn:
 * the parser returns an error with a message (never a crash, a leak under
 * ASan, or a half-filled spec reported as valid), and parses it once the
 * allocations succeed. */
static void test_spec_parser_allocation_countdown(void **state)
{
    (void)state;
    static const char *const files[] = {
        "steel-dw19-walls.json", "toy-n40-four-soft-grains.json",
        "steel-grains-rubber-walls.json"};
    hc_spec *s = malloc(sizeof *s);
    long positions = 0, refused = 0, recovered = 0;
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/examples/%s", HC_SOURCE_SCHEMA_DIR, files[i]);
        FILE *fp = fopen(path, "rb");
        assert_non_null(fp);
        char text[16384];
        size_t len = fread(text, 1, sizeof text, fp);
        fclose(fp);
        hc_error err;
        hcf_arm(HCF_JSON_MALLOC, 0, false, 0);
        assert_int_equal(hc_spec_from_text(text, len, s, &err), HC_OK);
        long total = hcf_count(HCF_JSON_MALLOC);
        char want[65];
        hc_spec_canonical_hash(s, want);
        assert_true(total > 0);
        for (long n = 1; n <= total; n++) {
            hcf_arm(HCF_JSON_MALLOC, n, false, 0);
            int rc = hc_spec_from_text(text, len, s, &err);
            hcf_disarm();
            if (hcf_injected() > 0 && rc != HC_OK) {
                assert_true(err.message[0] != '\0');
                refused++;
            } else if (hcf_injected() > 0) {
                /* jansson got over the failure (a table that could not
                 * grow): then the spec must be exactly the one parsed
                 * without faults, never a half-filled one. */
                char h[65];
                hc_spec_canonical_hash(s, h);
                assert_string_equal(h, want);
                recovered++;
            }
            positions++;
        }
        assert_int_equal(hc_spec_from_text(text, len, s, &err), HC_OK);
    }
    printf("# spec parser: %ld allocation positions failed in turn: %ld "
           "refused with a message, %ld got over it with the same spec\n",
           positions, refused, recovered);
    free(s);
}

int main(void)
{
    /* SQLite's allocator must be wrapped before its first use. */
    if (hcf_malloc_install() != SQLITE_OK || sqlite3_initialize() != SQLITE_OK
        || hcf_vfs_install() != SQLITE_OK) {
        fprintf(stderr, "cannot install the fault hooks\n");
        return 1;
    }
    hcf_json_alloc_install();
    curl_global_init(CURL_GLOBAL_DEFAULT);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spec_parser_allocation_countdown),
        cmocka_unit_test(test_job_life_write_faults),
        cmocka_unit_test(test_job_life_sync_faults),
        cmocka_unit_test(test_job_life_read_faults),
        cmocka_unit_test(test_job_life_sqlite_allocation_failures),
        cmocka_unit_test(test_job_life_json_allocation_failures),
        cmocka_unit_test(test_sweep_submission_io_faults),
        cmocka_unit_test(test_sweep_submission_allocation_failures),
    };
    int rc = cmocka_run_group_tests(tests, group_setup, group_teardown);
    curl_global_cleanup();
    return rc;
}
