/* Helpers of the store and jobs unit tests: a temporary directory per test
 * with a real SQLite file in it, and direct SQL for checking what the
 * store wrote (never a mock: the store under test uses the same file). */
#ifndef TEST_STORE_COMMON_H
#define TEST_STORE_COMMON_H

#include <stddef.h>
#include <stdint.h>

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

#endif
