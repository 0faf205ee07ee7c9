/* Errors that account for correlation, and fits that say when they fail,
 * against analytic results: AR(1) series of known variance of the mean,
 * erfc data with AR(1) noise (the spread of many realisations is the
 * truth), Maxwell–Boltzmann samples from a known law with and without
 * correlation, and shapes Eq. (3) does not describe.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "hertzchain/analysis.h"

static gsl_rng *rng_new(unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    return r;
}

/* Unit-variance AR(1): x_t = phi x_{t-1} + sqrt(1 - phi^2) e_t. */
static void ar1(gsl_rng *rng, double phi, double *x, size_t n)
{
    double v = gsl_ran_gaussian(rng, 1.0);
    for (size_t i = 0; i < n; i++) {
        v = phi * v + sqrt(1.0 - phi * phi) * gsl_ran_gaussian(rng, 1.0);
        x[i] = v;
    }
}

/* Var of the mean of n samples of that process, exactly:
 * (1/n^2)[n + 2 sum_k (n-k) phi^k]. */
static double ar1_var_mean(double phi, size_t n)
{
    double dn = (double)n;
    return (1.0 + phi) / ((1.0 - phi) * dn) -
           2.0 * phi * (1.0 - pow(phi, dn)) / (dn * dn * (1.0 - phi) * (1.0 - phi));
}

/* Blocking recovers the analytic variance of the mean of AR(1) series:
 * averaged over 48 series within 15 % for phi = 0, 0.9 and 0.99 (tau_int
 * 0.5, 9.5, 99.5 samples of 65536), where the
 * independent-sample figure is 1, 19 and 199 times too small in variance;
 * the spread of the 48 means (the independent estimate) agrees too. */
static void blocking_error_of_ar1_matches_analytic(void **state)
{
    (void)state;
    enum { N = 1 << 16, SERIES = 48 };
    double *x = malloc(N * sizeof *x);
    gsl_rng *rng = rng_new(7);
    const double phis[] = {0.0, 0.9, 0.99};
    for (size_t p = 0; p < 3; p++) {
        double phi = phis[p], want = ar1_var_mean(phi, N);
        double sum_var = 0.0, sum_m = 0.0, sum_m2 = 0.0, sum_iid = 0.0;
        int plateaus = 0;
        for (int s = 0; s < SERIES; s++) {
            ar1(rng, phi, x, N);
            hc_blocking_result r;
            assert_int_equal(hc_blocking_error(x, N, &r), HC_OK);
            sum_var += r.stderr * r.stderr;
            sum_iid += r.stderr_iid * r.stderr_iid;
            sum_m += r.mean;
            sum_m2 += r.mean * r.mean;
            plateaus += r.plateau;
        }
        double got = sum_var / SERIES;
        double spread = (sum_m2 - sum_m * sum_m / SERIES) / (SERIES - 1);
        printf("# phi %.2f: var of mean analytic %.4g, blocking %.4g (%.3f), "
               "spread of %d means %.4g, iid %.4g; plateau %d/%d\n", phi, want,
               got, got / want, SERIES, spread, sum_iid / SERIES, plateaus, SERIES);
        assert_true(fabs(got / want - 1.0) < 0.15);
        assert_true(spread / want > 0.6 && spread / want < 1.6);
        assert_true(plateaus >= SERIES * 3 / 4);
    }
    free(x);
    gsl_rng_free(rng);
}

/* A window shorter than its correlation time cannot be blocked: a random
 * walk has no plateau, and the error says so (plateau false) instead of
 * pretending; the estimate is still larger than the iid one. */
static void blocking_says_when_the_window_is_too_short(void **state)
{
    (void)state;
    enum { N = 1 << 14 };
    double *x = malloc(N * sizeof *x);
    gsl_rng *rng = rng_new(11);
    double w = 0.0;
    for (size_t i = 0; i < N; i++)
        x[i] = w += gsl_ran_gaussian(rng, 1.0);
    hc_blocking_result r;
    assert_int_equal(hc_blocking_error(x, N, &r), HC_OK);
    assert_false(r.plateau);
    assert_true(r.stderr > 10.0 * r.stderr_iid);
    /* Streaming equals the array form, and NaN is skipped. */
    hc_blocking b;
    hc_blocking_init(&b);
    for (size_t i = 0; i < N; i++) {
        hc_blocking_push(&b, x[i]);
        if (i == 5)
            hc_blocking_push(&b, NAN);
    }
    hc_blocking_result s;
    hc_blocking_get(&b, &s);
    assert_int_equal(s.n, N);
    assert_int_equal(b.nonfinite, 1);
    assert_true(s.stderr == r.stderr && s.mean == r.mean);
    assert_int_equal(hc_blocking_error(x, 1, &r), HC_ENODATA);
    free(x);
    gsl_rng_free(rng);
}

