/* hertzchain — late-window kinetic share of the energy against the virial
 * theorem: for V ~ delta^n the time-averaged kinetic energy is n/(n+2) of
 * the total (5/9 for Hertz contacts, n = 5/2).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

/* Mean and standard deviation of K(t)/E(t) over the n given samples. */
int hc_energy_partition(const double *kinetic_j, const double *total_j,
                        size_t n, double exponent,
                        hc_energy_partition_result *out)
{
    memset(out, 0, sizeof *out);
    out->virial = hc_virial_ke_fraction(exponent);
    out->ke_fraction = out->ke_fraction_std = out->deviation = NAN;
    out->ke_fraction_stderr = NAN;
    out->points = n;
    if (!kinetic_j || !total_j)
        return hc__status_set(&out->status, HC_EINVAL,
                              "energy_partition: arrays must not be NULL");
    if (n < 2)
        return hc__status_set(&out->status, HC_ENODATA,
                              "energy_partition: %zu samples in the late "
                              "window, at least 2 needed", n);
    double *q = malloc(n * sizeof *q);
    if (!q)
        return hc__status_set(&out->status, HC_ENOMEM,
                              "energy_partition: out of memory");
    for (size_t i = 0; i < n; i++) {
        if (!(total_j[i] > 0.0)) {
            free(q);
            return hc__status_set(&out->status, HC_EINVAL,
                                  "energy_partition: total energy of sample "
                                  "%zu is not > 0", i);
        }
        q[i] = kinetic_j[i] / total_j[i];
    }
    out->ke_fraction = gsl_stats_mean(q, 1, n);
    out->ke_fraction_std = gsl_stats_sd_m(q, 1, n, out->ke_fraction);
    out->deviation = out->ke_fraction - out->virial;
    hc_blocking_result br;
    hc_blocking_error(q, n, &br);
    out->ke_fraction_stderr = br.stderr;
    free(q);
    hc__status_ok(&out->status);
    return HC_OK;
}
