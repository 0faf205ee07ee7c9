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

#include "json/json_build.h"

#include "json/analysis_json.h"


/* results.json in the order of schema/api-v1.md "Results".  Returns a new
 * reference, or NULL when out of memory or an analysis section failed. */
json_t *hc_results_to_json(const hc_spec *spec, const hc_system *sys,
                           const hc_run_summary *sum,
                           const hc_analysis_results *analyses)
{
    int ok = 1;
    json_t *r = json_object();
    if (!r)
        return NULL;
    hc__json_set(&ok, r, "engine", json_string(HC_ENGINE_VERSION));
    hc__json_set(&ok, r, "name", json_string(spec->name));
    hc__json_set(&ok, r, "n", json_integer(sys ? sys->n : spec->n));
    hc__json_set(&ok, r, "dt_us", hc__json_real_or_null(sum->dt_us));
    hc__json_set(&ok, r, "steps", json_integer(sum->steps));
    hc__json_set(&ok, r, "t_end_us", hc__json_real_or_null(sum->t_end_us));

    json_t *e = json_object();
    hc__json_set(&ok, e, "initial_j",
                 hc__json_real_or_null(sum->initial_energy_j));
    hc__json_set(&ok, e, "max_rel_error",
                 hc__json_real_or_null(sum->max_rel_error));
    hc__json_set(&ok, e, "final_rel_error",
                 hc__json_real_or_null(sum->final_rel_error));
    hc__json_set(&ok, e, "guard_rel_error",
                 hc__json_real_or_null(sum->energy_guard));
    hc__json_set(&ok, r, "energy", e);

    hc__json_set(&ok, r, "wall_seconds",
                 hc__json_real_or_null(sum->wall_seconds));
    hc__json_set(&ok, r, "ns_per_grain_step",
                 hc__json_real_or_null(sum->ns_per_grain_step));
    /* 0 means dt was given, not chosen from a tolerance. */
    if (sum->tolerance > 0)
        hc__json_set(&ok, r, "tolerance",
                     hc__json_real_or_null(sum->tolerance));
    else
        hc__json_set(&ok, r, "tolerance", json_null());

    /* The integrator and precision used, and whether the tolerance rule
     * chose them ("auto" in the spec) or the spec named them. */
    hc__json_set(&ok, r, "integrator",
                 json_string(hc_integrator_name(sum->integrator)));
    hc__json_set(&ok, r, "precision",
                 json_string(hc_precision_name(sum->precision)));
    hc__json_set(&ok, r, "settings_chosen_by",
                 json_string(sum->settings_chosen ? "tolerance_rule" : "spec"));
    hc__json_set(&ok, r, "predicted_roundoff_rel_error",
                 hc__json_real_or_null(sum->predicted_roundoff));

    json_t *iv = json_object();
    hc__json_set(&ok, iv, "series",
                 hc__json_real_or_null(sum->series_every_us));
    hc__json_set(&ok, iv, "ke_density",
                 hc__json_real_or_null(sum->ke_density_every_us));
    hc__json_set(&ok, iv, "grain_velocities",
                 hc__json_real_or_null(sum->grains_every_us));
    hc__json_set(&ok, iv, "late", hc__json_real_or_null(sum->late_every_us));
    hc__json_set(&ok, iv, "energies",
                 hc__json_real_or_null(sum->energies_every_us));
    /* What the analyses saw: full rate, whatever was stored. */
    hc__json_set(&ok, iv, "series_analysed",
                 hc__json_real_or_null(sum->series_analysis_every_us));
    hc__json_set(&ok, iv, "grain_velocities_analysed",
                 hc__json_real_or_null(sum->grains_analysis_every_us));
    hc__json_set(&ok, r, "intervals_us", iv);
    hc__json_set(&ok, r, "late_start_us",
                 hc__json_real_or_null(sum->late_start_us));

    hc__json_set(&ok, r, "t_contact_min_us",
                 hc__json_real_or_null(sum->t_contact_min_us));
    hc__json_set(&ok, r, "stiffest_contact",
                 json_string(sum->stiffest_contact_name));
    hc__json_set(&ok, r, "stiffest_contact_index",
                 json_integer(sum->stiffest_contact));
    hc__json_set(&ok, r, "resumed", json_boolean(sum->resumed));

    if (analyses && hc_analysis_results_add_json(analyses, r) != 0)
        ok = 0;
    return hc__json_built(r, ok);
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
    int ok = 1;
    hc__json_set(&ok, o, "name", json_string(curve->name ? curve->name : ""));
    for (size_t c = 0; c < curve->ncols; c++) {
        hc__json_append(&ok, cols, json_string(curve->columns[c]));
        json_t *col = json_array();
        for (size_t i = 0; i < curve->nrows; i++) {
            double x = curve->data[i * curve->ncols + c];
            hc__json_append(&ok, col, hc__json_real_or_null(x));
        }
        hc__json_append(&ok, data, col);
    }
    hc__json_set(&ok, o, "columns", cols);
    hc__json_set(&ok, o, "data", data);
    return hc__json_built(o, ok);
}