/* Eq. (3) with the reference scene's shape plus AR(1) noise of 10-point
 * correlation: over 40 realisations the Newey–West stderr of tau* and
 * sigma matches their actual spread (0.7-1.5x) and covers the true value
 * at 2 stderr in at least 85 % of them, where the independent-residual
 * stderr is less than half the spread. */
static void erfc_errors_cover_correlated_noise(void **state)
{
    (void)state;
    enum { N = 12500, REAL = 40 };
    const double va = 1.5e-5, tau = 15000.0, sig = 7000.0, vb = 6e-5;
    const double noise = 8e-6, phi = 0.9;
    double *t = malloc(N * sizeof *t), *y = malloc(N * sizeof *y);
    double *e = malloc(N * sizeof *e);
    gsl_rng *rng = rng_new(2026);
    double st[2] = {0}, st2[2] = {0}, se[2] = {0}, se_iid[2] = {0};
    int covered[2] = {0}, fits = 0;
    for (int k = 0; k < REAL; k++) {
        ar1(rng, phi, e, N);
        for (size_t i = 0; i < N; i++) {
            t[i] = 4.0 + 8.0 * (double)i;
            y[i] = hc_erfc_model(t[i], va, tau, sig, vb) + noise * e[i];
        }
        hc_erfc_fit_result r;
        if (hc_erfc_fit(t, y, N, &r) != HC_OK)
            fail_msg("realisation %d: %s", k, r.status.message);
        fits++;
        double x[2] = {r.tau_star_us, r.sigma_us};
        double s[2] = {r.stderr_tau_star_us, r.stderr_sigma_us};
        double si[2] = {r.stderr_iid_tau_star_us, r.stderr_iid_sigma_us};
        double truth[2] = {tau, sig};
        for (int j = 0; j < 2; j++) {
            st[j] += x[j];
            st2[j] += x[j] * x[j];
            se[j] += s[j];
            se_iid[j] += si[j];
            covered[j] += fabs(x[j] - truth[j]) <= 2.0 * s[j];
        }
    }
    const char *names[2] = {"tau*", "sigma"};
    for (int j = 0; j < 2; j++) {
        double sd = sqrt((st2[j] - st[j] * st[j] / fits) / (fits - 1));
        double ratio = se[j] / fits / sd, ratio_iid = se_iid[j] / fits / sd;
        printf("# %s: spread %.4g, mean stderr %.4g (%.2fx), iid %.4g (%.2fx), "
               "covered %d/%d\n", names[j], sd, se[j] / fits, ratio,
               se_iid[j] / fits, ratio_iid, covered[j], fits);
        assert_true(ratio > 0.7 && ratio < 1.5);
        assert_true(ratio_iid < 0.5);
        assert_true(covered[j] >= fits * 85 / 100);
    }
    free(e);
    free(y);
    free(t);
    gsl_rng_free(rng);
}

/* Shapes that are not a relaxation come back converged false, with a
 * sentence that says why, and no numbers. */
