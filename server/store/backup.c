/* hertzchain — an online backup of the database (`hertzchaind backup`).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * SQLite's online backup API copies every page of the database;
 * sqlite3_backup_step(-1) does it inside one read transaction of the
 * source, and in WAL mode a reader neither blocks the daemon's writers nor
 * sees their later commits, so the copy is the database as it was at one
 * commit while the daemon goes on serving (a step of N pages at a time
 * would restart on every write the daemon makes).  The single-daemon
 * flock is not taken: like `user add`, a backup is a client of the file,
 * not a second daemon (issue 12's lock stays the daemon's).
 *
 * Write discipline (the store's): the copy goes to OUT.partial, created
 * exclusively and 0600 (it holds token hashes and everyone's jobs), is
 * checked with PRAGMA quick_check, fsync'd, then linked to OUT — link(2)
 * fails if OUT exists, so a backup never replaces a file even if one
 * appears meanwhile — and the folder fsync'd: OUT is either absent or a
 * whole, checked database.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <sqlite3.h>

#include "store/store.h"

/* Seconds on the monotonic clock. */
static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* fsync the file or folder at path; false with errno set. */
static bool sync_path(const char *path, bool dir)
{
    int fd = open(path, (dir ? O_RDONLY | O_DIRECTORY : O_RDWR) | O_CLOEXEC);
    if (fd < 0)
        return false;
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    errno = e;
    return rc == 0;
}

/* The folder of path into buf ("." when it names none). */
static void dir_of(const char *path, char *buf, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(buf, len, ".");
    else if (slash == path)
        snprintf(buf, len, "/");
    else
        snprintf(buf, len, "%.*s", (int)(slash - path), path);
}

/* One integer of a query on db, or -1. */
static int64_t count_of(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *q = NULL;
    int64_t n = -1;
    if (sqlite3_prepare_v2(db, sql, -1, &q, NULL) == SQLITE_OK &&
        sqlite3_step(q) == SQLITE_ROW)
        n = sqlite3_column_int64(q, 0);
    sqlite3_finalize(q);
    return n;
}

/* Copy src's main database into dst in one step (one snapshot). */
static int copy_pages(sqlite3 *src, sqlite3 *dst, const char *db_path,
                      hc_store_backup_stats *stats, hc_error *err)
{
    sqlite3_backup *b = sqlite3_backup_init(dst, "main", src, "main");
    if (!b)
        return hc_error_set(err, HC_EIO, "OUT", "backup of %s: %s", db_path,
                            sqlite3_errmsg(dst));
    int rc;
    /* BUSY: a writer held the lock past the busy timeout while the read
     * transaction began (a checkpoint restarting the WAL); try again,
     * boundedly. */
    for (int tries = 0;; tries++) {
        rc = sqlite3_backup_step(b, -1);
        if ((rc != SQLITE_BUSY && rc != SQLITE_LOCKED) || tries >= 100)
            break;
        sqlite3_sleep(100);
    }
    stats->pages = sqlite3_backup_pagecount(b);
    int frc = sqlite3_backup_finish(b);
    if (rc != SQLITE_DONE || frc != SQLITE_OK)
        return hc_error_set(err, HC_EIO, "--db", "backup of %s stopped: %s",
                            db_path,
                            sqlite3_errstr(rc != SQLITE_DONE ? rc : frc));
    return HC_OK;
}

/* quick_check the copy and read its figures. */
static int check_copy(sqlite3 *dst, const char *partial,
                      hc_store_backup_stats *stats, hc_error *err)
{
    sqlite3_stmt *q = NULL;
    bool ok = sqlite3_prepare_v2(dst, "PRAGMA quick_check(1)", -1, &q,
                                 NULL) == SQLITE_OK &&
              sqlite3_step(q) == SQLITE_ROW &&
              strcmp((const char *)sqlite3_column_text(q, 0), "ok") == 0;
    sqlite3_finalize(q);
    if (!ok)
        return hc_error_set(err, HC_EIO, "OUT", "the copy %s fails PRAGMA "
                            "quick_check: %s", partial, sqlite3_errmsg(dst));
    stats->page_size = (int)count_of(dst, "PRAGMA page_size");
    stats->jobs = count_of(dst, "SELECT count(*) FROM jobs");
    stats->running = count_of(dst, "SELECT count(*) FROM jobs WHERE state "
                                   "IN ('queued', 'running')");
    return HC_OK;
}

