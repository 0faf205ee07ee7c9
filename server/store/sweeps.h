/* hertzchain — sweeps in the SQLite store (migration 0002_sweeps.sql).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A sweep is a batch of ordinary jobs: the jobs layer (hc_sweep_submit)
 * checks every run as a job submission would, then the sweep, its jobs and
 * its run rows go in together (hc_store_sweep_insert, one transaction), so
 * scheduling, the cache and the per-user limits are the jobs' own; the
 * store keeps the request, its expansion, and which job runs which point.
 * Same threading and error rules as store.h; the statements are the
 * store's listed ones (statements.h).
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

/* One run of a sweep as the store inserts it: what the jobs layer decided
 * before the transaction (the spec checked, canonical and hashed, or the
 * run refused), and what the transaction made of it. */
typedef enum hc_sweep_outcome {
    HC_SWEEP_RUN_QUEUED = 0,     /* a new queued job */
    HC_SWEEP_RUN_CACHED = 1,     /* a succeeded job from the cache */
    HC_SWEEP_RUN_REFUSED = 2     /* no job: error_code / error say why */
} hc_sweep_outcome;

typedef struct hc_sweep_job_in {
    const char *name;            /* the job's name */
    const char *spec_json;       /* canonical; NULL: refused before storing */
    const char *spec_hash;       /* 64 hex characters */
    double size;                 /* grains × steps */
    bool cache;                  /* may be served from (and feed) the cache */
    int64_t predicted_bytes;     /* reserved against the quota when queued */
    const char *canonical_key;   /* a queued job's dimensionless key (64
                                    hex), or NULL / "" for none */
    int error_code;              /* spec_json NULL: the refusal's code */
    const char *error;           /*   and message */
    /* out */
    int64_t job_id;              /* 0 when refused */
    hc_sweep_outcome outcome;
} hc_sweep_job_in;

/* Asked, inside the transaction, before run is queued (not for cache
 * hits): queued is the owner's queued jobs at that moment, those this
 * sweep queued so far included.  HC_OK queues it; any other code refuses
 * the run with refusal's message (the pool's per-user limit). */
typedef int (*hc_sweep_admit_fn)(void *ctx, size_t run, int64_t queued,
                                 hc_error *refusal);

/* Insert a sweep, its jobs and its n_points × replicas run rows (run r is
 * point r / replicas, replica r % replicas, jobs[r]) in ONE transaction:
 * after a crash the database holds the whole sweep or nothing of it.  Per
 * run, in order: refused before storing → a run row with its error; else
 * when jobs[r].cache and a succeeded job has its hash → a cache-hit job;
 * else admit → a queued job, or a run row with admit's refusal.  *id_out
 * gets the sweep's id and every jobs[r] its outcome.  HC_STORE_ENOTFOUND
 * / HC_STORE_ECONFLICT for a missing / revoked owner, HC_EINVAL on bad
 * arguments; on any error nothing is inserted. */
int hc_store_sweep_insert(hc_store *db, int64_t owner_id, const char *name,
                          const char *request_json,
                          const char *expansion_json, int64_t n_points,
                          int replicas, hc_sweep_job_in *jobs,
                          hc_sweep_admit_fn admit, void *admit_ctx,
                          int64_t *id_out, hc_error *err);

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