static void erfc_refuses_what_is_not_a_relaxation(void **state)
{
    (void)state;
    enum { N = 12500 };
    double *t = malloc(N * sizeof *t), *y = malloc(N * sizeof *y);
    gsl_rng *rng = rng_new(5);
    hc_erfc_fit_result r;
    struct {
        const char *what, *reason;
        double va, tau, sig, vb, noise;
    } cases[] = {
        /* a step at 79000 µs: sigma of one sample */
        {"step", "steps at", 2.2e-5, 79000.0, 4.0, 1.2e-4, 3e-6},
        /* a clean decay that has barely begun when the run ends */
        {"late", "inside the run", 2e-5, 99000.0, 20000.0, 6e-5, 1e-6},
        /* a small drop drowned in noise: R^2 ~ 0.1 */
        {"noisy", "R^2", 1e-6, 40000.0, 8000.0, 7e-5, 4e-6},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        for (size_t i = 0; i < N; i++) {
            t[i] = 4.0 + 8.0 * (double)i;
            y[i] = hc_erfc_model(t[i], cases[c].va, cases[c].tau, cases[c].sig,
                                 cases[c].vb) +
                   gsl_ran_gaussian(rng, cases[c].noise);
        }
        assert_int_equal(hc_erfc_fit(t, y, N, &r), HC_ENOCONVERGE);
        printf("# %s: %s\n", cases[c].what, r.status.message);
        assert_false(r.converged);
        assert_true(isnan(r.tau_star_us) && isnan(r.sigma_us) && isnan(r.r2));
        if (!strstr(r.status.message, cases[c].reason))
            fail_msg("%s: reason '%s' lacks '%s'", cases[c].what,
                     r.status.message, cases[c].reason);
    }
    /* The same machinery accepts a real relaxation with the paper's R^2. */
    for (size_t i = 0; i < N; i++) {
        t[i] = 4.0 + 8.0 * (double)i;
        y[i] = hc_erfc_model(t[i], 1.5e-5, 15000.0, 7000.0, 6e-5) +
               gsl_ran_gaussian(rng, 1e-5);
    }
    assert_int_equal(hc_erfc_fit(t, y, N, &r), HC_OK);
    printf("# relaxation: R^2 %.2f, tau* %.0f ± %.0f\n", r.r2, r.tau_star_us,
           r.stderr_tau_star_us);
    assert_true(r.converged && r.r2 > 0.4 && r.r2 < 0.7);
    free(y);
    free(t);
    gsl_rng_free(rng);
}

/* n_snap snapshots of g grains from MB at kt, each grain an AR(1) in time
 * with coefficient phi (0: independent). */
static void mb_samples(gsl_rng *rng, double kt, double phi, size_t n_snap,
                       size_t g, double *w)
{
    for (size_t i = 0; i < g; i++) {
        double v = gsl_ran_gaussian(rng, sqrt(kt));
        for (size_t k = 0; k < n_snap; k++) {
            v = phi * v + sqrt(1.0 - phi * phi) * gsl_ran_gaussian(rng, sqrt(kt));
            w[k * g + i] = v;
        }
    }
}

/* From a known Maxwell–Boltzmann law, independent or correlated in time
 * (30 trials each): the ML kT is within 2 of its stderr of the truth in at
 * least 85 % of trials, the law is judged consistent in at least 80 % (two
 * 5 % tests), and under correlation the blocking error is several times
 * the iid one.  A flat distribution and a two-temperature mixture of the
 * same variance are judged inconsistent. */
