/* hertzchain — the cumulative impulse of each wall over the late window
 * (Figs. 7b/d and 8).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * I(t) = Int_0^t F dt (accumulated by the engine every step) is linear in
 * quasi-equilibrium; its slope is the mean force, which is compared with
 * the directly averaged force.  Since F = (5/2) a delta^(3/2) and for a
 * grain of radius R on a wall a = 2/(5 D_w) sqrt(R), the mean end-grain
 * overlap parameter is <delta^(3/2)> = D_w F_avg / sqrt(R) (mm^(3/2)), the
 * paper's D_w F_avg / sqrt(6) for R = 6 mm; it is computed from the slope
 * as in the paper (overlap_32) and from the direct mean (overlap_32_direct).
 *
 * Units: force in mg·mm/µs² (= kN), impulse in mg·mm/µs, D in mm·µs²/mg.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

/* <delta^(3/2)> from a force; see the file comment. */
double hc_overlap_32(double d_w, double force, double radius_mm)
{
    return d_w * force / sqrt(radius_mm);
}

/* Fit one wall's impulse and average its force (force may be NULL: then
 * mean_force and overlap_32_direct stay NaN for the caller to fill). */
int hc_wall_impulse_fit(const double *t_us, const double *impulse,
                        const double *force, size_t n, double d_w,
                        double radius_mm, hc_wall_impulse_side *out)
{
    memset(out, 0, sizeof *out);
    out->present = d_w > 0.0;
    out->d_w = d_w;
    out->radius_mm = radius_mm;
    out->points = n;
    out->slope = out->slope_stderr = out->intercept = out->r2 = NAN;
    out->slope_stderr_iid = out->mean_force_stderr = NAN;
    out->mean_force = out->overlap_32 = out->overlap_32_direct = NAN;
    if (!(d_w > 0.0))
        return hc__status_set(&out->status, HC_ENODATA,
                              "wall_impulse: there is no wall on this side");
    if (!(radius_mm > 0.0))
        return hc__status_set(&out->status, HC_EINVAL,
                              "wall_impulse: radius_mm must be > 0");
    hc_linear_fit_result lf;
    int rc = hc_linear_fit(t_us, impulse, n, &lf);
    if (rc != HC_OK) {
        out->status = lf.status;
        return rc;
    }
    out->slope = lf.slope;
    out->slope_stderr_iid = lf.slope_stderr;
    /* The residuals of a cumulative impulse are a random walk: the line's
     * own error means nothing.  The slope is a weighted mean of the forces
     * F_i = dI/dt (weights ~ i(n-i), whose sum of squares is 6/5 of the
     * flat mean's), so its error is sqrt(6/5) x the blocking error of
     * their mean. */
    hc_blocking fb;
    hc_blocking_init(&fb);
    for (size_t i = 0; i + 1 < n; i++)
        hc_blocking_push(&fb, (impulse[i + 1] - impulse[i]) /
                                  (t_us[i + 1] - t_us[i]));
    hc_blocking_result br;
    hc_blocking_get(&fb, &br);
    out->slope_stderr = sqrt(1.2) * br.stderr;
    out->intercept = lf.intercept;
    out->r2 = lf.r2;
    out->overlap_32 = hc_overlap_32(d_w, lf.slope, radius_mm);
    if (force) {
        out->mean_force = gsl_stats_mean(force, 1, n);
        out->overlap_32_direct = hc_overlap_32(d_w, out->mean_force, radius_mm);
    }
    hc__status_ok(&out->status);
    return HC_OK;
}
