/* hertzchain — the 1-D Maxwell–Boltzmann distribution of grain velocities
 * deep in quasi-equilibrium (Fig. 6).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Grains of different mass share one temperature only in momentum-scaled
 * velocities w = sqrt(m) v (units sqrt(J) = sqrt(mg)·mm/µs): the 1-D
 * Boltzmann factor exp(-m v^2 / 2kT) is a Gaussian in w of variance kT.
 *
 * kT is obtained by fitting the Gaussian density (amplitude, centre and kT
 * free) to the normalised histogram by nonlinear least squares, as the
 * paper fits its histograms.  That makes the paper's check non-trivial:
 * N kT/2 from the histogram's *shape* against the measured <sum m v^2/2>
 * (which equals N <w^2>/2, so it is the second moment).  The
 * Kolmogorov–Smirnov statistic sup|F_n(w) - F_fit(w)| over all samples says
 * how Gaussian the distribution is; no p-value is given because successive
 * snapshots are correlated.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_histogram.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>

typedef struct mb_data {
    const double *u;        /* bin centres, in units of the sample sd */
    const double *p;        /* density per unit u */
    size_t n;
} mb_data;

/* The normal density of variance k at distance z from its mean: the
 * model of the residuals, of their Jacobian and of the fitted curve. */
static double normal_density(double z, double k)
{
    return exp(-z * z / (2.0 * k)) / sqrt(2.0 * M_PI * k);
}

/* Residuals A g(u) - p, g the normal density of mean m, variance k. */
static int mb_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    const mb_data *d = params;
    double A = gsl_vector_get(x, 0), m = gsl_vector_get(x, 1),
           k = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, A * normal_density(d->u[i] - m, k) - d->p[i]);
    return GSL_SUCCESS;
}

/* Jacobian of mb_f with respect to (A, m, k). */
static int mb_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    const mb_data *d = params;
    double A = gsl_vector_get(x, 0), m = gsl_vector_get(x, 1),
           k = gsl_vector_get(x, 2);
    for (size_t i = 0; i < d->n; i++) {
        double z = d->u[i] - m;
        double g = normal_density(z, k);
        gsl_matrix_set(J, i, 0, g);
        gsl_matrix_set(J, i, 1, A * g * z / k);
        gsl_matrix_set(J, i, 2, A * g * (z * z / (2.0 * k * k) - 0.5 / k));
    }
    return GSL_SUCCESS;
}

