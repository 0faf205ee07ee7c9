/* hertzchain — the replicas of ensemble jobs in the store (migration 6).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A job whose spec asks for "ensemble": {"replicas": K > 1} has one row
 * per replica r = 0 … K-1 with its state, progress, results and (r >= 1)
 * checkpoint.  Replica 0 records the job's streams and curves and keeps
 * its checkpoint in the job's own (hc_store_append), so its rows and its
 * checkpoint stay in one transaction; replicas r >= 1 store no rows.
 * Every state change is one durable transaction guarded by the state it
 * leaves, as for jobs (HC_STORE_ECONFLICT when it does not apply).
 */
#ifndef HC_STORE_REPLICAS_H
#define HC_STORE_REPLICAS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "store/store.h"

typedef struct hc_replica_row {
    int replica;
    hc_job_state state;
    int error_code;             /* a failed replica's status, else 0 */
    char *error;                /* malloc'ed, or NULL */
    hc_job_progress progress;   /* as last stored (r >= 1: at each
                                   checkpoint; every replica: at its end) */
    int64_t checkpoint_step;    /* r >= 1: the stored checkpoint's, or -1 */
    char *results_json;         /* malloc'ed (a succeeded replica, when
                                   asked for), or NULL */
} hc_replica_row;

/* Make the rows 0 … k-1 of job_id, queued, unless it has rows already
 * (*created tells which), in one transaction. */
int hc_store_replicas_create(hc_store *db, int64_t job_id, int k,
                             bool *created, hc_error *err);

/* Every row of job_id in replica order (*n = 0 when none yet; a cache hit
 * reads its source's, as its streams); results only when with_results.
 * HC_STORE_ENOTFOUND for no such job.  Free with hc_replica_rows_free. */
int hc_store_replicas_get(hc_store *db, int64_t job_id, bool with_results,
                          hc_replica_row **rows, size_t *n, hc_error *err);
void hc_replica_rows_free(hc_replica_row *rows, size_t n); /* accepts NULL */

/* queued → running (HC_STORE_ECONFLICT: it is running or final). */
int hc_store_replica_start(hc_store *db, int64_t job_id, int replica,
                           hc_error *err);
/* running → queued for one replica: a derivation that could not finish
 * (derive.c) hands it back to be run (HC_STORE_ECONFLICT: not running). */
int hc_store_replica_requeue(hc_store *db, int64_t job_id, int replica,
                             hc_error *err);
/* Start-up recovery: every running replica of job_id back to queued. */
int hc_store_replicas_requeue(hc_store *db, int64_t job_id, hc_error *err);
/* Cancel or a failed sibling: every queued replica of job_id cancelled. */
int hc_store_replicas_cancel_queued(hc_store *db, int64_t job_id,
                                    hc_error *err);

/* Replica r >= 1 (no stored rows): replace its checkpoint (step, bytes)
 * and its progress, while it runs. */
int hc_store_replica_checkpoint_put(hc_store *db, int64_t job_id, int replica,
                                    int64_t step, const void *data,
                                    size_t size,
                                    const hc_job_progress *progress,
                                    hc_error *err);
/* Its checkpoint: *data malloc'ed (free()), NULL and *step = -1 when none. */
int hc_store_replica_checkpoint_get(hc_store *db, int64_t job_id, int replica,
                                    void **data, size_t *size, int64_t *step,
                                    hc_error *err);

/* running → succeeded (results_json required) / failed (code, message) /
 * cancelled, with its final progress; its checkpoint is deleted in the same
 * transaction (replica 0's: the job's). */
int hc_store_replica_finish(hc_store *db, int64_t job_id, int replica,
                            hc_job_state state, const char *results_json,
                            int error_code, const char *error_message,
                            const hc_job_progress *progress, hc_error *err);

#endif