static void maxwell_boltzmann_tested_against_known_laws(void **state)
{
    (void)state;
    enum { SNAP = 4000, G = 38, TRIALS = 30 };
    const double kt = 1e-6;
    double *w = malloc((size_t)SNAP * G * sizeof *w);
    gsl_rng *rng = rng_new(99);
    hc_maxwell_boltzmann_result r;
    const double phis[] = {0.0, 0.95};
    for (int p = 0; p < 2; p++) {
        int covered = 0, consistent = 0;
        double inflation = 0.0;
        for (int k = 0; k < TRIALS; k++) {
            mb_samples(rng, kt, phis[p], SNAP, G, w);
            assert_int_equal(hc_maxwell_boltzmann_fit(w, (size_t)SNAP * G, 60, G,
                                                      NULL, NULL, NULL, &r), HC_OK);
            covered += fabs(r.kt_j - kt) <= 2.0 * r.kt_stderr_j;
            consistent += r.consistent;
            inflation += r.kt_stderr_j / r.kt_stderr_iid_j / TRIALS;
        }
        printf("# phi %.2f: kT covered %d/%d, consistent %d/%d, stderr/iid %.2f; "
               "last: KS %.4f (n_eff %.0f, D* %.3f), kurtosis %.3f ± %.3f\n",
               phis[p], covered, TRIALS, consistent, TRIALS, inflation,
               r.ks_statistic, r.ks_n_eff, r.ks_modified, r.excess_kurtosis,
               r.excess_kurtosis_stderr);
        assert_true(covered >= TRIALS * 85 / 100);
        assert_true(consistent >= TRIALS * 80 / 100);
        if (phis[p] > 0.0)
            assert_true(inflation > 3.0);
        else
            assert_true(fabs(inflation - 1.0) < 0.3);
    }
    size_t n = (size_t)SNAP * G;
    double half = sqrt(3.0 * kt);
    for (size_t i = 0; i < n; i++)
        w[i] = gsl_ran_flat(rng, -half, half);
    assert_int_equal(hc_maxwell_boltzmann_fit(w, n, 60, G, NULL, NULL, NULL, &r), HC_OK);
    printf("# flat: KS D* %.2f, kurtosis %.2f ± %.3f\n", r.ks_modified,
           r.excess_kurtosis, r.excess_kurtosis_stderr);
    assert_false(r.consistent);
    assert_false(r.ks_consistent);
    /* Half the grains at kT, half at 4 kT: excess kurtosis 1.08. */
    for (size_t k = 0; k < SNAP; k++)
        for (size_t i = 0; i < G; i++)
            w[k * G + i] = gsl_ran_gaussian(rng, sqrt(i % 2 ? 4.0 * kt : kt));
    assert_int_equal(hc_maxwell_boltzmann_fit(w, n, 60, G, NULL, NULL, NULL, &r), HC_OK);
    printf("# two temperatures: kurtosis %.2f ± %.3f\n", r.excess_kurtosis,
           r.excess_kurtosis_stderr);
    assert_false(r.kurtosis_consistent);
    assert_true(fabs(r.excess_kurtosis - 1.08) < 0.1);
    free(w);
    gsl_rng_free(rng);
}

/* Weighted power law: points of y = 3 x^0.4 with 5 % errors give the
 * exponent within 2 of its error and chi^2/dof near 1; the same points
 * with errors claimed 10x too small have the exponent's error scaled up by
 * sqrt(chi^2/dof) to the same size.  x spanning less than a factor 2 is
 * refused with a reason. */
static void power_law_weighted_by_the_points_errors(void **state)
{
    (void)state;
    enum { N = 10 };
    double x[N], y[N], e[N], e_small[N];
    gsl_rng *rng = rng_new(3);
    for (int i = 0; i < N; i++) {
        x[i] = pow(10.0, 0.2 * i);
        double truth = 3.0 * pow(x[i], 0.4);
        e[i] = 0.05 * truth;
        e_small[i] = 0.1 * e[i];
        y[i] = truth + gsl_ran_gaussian(rng, e[i]);
    }
    hc_power_law_result r, s;
    assert_int_equal(hc_power_law_fit_weighted(x, y, e, N, &r), HC_OK);
    printf("# exponent %.4f ± %.4f, chi2/dof %.2f\n", r.exponent,
           r.exponent_stderr, r.chi2_dof);
    assert_true(r.weighted);
    assert_true(fabs(r.exponent - 0.4) < 2.0 * r.exponent_stderr);
    assert_true(r.chi2_dof > 0.2 && r.chi2_dof < 3.0);
    assert_int_equal(hc_power_law_fit_weighted(x, y, e_small, N, &s), HC_OK);
    assert_true(s.chi2_dof > 50.0);
    assert_true(fabs(s.exponent_stderr / r.exponent_stderr - 1.0) < 0.6);
    double xs[3] = {1.0, 1.3, 1.9}, ys[3] = {1.0, 1.1, 1.3};
    assert_int_equal(hc_power_law_fit(xs, ys, 3, &r), HC_ENOCONVERGE);
    assert_non_null(strstr(r.status.message, "factor"));
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(blocking_error_of_ar1_matches_analytic),
        cmocka_unit_test(blocking_says_when_the_window_is_too_short),
        cmocka_unit_test(erfc_errors_cover_correlated_noise),
        cmocka_unit_test(erfc_refuses_what_is_not_a_relaxation),
        cmocka_unit_test(maxwell_boltzmann_tested_against_known_laws),
        cmocka_unit_test(power_law_weighted_by_the_points_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
