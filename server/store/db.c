/* hertzchain — store connections: open, pragmas, embedded migrations, the
 * single-daemon lock, the statement cache and the connection pool.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "store/migrations.h"
#include "store/store_internal.h"

/* busy_timeout: long enough that a burst of writers (workers flushing
 * chunks, HTTP submissions) never surfaces "database is locked". */
#define HC__BUSY_TIMEOUT_MS 10000

/* Wall-clock time in µs since the epoch. */
int64_t hc_store_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* ISO 8601 UTC, whole seconds, into the caller's buffer. */
char *hc_store_time_iso(int64_t t_us, char *buf)
{
    time_t secs = (time_t)(t_us >= 0 ? t_us / 1000000
                                     : -((-t_us + 999999) / 1000000));
    struct tm tm;
    if (!gmtime_r(&secs, &tm)
        || strftime(buf, HC_STORE_TIME_ISO_LEN, "%Y-%m-%dT%H:%M:%SZ", &tm) == 0)
        snprintf(buf, HC_STORE_TIME_ISO_LEN, "1970-01-01T00:00:00Z");
    return buf;
}

void hc__put_le64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

uint64_t hc__get_le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v |= (uint64_t)p[i] << (8 * i);
    return v;
}

/* ------------------------------------------------------------------ */
/* The lock                                                            */

struct hc_store_lock {
    int fd;                      /* the database file itself, flock'ed */
};

/* The pid holding a flock on (dev, ino), from /proc/locks; 0 when it
 * cannot be told (informative only: the lock itself is the truth). */
static long flock_holder(dev_t dev, ino_t ino)
{
    FILE *f = fopen("/proc/locks", "re");
    if (!f)
        return 0;
    char line[256];
    long pid = 0;
    while (!pid && fgets(line, sizeof line, f)) {
        char kind[16];
        long p;
        unsigned maj, min;
        unsigned long long inode;
        /* "1: FLOCK  ADVISORY  WRITE 1234 08:01:5678 0 EOF" */
        if (sscanf(line, "%*d: %15s %*s %*s %ld %x:%x:%llu", kind, &p, &maj,
                   &min, &inode) == 5 &&
            strcmp(kind, "FLOCK") == 0 && maj == major(dev) &&
            min == minor(dev) && inode == (unsigned long long)ino)
            pid = p;
    }
    fclose(f);
    return pid;
}

