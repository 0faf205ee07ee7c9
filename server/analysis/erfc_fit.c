/* hertzchain — the paper's Eq. (3), |v_max|(t) = v_A erfc((t - tau*)/sigma)
 * + v_B, fitted with gsl_multifit_nlinear.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Why the starting values are derived as they are: in soft-wall chains the
 * v_max series has long gaps (energy parked in a wall) and is far from a
 * clean sigmoid, so a start from constants often ends in a local minimum or
 * no convergence.  With f(t) = (y - v_B)/(2 v_A) the model is the survival
 * function of a normal variable of mean tau* and variance sigma^2/2, so
 *   tau* = t_0 + Int f dt,   sigma^2/2 + (tau* - t_0)^2 = 2 Int (t-t_0) f dt
 * (moments by integration by parts).  Both integrals average over the gaps
 * instead of being fooled by them.  Several starts around these values are
 * fitted on a coarsened copy of the data, and the best converged one is
 * refined on all the points.
 *
 * The fit runs in scaled variables (t' = (t - t_0)/T, y' = y/Y with T the
 * time span and Y the largest |y|) so that the trust region sees parameters
 * of order one; results and standard errors are scaled back.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_vector.h>

#define ERFC_PARAMS 4
#define ERFC_MAX_ITER 300
/* Starts are tried on at most this many (bin-averaged) points. */
#define ERFC_START_POINTS 2048

typedef struct erfc_data {
    const double *t;    /* scaled */
    const double *y;    /* scaled */
    size_t n;
} erfc_data;

/* The model of Eq. (3). */
double hc_erfc_model(double t_us, double v_a_mm_us, double tau_star_us,
                     double sigma_us, double v_b_mm_us)
{
    return v_a_mm_us * erfc((t_us - tau_star_us) / sigma_us) + v_b_mm_us;
}

/* Residuals f_i = model(t_i) - y_i for gsl_multifit_nlinear. */
static int erfc_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    const erfc_data *d = params;
    double a = gsl_vector_get(x, 0), tau = gsl_vector_get(x, 1),
           s = gsl_vector_get(x, 2), b = gsl_vector_get(x, 3);
    for (size_t i = 0; i < d->n; i++)
        gsl_vector_set(f, i, a * erfc((d->t[i] - tau) / s) + b - d->y[i]);
    return GSL_SUCCESS;
}

/* Analytic Jacobian: d erfc(z)/dz = -2/sqrt(pi) exp(-z^2), z = (t-tau)/s. */
static int erfc_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    const erfc_data *d = params;
    double a = gsl_vector_get(x, 0), tau = gsl_vector_get(x, 1),
           s = gsl_vector_get(x, 2);
    const double c = 2.0 / sqrt(M_PI);
    for (size_t i = 0; i < d->n; i++) {
        double z = (d->t[i] - tau) / s;
        double g = a * c * exp(-z * z) / s;
        gsl_matrix_set(J, i, 0, erfc(z));
        gsl_matrix_set(J, i, 1, g);
        gsl_matrix_set(J, i, 2, g * z);
        gsl_matrix_set(J, i, 3, 1.0);
    }
    return GSL_SUCCESS;
}

/* One fit from x0 on d (see hc__nlin_solve).  d is not const because GSL
 * hands its params to the callbacks as void *; they only read it. */
static int erfc_solve(erfc_data *d, const double x0[ERFC_PARAMS],
                      hc__nlin_solution *sol)
{
    return hc__nlin_solve(erfc_f, erfc_df, d, d->n, ERFC_PARAMS, x0,
                          ERFC_MAX_ITER, sol);
}

/* Mean of y over [from, to). */
static double mean_range(const double *y, size_t from, size_t to)
{
    double s = 0.0;
    for (size_t i = from; i < to; i++)
        s += y[i];
    return to > from ? s / (double)(to - from) : 0.0;
}

/* Data-derived starts (scaled units), see the file comment.  Returns the
 * number of starts written to x0. */