/* See the header. */
int hc_maxwell_boltzmann_fit(const double *w, size_t n, int bins, int grains,
                             double *centre, double *density, double *fit,
                             hc_maxwell_boltzmann_result *out)
{
    memset(out, 0, sizeof *out);
    out->kt_j = out->kt_stderr_j = out->mean_sqrt_j = out->amplitude = NAN;
    out->kt_moment_j = out->ke_from_kt_j = out->ke_ratio = NAN;
    out->ks_statistic = out->r2 = out->bin_width_sqrt_j = NAN;
    out->bins = bins;
    out->grains = grains;
    out->samples = n;
    if (!w)
        return hc__status_set(&out->status, HC_EINVAL,
                              "maxwell_boltzmann: w must not be NULL");
    if (bins < 5)
        return hc__status_set(&out->status, HC_EINVAL,
                              "maxwell_boltzmann: histogram_bins must be >= 5");
    if (n < (size_t)bins * 4)
        return hc__status_set(&out->status, HC_ENODATA,
                              "maxwell_boltzmann: %zu velocities for %d bins, "
                              "at least %d needed", n, bins, 4 * bins);
    hc__gsl_quiet();
    double mean = gsl_stats_mean(w, 1, n);
    double sd = gsl_stats_sd_m(w, 1, n, mean);
    if (!(sd > 0.0) || !isfinite(sd))
        return hc__status_set(&out->status, HC_ENODATA,
                              "maxwell_boltzmann: all velocities are equal");
    /* Population variance, the moment estimate of kT. */
    out->kt_moment_j = sd * sd * (double)(n - 1) / (double)n;

    /* Symmetric range around 0 reaching the farthest sample, at most 6 sd
     * (farther outliers are counted in the normalisation but not binned). */
    double lim = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(w[i]) > lim)
            lim = fabs(w[i]);
    if (lim > fabs(mean) + 6.0 * sd)
        lim = fabs(mean) + 6.0 * sd;

    int rc = HC_ENOMEM;
    gsl_histogram *h = gsl_histogram_alloc((size_t)bins);
    double *u = malloc((size_t)bins * sizeof *u);
    double *p = malloc((size_t)bins * sizeof *p);
    double *sorted = malloc(n * sizeof *sorted);
    if (!h || !u || !p || !sorted)
        goto done;
    gsl_histogram_set_ranges_uniform(h, -lim, lim * (1.0 + 1e-12));
    for (size_t i = 0; i < n; i++)
        gsl_histogram_increment(h, w[i]);
    double width = 2.0 * lim * (1.0 + 1e-12) / bins;
    out->bin_width_sqrt_j = width;
    for (int b = 0; b < bins; b++) {
        double lo, hi;
        gsl_histogram_get_range(h, (size_t)b, &lo, &hi);
        u[b] = 0.5 * (lo + hi) / sd;
        /* density per unit u = count / (n * width/sd) */
        p[b] = gsl_histogram_get(h, (size_t)b) / ((double)n * width / sd);
    }

    mb_data d = {u, p, (size_t)bins};
    /* Two starts: the sample moments, and the histogram's peak (centre at
     * the fullest bin, variance from its height, p_max = 1/sqrt(2 pi k)),
     * which is what converges when the distribution is far from Gaussian
     * (a wave still travelling: a spike at 0 and a one-sided tail). */
    size_t bpk = 0;
    for (size_t b = 1; b < d.n; b++)
        if (p[b] > p[bpk])
            bpk = b;
    double kpk = 1.0 / (2.0 * M_PI * p[bpk] * p[bpk]);
    const double x0[2][3] = {{1.0, mean / sd, 1.0}, {1.0, u[bpk], kpk}};
    hc__nlin_solution sol = {0}, trial;
    for (int k = 0; k < 2; k++) {
        if ((rc = hc__nlin_solve(mb_f, mb_df, &d, d.n, 3, x0[k], 200, &trial)) != HC_OK)
            goto done;
        if (trial.ok && trial.x[2] > 0.0 && (!sol.ok || trial.rss < sol.rss))
            sol = trial;
    }
    if (!sol.ok) {
        rc = hc__status_set(&out->status, HC_ENOCONVERGE,
                            "maxwell_boltzmann: the Gaussian fit to the "
                            "histogram did not converge");
        goto done;
    }
    double dof = (double)bins - 3.0;
    double scale = sol.rss / dof;
    double pmean = gsl_stats_mean(p, 1, d.n);
    double tss = 0.0;
    for (size_t b = 0; b < d.n; b++)
        tss += (p[b] - pmean) * (p[b] - pmean);
    out->converged = true;
    out->amplitude = sol.x[0];
    out->mean_sqrt_j = sol.x[1] * sd;
    out->kt_j = sol.x[2] * sd * sd;
    out->kt_stderr_j = sqrt(sol.cov[2][2] * scale) * sd * sd;
    out->r2 = tss > 0.0 ? 1.0 - sol.rss / tss : NAN;
    if (grains > 0)
        out->ke_from_kt_j = 0.5 * grains * out->kt_j;

    for (int b = 0; b < bins; b++) {
        double z = u[b] - sol.x[1];
        double g = sol.x[0] * normal_density(z, sol.x[2]);
        if (centre)
            centre[b] = u[b] * sd;
        if (density)
            density[b] = p[b] / sd;
        if (fit)
            fit[b] = g / sd;
    }

    /* Kolmogorov–Smirnov against the fitted normal (unit amplitude). */
    memcpy(sorted, w, n * sizeof *sorted);
    gsl_sort(sorted, 1, n);
    double sigma = sqrt(out->kt_j), ks = 0.0;
    for (size_t i = 0; i < n; i++) {
        double F = gsl_cdf_gaussian_P(sorted[i] - out->mean_sqrt_j, sigma);
        double lo = F - (double)i / (double)n;
        double hi = (double)(i + 1) / (double)n - F;
        if (lo > ks)
            ks = lo;
        if (hi > ks)
            ks = hi;
    }
    out->ks_statistic = ks;
    hc__status_ok(&out->status);
    rc = HC_OK;
done:
    if (rc == HC_ENOMEM)
        hc__status_set(&out->status, HC_ENOMEM,
                       "maxwell_boltzmann: out of memory");
    free(sorted);
    free(p);
    free(u);
    if (h)
        gsl_histogram_free(h);
    return rc;
}