/* Take an exclusive flock on the database file itself; see store.h. */
hc_store_lock *hc_store_lock_new(const char *db_path, hc_error *err)
{
    if (!db_path || !*db_path) {
        hc_error_set(err, HC_EINVAL, "db_path", "db_path: must not be empty");
        return NULL;
    }
    hc_store_lock *lock = calloc(1, sizeof *lock);
    if (!lock) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    /* The lock belongs to the file, not to the name: a symlink, a hard
     * link or a bind mount of the same database opens the same inode and
     * meets the same lock.  flock locks are independent of the POSIX
     * record locks SQLite takes on the file (and not dropped when SQLite
     * closes one of its descriptors, as a POSIX lock of ours would be). */
    lock->fd = open(db_path, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (lock->fd < 0) {
        hc_error_set(err, HC_EIO, NULL, "cannot open database %s: %s",
                     db_path, strerror(errno));
        goto fail_lock;
    }
    struct stat st;
    if (fstat(lock->fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        hc_error_set(err, HC_EIO, NULL, "database %s is not a regular file",
                     db_path);
        goto fail_fd;
    }
    if (flock(lock->fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK) {
            long pid = flock_holder(st.st_dev, st.st_ino);
            char who[48] = "";
            if (pid > 0)
                snprintf(who, sizeof who, " (pid %ld)", pid);
            hc_error_set(err, HC_STORE_ELOCKED, NULL,
                         "database %s (device %u:%u, inode %llu) is in use by "
                         "another hertzchaind%s, under this or another path; "
                         "stop it first or use another --db",
                         db_path, major(st.st_dev), minor(st.st_dev),
                         (unsigned long long)st.st_ino, who);
        } else {
            hc_error_set(err, HC_EIO, NULL, "cannot lock %s: %s", db_path,
                         strerror(errno));
        }
        goto fail_fd;
    }
    return lock;

fail_fd:
    close(lock->fd);
fail_lock:
    free(lock);
    return NULL;
}

/* Closing the descriptor drops the lock. */
void hc_store_lock_free(hc_store_lock *lock)
{
    if (!lock)
        return;
    close(lock->fd);
    free(lock);
}

/* ------------------------------------------------------------------ */
/* What is at the path, before anything writes it                       */

/* The 16 bytes every SQLite 3 database file starts with. */
static const char sqlite_magic[16] = "SQLite format 3";

int hc_store_check_file(const char *path, hc_store_file_mode mode,
                        bool *is_new, hc_error *err)
{
    bool fresh = false;
    if (is_new)
        *is_new = false;
    struct stat st;
    if (stat(path, &st) != 0) {
        if (errno != ENOENT)
            return hc_error_set(err, HC_EIO, NULL, "cannot stat %s: %s",
                                path, strerror(errno));
        if (mode == HC_STORE_FILE_EXISTING)
            return hc_error_set(err, HC_EINVAL, "--db",
                                "there is no database at %s (a typo?); "
                                "hertzchaind serve --init --db %s creates a "
                                "new one",
                                path, path);
        fresh = true;
    } else if (!S_ISREG(st.st_mode)) {
        return hc_error_set(err, HC_EIO, NULL,
                            "%s is not a regular file: not a database", path);
    } else if (st.st_size == 0) {
        /* A truncated database looks like this: never silently start a
         * new one with a new admin over it. */
        if (mode != HC_STORE_FILE_INIT)
            return hc_error_set(err, HC_EIO, NULL,
                                "%s is empty (0 bytes): not a database. If it "
                                "was one, it was truncated: restore it from a "
                                "backup. To make a new database there, start "
                                "with --init",
                                path);
        fresh = true;
    } else {
        int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
        if (fd < 0)
            return hc_error_set(err, HC_EIO, NULL, "cannot open %s: %s",
                                path, strerror(errno));
        char head[16];
        ssize_t n = pread(fd, head, sizeof head, 0);
        close(fd);
        if (n != (ssize_t)sizeof head ||
            memcmp(head, sqlite_magic, sizeof head) != 0)
            return hc_error_set(err, HC_EIO, NULL,
                                "%s is not an SQLite database (%lld bytes "
                                "without the SQLite header); hertzchaind "
                                "leaves it alone, with or without --init",
                                path, (long long)st.st_size);
        /* An SQLite file of another program: migrating it would write our
         * tables into it. */
        sqlite3 *db = NULL;
        int rc = sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL);
        sqlite3_stmt *q = NULL;
        int tables = -1, ours = 0;
        if (rc == SQLITE_OK &&
            sqlite3_prepare_v2(db,
                               "SELECT count(*), "
                               "count(*) FILTER (WHERE name = "
                               "'schema_migrations') FROM sqlite_master "
                               "WHERE type = 'table'",
                               -1, &q, NULL) == SQLITE_OK &&
            sqlite3_step(q) == SQLITE_ROW) {
            tables = sqlite3_column_int(q, 0);
            ours = sqlite3_column_int(q, 1);
        }
        char msg[200];
        snprintf(msg, sizeof msg, "%s", db ? sqlite3_errmsg(db) : "?");
        sqlite3_finalize(q);
        sqlite3_close(db);
        if (tables < 0)
            return hc_error_set(err, HC_EIO, NULL,
                                "database %s is damaged: its schema cannot "
                                "be read (%s). Stop here: restore a backup, "
                                "or recover what can be read with sqlite3 %s "
                                ".recover | sqlite3 RECOVERED.db and serve "
                                "RECOVERED.db",
                                path, msg, path);
        if (tables > 0 && !ours)
            return hc_error_set(err, HC_EIO, NULL,
                                "%s is an SQLite database of another program "
                                "(%d tables, no schema_migrations); "
                                "hertzchaind leaves it alone",
                                path, tables);
        if (mode == HC_STORE_FILE_INIT)
            return hc_error_set(err, HC_EINVAL, "--init",
                                "--init: %s is already a database; start "
                                "without --init to serve it",
                                path);
    }
    if (is_new)
        *is_new = fresh;
    return HC_OK;
}

/* sqlite3_progress_handler: stop once the deadline (monotonic s) passed. */
static int past_deadline(void *arg)
{
    const double *deadline = arg;
    return hc__now_monotonic() > *deadline;
}

int hc_store_check_integrity(const char *path, double max_seconds,
                             bool *finished, hc_error *err)
{
    *finished = false;
    sqlite3 *db = NULL;
    int rc = sqlite3_open_v2(path, &db, SQLITE_OPEN_READONLY, NULL);
    if (rc != SQLITE_OK) {
        hc_error_set(err, HC_EIO, NULL, "cannot open %s: %s", path,
                     db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
        sqlite3_close(db);
        return HC_EIO;
    }
    double deadline = 0;
    if (max_seconds > 0) {
        deadline = hc__now_monotonic() + max_seconds;
        sqlite3_progress_handler(db, 10000, past_deadline, &deadline);
    }
    sqlite3_stmt *q = NULL;
    /* At most 10 problems: enough to judge, bounded to print. */
    const char *sql = max_seconds > 0 ? "PRAGMA quick_check(10)"
                                      : "PRAGMA integrity_check(10)";
    char problems[HC_ERROR_MESSAGE_MAX / 2] = "";
    size_t used = 0;
    int step = SQLITE_ERROR;
    bool ok = false;
    if (sqlite3_prepare_v2(db, sql, -1, &q, NULL) == SQLITE_OK) {
        int rows = 0;
        while ((step = sqlite3_step(q)) == SQLITE_ROW) {
            const char *line = (const char *)sqlite3_column_text(q, 0);
            if (rows++ == 0 && line && strcmp(line, "ok") == 0)
                ok = true;
            else if (line && used + 4 < sizeof problems) {
                int k = snprintf(problems + used, sizeof problems - used,
                                 "%s%s", used ? "; " : "", line);
                if (k > 0)
                    used += (size_t)k;
                if (used >= sizeof problems)
                    used = sizeof problems - 1;
            }
        }
    }
    char msg[200];
    snprintf(msg, sizeof msg, "%s", sqlite3_errmsg(db));
    sqlite3_finalize(q);
    sqlite3_close(db);
    if (step == SQLITE_INTERRUPT)
        return HC_OK;   /* out of time: not finished, not a verdict */
    if (step != SQLITE_DONE) {
        /* A database too damaged to even run the check ("database disk
         * image is malformed") is damaged. */
        snprintf(problems, sizeof problems, "%s", msg);
        ok = false;
    }
    *finished = true;
    if (ok && !problems[0])
        return HC_OK;
    return hc_error_set(err, HC_EIO, NULL,
                        "database %s is damaged (%s: %s). Stop here: restore "
                        "a backup, or recover what can be read with "
                        "sqlite3 %s .recover | sqlite3 RECOVERED.db and "
                        "serve RECOVERED.db",
                        path, max_seconds > 0 ? "quick_check"
                                              : "integrity_check",
                        problems, path);
}

/* ------------------------------------------------------------------ */
/* Helpers                                                              */

int hc__sql_error(hc_store *db, const char *context, hc_error *err)
{
    int rc = db && db->db ? sqlite3_errcode(db->db) : SQLITE_ERROR;
    const char *msg = db && db->db ? sqlite3_errmsg(db->db) : "no connection";
    int code = HC_EIO;
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED)
        code = HC_STORE_EBUSY;
    else if (rc == SQLITE_NOMEM)
        code = HC_ENOMEM;
    return hc_error_set(err, code, NULL, "database: %s: %s", context, msg);
}

/* ---- the statement idiom (store_internal.h) ------------------------- */

static const char *const k_stmt_sql[HC__STMT_COUNT] = {
#define HC__STMT_SQL(name, sql) sql,
    HC__STORE_STATEMENTS(HC__STMT_SQL)
#undef HC__STMT_SQL
};

static const char *const k_stmt_name[HC__STMT_COUNT] = {
#define HC__STMT_NAME(name, sql) #name,
    HC__STORE_STATEMENTS(HC__STMT_NAME)
#undef HC__STMT_NAME
};

/* A fresh prepared statement of listed statement id (persistent when it
 * goes into the connection's cache) into *st; HC_OK or the failure. */
static int prepare_listed(hc_store *db, hc__stmt_id id, bool cached,
                          sqlite3_stmt **st, hc_error *err)
{
    *st = NULL;
    if ((int)id < 0 || id >= HC__STMT_COUNT)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "database: no statement %d", (int)id);
    if (sqlite3_prepare_v3(db->db, k_stmt_sql[id], -1,
                           cached ? SQLITE_PREPARE_PERSISTENT : 0, st,
                           NULL) != SQLITE_OK) {
        char context[64];
        snprintf(context, sizeof context, "prepare %s", k_stmt_name[id]);
        sqlite3_finalize(*st);
        *st = NULL;
        return hc__sql_error(db, context, err);
    }
    /* The bound mask has 64 bits. */
    if (sqlite3_bind_parameter_count(*st) > 64) {
        sqlite3_finalize(*st);
        *st = NULL;
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "database: statement %s has more than 64 "
                            "parameters", k_stmt_name[id]);
    }
    return HC_OK;
}

