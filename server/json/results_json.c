/* hertzchain — results.json and curves as JSON.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The run figures come from the engine's hc_run_summary; the analysis
 * sections, when there are any, from the analysis module's own JSON writer
 * (server/json/analysis_json.c), so that this file does not need to know
 * each section's layout.
 */
#include "json/spec_json.h"

#include <math.h>

#ifdef HC_HAVE_ANALYSES
#include "json/analysis_json.h"
#endif

/* json_real refuses non-finite values; those become null. */
static json_t *real_or_null(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

/* results.json in the order of schema/api-v1.md "Results".  Returns a new
 * reference, or NULL when out of memory or an analysis section failed. */
json_t *hc_results_to_json(const hc_spec *spec, const hc_system *sys,
                           const hc_run_summary *sum,
                           const hc_analysis_results *analyses)
{
    json_t *r = json_object();
    if (!r)
        return NULL;
    json_object_set_new(r, "engine", json_string(HC_ENGINE_VERSION));
    json_object_set_new(r, "name", json_string(spec->name));
    json_object_set_new(r, "n", json_integer(sys ? sys->n : spec->n));
    json_object_set_new(r, "dt_us", real_or_null(sum->dt_us));
    json_object_set_new(r, "steps", json_integer(sum->steps));
    json_object_set_new(r, "t_end_us", real_or_null(sum->t_end_us));

    json_t *e = json_object();
    json_object_set_new(e, "initial_j", real_or_null(sum->initial_energy_j));
    json_object_set_new(e, "max_rel_error", real_or_null(sum->max_rel_error));
    json_object_set_new(e, "final_rel_error",
                        real_or_null(sum->final_rel_error));
    json_object_set_new(e, "guard_rel_error", real_or_null(sum->energy_guard));
    json_object_set_new(r, "energy", e);

    json_object_set_new(r, "wall_seconds", real_or_null(sum->wall_seconds));
    json_object_set_new(r, "ns_per_grain_step",
                        real_or_null(sum->ns_per_grain_step));
    /* 0 means dt was given, not chosen from a tolerance. */
    if (sum->tolerance > 0)
        json_object_set_new(r, "tolerance", real_or_null(sum->tolerance));
    else
        json_object_set_new(r, "tolerance", json_null());

    json_t *iv = json_object();
    json_object_set_new(iv, "series", real_or_null(sum->series_every_us));
    json_object_set_new(iv, "ke_density",
                        real_or_null(sum->ke_density_every_us));
    json_object_set_new(iv, "grain_velocities",
                        real_or_null(sum->grains_every_us));
    json_object_set_new(iv, "late", real_or_null(sum->late_every_us));
    json_object_set_new(iv, "energies", real_or_null(sum->energies_every_us));
    json_object_set_new(r, "intervals_us", iv);
    json_object_set_new(r, "late_start_us", real_or_null(sum->late_start_us));

    json_object_set_new(r, "t_contact_min_us",
                        real_or_null(sum->t_contact_min_us));
    json_object_set_new(r, "stiffest_contact",
                        json_string(sum->stiffest_contact_name));
    json_object_set_new(r, "stiffest_contact_index",
                        json_integer(sum->stiffest_contact));
    json_object_set_new(r, "resumed", json_boolean(sum->resumed));

#ifdef HC_HAVE_ANALYSES
    if (analyses && hc_analysis_results_add_json(analyses, r) != 0) {
        json_decref(r);
        return NULL;
    }
#else
    (void)analyses;
#endif
    return r;
}

/* {"name", "columns", "data"} with data column-oriented: data[c] holds
 * the nrows values of column c (uPlot's layout).  New reference. */
json_t *hc_curve_to_json(const hc_curve *curve)
{
    json_t *o = json_object();
    json_t *cols = json_array();
    json_t *data = json_array();
    if (!o || !cols || !data) {
        json_decref(o);
        json_decref(cols);
        json_decref(data);
        return NULL;
    }
    json_object_set_new(o, "name", json_string(curve->name ? curve->name : ""));
    for (size_t c = 0; c < curve->ncols; c++) {
        json_array_append_new(cols, json_string(curve->columns[c]));
        json_t *col = json_array();
        for (size_t i = 0; i < curve->nrows; i++)
            json_array_append_new(col,
                                  real_or_null(curve->data[i * curve->ncols + c]));
        json_array_append_new(data, col);
    }
    json_object_set_new(o, "columns", cols);
    json_object_set_new(o, "data", data);
    return o;
}
