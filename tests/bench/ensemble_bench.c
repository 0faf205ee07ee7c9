/* Benchmark: what an ensemble job costs against the single runs it
 * replaces (issue 14: <= 1.1x the sum of 8 single runs of wall time per
 * core).  Steel N = 38, D_w = 19 walls, 100000 us at the default
 * tolerance; 8 replicas.
 *
 *   singles: the 8 replica specs (hc_spec_replica) as 8 single jobs on a
 *            pool of 1 worker, one after the other: the sum of their wall
 *            times (started .. finished) and of their CPU seconds;
 *   ensemble: one job with "ensemble": {"replicas": 8} on a pool of W
 *            workers: its wall time x W (wall time per core) and its CPU
 *            seconds (every replica's worker thread).
 * Printed: both ratios.  The CPU ratio does not depend on what else the
 * machine runs; the wall ratio does (a shared core stretches the
 * ensemble's wall time), so both are shown.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "hertzchain/spec.h"
#include "jobs/jobs.h"
#include "store/store.h"

enum { K = 8 };

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static hc_spec *reference(void)
{
    hc_spec *s = malloc(sizeof *s);
    hc_spec_init(s);
    s->n = 38;
    s->t_end_us = 100000;
    s->left.kind = s->right.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = s->right.d_prefactor = 19.0;
    s->cache = false;
    return s;
}

/* Wait until job id is final; its wall seconds (started .. finished). */
static int wait_job(hc_store *db, int64_t id, double *wall)
{
    for (;;) {
        hc_job job;
        hc_error err;
        if (hc_store_job_get(db, id, false, &job, &err) != HC_OK)
            return -1;
        int st = job.state;
        *wall = 1e-6 * (double)(job.finished_us - job.started_us);
        hc_job_clear(&job);
        if (hc_job_state_final(st))
            return st == HC_JOB_SUCCEEDED ? 0 : -1;
        sleep_ms(20);
    }
}

/* The worker CPU seconds of every job of user id (the store's account). */
static double cpu_of(hc_store *db, int64_t user_id)
{
    hc_user_usage us;
    hc_error err;
    return hc_store_user_usage(db, user_id, &us, &err) == HC_OK
               ? us.cpu_seconds : -1;
}

static hc_pool *pool_on(const char *path, int workers)
{
    hc_pool_config cfg;
    hc_pool_config_init(&cfg);
    cfg.db_path = path;
    cfg.workers = workers;
    hc_error err;
    hc_pool *pool = hc_pool_new(&cfg, &err);
    if (!pool)
        fprintf(stderr, "pool: %s\n", err.message);
    return pool;
}

int main(void)
{
    char dir[] = "/tmp/hc-ensemble-bench-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char path[256];
    snprintf(path, sizeof path, "%s/bench.db", dir);
    hc_error err;
    hc_store *db = hc_store_open(path, &err);
    char tok[HC_TOKEN_HEX_LEN + 1];
    hc_user u, ue;
    if (!db || hc_store_user_add(db, "singles", false, tok, &u, &err) != HC_OK
        || hc_store_user_add(db, "ensemble", false, tok, &ue, &err) != HC_OK) {
        fprintf(stderr, "store: %s\n", err.message);
        return 1;
    }
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    int workers = cpus >= K ? K : cpus > 1 ? (int)cpus : 1;
    hc_spec *base = reference();
    base->ensemble.replicas = K;
    base->ensemble.perturbation = 1e-6;

    /* The 8 single runs, one at a time. */
    hc_pool *pool = pool_on(path, 1);
    if (!pool)
        return 1;
    hc_spec *one = malloc(sizeof *one);
    double wall_single = 0;
    for (int r = 0; r < K; r++) {
        int64_t id;
        double w;
        if (hc_spec_replica(base, HC_REPLICA_NUDGE, r, 1e-6, one, &err) != HC_OK
            || hc_pool_submit(pool, db, &u, one, &id, &err) != HC_OK
            || wait_job(db, id, &w) != 0) {
            fprintf(stderr, "single %d: %s\n", r, err.message);
            return 1;
        }
        printf("single replica %d: wall %.3f s\n", r, w);
        wall_single += w;
    }
    double cpu_single = cpu_of(db, u.id);
    hc_pool_free(pool);

    printf("singles: %d runs, wall %.3f s summed, cpu %.3f s summed\n", K,
           wall_single, cpu_single);

    /* The ensemble on 1 worker (what the ensemble's own machinery costs),
     * then on every worker (plus what running replicas side by side costs
     * on this machine: shared caches, SMT siblings, other users). */
    int nw = workers > 1 ? 2 : 1;
    int wlist[2] = {1, workers};
    hc_user users[2] = {ue, ue};
    if (nw == 2 && hc_store_user_add(db, "ensemble-w", false, tok, &users[1],
                                     &err) != HC_OK)
        return 1;
    for (int i = 0; i < nw; i++) {
        pool = pool_on(path, wlist[i]);
        if (!pool)
            return 1;
        int64_t id;
        double wall_ens;
        double t0 = hc__now_monotonic();
        if (hc_pool_submit(pool, db, &users[i], base, &id, &err) != HC_OK
            || wait_job(db, id, &wall_ens) != 0) {
            fprintf(stderr, "ensemble: %s\n", err.message);
            return 1;
        }
        double elapsed = hc__now_monotonic() - t0;
        hc_pool_free(pool);
        double cpu_ens = cpu_of(db, users[i].id);
        printf("ensemble: %d replicas on %d worker(s), wall %.3f s (%.3f s "
               "from submit), cpu %.3f s\n", K, wlist[i], wall_ens, elapsed,
               cpu_ens);
        printf("  ratio wall x workers / sum of single walls: %.3f "
               "(goal <= 1.1)\n", wall_ens * wlist[i] / wall_single);
        printf("  ratio cpu / sum of single cpu: %.3f (goal <= 1.1)\n",
               cpu_ens / cpu_single);
    }
    FILE *la = fopen("/proc/loadavg", "r");
    char load[64] = "?";
    if (la && fgets(load, sizeof load, la))
        load[strcspn(load, "\n")] = '\0';
    if (la)
        fclose(la);
    printf("load average after: %s (%ld cores)\n", load, cpus);
    hc_store_close(db);
    free(one);
    free(base);
    char rm[400];
    snprintf(rm, sizeof rm, "rm -rf '%s'", dir);
    return system(rm) == 0 ? 0 : 1;
}
