/* Single-run errors against an ensemble, and fits refused on real runs.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The truth about a chaotic chain's uncertainty is the spread of nudged
 * replicas (issue 14): a single run's stderr must cover it without being
 * inflated beyond it.  The runs use a tolerance of 1e-6 (a fraction of a
 * second each). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "analysis_run.h"
#include "hc_test_util.h"

#define TOL 1e-6
#define REPLICAS 8
#define QUANTITIES 5

/* Steel N = 38, D_w = 19 walls, 100000 µs; replica k > 0 gives the middle
 * grain 19 an extra k * 1e-6 * v0 (the sweeps' nudge). */
static hc_spec *replica(int k)
{
    hc_spec *s = hct_spec(38, "stainless_steel", 100000.0, 0.0, TOL);
    hct_walls_prefactor(s, 19.0);
    s->n_kicks = 1;
    s->kicks[0].grain = 1;
    s->kicks[0].velocity_mm_us = HC_PAPER_V0_MM_US;
    if (k > 0) {
        s->n_kicks = 2;
        s->kicks[1].grain = 19;
        s->kicks[1].velocity_mm_us = k * 1e-6 * HC_PAPER_V0_MM_US;
    }
    return s;
}

/* Over 8 nudged replicas, for tau*, sigma, kT, kappa_final and the mean
 * grain-grain contacts: |x_i - mean| <= 2 stderr_i for at least 6 of 8,
 * and the mean stderr is at most 3x the replicas' standard deviation. */
static void single_run_errors_cover_the_ensemble(void **state)
{
    (void)state;
    static const char *names[QUANTITIES] = {"tau*", "sigma", "kT", "kappa_final",
                                            "contacts_gg"};
    double x[QUANTITIES][REPLICAS], e[QUANTITIES][REPLICAS];
    for (int k = 0; k < REPLICAS; k++) {
        hc_spec *s = replica(k);
        hc_run_summary sum;
        hc_analysis_results *r = hcta_run(s, &sum);
        assert_non_null(r);
        if (!r->erfc_fit.converged)
            fail_msg("replica %d: %s", k, r->erfc_fit.status.message);
        x[0][k] = r->erfc_fit.tau_star_us;
        e[0][k] = r->erfc_fit.stderr_tau_star_us;
        x[1][k] = r->erfc_fit.sigma_us;
        e[1][k] = r->erfc_fit.stderr_sigma_us;
        x[2][k] = r->maxwell_boltzmann.kt_j;
        e[2][k] = r->maxwell_boltzmann.kt_stderr_j;
        x[3][k] = r->ke_fluctuation.kappa_final;
        e[3][k] = r->ke_fluctuation.kappa_stderr;
        x[4][k] = r->contacts.grain_grain_mean;
        e[4][k] = r->contacts.grain_grain_stderr;
        printf("# replica %d: tau* %.0f ± %.0f (iid %.0f), sigma %.0f ± %.0f "
               "(iid %.0f)\n", k, x[0][k], e[0][k],
               r->erfc_fit.stderr_iid_tau_star_us, x[1][k], e[1][k],
               r->erfc_fit.stderr_iid_sigma_us);
        hc_analysis_results_free(r);
        free(s);
    }
    for (int q = 0; q < QUANTITIES; q++) {
        double m = 0.0, v = 0.0, se = 0.0;
        for (int k = 0; k < REPLICAS; k++)
            m += x[q][k] / REPLICAS;
        for (int k = 0; k < REPLICAS; k++) {
            v += (x[q][k] - m) * (x[q][k] - m) / (REPLICAS - 1);
            se += e[q][k] / REPLICAS;
        }
        double sd = sqrt(v);
        int covered = 0;
        for (int k = 0; k < REPLICAS; k++)
            covered += fabs(x[q][k] - m) <= 2.0 * e[q][k];
        printf("# %-12s mean %.5g, replicas' sd %.3g, mean stderr %.3g (%.2fx), "
               "covered %d/%d\n", names[q], m, sd, se, se / sd, covered, REPLICAS);
        assert_true(covered >= 6);
        assert_true(se <= 3.0 * sd);
    }
}

/* The two fits the issue names: the README's example (steel grains with a
 * rubber middle, D_w = 19 and rubber walls, 100000 µs at dt 0.01: R^2 0.13)
 * and the toy N = 40 chain (a step of |v_max| near 79000 µs) come out not
 * converged with a reason and no numbers. */
