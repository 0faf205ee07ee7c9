/* Store connections: migrations applied once and recorded, WAL and
 * busy_timeout, a newer schema refused, the single-daemon lock. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "store/store.h"
#include "store/store_internal.h"
#include "test_store_common.h"

static void test_migrations_apply_once(void **state)
{
    tsc_fixture *f = *state;
    hc_error err;
    hc_store *db = f->db;
    assert_int_equal(hc_store_schema_version(db, &err), hc_store_schema_latest());
    assert_true(hc_store_schema_latest() >= 1);
    hc_store_close(db);
    f->db = NULL;       /* closed: the teardown must not close it again */

    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM schema_migrations"),
                     hc_store_schema_latest());
    char *name = tsc_sql_text(f->d.db,
                              "SELECT name FROM schema_migrations WHERE version = 1");
    assert_string_equal(name, "0001_init");
    free(name);
    int64_t applied = tsc_sql_int(f->d.db,
                                  "SELECT applied_us FROM schema_migrations WHERE version = 1");
    assert_true(applied > 0);
    /* The tables of 0001_init exist. */
    assert_int_equal(tsc_sql_int(f->d.db,
                                 "SELECT count(*) FROM sqlite_master WHERE type = 'table'"
                                 " AND name IN ('users','tokens','jobs','checkpoints',"
                                 "'streams','chunks','curves')"),
                     7);

    /* Opening again (several connections, as the daemon does) applies
     * nothing twice: same rows, same timestamp. */
    hc_store *a = hc_store_open(f->d.db, &err);
    hc_store *b = hc_store_open(f->d.db, &err);
    assert_non_null(a);
    assert_non_null(b);
    hc_store_close(a);
    hc_store_close(b);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM schema_migrations"),
                     hc_store_schema_latest());
    assert_int_equal(tsc_sql_int(f->d.db,
                                 "SELECT applied_us FROM schema_migrations WHERE version = 1"),
                     applied);
}

