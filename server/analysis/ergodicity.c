/* hertzchain — the Thirumalai–Mountain energy metric.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Omega(t) = (1/N) sum_i [ebar_i(t) - <ebar(t)>]^2 (J^2), with
 * ebar_i(t) = (1/t) Int_0^t eps_i dt' the time average of grain i's energy
 * (its kinetic energy plus half of each touching grain contact's potential
 * energy, wall contacts whole) from the start of the run, approximated by
 * the mean of the samples 0..k, and <ebar(t)> = (1/N) sum_i ebar_i(t).  In
 * an ergodic system the time averages converge to one value like a
 * diffusion, Omega(t) ~ 1/(D t), so the exponent of the late decay is 1.
 * The exponent is fitted (hc_power_law_fit) over t in [0.1 t_last, t_last].
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

/* Omega at every row; see the header. */
int hc_ergodicity_omega(const double *energies, size_t rows, size_t grains,
                        double *omega)
{
    if (!energies || !omega || grains < 2)
        return HC_EINVAL;
    double *sum = calloc(grains, sizeof *sum), *bar = malloc(grains * sizeof *bar);
    if (!sum || !bar) {
        free(sum);
        free(bar);
        return HC_ENOMEM;
    }
    for (size_t k = 0; k < rows; k++) {
        for (size_t i = 0; i < grains; i++) {
            sum[i] += energies[k * grains + i];
            bar[i] = sum[i] / (double)(k + 1);
        }
        omega[k] = gsl_stats_tss(bar, 1, grains) / (double)grains;
    }
    free(bar);
    free(sum);
    return HC_OK;
}

/* Late decay exponent of Omega; see the header. */
int hc_ergodicity_exponent(const double *t_us, const double *omega,
                           size_t n, hc_ergodicity_result *out)
{
    int grains = out->grains;
    memset(out, 0, sizeof *out);
    out->grains = grains;
    out->exponent = out->exponent_stderr = NAN;
    out->fit_from_us = out->fit_to_us = NAN;
    out->exponent_early = out->exponent_late = NAN;
    out->exponent_stderr_iid = out->r2 = out->rms_log = NAN;
    out->omega_first = out->omega_final = NAN;
    out->points = n;
    if (!t_us || !omega)
        return hc__status_set(&out->status, HC_EINVAL,
                              "ergodicity: arrays must not be NULL");
    if (n < 3)
        return hc__status_set(&out->status, HC_ENODATA,
                              "ergodicity: %zu points of Omega, at least 3 "
                              "needed", n);
    out->omega_first = omega[0];
    out->omega_final = omega[n - 1];
    double t_last = t_us[n - 1];
    out->fit_from_us = 0.1 * t_last;
    out->fit_to_us = t_last;
    size_t from = 0;
    while (from < n && !(t_us[from] >= out->fit_from_us && t_us[from] > 0.0))
        from++;
    size_t m = n - from;
    /* Omega == 0 exactly (all grains identical) has no decay to fit. */
    for (size_t k = from; k < n; k++)
        if (!(omega[k] > 0.0))
            return hc__status_set(&out->status, HC_ENODATA,
                                  "ergodicity: Omega is 0 at t = %g µs",
                                  t_us[k]);
    hc_power_law_result pl;
    int rc = hc_power_law_fit(t_us + from, omega + from, m, &pl);
    if (rc != HC_OK) {
        out->status = pl.status;
        return rc;
    }
    /* One exponent or several: fit each half of the window in log t. */
    double mid = sqrt(out->fit_from_us * t_last);
    size_t half = from;
    while (half < n && t_us[half] < mid)
        half++;
    hc_power_law_result a, b;
    if (half - from >= 3 && n - half >= 3 &&
        hc_power_law_fit(t_us + from, omega + from, half - from, &a) == HC_OK &&
        hc_power_law_fit(t_us + half, omega + half, n - half, &b) == HC_OK) {
        out->exponent_early = -a.exponent;
        out->exponent_late = -b.exponent;
    }
    out->r2 = pl.r2;
    double ss = 0.0;
    for (size_t k = from; k < n; k++) {
        double r = log(omega[k]) - (log(pl.prefactor) + pl.exponent * log(t_us[k]));
        ss += r * r;
    }
    out->rms_log = sqrt(ss / (double)m);
    /* Omega is a variance over N grains: even for an ergodic chain one
     * realisation scatters by ~sqrt(2/(N-1)) about its mean decay. */
    double allowed = HC_ERGODICITY_MAX_RMS;
    if (grains > 1 && 1.5 * sqrt(2.0 / (grains - 1)) > allowed)
        allowed = 1.5 * sqrt(2.0 / (grains - 1));
    if (!(out->rms_log <= allowed))
        return hc__status_set(
            &out->status, HC_ENOCONVERGE,
            "Omega(t) is not a power law over %.6g … %.6g µs: it strays "
            "%.0f %% (rms) from the best line in log-log, at most %.0f %% "
            "allowed (local exponents %.2f then %.2f)", out->fit_from_us,
            t_last, 100.0 * out->rms_log, 100.0 * allowed,
            out->exponent_early, out->exponent_late);
    /* Newey–West over the log-log residuals. */
    double *J = malloc(2 * m * sizeof *J), *res = malloc(m * sizeof *res);
    if (!J || !res) {
        free(J);
        free(res);
        return hc__status_set(&out->status, HC_ENOMEM,
                              "ergodicity: out of memory");
    }
    double sxx = 0.0, sx = 0.0;
    for (size_t k = 0; k < m; k++) {
        double lx = log(t_us[from + k]);
        J[2 * k] = 1.0;
        J[2 * k + 1] = lx;
        res[k] = log(omega[from + k]) - (log(pl.prefactor) + pl.exponent * lx);
        sx += lx;
        sxx += lx * lx;
    }
    double det = (double)m * sxx - sx * sx;
    double A[HC__NLIN_MAX_P][HC__NLIN_MAX_P] = {{sxx / det, -sx / det},
                                                {-sx / det, (double)m / det}};
    double cov[HC__NLIN_MAX_P][HC__NLIN_MAX_P];
    hc__hac_covariance(J, res, m, 2, A, cov);
    free(J);
    free(res);
    out->converged = true;
    out->exponent = -pl.exponent;
    out->exponent_stderr_iid = pl.exponent_stderr;
    out->exponent_stderr = sqrt(cov[1][1]);
    hc__status_ok(&out->status);
    return HC_OK;
}
