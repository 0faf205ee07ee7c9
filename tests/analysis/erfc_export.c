/* Writes the points an erfc fit used and the fit's results, for the scipy
 * cross-check (erfc_scipy_check.py).  Usage: erfc_export synthetic|steel|softwall
 * Output: line 1 a JSON object of the C results, then "t_us,vmax_mm_us" rows
 * with %.17g.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "analysis_run.h"
#include "hc_test_util.h"

static void print_fit(const hc_erfc_fit_result *e)
{
    printf("{\"converged\": %s, \"v_a\": %.17g, \"tau\": %.17g, \"sigma\": %.17g, "
           "\"v_b\": %.17g, \"se_v_a\": %.17g, \"se_tau\": %.17g, \"se_sigma\": %.17g, "
           "\"se_v_b\": %.17g, \"r2\": %.17g, \"start\": [%.17g, %.17g, %.17g, %.17g]}\n",
           e->converged ? "true" : "false", e->v_a_mm_us, e->tau_star_us,
           e->sigma_us, e->v_b_mm_us, e->stderr_iid_v_a_mm_us, e->stderr_iid_tau_star_us,
           e->stderr_iid_sigma_us, e->stderr_iid_v_b_mm_us, e->r2, e->start[0],
           e->start[1], e->start[2], e->start[3]);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: erfc_export synthetic|steel|softwall\n");
        return 2;
    }
    if (strcmp(argv[1], "synthetic") == 0) {
        enum { N = 8000 };
        static double t[N], y[N];
        gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
        gsl_rng_set(rng, 4242);
        for (int i = 0; i < N; i++) {
            t[i] = 12.5 * i;
            y[i] = hc_erfc_model(t[i], 3e-5, 40000.0, 15000.0, 8e-6) +
                   gsl_ran_gaussian(rng, 6e-6);
        }
        gsl_rng_free(rng);
        hc_erfc_fit_result e;
        if (hc_erfc_fit(t, y, N, &e) != HC_OK) {
            fprintf(stderr, "erfc_export: the fit failed: %s\n",
                    e.status.message);
            return 1;
        }
        print_fit(&e);
        for (int i = 0; i < N; i++)
            printf("%.17g,%.17g\n", t[i], y[i]);
        return 0;
    }
    hc_spec *s = hct_spec(38, "stainless_steel", 100000.0, 0.0, 1e-6);
    if (strcmp(argv[1], "softwall") == 0)
        hct_walls_prefactor(s, 19.0);
    else if (strcmp(argv[1], "steel") != 0) {
        fprintf(stderr, "unknown case %s\n", argv[1]);
        free(s);
        return 2;
    }
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT);
    hc_run_summary sum;
    hc_analysis_results *r = hcta_run(s, &sum);
    free(s);
    if (!r)
        return 1;
    const hc_curve *c = hc_analysis_curve_find(r, "erfc_fit");
    if (!c) {
        hc_analysis_results_free(r);
        return 1;
    }
    /* The stored curve is thinned for plotting (each bin's largest
     * |v_max|), so it is not the fit's input: fit its rows again, and let
     * scipy fit the very same rows.  hcta_run printed a "# run" line
     * first; keep stdout parseable. */
    double *t = malloc(c->nrows * sizeof *t), *y = malloc(c->nrows * sizeof *y);
    int rc = 1;
    hc_erfc_fit_result e;
    if (t && y) {
        for (size_t i = 0; i < c->nrows; i++) {
            t[i] = c->data[i * c->ncols];
            y[i] = c->data[i * c->ncols + 1];
        }
        if (hc_erfc_fit(t, y, c->nrows, &e) == HC_OK) {
            print_fit(&e);
            for (size_t i = 0; i < c->nrows; i++)
                printf("%.17g,%.17g\n", t[i], y[i]);
            rc = 0;
        } else {
            fprintf(stderr, "erfc_export: the fit failed: %s\n",
                    e.status.message);
        }
    }
    free(t);
    free(y);
    hc_analysis_results_free(r);
    return rc;
}