/* q empty, for statement id, failures to err. */
static void q_init(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err)
{
    memset(q, 0, sizeof *q);
    q->db = db;
    q->id = id;
    q->err = err;
}

int hc__q_open(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err)
{
    q_init(q, db, id, err);
    if ((int)id >= 0 && id < HC__STMT_COUNT && db->stmts[id]) {
        q->st = db->stmts[id];
        sqlite3_reset(q->st);
        sqlite3_clear_bindings(q->st);
        return HC_OK;
    }
    int rc = prepare_listed(db, id, true, &q->st, err);
    if (rc != HC_OK)
        return q->rc = rc;
    db->stmts[id] = q->st;
    return HC_OK;
}

int hc__q_prepare(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err)
{
    q_init(q, db, id, err);
    return q->rc = prepare_listed(db, id, false, &q->st, err);
}

void hc__q_rebind(hc__query *q, hc_error *err)
{
    q->err = err;
    q->bound = 0;
    if (!q->st)
        return;     /* the failed prepare stays the failure */
    q->rc = HC_OK;
    sqlite3_reset(q->st);
    sqlite3_clear_bindings(q->st);
}

void hc__q_finalize(hc__query *q)
{
    sqlite3_finalize(q->st);
    q->st = NULL;
}

int hc__q_open_id(hc__query *q, hc_store *db, hc__stmt_id id,
                  const char *name, int64_t v, hc_error *err)
{
    hc__q_open(q, db, id, err);
    hc__q_i64(q, name, v);
    return hc__q_ready(q);
}

