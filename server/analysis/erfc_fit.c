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
#include <stdio.h>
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

/* The physical-unit form of a solution with sigma > 0 (erfc(-z) =
 * 2 - erfc(z): a negative sigma is the same curve with v_A -> -v_A,
 * v_B -> v_B + 2 v_A). */
typedef struct erfc_params {
    double a, tau, s, b;            /* v_A, tau*, sigma, v_B (physical) */
} erfc_params;

static erfc_params physical(const double x[ERFC_PARAMS], double t0, double T,
                            double Y)
{
    double a = x[0], tau = x[1], s = x[2], b = x[3];
    if (s < 0.0) {
        b += 2.0 * a;
        a = -a;
        s = -s;
    }
    return (erfc_params){a * Y, t0 + T * tau, s * T, b * Y};
}

/* Share of the fitted drop 2 v_A that happens between t_first and t_last. */
static double decay_inside(const erfc_params *p, double t_first, double t_last)
{
    return 0.5 * (erfc((t_first - p->tau) / p->s) -
                  erfc((t_last - p->tau) / p->s));
}

/* Eq. (3) describes a relaxation: |v_max| falls (v_A > 0), its midpoint
 * and most of its decay lie within the series, and the decay is wider than
 * a few samples and narrower than the run.  A least-squares optimum
 * outside that (a far minimum in the noise of a soft-wall series, a step
 * of a few samples, tau* beyond the run) is not the paper's fit, whatever
 * its residual.  Returns NULL when p is a relaxation, else writes the
 * reason (a sentence) to why and returns it.  r2 < 0 skips the R^2 test
 * (the starts, which are compared by residual only). */
static const char *refusal(const erfc_params *p, double t_first, double t_last,
                           double sample_us, double r2, char *why, size_t size)
{
    double span = t_last - t_first;
    if (!(p->a > 0.0)) {
        snprintf(why, size, "the best fit of Eq. (3) has |v_max| rising, "
                 "not relaxing (v_A = %.3g mm/µs)", p->a);
        return why;
    }
    if (!(p->tau >= t_first && p->tau <= t_last)) {
        snprintf(why, size, "the fitted midpoint tau* = %.6g µs lies outside "
                 "the run (%.6g … %.6g µs): no relaxation of |v_max| is seen "
                 "in it", p->tau, t_first, t_last);
        return why;
    }
    if (p->s < HC_ERFC_MIN_SIGMA_SAMPLES * sample_us) {
        snprintf(why, size, "the fitted width sigma = %.3g µs is shorter than "
                 "%g sample intervals (%g × %.3g µs): |v_max| steps at "
                 "t = %.6g µs instead of relaxing, which Eq. (3) does not "
                 "describe", p->s, HC_ERFC_MIN_SIGMA_SAMPLES,
                 HC_ERFC_MIN_SIGMA_SAMPLES, sample_us, p->tau);
        return why;
    }
    if (p->s > span) {
        snprintf(why, size, "the fitted width sigma = %.6g µs is longer than "
                 "the run (%.6g µs): the relaxation is not resolved; run "
                 "longer", p->s, span);
        return why;
    }
    double inside = decay_inside(p, t_first, t_last);
    if (inside < HC_ERFC_MIN_DECAY_INSIDE) {
        snprintf(why, size, "only %.0f %% of the fitted decay of |v_max| "
                 "(tau* = %.6g µs, sigma = %.6g µs) lies inside the run, at "
                 "least %.0f %% needed: the relaxation is not over; run "
                 "longer", 100.0 * inside, p->tau, p->s,
                 100.0 * HC_ERFC_MIN_DECAY_INSIDE);
        return why;
    }
    if (r2 >= 0.0 && !(r2 >= HC_ERFC_R2_MIN)) {
        snprintf(why, size, "Eq. (3) explains R^2 = %.2f of the variance of "
                 "|v_max|, below the floor %.2f (the paper's soft-wall fits "
                 "have R^2 ~ 0.5-0.6): this run shows no single relaxation "
                 "of |v_max| (tau* would be %.6g µs, sigma %.6g µs)",
                 r2, HC_ERFC_R2_MIN, p->tau, p->s);
        return why;
    }
    (void)why;
    return NULL;
}

/* Standard errors (scaled back to physical units) of the sigma > 0 form
 * from a covariance of the scaled parameters x. */
static void stderrs(const double x[ERFC_PARAMS],
                    double cov[HC__NLIN_MAX_P][HC__NLIN_MAX_P], double scale,
                    double T, double Y, double out[ERFC_PARAMS])
{
    double var_b = cov[3][3];
    if (x[2] < 0.0)
        var_b = cov[3][3] + 4.0 * cov[0][0] + 4.0 * cov[0][3];
    out[0] = Y * sqrt(cov[0][0] * scale);
    out[1] = T * sqrt(cov[1][1] * scale);
    out[2] = T * sqrt(cov[2][2] * scale);
    out[3] = Y * sqrt(var_b * scale);
}

/* The residuals' correlation in the errors: the Jacobian and residuals of
 * the scaled problem at x, then the Newey–West covariance.  HC_ENOMEM or
 * HC_OK. */
