/* hertzchain — the 1-D Maxwell–Boltzmann distribution of grain velocities
 * deep in quasi-equilibrium (Fig. 6).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Grains of different mass share one temperature only in momentum-scaled
 * velocities w = sqrt(m) v (units sqrt(J) = sqrt(mg)·mm/µs): the 1-D
 * Boltzmann factor exp(-m v^2 / 2kT) is a Gaussian in w of variance kT.
 *
 * The temperature is the maximum-likelihood estimate for that Gaussian,
 * the variance of w about its mean.  A least-squares fit to the histogram
 * (what the paper did) depends on the binning and on a few sparse bins; in
 * runs that differ only by dt it scatters by ±10 % where the ML estimate is
 * stable to 0.5 %.  It is kept for the figure's curve.
 *
 * Errors: snapshots of the chain are correlated in time (and the grains of
 * one snapshot with each other), so every error is a blocking error
 * (uncertainty.c) over the snapshot series of a per-snapshot quantity whose
 * mean is the estimate, or its linearisation (the influence function):
 *   kT        q2_t = mean_i (w - wbar)^2
 *   kurtosis  q4_t / M2^2 - 2 M4 q2_t / M2^3
 *   ke_ratio  -2 wbar wbar_t / m2 + wbar^2 q_t / m2^2 (driver's K = N m2/2)
 * The same blocking gives the effective sample size n_eff = n var_iid /
 * var_blocked of kT, at which the Kolmogorov–Smirnov statistic is judged
 * (Stephens' modified form for a normal law whose mean and variance were
 * estimated: 5 % critical value 0.895).  With the ML temperature,
 * N kT/2 = <K> - N wbar^2/2 on the same snapshots, so Fig. 6's ratio tests
 * only a drift; whether the distribution is Maxwell–Boltzmann is what KS
 * and the kurtosis say.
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

/* Blocking stderr of per-snapshot quantities: q(row) over the complete
 * snapshots, pushed in time order. */
typedef double (*row_fn)(const double *row, size_t len, const double *par);

static void block_rows(const double *w, size_t rows, size_t len, row_fn q,
                       const double *par, hc_blocking_result *out)
{
    hc_blocking b;
    hc_blocking_init(&b);
    for (size_t r = 0; r < rows; r++)
        hc_blocking_push(&b, q(w + r * len, len, par));
    hc_blocking_get(&b, out);
}

/* par = {wbar, M2, M4}. */
static double row_q2(const double *row, size_t len, const double *par)
{
    double s = 0.0;
    for (size_t i = 0; i < len; i++)
        s += (row[i] - par[0]) * (row[i] - par[0]);
    return s / (double)len;
}

static double row_kurtosis_influence(const double *row, size_t len,
                                     const double *par)
{
    double s2 = 0.0, s4 = 0.0;
    for (size_t i = 0; i < len; i++) {
        double z = (row[i] - par[0]) * (row[i] - par[0]);
        s2 += z;
        s4 += z * z;
    }
    s2 /= (double)len;
    s4 /= (double)len;
    return s4 / (par[1] * par[1]) - 2.0 * par[2] * s2 / (par[1] * par[1] * par[1]);
}

/* The ratio M2 / m2 = 1 - wbar^2 / m2 (m2 = <w^2>, par = {wbar, m2}). */
static double row_ratio_influence(const double *row, size_t len,
                                  const double *par)
{
    double s1 = 0.0, s2 = 0.0;
    for (size_t i = 0; i < len; i++) {
        s1 += row[i];
        s2 += row[i] * row[i];
    }
    s1 /= (double)len;
    s2 /= (double)len;
    return -2.0 * par[0] * s1 / par[1] + par[0] * par[0] * s2 / (par[1] * par[1]);
}

/* Share of the row at or below par[0]. */
static double row_below(const double *row, size_t len, const double *par)
{
    size_t k = 0;
    for (size_t i = 0; i < len; i++)
        k += row[i] <= par[0];
    return (double)k / (double)len;
}

/* ML temperature, its errors, the KS and kurtosis tests; see the file
 * comment.  sorted receives w sorted. */
