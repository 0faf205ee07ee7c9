/* hertzchain — /v1/health, the spec tables (/v1/materials,
 * /v1/spec/defaults, /v1/analyses) and /metrics.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <stdlib.h>

#include "hc_config.h"
#include "hertzchain/material.h"
#include "hertzchain/sim.h"
#include "http/handlers.h"
#include "json/spec_json.h"

enum MHD_Result hc__handle_health(hc__request *rq)
{
    hc_pool_stats st;
    hc_pool_stats_get(rq->srv->pool, &st);
    json_t *doc =
        json_pack("{s:s, s:s, s:s, s:i, s:I, s:i, s:b, s:s}", "status",
                  st.stopping ? "stopping" : "ok", "version", HC_VERSION,
                  "engine", HC_ENGINE_VERSION, "workers", st.workers,
                  "queued", (json_int_t)st.queued, "running", st.running,
                  "paused", st.paused, "executor",
                  st.executor == HC_EXECUTOR_SLURM ? "slurm" : "local");
    if (doc && st.executor == HC_EXECUTOR_SLURM)
        json_object_set_new(
            doc, "slurm",
            json_pack("{s:I, s:I, s:I, s:I, s:I, s:f}", "in_flight",
                      (json_int_t)st.slurm_in_flight, "sbatch_calls",
                      (json_int_t)st.slurm_sbatch_calls, "squeue_calls",
                      (json_int_t)st.slurm_squeue_calls, "scancel_calls",
                      (json_int_t)st.slurm_scancel_calls, "sacct_calls",
                      (json_int_t)st.slurm_sacct_calls, "poll_interval_s",
                      st.slurm_poll_interval_s));
    return hc__reply_json(rq, 200, doc);
}

/* The tables a client builds a spec from, computed by the JSON module from
 * the engine's tables so that no client keeps copies of them (NULL, out of
 * memory, is a 500). */
enum MHD_Result hc__handle_materials(hc__request *rq)
{
    return hc__reply_json(rq, 200, hc_materials_to_json());
}

enum MHD_Result hc__handle_spec_defaults(hc__request *rq)
{
    return hc__reply_json(rq, 200, hc_spec_defaults_to_json());
}

enum MHD_Result hc__handle_analyses(hc__request *rq)
{
    return hc__reply_json(rq, 200, hc_analyses_to_json());
}

enum MHD_Result hc__handle_metrics(hc__request *rq)
{
    /* Job counts, users' activity and request rates are the operator's
     * business: an admin token unless the operator opened them (for a
     * scraper on a trusted network). */
    if (!rq->srv->metrics_public) {
        enum MHD_Result ret;
        if (!hc__authenticate(rq, &ret))
            return ret;
        if (!rq->user.admin)
            return hc__reply_error(rq, 403, "forbidden", NULL,
                                   "/metrics needs an administrator's token "
                                   "(or a daemon started with "
                                   "--metrics-public)");
    }
    hc_pool_stats st;
    hc_pool_stats_get(rq->srv->pool, &st);
    int64_t counts[HC_JOB_STATE_COUNT];
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_job_counts(rq->db, 0, counts, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);

