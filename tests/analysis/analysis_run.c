/* A real engine run feeding a collector, for the analysis tests.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "analysis_run.h"

#include <stdio.h>

/* See the header. */
int hcta_on_series(void *ctx, const hc_sample *s)
{
    hcta_feed *f = ctx;
    if (!(hc_sim_sample_purpose(f->sim, HC_STREAM_SERIES, s->step) &
          HC_PURPOSE_ANALYSE))
        return 0;
    return hc_collector_series(f->c, s);
}

/* See the header. */
int hcta_on_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                   const double *values, size_t count)
{
    hcta_feed *f = ctx;
    if (!(hc_sim_sample_purpose(f->sim, stream, step) & HC_PURPOSE_ANALYSE))
        return 0;
    return hc_collector_vector(f->c, stream, step, t_us, values, count);
}

/* See the header. */
hc_analysis_results *hcta_run(const hc_spec *spec, hc_run_summary *sum)
{
    hc_error err;
    hc_error_clear(&err);
    hc_record_plan plan;
    if (hc_record_plan_from_spec(spec, &plan, &err) != HC_OK) {
        fprintf(stderr, "# hc_record_plan_from_spec: %s\n", err.message);
        return NULL;
    }
    hc_analysis_extend_plan(spec, &plan);
    hc_sim *sim = hc_sim_new(spec, &plan, &err);
    if (!sim) {
        fprintf(stderr, "# hc_sim_new: %s (%s)\n", err.message, err.field);
        return NULL;
    }
    hc_analysis_results *res = NULL;
    hc_collector *c = hc_collector_new(spec, hc_sim_system(sim), hc_sim_plan(sim), &err);
    if (!c) {
        fprintf(stderr, "# hc_collector_new: %s\n", err.message);
        goto done;
    }
    hcta_feed f = {c, sim};
    hc_sink sink = {.ctx = &f, .series = hcta_on_series,
                    .vector = hcta_on_vector};
    int rc = hc_sim_run(sim, &sink, &err);
    if (rc != HC_OK) {
        fprintf(stderr, "# hc_sim_run: %s\n", err.message);
        goto done;
    }
    *sum = *hc_sim_summary(sim);
    if (hc_analysis_run(c, sum, &res, &err) != HC_OK)
        fprintf(stderr, "# hc_analysis_run: %s\n", err.message);
    printf("# run: dt %.4g us, %lld steps, %.3f s integration, %.3f s analyses\n",
           sum->dt_us, (long long)sum->steps, sum->wall_seconds,
           res ? res->analysis_seconds : -1.0);
done:
    hc_collector_free(c);
    hc_sim_free(sim);
    return res;
}