int hc_store_backup(const char *db_path, const char *out_path,
                    hc_store_backup_stats *stats, hc_error *err)
{
    memset(stats, 0, sizeof *stats);
    double t0 = now_s();
    struct stat st;
    if (lstat(out_path, &st) == 0)
        return hc_error_set(err, HC_EINVAL, "OUT", "%s exists: a backup never "
                            "replaces a file (remove it or name another)",
                            out_path);
    char partial[4200];
    int k = snprintf(partial, sizeof partial, "%s.partial", out_path);
    if (k < 0 || (size_t)k >= sizeof partial)
        return hc_error_set(err, HC_EINVAL, "OUT", "the path %s is too long",
                            out_path);
    /* The source must be a hertzchain database already: never create or
     * touch anything at a mistyped --db. */
    int rc = hc_store_check_file(db_path, HC_STORE_FILE_EXISTING, NULL, err);
    if (rc != HC_OK)
        return rc;
    char out_dir[4200];
    dir_of(out_path, out_dir, sizeof out_dir);
    if (stat(out_dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return hc_error_set(err, HC_EINVAL, "OUT", "the folder %s of %s does "
                            "not exist", out_dir, out_path);
    int fd = open(partial, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        int e = errno;
        return hc_error_set(err, e == EEXIST ? HC_EINVAL : HC_EIO, "OUT",
                            "cannot create %s: %s%s", partial, strerror(e),
                            e == EEXIST ? " (left by an interrupted backup? "
                                          "remove it)"
                                        : "");
    }
    close(fd);

    sqlite3 *src = NULL, *dst = NULL;
    rc = sqlite3_open_v2(db_path, &src, SQLITE_OPEN_READWRITE, NULL);
    if (rc != SQLITE_OK) {
        hc_error_set(err, HC_EIO, "--db", "cannot open %s: %s", db_path,
                     src ? sqlite3_errmsg(src) : sqlite3_errstr(rc));
        goto fail;
    }
    /* The daemon's writers hold the write lock for milliseconds. */
    sqlite3_busy_timeout(src, 10000);
    rc = sqlite3_open_v2(partial, &dst, SQLITE_OPEN_READWRITE, NULL);
    if (rc != SQLITE_OK) {
        hc_error_set(err, HC_EIO, "OUT", "cannot open %s: %s", partial,
                     dst ? sqlite3_errmsg(dst) : sqlite3_errstr(rc));
        goto fail;
    }
    if (copy_pages(src, dst, db_path, stats, err) != HC_OK ||
        check_copy(dst, partial, stats, err) != HC_OK)
        goto fail;
    /* The copy is in WAL mode like its source: fold its WAL in and close
     * it, so that OUT is one self-contained file. */
    sqlite3_exec(dst, "PRAGMA wal_checkpoint(TRUNCATE)", NULL, NULL, NULL);
    rc = sqlite3_close(dst);
    dst = NULL;
    if (rc != SQLITE_OK) {
        hc_error_set(err, HC_EIO, "OUT", "closing %s: %s", partial,
                     sqlite3_errstr(rc));
        goto fail;
    }
    if (!sync_path(partial, false)) {
        hc_error_set(err, HC_EIO, "OUT", "fsync %s: %s", partial,
                     strerror(errno));
        goto fail;
    }
    if (link(partial, out_path) != 0) {
        int e = errno;
        hc_error_set(err, e == EEXIST ? HC_EINVAL : HC_EIO, "OUT",
                     "cannot create %s: %s", out_path, strerror(e));
        goto fail;
    }
    unlink(partial);
    if (!sync_path(out_dir, true)) {
        hc_error_set(err, HC_EIO, "OUT", "fsync of the folder %s: %s",
                     out_dir, strerror(errno));
        sqlite3_close(src);
        return HC_EIO;   /* OUT is whole; only its name may not be durable */
    }
    sqlite3_close(src);
    stats->seconds = now_s() - t0;
    return HC_OK;
fail:
    sqlite3_close(dst);
    sqlite3_close(src);
    unlink(partial);
    char side[4300];
    snprintf(side, sizeof side, "%s-wal", partial);
    unlink(side);
    snprintf(side, sizeof side, "%s-shm", partial);
    unlink(side);
    return err->code ? err->code : HC_EIO;
}