static size_t erfc_starts(const erfc_data *d, double x0[][ERFC_PARAMS])
{
    size_t n = d->n, tenth = n / 10 ? n / 10 : 1;
    double head = mean_range(d->y, 0, tenth);
    double b0 = mean_range(d->y, n - tenth, n);
    double a0 = 0.5 * (head - b0);
    if (!(fabs(a0) > 0.0))
        a0 = 0.5 * (d->y[0] - b0) + 1e-3;
    double span = d->t[n - 1] - d->t[0];
    double m1 = 0.0, m2 = 0.0;
    for (size_t i = 1; i < n; i++) {
        double dt = d->t[i] - d->t[i - 1];
        double f0 = (d->y[i - 1] - b0) / (2.0 * a0);
        double f1 = (d->y[i] - b0) / (2.0 * a0);
        double u0 = d->t[i - 1] - d->t[0], u1 = d->t[i] - d->t[0];
        m1 += 0.5 * dt * (f0 + f1);
        m2 += 0.5 * dt * (2.0 * u0 * f0 + 2.0 * u1 * f1);
    }
    double tau0 = d->t[0] + m1;
    if (!(tau0 > d->t[0] + 0.01 * span && tau0 < d->t[n - 1] - 0.01 * span))
        tau0 = d->t[0] + 0.3 * span;
    double var = m2 - m1 * m1;          /* = sigma^2 / 2 */
    double s0 = var > 0.0 ? sqrt(2.0 * var) : 0.1 * span;
    if (!(s0 > 1e-3 * span))
        s0 = 1e-3 * span;
    if (s0 > span)
        s0 = span;
    const double taus[] = {tau0, tau0, tau0, d->t[0] + 0.2 * span,
                           d->t[0] + 0.5 * span};
    const double sigmas[] = {s0, s0 / 4.0, s0 * 3.0, 0.1 * span, 0.2 * span};
    size_t k = 0;
    for (; k < sizeof taus / sizeof taus[0]; k++) {
        x0[k][0] = a0;
        x0[k][1] = taus[k];
        x0[k][2] = sigmas[k];
        x0[k][3] = b0;
    }
    return k;
}

/* Eq. (3) describes a relaxation: |v_max| falls (v_A > 0 once sigma > 0)
 * and its midpoint tau* lies within the series.  A least-squares optimum
 * outside that (a far minimum in the noise of a soft-wall series, tau* < 0
 * or beyond the run) is not the paper's fit, whatever its residual. */
static bool decays_within(const hc__nlin_solution *s, const erfc_data *d)
{
    double a = s->x[2] < 0.0 ? -s->x[0] : s->x[0];
    return a > 0.0 && s->x[1] >= d->t[0] && s->x[1] <= d->t[d->n - 1];
}