int hc__q_rows_end(hc__query *q, int step, int oom, const char *context)
{
    sqlite3_reset(q->st);
    if (oom)
        return hc_error_set(q->err, HC_ENOMEM, NULL, "out of memory");
    if (step != SQLITE_DONE)
        return hc__sql_error(q->db, context, q->err);
    return HC_OK;
}

int hc__q_scalar_i64(hc__query *q, const char *context, int64_t *v,
                     bool *found)
{
    int step = sqlite3_step(q->st);
    int rc = HC_OK;
    if (step == SQLITE_ROW)
        *v = sqlite3_column_int64(q->st, 0);
    else if (step != SQLITE_DONE)
        rc = hc__sql_error(q->db, context, q->err);
    if (found)
        *found = step == SQLITE_ROW;
    sqlite3_reset(q->st);
    return rc;
}

int hc__q_begin(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK) {
        memset(q, 0, sizeof *q);
        return q->rc = rc;
    }
    if ((rc = hc__q_open(q, db, id, err)) != HC_OK)
        hc__rollback(db);
    return rc;
}

/* The index of parameter name in q's statement, or 0 after a failure (the
 * unknown name is the failure then). */
static int q_param(hc__query *q, const char *name)
{
    if (q->rc != HC_OK)
        return 0;
    int i = sqlite3_bind_parameter_index(q->st, name);
    if (i == 0)
        q->rc = hc_error_set(q->err, HC_EINTERNAL, NULL,
                             "database: statement %s has no parameter %s",
                             k_stmt_name[q->id], name);
    return i;
}

