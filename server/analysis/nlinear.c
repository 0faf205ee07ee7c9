/* hertzchain — the one place that drives gsl_multifit_nlinear, shared by
 * the erfc and Maxwell–Boltzmann fits.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

/* GSL's gradient test, max_i |(J^T f)_i| max(|x_i|, 1) <= gtol max(phi, 1)
 * with phi = |f|^2/2, evaluated at the workspace's current point. */
static bool gradient_small(gsl_multifit_nlinear_workspace *w, size_t p,
                           double gtol)
{
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    const gsl_vector *f = gsl_multifit_nlinear_residual(w);
    const gsl_vector *x = gsl_multifit_nlinear_position(w);
    double g[HC__NLIN_MAX_P];
    gsl_vector_view gv = gsl_vector_view_array(g, p);
    if (gsl_blas_dgemv(CblasTrans, 1.0, J, f, 0.0, &gv.vector) != GSL_SUCCESS)
        return false;
    double phi;
    gsl_blas_ddot(f, f, &phi);
    phi *= 0.5;
    double gmax = 0.0;
    for (size_t k = 0; k < p; k++) {
        double xk = fabs(gsl_vector_get(x, k));
        double gk = fabs(g[k]) * (xk > 1.0 ? xk : 1.0);
        if (!isfinite(gk))
            return false;
        if (gk > gmax)
            gmax = gk;
    }
    return gmax <= gtol * (phi > 1.0 ? phi : 1.0);
}

/* Fit from x0; see analysis_internal.h.  Tolerances: xtol = gtol = 1e-10
 * on the scaled problems the callers set up (parameters of order one). */
int hc__nlin_solve(hc__nlin_f f, hc__nlin_df df, void *params, size_t n,
                   size_t p, const double *x0, size_t max_iter,
                   hc__nlin_solution *sol)
{
    memset(sol, 0, sizeof *sol);
    if (p > HC__NLIN_MAX_P || n < p)
        return HC_OK;
    hc__gsl_quiet();
    gsl_multifit_nlinear_parameters par =
        gsl_multifit_nlinear_default_parameters();
    par.trs = gsl_multifit_nlinear_trs_lm;
    par.scale = gsl_multifit_nlinear_scale_more;
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = f;
    fdf.df = df;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = p;
    fdf.params = params;

    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, n, p);
    if (!w)
        return HC_ENOMEM;
    gsl_matrix *covar = gsl_matrix_alloc(p, p);
    if (!covar) {
        gsl_multifit_nlinear_free(w);
        return HC_ENOMEM;
    }
    gsl_vector_const_view xv = gsl_vector_const_view_array(x0, p);
    int info = 0;
    int st = gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
    if (st == GSL_SUCCESS)
        st = gsl_multifit_nlinear_driver(max_iter, 1e-10, 1e-10, 0.0, NULL,
                                         NULL, &info, w);
    /* Started at (or reaching) the minimum to rounding, the trust region
     * can reject every step and the driver reports GSL_ENOPROG (or runs
     * out of iterations) although the point is optimal.  Accept it when
     * the gradient test passes at 1e-8: the callers' problems are scaled
     * so that parameters and the cost are of order one or less. */
    if ((st == GSL_ENOPROG || st == GSL_EMAXITER) && gradient_small(w, p, 1e-8))
        st = GSL_SUCCESS;
    if (st == GSL_SUCCESS) {
        const gsl_vector *x = gsl_multifit_nlinear_position(w);
        const gsl_vector *r = gsl_multifit_nlinear_residual(w);
        gsl_blas_ddot(r, r, &sol->rss);
        sol->iterations = gsl_multifit_nlinear_niter(w);
        int cst = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w),
                                             0.0, covar);
        bool finite = cst == GSL_SUCCESS && isfinite(sol->rss);
        for (size_t k = 0; k < p; k++) {
            sol->x[k] = gsl_vector_get(x, k);
            finite = finite && isfinite(sol->x[k]);
            for (size_t l = 0; l < p; l++) {
                sol->cov[k][l] = gsl_matrix_get(covar, k, l);
                finite = finite && isfinite(sol->cov[k][l]);
            }
        }
        sol->ok = finite;
    }
    gsl_matrix_free(covar);
    gsl_multifit_nlinear_free(w);
    return HC_OK;
}