static int hac(erfc_data *d, const hc__nlin_solution *sol,
               double cov[HC__NLIN_MAX_P][HC__NLIN_MAX_P], size_t *bandwidth,
               double *tau_int)
{
    size_t n = d->n;
    double *J = malloc(n * ERFC_PARAMS * sizeof *J), *r = malloc(n * sizeof *r);
    if (!J || !r) {
        free(J);
        free(r);
        return HC_ENOMEM;
    }
    gsl_vector_const_view xv = gsl_vector_const_view_array(sol->x, ERFC_PARAMS);
    gsl_vector_view rv = gsl_vector_view_array(r, n);
    gsl_matrix_view Jv = gsl_matrix_view_array(J, n, ERFC_PARAMS);
    erfc_f(&xv.vector, d, &rv.vector);
    erfc_df(&xv.vector, d, &Jv.matrix);
    double A[HC__NLIN_MAX_P][HC__NLIN_MAX_P];
    memcpy(A, sol->cov, sizeof A);
    *bandwidth = hc__hac_covariance(J, r, n, ERFC_PARAMS, A, cov);
    size_t win;
    *tau_int = hc__tau_int(r, n, &win);
    free(J);
    free(r);
    return HC_OK;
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
    out->stderr_iid_v_a_mm_us = out->stderr_iid_tau_star_us = NAN;
    out->stderr_iid_sigma_us = out->stderr_iid_v_b_mm_us = NAN;
    out->sample_us = out->decay_inside = out->residual_tau_int = NAN;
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

    double sample_us = T / (double)(n - 1);
    char why[HC_SECTION_MESSAGE_MAX], reason[HC_SECTION_MESSAGE_MAX] = "";
    bool any_ok = false;
    double best_refused_rss = 0.0;
    int best_refused_rank = 0;
    hc__nlin_solution best = {0}, sol;
    for (size_t k = 0; k < ns; k++) {
        if ((rc = erfc_solve(&coarse, starts[k], &sol)) != HC_OK)
            goto done;
        if (!sol.ok)
            continue;
        erfc_params pp = physical(sol.x, t0, T, Y);
        bool fine = !refusal(&pp, t_us[0], t_us[n - 1], sample_us, -1.0,
                             why, sizeof why);
        /* The reason reported when no start is acceptable: the one of the
         * best-fitting start among those that at least decay with their
         * midpoint inside the run (the most specific reason), else of the
         * best-fitting one. */
        int rank = pp.a > 0.0 && pp.tau >= t_us[0] && pp.tau <= t_us[n - 1];
        if (!fine && (!any_ok || rank > best_refused_rank ||
                      (rank == best_refused_rank && sol.rss < best_refused_rss))) {
            any_ok = true;
            best_refused_rss = sol.rss;
            best_refused_rank = rank;
            memcpy(reason, why, sizeof reason);
        }
        if (fine && (!best.ok || sol.rss < best.rss))
            best = sol;
    }
    if (!best.ok) {
        if (any_ok)
            rc = hc__status_set(&out->status, HC_ENOCONVERGE, "%s", reason);
        else
            rc = hc__status_set(&out->status, HC_ENOCONVERGE,
                                "no start of the fit of Eq. (3) to |v_max| "
                                "converged (%zu tried)", ns);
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
                            "the fit of Eq. (3) on all %zu points of |v_max| "
                            "did not converge", n);
        goto done;
    }
    double ymean = mean_range(ys, 0, n), tss = 0.0;
    for (size_t i = 0; i < n; i++)
        tss += (ys[i] - ymean) * (ys[i] - ymean);
    double r2 = tss > 0.0 ? 1.0 - sol.rss / tss : NAN;
    erfc_params p = physical(sol.x, t0, T, Y);
    if (refusal(&p, t_us[0], t_us[n - 1], sample_us, isfinite(r2) ? r2 : 0.0,
                why, sizeof why)) {
        rc = hc__status_set(&out->status, HC_ENOCONVERGE, "%s", why);
        goto done;
    }

    double hcov[HC__NLIN_MAX_P][HC__NLIN_MAX_P];
    if ((rc = hac(&full, &sol, hcov, &out->hac_bandwidth,
                  &out->residual_tau_int)) != HC_OK)
        goto done;
    double se[ERFC_PARAMS], se_iid[ERFC_PARAMS];
    stderrs(sol.x, sol.cov, sol.rss / (double)(n - ERFC_PARAMS), T, Y, se_iid);
    stderrs(sol.x, hcov, 1.0, T, Y, se);

    out->converged = true;
    out->v_a_mm_us = p.a;
    out->tau_star_us = p.tau;
    out->sigma_us = p.s;
    out->v_b_mm_us = p.b;
    out->stderr_v_a_mm_us = se[0];
    out->stderr_tau_star_us = se[1];
    out->stderr_sigma_us = se[2];
    out->stderr_v_b_mm_us = se[3];
    out->stderr_iid_v_a_mm_us = se_iid[0];
    out->stderr_iid_tau_star_us = se_iid[1];
    out->stderr_iid_sigma_us = se_iid[2];
    out->stderr_iid_v_b_mm_us = se_iid[3];
    out->rss = sol.rss * Y * Y;
    out->r2 = r2;
    out->decay_inside = decay_inside(&p, t_us[0], t_us[n - 1]);
    out->sample_us = sample_us;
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
