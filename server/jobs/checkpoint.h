/* hertzchain — the checkpoint of a job's run: the integrator, the
 * analyses' collector and the stored series' vmax envelope, in one blob.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * One format for every executor: the local pool keeps it in the database
 * (checkpoints table), `hertzchaind run --checkpoint-every S` in its output
 * directory (a Slurm job, requeued or preempted, resumes from it).  Loaded
 * into a fresh sim and collector of the same spec and engine build, the
 * run goes on exactly as an uninterrupted one: bit-identical rows and
 * results.
 */
#ifndef HC_JOBS_CHECKPOINT_H
#define HC_JOBS_CHECKPOINT_H

#include <stddef.h>

#include "hertzchain/analysis.h"
#include "hertzchain/error.h"
#include "hertzchain/sim.h"

/* A growable buffer holding the last built checkpoint (data[0..used)). */
typedef struct hc_job_ckpt {
    void *data;
    size_t cap, used;
} hc_job_ckpt;

/* Build the checkpoint of sim, col and env into ck (grown as needed). */
int hc_job_checkpoint_build(hc_job_ckpt *ck, const hc_sim *sim,
                            const hc_collector *col,
                            const hc_series_envelope *env, hc_error *err);

/* Load a checkpoint into a fresh sim and collector (and env).
 * HC_ECHECKPOINT when it does not fit them (another engine build, another
 * format, damage): the caller starts over with fresh ones (both may be
 * half-loaded). */
int hc_job_checkpoint_load(hc_sim *sim, hc_collector *col,
                           hc_series_envelope *env, const void *data,
                           size_t size, hc_error *err);

/* Free the buffer (accepts a zeroed one). */
void hc_job_checkpoint_free(hc_job_ckpt *ck);

#endif
