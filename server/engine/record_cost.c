/* hertzchain — the row budget of a spec's defaults and the predicted cost
 * of a run, both from the spec alone.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The prediction counts rows with the clocks hc_sim_new builds
 * (hc__sim_timing), so it is the exact number of rows the run emits, not
 * an estimate; bytes are raw, an upper bound of what the store writes.
 */
#include "hertzchain/sim.h"
#include "engine/engine_internal.h"

#include <math.h>
#include <string.h>

#include "hertzchain/system.h"

static const char *const stream_names[] = {
    "series", "ke_density", "grain_velocities", "late_velocities",
    "grain_energies"};

const char *hc_stream_name(int stream)
{
    if (stream < 0 || stream >= (int)(sizeof stream_names / sizeof stream_names[0]))
        return NULL;
    return stream_names[stream];
}

/* The smallest value of the 1-2-5 series (…, 1, 2, 5, 10, 20, …) >= x. */
static double nice_ceil(double x)
{
    double decade = pow(10.0, floor(log10(x)));
    static const double steps[] = {1.0, 2.0, 5.0, 10.0};
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        /* The relative slack keeps 20 000 / 20 000 at 1, not 2. */
        if (steps[i] * decade >= x * (1.0 - 1e-12))
            return steps[i] * decade;
    }
    return 10.0 * decade;
}

void hc_record_budget_apply(hc_spec *spec, unsigned given)
{
    hc_record *r = &spec->record;
    double t = spec->t_end_us;
    if (!(t > 0))
        return;
    if (!(given & HC_RECORD_GIVEN_EVERY))
        r->every_us = t <= HC_BUDGET_SERIES_ROWS * HC_ANALYSIS_RATE_US
                          ? HC_ANALYSIS_RATE_US
                          : nice_ceil(t / HC_BUDGET_SERIES_ROWS);
    if (!(given & HC_RECORD_GIVEN_KE_DENSITY)) {
        double rows = fmin(HC_BUDGET_KE_ROWS,
                           floor(HC_BUDGET_KE_VALUES / (double)spec->n));
        r->ke_density_every_us =
            rows < HC_BUDGET_KE_MIN_ROWS
                ? 0
                : fmax(HC_ANALYSIS_RATE_US, nice_ceil(t / rows));
    }
    if (!(given & HC_RECORD_GIVEN_GRAINS_EVERY) ||
        r->grain_velocities_every_us == 0)
        r->grain_velocities_every_us = r->every_us;
}

int hc_record_cost_predict(const hc_spec *spec, const hc_record_plan *plan,
                           hc_record_cost *out, hc_error *err)
{
    memset(out, 0, sizeof *out);
    int rc = hc_spec_check(spec, err);
    if (rc != HC_OK)
        return rc;
    hc_system *sys = hc_system_new(spec, err);
    if (!sys)
        return err ? err->code : HC_ENOMEM;
    hc__timing t;
    hc__sim_timing(sys, spec, plan, &t);
    hc_system_free(sys);
    if (!(t.dt > 0) || !isfinite(t.dt))
        return hc_error_set(err, HC_EINVAL, "/tolerance",
                            "/tolerance: no usable time step for this spec");
    out->dt_us = t.dt;
    out->steps = t.steps;
    out->grain_steps = (double)spec->n * (double)t.steps;
    int64_t n = spec->n;
    bool listed = plan->n_grains > 0;
    struct {
        int stream;
        const hc__clock *stored, *analysed;
        int64_t ncols;
    } s[] = {
        {HC_STREAM_SERIES, &t.series, &t.series_an, 12},
        {HC_STREAM_KE_DENSITY, &t.ke_density, NULL, n + 1},
        {HC_STREAM_GRAIN_VELOCITIES, listed ? &t.grains : NULL,
         listed ? &t.grains_an : NULL, plan->n_grains + 1},
        {HC_STREAM_LATE_VELOCITIES, plan->late_stored ? &t.late : NULL,
         &t.late, n + 1},
        {HC_STREAM_GRAIN_ENERGIES, NULL, &t.energies, n + 1},
    };
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
        hc_stream_cost *c = &out->streams[s[i].stream];
        c->ncols = (size_t)s[i].ncols;
        c->rows = s[i].stored ? hc__clock_count(s[i].stored, t.steps) : 0;
        c->analysed_rows =
            s[i].analysed ? hc__clock_count(s[i].analysed, t.steps) : 0;
        c->bytes = (double)c->rows * 8.0 * (double)(c->ncols + 1);
        out->stream_bytes += c->bytes;
    }
    /* sim.c's checkpoint: a fixed header, then u and w (and their low
     * parts with compensated precision). */
    out->checkpoint_bytes =
        128.0 + (t.settings.precision == HC_PRECISION_COMPENSATED ? 32.0 : 16.0) *
                    (double)n;
    return HC_OK;
}