/* Record the outcome of binding parameter i (name) of value field. */
static void q_bound(hc__query *q, int i, int src, const char *name,
                    const char *field)
{
    if (src == SQLITE_OK) {
        q->bound |= (uint64_t)1 << (i - 1);
        return;
    }
    /* As hc__sql_error maps them; a wrong index or misuse is ours. */
    int code = src == SQLITE_NOMEM                          ? HC_ENOMEM
               : src == SQLITE_RANGE || src == SQLITE_MISUSE ? HC_EINTERNAL
                                                             : HC_EIO;
    q->rc = hc_error_set(q->err, code, field,
                         "database: binding %s of %s%s%s%s: %s",
                         name, k_stmt_name[q->id], field ? " (" : "",
                         field ? field : "",
                         field ? ")" : "", sqlite3_errstr(src));
}

void hc__q_i64(hc__query *q, const char *name, int64_t v)
{
    int i = q_param(q, name);
    if (i)
        q_bound(q, i, sqlite3_bind_int64(q->st, i, v), name, NULL);
}

void hc__q_f64(hc__query *q, const char *name, double v)
{
    int i = q_param(q, name);
    if (i)
        q_bound(q, i, sqlite3_bind_double(q->st, i, v), name, NULL);
}

void hc__q_null(hc__query *q, const char *name)
{
    int i = q_param(q, name);
    if (i)
        q_bound(q, i, sqlite3_bind_null(q->st, i), name, NULL);
}

void hc__q_text(hc__query *q, const char *name, const char *text,
                const char *field)
{
    int i = q_param(q, name);
    if (i)
        q_bound(q, i,
                text ? sqlite3_bind_text(q->st, i, text, -1, SQLITE_TRANSIENT)
                     : sqlite3_bind_null(q->st, i),
                name, field);
}

void hc__q_blob(hc__query *q, const char *name, const void *data,
                size_t size, const char *field)
{
    int i = q_param(q, name);
    /* The blob stays the caller's until the statement has been stepped
     * and its bindings cleared (the next hc__q_open). */
    if (i)
        q_bound(q, i, sqlite3_bind_blob64(q->st, i, data, size, SQLITE_STATIC),
                name, field);
}

void hc__q_progress(hc__query *q, const hc_job_progress *p)
{
    if (!p) {
        static const char *const names[] = {
            ":steps", ":steps_total", ":fraction", ":t_us", ":steps_per_s",
            ":eta_s", ":energy_rel_error"};
        for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
            hc__q_null(q, names[k]);
        return;
    }
    hc__q_i64(q, ":steps", p->steps);
    hc__q_i64(q, ":steps_total", p->steps_total);
    hc__q_f64(q, ":fraction", p->fraction);
    hc__q_f64(q, ":t_us", p->t_us);
    hc__q_f64(q, ":steps_per_s", p->steps_per_s);
    hc__q_f64(q, ":eta_s", p->eta_s);
    hc__q_f64(q, ":energy_rel_error", p->energy_rel_error);
}

int hc__q_ready(hc__query *q)
{
    if (q->rc != HC_OK)
        return q->rc;
    int n = sqlite3_bind_parameter_count(q->st);
    for (int i = 1; i <= n; i++)
        if (!(q->bound & ((uint64_t)1 << (i - 1)))) {
            const char *name = sqlite3_bind_parameter_name(q->st, i);
            return q->rc = hc_error_set(q->err, HC_EINTERNAL, NULL,
                                        "database: statement %s: parameter "
                                        "%s was not bound",
                                        k_stmt_name[q->id],
                                        name ? name : "?");
        }
    return HC_OK;
}

int hc__q_exec(hc__query *q, const char *context)
{
    int rc = hc__q_ready(q);
    if (rc != HC_OK)
        return rc;
    return hc__exec_stmt(q->db, q->st, context, q->err);
}

int hc__begin(hc_store *db, hc_error *err)
{
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_BEGIN, err);
    return rc == HC_OK ? hc__q_exec(&q, "begin") : rc;
}

