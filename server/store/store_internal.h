/* hertzchain — internals shared by the store's source files.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_STORE_INTERNAL_H
#define HC_STORE_INTERNAL_H

#include <sqlite3.h>

#include <stdint.h>

#include "store/statements.h"
#include "store/store.h"

struct hc_store {
    sqlite3 *db;
    char *path;
    /* One prepared statement per listed statement (statements.h), made on
     * first use: sized at compile time, it cannot overflow. */
    sqlite3_stmt *stmts[HC__STMT_COUNT];
};

/* ---- the statement idiom --------------------------------------------
 *
 *     hc__query q;
 *     int rc = hc__q_open(&q, db, HC__STMT_JOB_GET, err);
 *     hc__q_i64(&q, ":id", id);
 *     if (rc == HC_OK)
 *         rc = hc__q_ready(&q);       // every bind checked here, once
 *     ... sqlite3_step(q.st) ...
 *
 * The binds are sticky: after the first failure (an unknown name, a bind
 * SQLite refused, or an open that failed) the others do nothing, and
 * hc__q_ready / hc__q_exec return that failure.  A name the statement does
 * not have, and a parameter never bound, are HC_EINTERNAL naming the
 * statement and the parameter: programming errors, caught by every test
 * that runs the statement. */
typedef struct hc__query {
    hc_store *db;
    sqlite3_stmt *st;       /* owned by the connection; NULL if open failed */
    hc__stmt_id id;
    hc_error *err;
    int rc;                 /* HC_OK or the first failure */
    uint64_t bound;         /* bit i-1: parameter i was bound */
} hc__query;

/* The listed statement id, reset and unbound, into q.  Returns HC_OK or
 * the status of the failed prepare (also kept in q->rc). */
int hc__q_open(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err);
/* hc__begin, then hc__q_open: the opening of every one-statement write.
 * On failure nothing is left open (rolled back) and the status returned. */
int hc__q_begin(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err);

/* A listed statement prepared for the caller alone (a reader that keeps
 * it across calls while other queries use the connection's cached
 * ones): binds and readiness as hc__q_open's; hc__q_rebind empties it
 * for the next use (err: where its failures go now); hc__q_finalize
 * releases it (accepts one that failed to prepare). */
int hc__q_prepare(hc__query *q, hc_store *db, hc__stmt_id id, hc_error *err);
void hc__q_rebind(hc__query *q, hc_error *err);
void hc__q_finalize(hc__query *q);

/* hc__q_open, hc__q_i64(name, v), hc__q_ready: the opening of every
 * statement keyed by one id.  HC_OK with q ready to step, or the status. */
int hc__q_open_id(hc__query *q, hc_store *db, hc__stmt_id id,
                  const char *name, int64_t v, hc_error *err);

/* Bind by name (":name").  text/blob with SQLITE_TRANSIENT (text) or
 * SQLITE_STATIC (blob: the caller keeps it alive until the statement is
 * stepped); NULL text binds SQL NULL.  field names the value in the error
 * of a bind SQLite refused (SQLITE_NOMEM, SQLITE_TOOBIG). */
void hc__q_i64(hc__query *q, const char *name, int64_t v);
void hc__q_f64(hc__query *q, const char *name, double v);
void hc__q_null(hc__query *q, const char *name);
void hc__q_text(hc__query *q, const char *name, const char *text,
                const char *field);
void hc__q_blob(hc__query *q, const char *name, const void *data,
                size_t size, const char *field);
/* The seven progress parameters (HC__PROGRESS_SET's names), or NULL for
 * each when p is NULL. */
void hc__q_progress(hc__query *q, const hc_job_progress *p);

/* HC_OK when every parameter of the statement is bound and no bind
 * failed; otherwise that status, err filled. */
int hc__q_ready(hc__query *q);
/* hc__q_ready, then step until DONE (context names the operation in a
 * SQLite error) and reset. */
int hc__q_exec(hc__query *q, const char *context);

/* The end of a row loop over the ready q: resets it; HC_OK when the loop
 * ended at SQLITE_DONE (step: the last sqlite3_step result) with no copy
 * failed (oom), else HC_ENOMEM, or the SQLite error naming context. */
int hc__q_rows_end(hc__query *q, int step, int oom, const char *context);
/* Step the ready q once and reset it: the first row's integer column 0 in
 * *v (and *found true), or *found false and *v untouched when there is no
 * row; a step error is the SQLite error naming context.  found may be NULL
 * where no row is no answer to tell apart. */
int hc__q_scalar_i64(hc__query *q, const char *context, int64_t *v,
                     bool *found);

/* Fill err from the connection's last SQLite error (context names the
 * operation) and return the matching status: HC_STORE_EBUSY for
 * SQLITE_BUSY/LOCKED, HC_ENOMEM for SQLITE_NOMEM, else HC_EIO. */
int hc__sql_error(hc_store *db, const char *context, hc_error *err);

/* BEGIN IMMEDIATE / COMMIT / ROLLBACK.  rollback never fails (it is the
 * unwinding path) and is a no-op outside a transaction. */
int hc__begin(hc_store *db, hc_error *err);
int hc__commit(hc_store *db, hc_error *err);
void hc__rollback(hc_store *db);

/* Run a statement that returns no rows: step until DONE.  Resets it. */
int hc__exec_stmt(hc_store *db, sqlite3_stmt *st, const char *context,
                  hc_error *err);

/* A malloc'ed copy of the text column i, or NULL for SQL NULL. The caller
 * frees it.  *oom is set when the copy failed for a non-NULL value. */
char *hc__column_strdup(sqlite3_stmt *st, int i, int *oom);

/* Inside the caller's transaction (a sweep's): insert one queued job, or
 * one cache hit copying from_id, exactly as hc_store_job_insert /
 * hc_store_job_insert_cached do but without a transaction or the owner
 * check of their own (hc__check_owner, once per transaction).  A queued
 * job's predicted_bytes is reserved in its own row, as
 * hc_store_job_set_predicted would set it. */
int hc__job_insert_queued_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, bool cache, double size,
                             int64_t predicted_bytes, int64_t *id_out,
                             hc_error *err);
/* Inside the caller's transaction: set job id's canonical key (64 hex;
 * hc_store_job_canonical_set without a transaction of its own). */
int hc__job_canonical_set_tx(hc_store *db, int64_t id, const char *key,
                             hc_error *err);
/* Inside the caller's transaction: set job id's predicted_bytes. */
int hc__job_set_predicted_tx(hc_store *db, int64_t id, int64_t bytes,
                             hc_error *err);
int hc__job_insert_cached_tx(hc_store *db, int64_t owner_id,
                             const char *name, const char *spec_json,
                             const char *spec_hash, double size,
                             int64_t from_id, int64_t *id_out, hc_error *err);
/* Inside a transaction: the owner exists and is not revoked
 * (HC_STORE_ENOTFOUND / HC_STORE_ECONFLICT otherwise). */
int hc__check_owner(hc_store *db, int64_t owner_id, hc_error *err);

/* The job whose recorded data (streams, curves) job_id reads: job_id itself
 * or its cached_from.  HC_STORE_ENOTFOUND when the job is missing. */
int hc__data_job(hc_store *db, int64_t job_id, int64_t *data_id,
                 hc_error *err);

/* Little-endian encoding of doubles and int64s, independent of the host. */
void hc__put_le64(unsigned char *p, uint64_t v);
uint64_t hc__get_le64(const unsigned char *p);

#endif