/* Fit Eq. (3); see the header. */
int hc_erfc_fit(const double *t_us, const double *y, size_t n,
                hc_erfc_fit_result *out)
{
    memset(out, 0, sizeof *out);
    out->points = n;
    out->v_a_mm_us = out->tau_star_us = out->sigma_us = out->v_b_mm_us = NAN;
    out->stderr_v_a_mm_us = out->stderr_tau_star_us = NAN;
    out->stderr_sigma_us = out->stderr_v_b_mm_us = out->r2 = out->rss = NAN;
    if (!t_us || !y)
        return hc__status_set(&out->status, HC_EINVAL,
                              "erfc_fit: t_us and y must not be NULL");
    if (n < 8)
        return hc__status_set(&out->status, HC_ENODATA,
                              "erfc_fit: %zu points, at least 8 needed", n);
    hc__gsl_quiet();

    double t0 = t_us[0], T = t_us[n - 1] - t_us[0], Y = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(t_us[i]) || !isfinite(y[i]) ||
            (i && !(t_us[i] > t_us[i - 1])))
            return hc__status_set(&out->status, HC_EINVAL,
                                  "erfc_fit: point %zu is not finite or t_us "
                                  "is not strictly increasing", i);
        if (fabs(y[i]) > Y)
            Y = fabs(y[i]);
    }
    if (!(Y > 0.0))
        return hc__status_set(&out->status, HC_ENODATA,
                              "erfc_fit: the series is identically zero");

    int rc = HC_ENOMEM;
    size_t nc = n > ERFC_START_POINTS ? ERFC_START_POINTS : n;
    double *ts = malloc(n * sizeof *ts), *ys = malloc(n * sizeof *ys);
    double *tc = malloc(nc * sizeof *tc), *yc = malloc(nc * sizeof *yc);
    if (!ts || !ys || !tc || !yc)
        goto done;
    for (size_t i = 0; i < n; i++) {
        ts[i] = (t_us[i] - t0) / T;
        ys[i] = y[i] / Y;
    }
    /* Coarse copy: nc bins of consecutive points, averaged. */
    for (size_t k = 0; k < nc; k++) {
        size_t from = k * n / nc, to = (k + 1) * n / nc;
        tc[k] = mean_range(ts, from, to);
        yc[k] = mean_range(ys, from, to);
    }
    erfc_data coarse = {tc, yc, nc}, full = {ts, ys, n};
    double starts[8][ERFC_PARAMS];
    size_t ns = erfc_starts(&coarse, starts);
    memcpy(out->start, starts[0], sizeof out->start);
    out->start[0] *= Y;
    out->start[1] = t0 + T * out->start[1];
    out->start[2] *= T;
    out->start[3] *= Y;

    hc__nlin_solution best = {0}, sol;
    for (size_t k = 0; k < ns; k++) {
        if ((rc = erfc_solve(&coarse, starts[k], &sol)) != HC_OK)
            goto done;
        if (sol.ok && decays_within(&sol, &coarse) &&
            (!best.ok || sol.rss < best.rss))
            best = sol;
    }
    if (!best.ok) {
        rc = hc__status_set(&out->status, HC_ENOCONVERGE,
                            "erfc_fit: no start of %zu converged to a decay "
                            "with its midpoint inside the run",
                            ns);
        goto done;
    }
    if (nc == n) {
        /* The coarse copy is the data itself: nothing to refine. */
        sol = best;
    } else if ((rc = erfc_solve(&full, best.x, &sol)) != HC_OK) {
        goto done;
    }
    if (!sol.ok) {
        rc = hc__status_set(&out->status, HC_ENOCONVERGE,
                            "erfc_fit: the fit on all %zu points did not "
                            "converge", n);
        goto done;
    }
    if (!decays_within(&sol, &full)) {
        rc = hc__status_set(&out->status, HC_ENOCONVERGE,
                            "erfc_fit: the fit on all %zu points left the "
                            "run (tau* = %.6g us, outside %.6g … %.6g us) or "
                            "does not decay",
                            n, t0 + T * sol.x[1], t_us[0], t_us[n - 1]);
        goto done;
    }

    /* erfc(-z) = 2 - erfc(z): a negative sigma is the same curve with
     * v_A -> -v_A, v_B -> v_B + 2 v_A; report the sigma > 0 form. */
    double a = sol.x[0], tau = sol.x[1], s = sol.x[2], b = sol.x[3];
    double var_a = sol.cov[0][0], var_b = sol.cov[3][3];
    if (s < 0.0) {
        var_b = sol.cov[3][3] + 4.0 * sol.cov[0][0] + 4.0 * sol.cov[0][3];
        b += 2.0 * a;
        a = -a;
        s = -s;
    }
    double dof = (double)(n - ERFC_PARAMS);
    double scale = sol.rss / dof;
    double ymean = mean_range(ys, 0, n), tss = 0.0;
    for (size_t i = 0; i < n; i++)
        tss += (ys[i] - ymean) * (ys[i] - ymean);

    out->converged = true;
    out->v_a_mm_us = a * Y;
    out->tau_star_us = t0 + T * tau;
    out->sigma_us = s * T;
    out->v_b_mm_us = b * Y;
    out->stderr_v_a_mm_us = Y * sqrt(var_a * scale);
    out->stderr_tau_star_us = T * sqrt(sol.cov[1][1] * scale);
    out->stderr_sigma_us = T * sqrt(sol.cov[2][2] * scale);
    out->stderr_v_b_mm_us = Y * sqrt(var_b * scale);
    out->rss = sol.rss * Y * Y;
    out->r2 = tss > 0.0 ? 1.0 - sol.rss / tss : NAN;
    out->iterations = sol.iterations;
    hc__status_ok(&out->status);
    rc = HC_OK;
done:
    if (rc == HC_ENOMEM)
        hc__status_set(&out->status, HC_ENOMEM, "erfc_fit: out of memory");
    free(yc);
    free(tc);
    free(ys);
    free(ts);
    return rc;
}