static void false_fits_are_refused(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 100000.0, 0.01, 0.0);
    s->n_segments = 1;
    s->segments[0] = (hc_segment){.first = 19, .last = 21, .has_radius = true,
                                  .radius_mm = 3.0, .has_material = true,
                                  .material = *hc_material_find("rubber_hard")};
    s->left.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = 19.0;
    s->right.kind = HC_WALL_MATERIAL;
    s->right.material = *hc_material_find("rubber_hard");
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT);
    hc_run_summary sum;
    hc_analysis_results *r = hcta_run(s, &sum);
    assert_non_null(r);
    printf("# example: %s\n", r->erfc_fit.status.message);
    assert_false(r->erfc_fit.converged);
    assert_int_equal(r->erfc_fit.status.code, HC_ENOCONVERGE);
    assert_true(isnan(r->erfc_fit.tau_star_us));
    assert_non_null(strstr(r->erfc_fit.status.message, "R^2 = 0.13"));
    hc_analysis_results_free(r);
    free(s);

    s = hct_spec(40, "stainless_steel", 100000.0, 0.0, TOL);
    s->n_segments = 1;
    s->segments[0] = (hc_segment){.first = 19, .last = 22, .has_radius = true,
                                  .radius_mm = 3.0, .has_material = true,
                                  .material = *hc_material_find("rubber_hard")};
    s->left.material = s->right.material = *hc_material_find("rubber_hard");
    s->n_kicks = 2;
    s->kicks[0] = (hc_kick){1, HC_PAPER_V0_MM_US};
    s->kicks[1] = (hc_kick){40, -HC_PAPER_V0_MM_US};
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT);
    r = hcta_run(s, &sum);
    assert_non_null(r);
    printf("# toy N = 40: %s\n", r->erfc_fit.status.message);
    assert_false(r->erfc_fit.converged);
    assert_true(isnan(r->erfc_fit.sigma_us));
    assert_non_null(strstr(r->erfc_fit.status.message, "steps at"));
    hc_analysis_results_free(r);
    free(s);
}

/* The dt variation (steel N = 38, hard walls, 100000 µs at dt =
 * 0.005 … 0.03 µs): the maximum-likelihood kT is stable (relative sd over
 * the six runs below 2 %, each within 2.5 stderr of their mean), N kT/2
 * over <K> within 2 % of 1 in every run, while the histogram fit
 * scatters at least twice as much as the ML kT. */
static void ml_temperature_is_stable_across_dt(void **state)
{
    (void)state;
    const double dts[] = {0.005, 0.008, 0.01, 0.012, 0.02, 0.03};
    enum { K = sizeof dts / sizeof dts[0] };
    double kt[K], se[K], hist[K], m = 0.0, mh = 0.0;
    for (int k = 0; k < K; k++) {
        hc_spec *s = hct_spec(38, "stainless_steel", 100000.0, dts[k], 0.0);
        s->analyses_given = true;
        s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN);
        hc_run_summary sum;
        hc_analysis_results *r = hcta_run(s, &sum);
        assert_non_null(r);
        const hc_maxwell_boltzmann_result *mb = &r->maxwell_boltzmann;
        assert_int_equal(mb->status.code, HC_OK);
        kt[k] = mb->kt_j;
        se[k] = mb->kt_stderr_j;
        hist[k] = mb->kt_hist_j;
        m += kt[k] / K;
        mh += hist[k] / K;
        printf("# dt %.3f: kT %.5g ± %.2g (ML), %.5g (histogram); ke_ratio "
               "%.4f ± %.2g, hist %.4f; MB consistent %d (KS D* %.2f, excess "
               "kurtosis %.3f ± %.3f)\n", dts[k], kt[k], se[k], hist[k],
               mb->ke_ratio, mb->ke_ratio_stderr, mb->ke_ratio_hist,
               mb->consistent, mb->ks_modified, mb->excess_kurtosis,
               mb->excess_kurtosis_stderr);
        assert_true(fabs(mb->ke_ratio - 1.0) < 0.02);
        hc_analysis_results_free(r);
        free(s);
    }
    double v = 0.0, vh = 0.0;
    for (int k = 0; k < K; k++) {
        v += (kt[k] - m) * (kt[k] - m) / (K - 1);
        vh += (hist[k] - mh) * (hist[k] - mh) / (K - 1);
        assert_true(fabs(kt[k] - m) <= 2.5 * se[k]);
    }
    printf("# relative sd over dt: ML %.4f, histogram %.4f\n", sqrt(v) / m,
           sqrt(vh) / mh);
    assert_true(sqrt(v) / m < 0.02);
    assert_true(sqrt(vh) / mh > 2.0 * sqrt(v) / m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(single_run_errors_cover_the_ensemble),
        cmocka_unit_test(false_fits_are_refused),
        cmocka_unit_test(ml_temperature_is_stable_across_dt),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
