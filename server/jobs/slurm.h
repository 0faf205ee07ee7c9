/* hertzchain — the Slurm executor's internals: the command runner and the
 * dispatcher thread that replaces the worker threads under
 * --executor slurm.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The seam: the pool (pool.c) owns submission, limits, the cache, the fair
 * queue and the live view whatever the executor; only what happens after a
 * pick differs.  A local worker runs the job (runner.c); the Slurm
 * dispatcher hands it over (sbatch), watches it (one squeue per interval
 * for every job in flight), reads its progress file into the live view,
 * and imports its outputs through the runner's own store path
 * (hc__import_job) when it completes.
 */
#ifndef HC_JOBS_SLURM_H
#define HC_JOBS_SLURM_H

#include <stddef.h>

#include "common/textbuf.h"
#include "hertzchain/error.h"

struct hc_pool;

/* What a command printed and how it ended. */
typedef struct hc__slurm_out {
    hc__textbuf out, err;   /* NUL-terminated; err capped at 64 KiB */
    int exit_status;        /* exit code, 128 + signal, -1 unknown */
    double duration_s;      /* wall time of the call */
} hc__slurm_out;

/* Run argv[0] (looked up in PATH) with argv, no shell, stdin /dev/null;
 * stdout capped at max_out bytes.  HC_OK when it ran to its end (whatever
 * its exit status), HC_EIO when it could not start, outlived timeout_s
 * (killed) or printed too much.  o is filled either way; clear it with
 * hc__slurm_out_clear. */
int hc__slurm_run(const char *const *argv, double timeout_s, size_t max_out,
                  hc__slurm_out *o, hc_error *err);
void hc__slurm_out_clear(hc__slurm_out *o);

/* The dispatcher (slurm.c). */
typedef struct hc__slurm hc__slurm;

/* Check the configuration (spool directory present and writable, paths a
 * job script can quote) and make the dispatcher; NULL with err filled. */
hc__slurm *hc__slurm_new(struct hc_pool *pool, hc_error *err);
/* The dispatcher thread's body: until the pool stops. */
void *hc__slurm_main(void *arg);
void hc__slurm_free(hc__slurm *s);   /* accepts NULL */

#endif
