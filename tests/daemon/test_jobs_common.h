/* Helpers of the job-pool tests and the fault test (header only, static
 * inline functions: a file uses the ones it needs). */
#ifndef TEST_JOBS_COMMON_H
#define TEST_JOBS_COMMON_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/clock.h"
#include "hc_test_util.h"
#include "jobs/jobs.h"
#include "store/store.h"

static inline void tj_sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* A chain of n steel grains between steel walls, t_end µs, dt from the
 * default tolerance, only the series recorded (every 1 µs). */
static inline hc_spec *tj_spec(int n, double t_end_us)
{
    hc_spec *s = hct_spec(n, "stainless_steel", t_end_us, 0, 0);
    snprintf(s->name, sizeof s->name, "test chain n=%d", n);
    return s;
}

/* Poll the job until it is in a final state or timeout_s passes; returns
 * the state (or -1 on timeout). */
static inline int tj_wait_final(hc_store *db, int64_t id, double timeout_s)
{
    double end = hc__now_monotonic() + timeout_s;
    while (hc__now_monotonic() < end) {
        hc_job job;
        hc_error err;
        if (hc_store_job_get(db, id, false, &job, &err) != HC_OK)
            return -1;
        int st = job.state;
        hc_job_clear(&job);
        if (hc_job_state_final(st))
            return st;
        tj_sleep_ms(5);
    }
    return -1;
}

/* A pool config on path with the test's knobs. */
static inline hc_pool_config tj_config(const char *path, int workers, bool paused)
{
    hc_pool_config cfg;
    hc_pool_config_init(&cfg);
    cfg.db_path = path;
    cfg.workers = workers;
    cfg.start_paused = paused;
    return cfg;
}

/* A pool of one worker on path, started paused or not; the test fails
 * when it cannot be made.  The caller frees it (hc_pool_free). */
static inline hc_pool *tj_pool(const char *path, bool paused)
{
    hc_pool_config cfg = tj_config(path, 1, paused);
    hc_error err;
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!pool)
        fail_msg("hc_pool_new(%s): %s", path, err.message);
    return pool;
}

#endif
