/* hertzchain — sweeps in the jobs layer: submitting one (every run
 * admitted as the same job alone would be, all stored in one transaction)
 * and the state of a sweep, derived from its runs in one place.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The HTTP layer parses, authorizes and replies; what a sweep is made of
 * and what state it is in is decided here, so the API, the CLI (through
 * the API) and any later caller agree.
 */
#ifndef HC_JOBS_SWEEPS_H
#define HC_JOBS_SWEEPS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <jansson.h>

#include "jobs/jobs.h"
#include "store/sweeps.h"
#include "sweep/sweep.h"

/* Submit the sweep request (schema/api-v1.md, "Sweeps and scenes") for
 * user: the one place a sweep is admitted and stored.  In order, changing
 * nothing on failure:
 *   1. parse and expand it (hc_sweep_request_from_json, hc_sweep_expand:
 *      every point's spec is checked; HC_EINVAL naming the field);
 *   2. refuse it whole when the pool is stopping (HC_JOBS_ESTOPPING);
 *   3. prepare every run as hc_pool_submit would (its spec parsed once,
 *      its storage predicted -- a prediction that fails refuses the sweep
 *      with its HC_EINVAL --, the per-job size limit, canonical text and
 *      cache key); a run over the size limit is kept as refused with the
 *      limit's message;
 *   4. under the pool's submission lock, check the sweep's storage as a
 *      whole (hc_pool_storage_check over every run: HC_JOBS_EQUOTA,
 *      HC_JOBS_EDISK, or for a one-run sweep HC_JOBS_ESTORAGE -- the 413s
 *      quota_exceeded, insufficient_storage, storage_limit), then store
 *      the sweep, its jobs and its runs in ONE transaction
 *      (hc_store_sweep_insert), deciding in it per run as hc_pool_submit
 *      does: a cache hit, else the per-job storage limit and the per-user
 *      queue limit (a refused run, with the job's own message), else a
 *      queued job reserving its predicted bytes;
 *   5. queue the new jobs in memory.
 * A crash before 4 commits leaves nothing; after, the whole sweep (its
 * queued jobs are loaded by the next start).  *sweep_id gets the id and,
 * when ex_out is not NULL, *ex_out the expansion as stored (the caller
 * frees it with hc_sweep_expansion_free; NULL on failure), which spares a
 * reply reading it back (hc_sweep_view_load's given).  request is the
 * caller's (not stolen); a scene's request is built by the caller. */
int hc_sweep_submit(hc_pool *pool, hc_store *db, const hc_user *user,
                    const json_t *request, int64_t *sweep_id,
                    hc_sweep_expansion **ex_out, hc_error *err);

/* The runs of sweep_id in run order (hc_store_sweep_runs) with the pool's
 * live state and progress overlaid on those it holds.  *runs malloc'ed
 * (hc_sweep_runs_free). */
int hc_sweep_runs_live(hc_pool *pool, hc_store *db, int64_t sweep_id,
                       hc_sweep_run_row **runs, size_t *count, hc_error *err);

/* Everything a sweep object is made of: its row, the runs (the pool's
 * live state overlaid), and with full the expansion and every succeeded
 * run's results. */
typedef struct hc_sweep_view {
    hc_sweep_row row;            /* request_json, expansion_json left out */
    hc_sweep_expansion *ex;      /* full only */
    hc_sweep_run_row *runs;
    size_t n_runs;
    json_t **results;            /* full only: [n_runs], NULL where none */
} hc_sweep_view;

/* Load sweep id into *v.  given, when not NULL, is its expansion as just
 * stored (hc_sweep_submit's ex_out), taken over, which spares reading the
 * stored text back.  HC_STORE_ENOTFOUND when missing; visibility is the
 * caller's check.  The caller clears *v (hc_sweep_view_clear), also after
 * a failure. */
int hc_sweep_view_load(hc_pool *pool, hc_store *db, int64_t id, bool full,
                       hc_sweep_expansion *given, hc_sweep_view *v,
                       hc_error *err);
void hc_sweep_view_clear(hc_sweep_view *v);

/* Runs of a sweep (or of one point) by state; a run without a job (refused
 * at submission) counts as refused. */
typedef struct hc_sweep_counts {
    int64_t queued, running, succeeded, failed, cancelled, refused;
    double fraction;             /* finished share, running runs by their
                                    progress; 1 for no runs */
} hc_sweep_counts;

hc_sweep_counts hc_sweep_count_runs(const hc_sweep_run_row *runs, size_t n);

/* The state of a sweep (or a point) from its counts and whether it was
 * cancelled (schema/api-v1.md): "queued", "running", "cancelling",
 * "cancelled", "succeeded", "partial" or "failed".  Static string. */
const char *hc_sweep_state(const hc_sweep_counts *c, bool cancelled);

/* The state a run shows: its job's state name, or "refused". */
const char *hc_sweep_run_state(const hc_sweep_run_row *run);

/* Cancel sweep_id: mark it (the first time is kept) and cancel each of its
 * unfinished jobs (hc_pool_cancel: queued ones at once, running ones at
 * their next progress call).  HC_STORE_ENOTFOUND when missing; visibility
 * is the caller's check. */
int hc_sweep_cancel(hc_pool *pool, hc_store *db, int64_t sweep_id,
                    hc_error *err);

#endif
