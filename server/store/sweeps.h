/* hertzchain — sweeps in the SQLite store (migration 0002_sweeps.sql).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A sweep is a batch of ordinary jobs: the jobs are submitted one by one
 * through the pool (hc_pool_submit), so scheduling, the cache and the
 * per-user limits are the jobs' own; the store only keeps the request, its
 * expansion, and which job runs which point.  Same threading and error
 * rules as store.h.  Statements are prepared per call (sweeps are rare next
 * to job traffic), so the connection's statement cache is not used.
 */
#ifndef HC_STORE_SWEEPS_H
#define HC_STORE_SWEEPS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "store/store.h"

#define HC_SWEEP_ROW_NAME_MAX 128

/* A row of the sweeps table (owner's name joined in). */
typedef struct hc_sweep_row {
    int64_t id;
    int64_t owner_id;
    char owner[HC_USER_NAME_MAX];
    char name[HC_SWEEP_ROW_NAME_MAX];
    int64_t created_us, cancelled_us;   /* 0 = not cancelled */
    int64_t n_points, n_runs;
    char *request_json;                 /* malloc'ed, or NULL when left out */
    char *expansion_json;               /* malloc'ed, or NULL when left out */
} hc_sweep_row;

/* Free the strings of a row and zero it.  Accepts NULL. */
void hc_sweep_row_clear(hc_sweep_row *row);

/* One run of a sweep with its job's state joined in. */
typedef struct hc_sweep_run_row {
    int64_t run, point;
    int replica;
    int64_t job_id;                 /* 0 when the submission was refused */
    int error_code;                 /* the refusal's or the failed job's */
    char *error;                    /* malloc'ed message, or NULL */
    int job_state;                  /* hc_job_state, or -1 without a job */
    double fraction;                /* the job's stored progress, 0..1 */
} hc_sweep_run_row;

void hc_sweep_runs_free(hc_sweep_run_row *runs, size_t count);

/* Insert a sweep and its n_runs run rows (job_id NULL, point = run /
 * replicas, replica = run % replicas) in one transaction.  *id_out gets
 * the id.  HC_STORE_ENOTFOUND when the owner is missing, HC_EINVAL on bad
 * arguments (nothing inserted). */
int hc_store_sweep_insert(hc_store *db, int64_t owner_id, const char *name,
                          const char *request_json,
                          const char *expansion_json, int64_t n_points,
                          int replicas, int64_t *id_out, hc_error *err);

/* Record the outcome of submitting run `run`: its job id, or 0 with the
 * refusal's code and message. */
int hc_store_sweep_run_set(hc_store *db, int64_t sweep_id, int64_t run,
                           int64_t job_id, int error_code, const char *error,
                           hc_error *err);

/* Read a sweep; with_json fills request_json and expansion_json.
 * HC_STORE_ENOTFOUND when missing.  The caller clears *out. */
int hc_store_sweep_get(hc_store *db, int64_t id, bool with_json,
                       hc_sweep_row *out, hc_error *err);

/* The runs of a sweep in run order, each with its job's state, stored
 * progress and (for a failed job) error.  *out malloc'ed
 * (hc_sweep_runs_free). */
int hc_store_sweep_runs(hc_store *db, int64_t sweep_id,
                        hc_sweep_run_row **out, size_t *count,
                        hc_error *err);

/* A page of sweeps, newest first, without their JSON; owner_id 0 = all.
 * limit 1..200 (0 = 50); cursor 0 = from the newest, else ids < cursor;
 * *next_cursor 0 on the last page.  *out malloc'ed: clear each row, then
 * free() the array (hc_sweep_list_free does both). */
int hc_store_sweep_list(hc_store *db, int64_t owner_id, size_t limit,
                        int64_t cursor, hc_sweep_row **out, size_t *count,
                        int64_t *next_cursor, hc_error *err);
void hc_sweep_list_free(hc_sweep_row *rows, size_t count);

/* Mark a sweep cancelled (first time only: a second call keeps the first
 * time).  The jobs are the caller's to cancel (hc_pool_cancel).
 * HC_STORE_ENOTFOUND when missing. */
int hc_store_sweep_mark_cancelled(hc_store *db, int64_t id, hc_error *err);

#endif