int hc__commit(hc_store *db, hc_error *err)
{
    hc__query q;
    int rc = hc__q_open(&q, db, HC__STMT_COMMIT, err);
    if (rc == HC_OK)
        rc = hc__q_exec(&q, "commit");
    if (rc != HC_OK)
        hc__rollback(db);
    return rc;
}

void hc__rollback(hc_store *db)
{
    if (!sqlite3_get_autocommit(db->db))
        sqlite3_exec(db->db, "ROLLBACK", NULL, NULL, NULL);
}

int hc__exec_stmt(hc_store *db, sqlite3_stmt *st, const char *context,
                  hc_error *err)
{
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW)
        ;
    int status = HC_OK;
    if (rc != SQLITE_DONE)
        status = hc__sql_error(db, context, err);
    sqlite3_reset(st);
    return status;
}

char *hc__column_strdup(sqlite3_stmt *st, int i, int *oom)
{
    const unsigned char *text = sqlite3_column_text(st, i);
    if (!text)
        return NULL;
    size_t len = (size_t)sqlite3_column_bytes(st, i);
    char *copy = malloc(len + 1);
    if (!copy) {
        *oom = 1;
        return NULL;
    }
    memcpy(copy, text, len);
    copy[len] = '\0';
    return copy;
}

/* ------------------------------------------------------------------ */
/* Migrations                                                           */

int hc_store_schema_latest(void)
{
    return hc__migration_count;
}

int hc_store_schema_version(hc_store *db, hc_error *err)
{
    hc__query q;
    if (hc__q_open(&q, db, HC__STMT_SCHEMA_VERSION, err) != HC_OK ||
        hc__q_ready(&q) != HC_OK)
        return -1;
    sqlite3_stmt *st = q.st;
    int version = -1;
    if (sqlite3_step(st) == SQLITE_ROW)
        version = sqlite3_column_int(st, 0);
    else
        hc__sql_error(db, "schema version", err);
    sqlite3_reset(st);
    return version;
}

/* True when every embedded migration is recorded, in order, under its
 * name: the common case, checked without taking the write lock. */
static int fully_migrated(hc_store *db)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db->db,
                           "SELECT version, name FROM schema_migrations "
                           "ORDER BY version", -1, &st, NULL) != SQLITE_OK)
        return 0;   /* no table yet */
    int v = 0, ok = 1;
    while (ok && sqlite3_step(st) == SQLITE_ROW) {
        v++;
        const char *name = (const char *)sqlite3_column_text(st, 1);
        ok = sqlite3_column_int(st, 0) == v && v <= hc__migration_count
             && name && strcmp(name, hc__migrations[v - 1].name) == 0;
    }
    sqlite3_finalize(st);
    return ok && v == hc__migration_count;
}

/* Under BEGIN IMMEDIATE: check the recorded migrations against the
 * embedded ones and apply the missing ones, all in this one transaction
 * (a failure rolls everything back: the schema is never half-applied). */