    hc__textbuf b;
    hc__textbuf_init(&b, (size_t)4 << 20);
    hc__textbuf_printf(&b, "# HELP hertzchain_jobs Jobs in the database, by "
                           "state.\n# TYPE hertzchain_jobs gauge\n");
    for (int s = 0; s < HC_JOB_STATE_COUNT; s++)
        hc__textbuf_printf(&b, "hertzchain_jobs{state=\"%s\"} %lld\n",
                           hc_job_state_name(s), (long long)counts[s]);
    hc__textbuf_printf(
        &b,
        "# HELP hertzchain_queue_depth Jobs waiting for a worker.\n"
        "# TYPE hertzchain_queue_depth gauge\n"
        "hertzchain_queue_depth %lld\n"
        "# HELP hertzchain_workers Worker threads.\n"
        "# TYPE hertzchain_workers gauge\n"
        "hertzchain_workers %d\n"
        "# HELP hertzchain_jobs_running Jobs being integrated now.\n"
        "# TYPE hertzchain_jobs_running gauge\n"
        "hertzchain_jobs_running %d\n"
        "# HELP hertzchain_simulated_steps_per_second Integration steps per "
        "second, summed over running jobs.\n"
        "# TYPE hertzchain_simulated_steps_per_second gauge\n"
        "hertzchain_simulated_steps_per_second %.6g\n"
        "# HELP hertzchain_pool_jobs_total Jobs the pool handled since it "
        "started, by outcome.\n"
        "# TYPE hertzchain_pool_jobs_total counter\n"
        "hertzchain_pool_jobs_total{outcome=\"started\"} %lld\n"
        "hertzchain_pool_jobs_total{outcome=\"succeeded\"} %lld\n"
        "hertzchain_pool_jobs_total{outcome=\"failed\"} %lld\n"
        "hertzchain_pool_jobs_total{outcome=\"cancelled\"} %lld\n"
        "hertzchain_pool_jobs_total{outcome=\"cache_hit\"} %lld\n",
        (long long)st.queued, st.workers, st.running, st.steps_per_s,
        (long long)st.jobs_started, (long long)st.jobs_succeeded,
        (long long)st.jobs_failed, (long long)st.jobs_cancelled,
        (long long)st.cache_hits);
    if (st.executor == HC_EXECUTOR_SLURM)
        hc__textbuf_printf(
            &b,
            "# HELP hertzchain_slurm_jobs_in_flight Jobs handed to Slurm "
            "(pending or running there).\n"
            "# TYPE hertzchain_slurm_jobs_in_flight gauge\n"
            "hertzchain_slurm_jobs_in_flight %lld\n"
            "# HELP hertzchain_slurm_calls_total Slurm client commands run "
            "since the start, by command.\n"
            "# TYPE hertzchain_slurm_calls_total counter\n"
            "hertzchain_slurm_calls_total{command=\"sbatch\"} %lld\n"
            "hertzchain_slurm_calls_total{command=\"squeue\"} %lld\n"
            "hertzchain_slurm_calls_total{command=\"scancel\"} %lld\n"
            "hertzchain_slurm_calls_total{command=\"sacct\"} %lld\n"
            "# HELP hertzchain_slurm_poll_interval_seconds The squeue "
            "interval now (>= --slurm-poll-s, >= 5x the last call).\n"
            "# TYPE hertzchain_slurm_poll_interval_seconds gauge\n"
            "hertzchain_slurm_poll_interval_seconds %.6g\n",
            (long long)st.slurm_in_flight, (long long)st.slurm_sbatch_calls,
            (long long)st.slurm_squeue_calls,
            (long long)st.slurm_scancel_calls,
            (long long)st.slurm_sacct_calls, st.slurm_poll_interval_s);
    hc__conn_stats cs;
    hc__conn_guard_stats(rq->srv->guard, &cs);
    hc__textbuf_printf(
        &b,
        "# HELP hertzchain_http_connections Open HTTP connections (counted "
        "against --max-connections).\n"
        "# TYPE hertzchain_http_connections gauge\n"
        "hertzchain_http_connections %u\n"
        "# HELP hertzchain_http_connections_refused_total Connections refused "
        "at the connection limit.\n"
        "# TYPE hertzchain_http_connections_refused_total counter\n"
        "hertzchain_http_connections_refused_total %lu\n"
        "# HELP hertzchain_http_connections_cut_total Connections closed at a "
        "request deadline, by phase.\n"
        "# TYPE hertzchain_http_connections_cut_total counter\n"
        "hertzchain_http_connections_cut_total{phase=\"headers\"} %lu\n"
        "hertzchain_http_connections_cut_total{phase=\"body\"} %lu\n",
        cs.open, cs.refused, cs.cut_headers, cs.cut_body);
    if (!hc__metrics_write(rq->srv->metrics, &b) || b.failed) {
        hc__textbuf_finish(&b);
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    }
    size_t len;
    char *text = hc__textbuf_take(&b, &len);
    if (!text)
        return MHD_NO;
    return hc__reply_owned(rq, 200, "text/plain; version=0.0.4; charset=utf-8",
                           text, len);
}