static void test_pragmas(void **state)
{
    tsc_fixture *f = *state;
    hc_store *db = f->db;
    /* WAL is a property of the file: visible from another connection. */
    char *mode = tsc_sql_text(f->d.db, "PRAGMA journal_mode");
    assert_string_equal(mode, "wal");
    free(mode);
    /* busy_timeout and synchronous are per connection: ask ours. */
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(db->db, "PRAGMA busy_timeout", -1, &st, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_true(sqlite3_column_int(st, 0) >= 5000);
    sqlite3_finalize(st);
    assert_int_equal(sqlite3_prepare_v2(db->db, "PRAGMA synchronous", -1, &st, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), 2); /* FULL */
    sqlite3_finalize(st);
}

/* A freshly migrated database, then tampered with by tamper_sql on a raw
 * connection (as a later or a different build would leave it), must be
 * refused by hc_store_open with HC_STORE_ESCHEMA and a message that
 * contains needle. */
static void assert_tampered_schema_refused(const char *tamper_sql,
                                           const char *needle)
{
    tsc_dir d;
    tsc_dir_new(&d);
    hc_error err;
    hc_store *db = hc_store_open(d.db, &err);
    assert_non_null(db);
    hc_store_close(db);
    sqlite3 *raw;
    assert_int_equal(sqlite3_open(d.db, &raw), SQLITE_OK);
    assert_int_equal(sqlite3_exec(raw, tamper_sql, NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(raw);
    db = hc_store_open(d.db, &err);
    assert_null(db);
    assert_int_equal(err.code, HC_STORE_ESCHEMA);
    assert_non_null(strstr(err.message, needle));
    tsc_dir_free(&d);
}

static void test_newer_schema_refused(void **state)
{
    (void)state;
    /* A later build recorded migration latest+1. */
    char sql[200];
    snprintf(sql, sizeof sql,
             "INSERT INTO schema_migrations VALUES (%d, '9999_future', 1)",
             hc_store_schema_latest() + 1);
    assert_tampered_schema_refused(sql, "newer");
}

static void test_renamed_migration_refused(void **state)
{
    (void)state;
    assert_tampered_schema_refused("UPDATE schema_migrations SET name = '0001_other'"
                                   " WHERE version = 1",
                                   "0001_other");
}

/* In a forked child (a second daemon process): try the lock and report
 * the code and message through a pipe. */
static int lock_from_child(const char *db_path, char *msg, size_t len)
{
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(fds[0]);
        hc_error e;
        hc_error_clear(&e);
        hc_store_lock *l = hc_store_lock_new(db_path, &e);
        int code = l ? 0 : e.code;
        (void)!write(fds[1], e.message, strlen(e.message) + 1);
        hc_store_lock_free(l);
        _exit(code);
    }
    close(fds[1]);
    ssize_t n = read(fds[0], msg, len - 1);
    msg[n > 0 ? n : 0] = '\0';
    close(fds[0]);
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFEXITED(status));
    return WEXITSTATUS(status);
}

static void test_second_daemon_refused(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    hc_error err;
    hc_store_lock *lock = hc_store_lock_new(d.db, &err);
    assert_non_null(lock);
    char msg[HC_ERROR_MESSAGE_MAX];
    int code = lock_from_child(d.db, msg, sizeof msg);
    assert_int_equal(code, HC_STORE_ELOCKED);
    assert_non_null(strstr(msg, "in use by another hertzchaind"));
    char pid[32];
    snprintf(pid, sizeof pid, "pid %ld", (long)getpid());
    assert_non_null(strstr(msg, pid));
    assert_non_null(strstr(msg, d.db));
    /* Released: the next daemon may start. */
    hc_store_lock_free(lock);
    assert_int_equal(lock_from_child(d.db, msg, sizeof msg), 0);
    tsc_dir_free(&d);
}

static void test_lock_dropped_by_kill(void **state)
{
    (void)state;
    tsc_dir d;
    tsc_dir_new(&d);
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(fds[0]);
        hc_error e;
        hc_store_lock *l = hc_store_lock_new(d.db, &e);
        char ok = l ? 'y' : 'n';
        (void)!write(fds[1], &ok, 1);
        pause();
        _exit(0);
    }
    close(fds[1]);
    char ok = 0;
    assert_int_equal(read(fds[0], &ok, 1), 1);
    assert_int_equal(ok, 'y');
    close(fds[0]);
    hc_error err;
    assert_null(hc_store_lock_new(d.db, &err));
    assert_int_equal(err.code, HC_STORE_ELOCKED);
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    /* kill -9 leaves no stale lock behind. */
    hc_store_lock *lock = hc_store_lock_new(d.db, &err);
    assert_non_null(lock);
    hc_store_lock_free(lock);
    tsc_dir_free(&d);
}