static int migrate(hc_store *db, hc_error *err)
{
    int rc = hc__begin(db, err);
    if (rc != HC_OK)
        return rc;
    char *msg = NULL;
    if (sqlite3_exec(db->db,
                     "CREATE TABLE IF NOT EXISTS schema_migrations ("
                     " version INTEGER PRIMARY KEY,"
                     " name TEXT NOT NULL,"
                     " applied_us INTEGER NOT NULL)",
                     NULL, NULL, &msg) != SQLITE_OK) {
        rc = hc_error_set(err, HC_EIO, NULL, "database: schema_migrations: %s",
                          msg ? msg : "error");
        goto fail;
    }
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db->db,
                           "SELECT version, name FROM schema_migrations "
                           "ORDER BY version", -1, &st, NULL) != SQLITE_OK) {
        rc = hc__sql_error(db, "read schema_migrations", err);
        goto fail;
    }
    int applied = 0;
    int step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        int version = sqlite3_column_int(st, 0);
        const char *name = (const char *)sqlite3_column_text(st, 1);
        if (version > hc__migration_count) {
            rc = hc_error_set(err, HC_STORE_ESCHEMA, NULL,
                              "database %s has schema version %d, newer than "
                              "this hertzchaind (%d); use a newer build",
                              db->path, version, hc__migration_count);
            sqlite3_finalize(st);
            goto fail;
        }
        if (version != applied + 1 || !name
            || strcmp(name, hc__migrations[version - 1].name) != 0) {
            rc = hc_error_set(err, HC_STORE_ESCHEMA, NULL,
                              "database %s: recorded migration %d (%s) does "
                              "not match this build's %s",
                              db->path, version, name ? name : "?",
                              version >= 1 && version <= hc__migration_count
                                  ? hc__migrations[version - 1].name : "none");
            sqlite3_finalize(st);
            goto fail;
        }
        applied = version;
    }
    sqlite3_finalize(st);
    if (step != SQLITE_DONE) {
        rc = hc__sql_error(db, "read schema_migrations", err);
        goto fail;
    }
    for (int v = applied + 1; v <= hc__migration_count; v++) {
        const hc_embedded_file *m = &hc__migrations[v - 1];
        if (sqlite3_exec(db->db, m->text, NULL, NULL, &msg) != SQLITE_OK) {
            rc = hc_error_set(err, HC_STORE_ESCHEMA, NULL,
                              "database: migration %s failed: %s", m->name,
                              msg ? msg : "error");
            goto fail;
        }
        /* Prepared now that the migrations made schema_migrations. */
        hc__query q;
        hc__q_open(&q, db, HC__STMT_MIGRATION_RECORD, err);
        hc__q_i64(&q, ":version", v);
        hc__q_text(&q, ":name", m->name, "migration name");
        hc__q_i64(&q, ":now_us", hc_store_now_us());
        if ((rc = hc__q_exec(&q, "record migration")) != HC_OK)
            goto fail;
    }
    return hc__commit(db, err);

fail:
    sqlite3_free(msg);
    hc__rollback(db);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Connections                                                          */

/* One statement of set-up, with its own error context. */
static int pragma(hc_store *db, const char *sql, hc_error *err)
{
    char *msg = NULL;
    if (sqlite3_exec(db->db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        int rc = hc_error_set(err, HC_EIO, NULL, "database %s: %s: %s",
                              db->path, sql, msg ? msg : "error");
        sqlite3_free(msg);
        return rc;
    }
    return HC_OK;
}

hc_store *hc_store_open(const char *path, hc_error *err)
{
    if (!path || !*path) {
        hc_error_set(err, HC_EINVAL, "db_path", "db_path: must not be empty");
        return NULL;
    }
    hc_store *db = calloc(1, sizeof *db);
    if (!db) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    db->path = malloc(strlen(path) + 1);
    if (!db->path) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail;
    }
    strcpy(db->path, path);
    int rc = sqlite3_open_v2(path, &db->db,
                             SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                                 | SQLITE_OPEN_NOMUTEX,
                             NULL);
    if (rc != SQLITE_OK) {
        hc_error_set(err, rc == SQLITE_NOMEM ? HC_ENOMEM : HC_EIO, NULL,
                     "cannot open database %s: %s", path,
                     db->db ? sqlite3_errmsg(db->db) : sqlite3_errstr(rc));
        goto fail;
    }
    sqlite3_extended_result_codes(db->db, 0);
    sqlite3_busy_timeout(db->db, HC__BUSY_TIMEOUT_MS);
    /* synchronous = FULL on every connection: each commit (job states,
     * users, chunk+checkpoint transactions) is fsynced before the call
     * returns.  Writes are few and large (chunks of thousands of rows), so
     * the cost is one fsync per transaction; see the store benchmark. */
    /* Incremental auto-vacuum, so that deleted jobs' pages are reused or
     * returned (hc_store_reclaim).  Takes effect on a new, empty database;
     * an older one switches with hc_store_vacuum_setup. */
    if (pragma(db, "PRAGMA auto_vacuum = INCREMENTAL", err) != HC_OK
        || pragma(db, "PRAGMA journal_mode = WAL", err) != HC_OK
        || pragma(db, "PRAGMA synchronous = FULL", err) != HC_OK
        || pragma(db, "PRAGMA foreign_keys = ON", err) != HC_OK
        /* Reads of chunk BLOBs through a memory map instead of one pread
         * per 4 KiB page (a million-row series read is ~2x faster); the
         * map is address space, not resident memory. */
        || pragma(db, "PRAGMA mmap_size = 268435456", err) != HC_OK)
        goto fail;
    /* Make sure WAL really is on (a read-only or odd filesystem refuses). */
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db->db, "PRAGMA journal_mode", -1, &st, NULL)
            != SQLITE_OK
        || sqlite3_step(st) != SQLITE_ROW) {
        /* Unverified is not verified: fail rather than run without WAL. */
        hc__sql_error(db, "PRAGMA journal_mode", err);
        sqlite3_finalize(st);
        goto fail;
    }
    const char *mode = (const char *)sqlite3_column_text(st, 0);
    if (!mode || strcmp(mode, "wal") != 0) {
        hc_error_set(err, HC_EIO, NULL,
                     "database %s: cannot switch to WAL mode (got %s)",
                     path, mode ? mode : "?");
        sqlite3_finalize(st);
        goto fail;
    }
    sqlite3_finalize(st);
    if (!fully_migrated(db) && migrate(db, err) != HC_OK)
        goto fail;
    return db;

