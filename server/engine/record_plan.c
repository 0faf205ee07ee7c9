/* hertzchain — the record plan a spec's own "record" section asks for.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "hertzchain/sim.h"

#include <string.h>

#include "hertzchain/error.h"

static const char *const sample_columns[] = {
    "t_us",          "kinetic_j",    "potential_j",
    "total_j",       "vmax_mm_us",   "vmax_grain",
    "contacts_grain_grain", "contacts_grain_wall",
    "force_left",    "force_right",  "impulse_left",
    "impulse_right",
};

const char *const *hc_sample_columns(size_t *count)
{
    if (count)
        *count = sizeof sample_columns / sizeof sample_columns[0];
    return sample_columns;
}

int hc_record_plan_from_spec(const hc_spec *spec, hc_record_plan *plan,
                             hc_error *err)
{
    if (!spec || !plan)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "hc_record_plan_from_spec: %s is NULL",
                            spec ? "plan" : "spec");
    const hc_record *r = &spec->record;
    memset(plan, 0, sizeof *plan);
    /* Checked before grain_velocities[] is read: the count bounds the copy
     * and every listed grain must exist in this chain. */
    if (r->n_grain_velocities < 0 ||
        r->n_grain_velocities > HC_MAX_LISTED_GRAINS)
        return hc_error_set(err, HC_EINVAL, "/record/grain_velocities",
                            "/record/grain_velocities: %d grains listed, "
                            "the limit is 0 … %d",
                            r->n_grain_velocities, HC_MAX_LISTED_GRAINS);
    for (int i = 0; i < r->n_grain_velocities; i++)
        if (r->grain_velocities[i] < 1 || r->grain_velocities[i] > spec->n)
            return hc_error_set(err, HC_EINVAL, "/record/grain_velocities",
                                "/record/grain_velocities/%d: grain %d does "
                                "not exist (1 … %d)",
                                i, r->grain_velocities[i], spec->n);
    plan->series_every_us = r->every_us;
    plan->ke_density_every_us = r->ke_density_every_us;
    plan->n_grains = r->n_grain_velocities;
    memcpy(plan->grains, r->grain_velocities,
           sizeof plan->grains[0] * (size_t)r->n_grain_velocities);
    if (plan->n_grains > 0)
        plan->grains_every_us = r->grain_velocities_every_us > 0
                                    ? r->grain_velocities_every_us
                                    : r->every_us;
    plan->late_fraction = r->late_fraction;
    plan->late_every_us = r->late_velocities ? r->every_us : 0;
    plan->late_stored = r->late_velocities;
    plan->energies_every_us = 0;
    /* hc_analysis_extend_plan sets what the analyses consume. */
    plan->series_analysis_every_us = 0;
    plan->grains_analysis_every_us = 0;
    return HC_OK;
}
