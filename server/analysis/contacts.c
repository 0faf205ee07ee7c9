/* hertzchain — late-window statistics of the number of contacts (overlaps
 * delta > 0) between grains and between grains and walls (Fig. 7a/c).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_int.h>

/* Means, sample standard deviations and blocking errors of the means of
 * the two counts. */
int hc_contacts(const int *grain_grain, const int *grain_wall, size_t n,
                hc_contacts_result *out)
{
    memset(out, 0, sizeof *out);
    out->grain_grain_mean = out->grain_grain_std = NAN;
    out->grain_wall_mean = out->grain_wall_std = NAN;
    out->grain_grain_stderr = out->grain_wall_stderr = NAN;
    out->points = n;
    if (!grain_grain || !grain_wall)
        return hc__status_set(&out->status, HC_EINVAL,
                              "contacts: arrays must not be NULL");
    if (n < 2)
        return hc__status_set(&out->status, HC_ENODATA,
                              "contacts: %zu samples in the late window, at "
                              "least 2 needed", n);
    out->grain_grain_mean = gsl_stats_int_mean(grain_grain, 1, n);
    out->grain_grain_std = gsl_stats_int_sd_m(grain_grain, 1, n,
                                              out->grain_grain_mean);
    out->grain_wall_mean = gsl_stats_int_mean(grain_wall, 1, n);
    out->grain_wall_std = gsl_stats_int_sd_m(grain_wall, 1, n,
                                             out->grain_wall_mean);
    hc_blocking gg, gw;
    hc_blocking_init(&gg);
    hc_blocking_init(&gw);
    for (size_t i = 0; i < n; i++) {
        hc_blocking_push(&gg, (double)grain_grain[i]);
        hc_blocking_push(&gw, (double)grain_wall[i]);
    }
    hc_blocking_result r;
    hc_blocking_get(&gg, &r);
    out->grain_grain_stderr = r.stderr;
    hc_blocking_get(&gw, &r);
    out->grain_wall_stderr = r.stderr;
    hc__status_ok(&out->status);
    return HC_OK;
}