fail:
    hc_store_close(db);
    return NULL;
}

void hc_store_close(hc_store *db)
{
    if (!db)
        return;
    for (int i = 0; i < HC__STMT_COUNT; i++)
        sqlite3_finalize(db->stmts[i]);     /* NULL is a no-op */
    if (db->db)
        sqlite3_close(db->db);
    free(db->path);
    free(db);
}

const char *hc_store_path(const hc_store *db)
{
    return db->path;
}

/* ------------------------------------------------------------------ */
/* Connection pool                                                      */

struct hc_store_pool {
    pthread_mutex_t mu;
    char *path;
    size_t max_idle;
    size_t nidle;
    hc_store **idle;
};

hc_store_pool *hc_store_pool_new(const char *path, size_t max_idle,
                                 hc_error *err)
{
    if (!path || !*path) {
        hc_error_set(err, HC_EINVAL, "db_path", "db_path: must not be empty");
        return NULL;
    }
    hc_store_pool *pool = calloc(1, sizeof *pool);
    if (!pool) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    if (max_idle == 0)
        max_idle = 1;
    pool->max_idle = max_idle;
    pool->idle = calloc(max_idle, sizeof *pool->idle);
    pool->path = malloc(strlen(path) + 1);
    if (!pool->idle || !pool->path) {
        hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
        goto fail_alloc;
    }
    strcpy(pool->path, path);
    if (pthread_mutex_init(&pool->mu, NULL) != 0) {
        hc_error_set(err, HC_ENOMEM, NULL, "cannot create a mutex");
        goto fail_alloc;
    }
    /* The first connection applies the migrations and proves the path. */
    hc_store *first = hc_store_open(path, err);
    if (!first)
        goto fail_mutex;
    pool->idle[pool->nidle++] = first;
    return pool;

fail_mutex:
    pthread_mutex_destroy(&pool->mu);
fail_alloc:
    free(pool->path);
    free(pool->idle);
    free(pool);
    return NULL;
}

void hc_store_pool_free(hc_store_pool *pool)
{
    if (!pool)
        return;
    for (size_t i = 0; i < pool->nidle; i++)
        hc_store_close(pool->idle[i]);
    pthread_mutex_destroy(&pool->mu);
    free(pool->idle);
    free(pool->path);
    free(pool);
}

hc_store *hc_store_pool_get(hc_store_pool *pool, hc_error *err)
{
    hc_store *db = NULL;
    pthread_mutex_lock(&pool->mu);
    if (pool->nidle > 0)
        db = pool->idle[--pool->nidle];
    pthread_mutex_unlock(&pool->mu);
    if (!db)
        db = hc_store_open(pool->path, err);
    return db;
}

void hc_store_pool_put(hc_store_pool *pool, hc_store *db)
{
    if (!db)
        return;
    /* A connection left inside a transaction (a bug upstream) must not
     * leak its write lock into the next borrower. */
    hc__rollback(db);
    pthread_mutex_lock(&pool->mu);
    if (pool->nidle < pool->max_idle) {
        pool->idle[pool->nidle++] = db;
        db = NULL;
    }
    pthread_mutex_unlock(&pool->mu);
    hc_store_close(db);
}