static void test_bad_paths(void **state)
{
    (void)state;
    hc_error err;
    assert_null(hc_store_open("", &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_null(hc_store_open("/nonexistent-dir-hc/x.db", &err));
    assert_int_equal(err.code, HC_EIO);
    assert_non_null(strstr(err.message, "/nonexistent-dir-hc/x.db"));
    assert_null(hc_store_lock_new("/nonexistent-dir-hc/x.db", &err));
    assert_int_equal(err.code, HC_EIO);
}

static void test_time_iso(void **state)
{
    (void)state;
    char buf[HC_STORE_TIME_ISO_LEN];
    /* 2026-12-13T11:02:03Z = 1797159723 s. */
    assert_string_equal(hc_store_time_iso(INT64_C(1797159723) * 1000000 + 999999, buf),
                        "2026-12-13T11:02:03Z");
    assert_string_equal(hc_store_time_iso(0, buf), "1970-01-01T00:00:00Z");
}

typedef struct hammer {
    const char *path;
    int64_t owner;
    int index;
    int errors;
    char first_error[HC_ERROR_MESSAGE_MAX];
} hammer;

/* One thread with its own connection: insert and read jobs, append rows,
 * list, as a worker and an HTTP thread would. */
static void *hammer_main(void *arg)
{
    hammer *h = arg;
    static const char hash[] =
        "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
    static const char *const cols[] = {"t_us", "x"};
    hc_error err;
    hc_store *db = hc_store_open(h->path, &err);
    if (!db) {
        h->errors++;
        snprintf(h->first_error, sizeof h->first_error, "%s", err.message);
        return NULL;
    }
    for (int i = 0; i < 60; i++) {
        int64_t id;
        int rc = hc_store_job_insert(db, h->owner, "load", "{}", hash, true, 1, &id, &err);
        if (rc == HC_OK)
            rc = hc_store_stream_declare(db, id, 0, cols, 2, &err);
        int64_t steps[64];
        double data[128];
        for (int r = 0; r < 64; r++) {
            steps[r] = r;
            data[2 * r] = r;
            data[2 * r + 1] = h->index;
        }
        hc_store_chunk c = {0, 2, 64, steps, data};
        if (rc == HC_OK)
            rc = hc_store_append(db, id, &c, 1, NULL, &err);
        hc_job job;
        if (rc == HC_OK && (rc = hc_store_job_get(db, id, true, &job, &err)) == HC_OK)
            hc_job_clear(&job);
        hc_job *list;
        size_t n;
        int64_t next;
        hc_job_filter flt = {0, -1, 20, 0};
        if (rc == HC_OK
            && (rc = hc_store_job_list(db, &flt, &list, &n, &next, &err)) == HC_OK)
            hc_job_list_free(list, n);
        hc_store_rows rows;
        if (rc == HC_OK
            && (rc = hc_store_rows_read(db, id, 0, 0, 1e9, 10, &rows, &err)) == HC_OK)
            hc_store_rows_clear(&rows);
        if (rc != HC_OK) {
            if (!h->errors)
                snprintf(h->first_error, sizeof h->first_error, "%s", err.message);
            h->errors++;
        }
    }
    hc_store_close(db);
    return NULL;
}

static void test_concurrent_connections(void **state)
{
    tsc_fixture *f = *state;
    hc_error err;
    hc_store *db = f->db;
    char t[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    assert_int_equal(hc_store_user_add(db, "load", false, t, &u, &err), HC_OK);
    enum { THREADS = 8 };
    pthread_t th[THREADS];
    hammer h[THREADS];
    for (int i = 0; i < THREADS; i++) {
        h[i] = (hammer){f->d.db, u.id, i, 0, ""};
        assert_int_equal(pthread_create(&th[i], NULL, hammer_main, &h[i]), 0);
    }
    int errors = 0;
    for (int i = 0; i < THREADS; i++) {
        assert_int_equal(pthread_join(th[i], NULL), 0);
        if (h[i].errors)
            fprintf(stderr, "thread %d: %d errors, first: %s\n", i, h[i].errors,
                    h[i].first_error);
        errors += h[i].errors;
    }
    /* Never "database is locked": busy_timeout and BEGIN IMMEDIATE. */
    assert_int_equal(errors, 0);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM jobs"), THREADS * 60);
    assert_int_equal(tsc_sql_int(f->d.db, "SELECT count(*) FROM chunks"), THREADS * 60);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_migrations_apply_once, tsc_setup_store, tsc_teardown),
        cmocka_unit_test_setup_teardown(test_pragmas, tsc_setup_store, tsc_teardown),
        cmocka_unit_test(test_newer_schema_refused),
        cmocka_unit_test(test_renamed_migration_refused),
        cmocka_unit_test(test_second_daemon_refused),
        cmocka_unit_test(test_lock_dropped_by_kill),
        cmocka_unit_test(test_bad_paths),
        cmocka_unit_test(test_time_iso),
        cmocka_unit_test_setup_teardown(test_concurrent_connections, tsc_setup_store, tsc_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
