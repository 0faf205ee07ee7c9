/* Helpers of the store and jobs unit tests: a temporary directory per test
 * with a real SQLite file in it, and direct SQL for checking what the
 * store wrote (never a mock: the store under test uses the same file). */
#ifndef TEST_STORE_COMMON_H
#define TEST_STORE_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "store/store.h"

/* A valid cache key (64 hex characters) for jobs whose spec is not run. */
#define TSC_HASH \
    "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"

typedef struct tsc_dir {
    char dir[256];
    char db[300];
} tsc_dir;

/* Make a fresh directory under $TMPDIR (or /tmp); db is "<dir>/test.db". */
void tsc_dir_new(tsc_dir *d);
/* Remove the database files and the directory. */
void tsc_dir_free(tsc_dir *d);

/* Run a query on a separate connection to path and return the first
 * column of the first row as int64 (-1 when no row). */
int64_t tsc_sql_int(const char *path, const char *sql);
/* The same as a malloc'ed string (NULL when no row or SQL NULL). */
char *tsc_sql_text(const char *path, const char *sql);
/* Whether the bytes of the file at path contain needle. */
int tsc_file_contains(const char *path, const char *needle);

/* The cmocka fixture the store and pool tests share: a fresh directory,
 * an open store on its database, and (tsc_setup_users) the two ordinary
 * users alice and bob.  job is free for a test file's own setup. */
typedef struct tsc_fixture {
    tsc_dir d;
    hc_store *db;
    hc_user alice, bob;
    int64_t job;
} tsc_fixture;

/* cmocka setups: *state becomes a calloc'ed tsc_fixture (freed by
 * tsc_teardown); -1 when the store cannot be opened or a user added. */
int tsc_setup_store(void **state);
int tsc_setup_users(void **state);
/* tsc_setup_users, then one queued job of alice's ("j", spec {"n":5},
 * hash TSC_HASH, size 100) in job. */
int tsc_setup_users_job(void **state);
/* Declare stream of job with ncols columns "t_us", "g1" … "g<ncols-1>":
 * hc_store_stream_declare's status (HC_ENOMEM when the names cannot be
 * made). */
int tsc_declare_wide(hc_store *db, int64_t job, int stream, int ncols);

/* cmocka teardown of both: close the store, remove the directory. */
int tsc_teardown(void **state);

#endif
