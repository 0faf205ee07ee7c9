/* hertzchain — straight-line and power-law least squares (gsl_fit_linear).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Used by wall_impulse (I(t) is linear in the late window), ergodicity
 * (the late decay of Omega) and the sweeps (sigma, tau* against rho D;
 * kappa against N).
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_fit.h>
#include <gsl/gsl_statistics_double.h>

/* y = intercept + slope x.  The slope's standard error comes from the
 * scatter about the line (gsl_fit_linear's covariance). */
int hc_linear_fit(const double *x, const double *y, size_t n,
                  hc_linear_fit_result *out)
{
    memset(out, 0, sizeof *out);
    out->slope = out->intercept = out->slope_stderr = out->r2 = NAN;
    out->points = n;
    if (!x || !y)
        return hc__status_set(&out->status, HC_EINVAL,
                              "linear fit: x and y must not be NULL");
    if (n < 3)
        return hc__status_set(&out->status, HC_ENODATA,
                              "linear fit: %zu points, at least 3 needed", n);
    hc__gsl_quiet();
    double c0, c1, cov00, cov01, cov11, sumsq;
    if (gsl_fit_linear(x, 1, y, 1, n, &c0, &c1, &cov00, &cov01, &cov11,
                       &sumsq) != 0 || !isfinite(c1))
        return hc__status_set(&out->status, HC_ENODATA,
                              "linear fit: x has no spread");
    double tss = gsl_stats_tss(y, 1, n);
    out->intercept = c0;
    out->slope = c1;
    out->slope_stderr = sqrt(cov11);
    out->r2 = tss > 0.0 ? 1.0 - sumsq / tss : 1.0;
    hc__status_ok(&out->status);
    return HC_OK;
}

/* y = prefactor x^exponent by a line through (ln x, ln y). */
int hc_power_law_fit(const double *x, const double *y, size_t n,
                     hc_power_law_result *out)
{
    return hc_power_law_fit_weighted(x, y, NULL, n, out);
}

/* See the header. */
int hc_power_law_fit_weighted(const double *x, const double *y,
                              const double *y_err, size_t n,
                              hc_power_law_result *out)
{
    memset(out, 0, sizeof *out);
    out->exponent = out->exponent_stderr = out->prefactor = NAN;
    out->log_prefactor_stderr = out->r2 = out->chi2_dof = NAN;
    out->points = n;
    if (!x || !y)
        return hc__status_set(&out->status, HC_EINVAL,
                              "power_law: x and y must not be NULL");
    if (n < 3)
        return hc__status_set(&out->status, HC_ENODATA,
                              "power_law: %zu points, at least 3 needed", n);
    double xmin = INFINITY, xmax = 0.0;
    bool weighted = y_err != NULL;
    for (size_t i = 0; i < n; i++) {
        if (!(x[i] > 0.0) || !(y[i] > 0.0) || !isfinite(x[i]) ||
            !isfinite(y[i]))
            return hc__status_set(&out->status, HC_EINVAL,
                                  "power_law: point %zu has x or y not > 0", i);
        if (x[i] < xmin)
            xmin = x[i];
        if (x[i] > xmax)
            xmax = x[i];
        if (weighted && !(isfinite(y_err[i]) && y_err[i] > 0.0))
            weighted = false;
    }
    if (!(xmax >= HC_POWER_LAW_MIN_SPAN * xmin))
        return hc__status_set(&out->status, HC_ENOCONVERGE,
                              "x spans only %.3g … %.3g, less than a factor "
                              "of %g: no exponent can be told from it",
                              xmin, xmax, HC_POWER_LAW_MIN_SPAN);
    hc__gsl_quiet();
    double *lx = malloc(n * sizeof *lx), *ly = malloc(n * sizeof *ly);
    double *wt = malloc(n * sizeof *wt);
    if (!lx || !ly || !wt) {
        free(lx);
        free(ly);
        free(wt);
        return hc__status_set(&out->status, HC_ENOMEM, "power_law: out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        lx[i] = log(x[i]);
        ly[i] = log(y[i]);
        /* The error of ln y is y_err / y. */
        wt[i] = weighted ? (y[i] / y_err[i]) * (y[i] / y_err[i]) : 1.0;
    }
    double c0, c1, cov00, cov01, cov11, sumsq;
    int st = weighted ? gsl_fit_wlinear(lx, 1, wt, 1, ly, 1, n, &c0, &c1, &cov00,
                                        &cov01, &cov11, &sumsq)
                      : gsl_fit_linear(lx, 1, ly, 1, n, &c0, &c1, &cov00,
                                       &cov01, &cov11, &sumsq);
    double tss = gsl_stats_tss(ly, 1, n), rss = 0.0;
    for (size_t i = 0; i < n; i++) {
        double r = ly[i] - (c0 + c1 * lx[i]);
        rss += r * r;
    }
    free(wt);
    free(lx);
    free(ly);
    if (st != 0 || !isfinite(c1))
        return hc__status_set(&out->status, HC_ENODATA,
                              "power_law: x has no spread");
    double inflate = 1.0;
    if (weighted) {
        /* gsl_fit_wlinear's covariance takes the weights as exact
         * 1/variances; sumsq is then chi^2. */
        out->chi2_dof = sumsq / (double)(n - 2);
        if (out->chi2_dof > 1.0)
            inflate = out->chi2_dof;
    }
    out->weighted = weighted;
    out->exponent = c1;
    out->exponent_stderr = sqrt(cov11 * inflate);
    out->prefactor = exp(c0);
    out->log_prefactor_stderr = sqrt(cov00 * inflate);
    out->r2 = tss > 0.0 ? 1.0 - rss / tss : 1.0;
    hc__status_ok(&out->status);
    return HC_OK;
}
