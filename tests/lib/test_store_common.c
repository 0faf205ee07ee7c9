#include "test_store_common.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void tsc_dir_new(tsc_dir *d)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(d->dir, sizeof d->dir, "%s/hc_store_test_XXXXXX",
             tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(d->dir)) {
        perror("mkdtemp");
        abort();
    }
    snprintf(d->db, sizeof d->db, "%s/test.db", d->dir);
}

void tsc_dir_free(tsc_dir *d)
{
    const char *suffixes[] = {"", "-wal", "-shm", "-journal", ".lock"};
    for (size_t i = 0; i < sizeof suffixes / sizeof suffixes[0]; i++) {
        char p[320];
        snprintf(p, sizeof p, "%s%s", d->db, suffixes[i]);
        unlink(p);
    }
    rmdir(d->dir);
}

static sqlite3_stmt *query(const char *path, const char *sql, sqlite3 **db)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_open_v2(path, db, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK) {
        fprintf(stderr, "open %s: %s\n", path, sqlite3_errmsg(*db));
        abort();
    }
    sqlite3_busy_timeout(*db, 10000);
    if (sqlite3_prepare_v2(*db, sql, -1, &st, NULL) != SQLITE_OK) {
        fprintf(stderr, "%s: %s\n", sql, sqlite3_errmsg(*db));
        abort();
    }
    return st;
}

int64_t tsc_sql_int(const char *path, const char *sql)
{
    sqlite3 *db = NULL;
    sqlite3_stmt *st = query(path, sql, &db);
    int64_t v = -1;
    if (sqlite3_step(st) == SQLITE_ROW)
        v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    sqlite3_close(db);
    return v;
}

char *tsc_sql_text(const char *path, const char *sql)
{
    sqlite3 *db = NULL;
    sqlite3_stmt *st = query(path, sql, &db);
    char *v = NULL;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) {
        const char *t = (const char *)sqlite3_column_text(st, 0);
        v = malloc(strlen(t) + 1);
        strcpy(v, t);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    return v;
}

int tsc_file_contains(const char *path, const char *needle)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = strlen(needle), cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    int found = 0;
    size_t got;
    /* Sliding window: keep the last n-1 bytes across reads. */
    while ((got = fread(buf + len, 1, cap - len, f)) > 0) {
        len += got;
        for (size_t i = 0; i + n <= len; i++)
            if (memcmp(buf + i, needle, n) == 0) {
                found = 1;
                break;
            }
        if (found)
            break;
        size_t keep = n - 1 < len ? n - 1 : len;
        memmove(buf, buf + len - keep, keep);
        len = keep;
    }
    free(buf);
    fclose(f);
    return found;
}

int tsc_setup_store(void **state)
{
    tsc_fixture *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    tsc_dir_new(&f->d);
    *state = f;
    hc_error err;
    f->db = hc_store_open(f->d.db, &err);
    return f->db ? 0 : -1;
}

int tsc_setup_users(void **state)
{
    if (tsc_setup_store(state) != 0)
        return -1;
    tsc_fixture *f = *state;
    hc_error err;
    char t[HC_TOKEN_HEX_LEN + 1];
    if (hc_store_user_add(f->db, "alice", false, t, &f->alice, &err) != HC_OK
        || hc_store_user_add(f->db, "bob", false, t, &f->bob, &err) != HC_OK)
        return -1;
    return 0;
}

int tsc_setup_users_job(void **state)
{
    if (tsc_setup_users(state) != 0)
        return -1;
    tsc_fixture *f = *state;
    hc_error err;
    return hc_store_job_insert(f->db, f->alice.id, "j", "{\"n\":5}",
                               TSC_HASH, true, 100, &f->job, &err) == HC_OK
               ? 0 : -1;
}

int tsc_declare_wide(hc_store *db, int64_t job, int stream, int ncols)
{
    char **names = calloc((size_t)ncols, sizeof *names);
    int rc = names ? HC_OK : HC_ENOMEM;
    for (int c = 0; c < ncols && rc == HC_OK; c++) {
        names[c] = malloc(16);
        if (!names[c])
            rc = HC_ENOMEM;
        else
            snprintf(names[c], 16, c ? "g%d" : "t_us", c);
    }
    hc_error err;
    if (rc == HC_OK)
        rc = hc_store_stream_declare(db, job, stream,
                                     (const char *const *)names,
                                     (size_t)ncols, &err);
    for (int c = 0; names && c < ncols; c++)
        free(names[c]);
    free(names);
    return rc;
}

int tsc_teardown(void **state)
{
    tsc_fixture *f = *state;
    if (!f)
        return 0;
    hc_store_close(f->db);
    tsc_dir_free(&f->d);
    free(f);
    return 0;
}