static void ml_and_tests(const double *w, size_t n, int grains, double *sorted,
                         hc_maxwell_boltzmann_result *out)
{
    size_t len = grains > 0 ? (size_t)grains : 1;
    size_t rows = n / len;
    double wbar = 0.0, m2 = 0.0, m4 = 0.0, raw2 = 0.0;
    for (size_t i = 0; i < n; i++)
        wbar += w[i];
    wbar /= (double)n;
    for (size_t i = 0; i < n; i++) {
        double z = (w[i] - wbar) * (w[i] - wbar);
        m2 += z;
        m4 += z * z;
        raw2 += w[i] * w[i];
    }
    m2 /= (double)n;
    m4 /= (double)n;
    raw2 /= (double)n;
    out->mean_sqrt_j = wbar;
    out->kt_j = out->kt_moment_j = m2;
    if (grains > 0)
        out->ke_from_kt_j = 0.5 * grains * m2;

    double par[3] = {wbar, m2, m4};
    hc_blocking_result bk;
    block_rows(w, rows, len, row_q2, par, &bk);
    out->kt_plateau = bk.plateau;
    /* Independent samples: var(w^2) / n. */
    double se_iid = sqrt((m4 - m2 * m2) / (double)n);
    out->kt_stderr_iid_j = se_iid;
    out->kt_stderr_j = rows >= 2 && bk.stderr > se_iid ? bk.stderr : se_iid;
    out->n_eff = (double)n * (se_iid / out->kt_stderr_j) * (se_iid / out->kt_stderr_j);

    out->excess_kurtosis = m4 / (m2 * m2) - 3.0;
    block_rows(w, rows, len, row_kurtosis_influence, par, &bk);
    out->kurtosis_plateau = bk.plateau;
    /* At least the Gaussian's own sqrt(24 / n_eff). */
    double se_k = sqrt(24.0 / out->n_eff);
    out->excess_kurtosis_stderr = rows >= 2 && bk.stderr > se_k ? bk.stderr : se_k;
    out->kurtosis_consistent =
        fabs(out->excess_kurtosis) <= 2.0 * out->excess_kurtosis_stderr;

    double rpar[2] = {wbar, raw2};
    block_rows(w, rows, len, row_ratio_influence, rpar, &bk);
    out->ke_ratio_stderr = rows >= 2 ? bk.stderr : NAN;

    memcpy(sorted, w, n * sizeof *sorted);
    gsl_sort(sorted, 1, n);
    double sigma = sqrt(m2), ks = 0.0, ks_at = wbar;
    for (size_t i = 0; i < n; i++) {
        double F = gsl_cdf_gaussian_P(sorted[i] - wbar, sigma);
        double lo = F - (double)i / (double)n;
        double hi = (double)(i + 1) / (double)n - F;
        if (lo > ks || hi > ks) {
            ks = lo > hi ? lo : hi;
            ks_at = sorted[i];
        }
    }
    out->ks_statistic = ks;
    /* The empirical CDF at the largest deviation w* is a mean of
     * indicators; its blocking error over the snapshots gives the number
     * of independent samples the KS statistic is worth there:
     * F (1 - F) / var.  (The variance's n_eff says little about the CDF:
     * the grains of one snapshot share the sign pattern of its waves.) */
    double ipar[1] = {ks_at};
    block_rows(w, rows, len, row_below, ipar, &bk);
    out->ks_plateau = bk.plateau;
    double Fw = gsl_cdf_gaussian_P(ks_at - wbar, sigma);
    out->ks_n_eff = rows >= 2 && bk.stderr > 0.0
                        ? Fw * (1.0 - Fw) / (bk.stderr * bk.stderr)
                        : (double)n;
    if (out->ks_n_eff > (double)n)
        out->ks_n_eff = (double)n;
    double rn = sqrt(out->ks_n_eff);
    out->ks_modified = ks * (rn - 0.01 + 0.85 / rn);
    out->ks_consistent = out->ks_modified <= HC_MB_KS_CRITICAL_5PCT;
    out->consistent = out->ks_consistent && out->kurtosis_consistent;
}

/* See the header. */
int hc_maxwell_boltzmann_fit(const double *w, size_t n, int bins, int grains,
                             double *centre, double *density, double *fit,
                             hc_maxwell_boltzmann_result *out)
{
    memset(out, 0, sizeof *out);
    out->kt_j = out->kt_stderr_j = out->kt_stderr_iid_j = NAN;
    out->mean_sqrt_j = out->kt_moment_j = out->ke_from_kt_j = NAN;
    out->ke_mean_j = out->ke_mean_stderr_j = NAN;
    out->ke_ratio = out->ke_ratio_stderr = out->ke_ratio_hist = NAN;
    out->n_eff = out->ks_statistic = out->ks_modified = out->ks_n_eff = NAN;
    out->excess_kurtosis = out->excess_kurtosis_stderr = NAN;
    out->kt_hist_j = out->kt_hist_stderr_iid_j = out->hist_mean_sqrt_j = NAN;
    out->amplitude = out->r2 = out->bin_width_sqrt_j = NAN;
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
    ml_and_tests(w, n, grains, sorted, out);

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
    for (int b = 0; b < bins; b++) {
        if (centre)
            centre[b] = u[b] * sd;
        if (density)
            density[b] = p[b] / sd;
        if (fit)
            fit[b] = sol.ok ? sol.x[0] * normal_density(u[b] - sol.x[1], sol.x[2]) / sd
                            : NAN;
    }
    if (sol.ok) {
        double dof = (double)bins - 3.0;
        double scale = sol.rss / dof;
        double pmean = gsl_stats_mean(p, 1, d.n);
        double tss = 0.0;
        for (size_t b = 0; b < d.n; b++)
            tss += (p[b] - pmean) * (p[b] - pmean);
        out->converged = true;
        out->amplitude = sol.x[0];
        out->hist_mean_sqrt_j = sol.x[1] * sd;
        out->kt_hist_j = sol.x[2] * sd * sd;
        out->kt_hist_stderr_iid_j = sqrt(sol.cov[2][2] * scale) * sd * sd;
        out->r2 = tss > 0.0 ? 1.0 - sol.rss / tss : NAN;
    }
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
