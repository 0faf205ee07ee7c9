/* Fits on synthetic data with known answers: Eq. (3) with noise, power
 * laws, straight lines.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "hertzchain/analysis.h"

/* |est - truth| within k reported standard errors. */
static void assert_within(double est, double truth, double se, double k)
{
    assert_true(isfinite(est) && isfinite(se) && se > 0.0);
    if (fabs(est - truth) > k * se)
        fail_msg("estimate %.6g differs from %.6g by %.2f stderr (%.3g)", est,
                 truth, fabs(est - truth) / se, se);
}

/* A clean sigmoid with Gaussian noise: every parameter is recovered within
 * 3 of its reported standard errors, and the errors are small. */
static void erfc_recovers_parameters(void **state)
{
    (void)state;
    const double va = 4e-5, tau = 12000.0, sig = 3000.0, vb = 1.5e-5;
    const size_t n = 6000;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    double *t = malloc(n * sizeof *t), *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; i++) {
        t[i] = 10.0 * (double)i;
        y[i] = hc_erfc_model(t[i], va, tau, sig, vb) + gsl_ran_gaussian(rng, 4e-6);
    }
    hc_erfc_fit_result r;
    assert_int_equal(hc_erfc_fit(t, y, n, &r), HC_OK);
    assert_true(r.converged);
    assert_int_equal(r.points, n);
    assert_within(r.v_a_mm_us, va, r.stderr_v_a_mm_us, 3.0);
    assert_within(r.tau_star_us, tau, r.stderr_tau_star_us, 3.0);
    assert_within(r.sigma_us, sig, r.stderr_sigma_us, 3.0);
    assert_within(r.v_b_mm_us, vb, r.stderr_v_b_mm_us, 3.0);
    assert_true(r.stderr_tau_star_us < 0.01 * tau);
    assert_true(r.r2 > 0.9 && r.r2 <= 1.0);
    free(t);
    free(y);
    gsl_rng_free(rng);
}

/* A soft-wall-like series: the sigmoid with long gaps (every other 800 µs
 * the speed drops to near zero, energy parked in a wall) and an unlucky
 * scale.  The data-derived starts still find a converged fit whose
 * midpoint is near the truth; the gaps lower v_A (the fit follows the
 * mean) and R^2, as in the paper (R^2 ~ 0.5–0.6). */
static void erfc_converges_through_gaps(void **state)
{
    (void)state;
    const double va = 5e-5, tau = 30000.0, sig = 8000.0, vb = 1e-5;
    const size_t n = 20000;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 777);
    double *t = malloc(n * sizeof *t), *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; i++) {
        t[i] = 5.0 * (double)i;
        bool gap = fmod(t[i], 1600.0) < 800.0 && t[i] < tau + sig;
        double clean = hc_erfc_model(t[i], va, tau, sig, vb);
        y[i] = (gap ? 0.1 * clean : clean) + gsl_ran_gaussian(rng, 5e-6);
        if (y[i] < 0.0)
            y[i] = -y[i];
    }
    hc_erfc_fit_result r;
    assert_int_equal(hc_erfc_fit(t, y, n, &r), HC_OK);
    assert_true(r.converged);
    assert_true(fabs(r.tau_star_us - tau) < 0.15 * tau);
    assert_true(r.sigma_us > 0.0);
    assert_true(r.r2 > 0.3 && r.r2 < 0.95);
    free(t);
    free(y);
    gsl_rng_free(rng);
}

/* A fit that cannot be made gives a status and no numbers. */
static void erfc_without_a_transition_gives_no_numbers(void **state)
{
    (void)state;
    double t[64], y[64];
    for (int i = 0; i < 64; i++) {
        t[i] = i;
        y[i] = 0.0;
    }
    hc_erfc_fit_result r;
    assert_int_equal(hc_erfc_fit(t, y, 64, &r), HC_ENODATA);
    assert_false(r.converged);
    assert_true(isnan(r.tau_star_us) && isnan(r.sigma_us));
    assert_int_equal(hc_erfc_fit(t, y, 5, &r), HC_ENODATA);
    t[10] = t[9];   /* not increasing */
    y[0] = 1.0;
    assert_int_equal(hc_erfc_fit(t, y, 64, &r), HC_EINVAL);
    assert_true(r.status.message[0] != '\0');
}

/* Eq. (3) is a relaxation inside the run: a rising sigmoid is not fitted
 * (converged false, no numbers), and on pure noise the fit either gives up
 * or keeps tau* inside the data with v_A > 0 — never a far minimum. */
static void erfc_only_reports_a_decay_inside_the_run(void **state)
{
    (void)state;
    const size_t n = 4000;
    double *t = malloc(n * sizeof *t), *y = malloc(n * sizeof *y);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 2024);
    for (size_t i = 0; i < n; i++) {
        t[i] = 25.0 * (double)i;
        y[i] = hc_erfc_model(t[i], -3e-5, 50000.0, 8000.0, 7e-5) +
               gsl_ran_gaussian(rng, 2e-6);
    }
    hc_erfc_fit_result r;
    assert_int_equal(hc_erfc_fit(t, y, n, &r), HC_ENOCONVERGE);
    assert_false(r.converged);
    assert_true(isnan(r.tau_star_us));
    for (int trial = 0; trial < 5; trial++) {
        for (size_t i = 0; i < n; i++)
            y[i] = 2e-5 + gsl_ran_gaussian(rng, 5e-6);
        int rc = hc_erfc_fit(t, y, n, &r);
        if (rc == HC_OK) {
            assert_true(r.converged);
            assert_true(r.v_a_mm_us > 0.0 && r.sigma_us > 0.0);
            assert_true(r.tau_star_us >= t[0] && r.tau_star_us <= t[n - 1]);
        } else {
            assert_int_equal(rc, HC_ENOCONVERGE);
            assert_false(r.converged);
        }
    }
    free(t);
    free(y);
    gsl_rng_free(rng);
}

/* y = 3 x^-0.5 with 2 % multiplicative noise: exponent within 3 stderr;
 * exact data give the exponent to rounding. */
static void power_law_recovers_exponent(void **state)
{
    (void)state;
    enum { N = 40 };
    double x[N], y[N];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 99);
    for (int i = 0; i < N; i++) {
        x[i] = pow(10.0, 1.0 + 3.0 * i / (N - 1));
        y[i] = 3.0 * pow(x[i], -0.5) * exp(gsl_ran_gaussian(rng, 0.02));
    }
    hc_power_law_result r;
    assert_int_equal(hc_power_law_fit(x, y, N, &r), HC_OK);
    assert_within(r.exponent, -0.5, r.exponent_stderr, 3.0);
    assert_true(r.exponent_stderr < 0.01);
    assert_true(fabs(r.prefactor - 3.0) < 0.1);
    for (int i = 0; i < N; i++)
        y[i] = 2.0 * pow(x[i], 1.25);
    assert_int_equal(hc_power_law_fit(x, y, N, &r), HC_OK);
    assert_true(fabs(r.exponent - 1.25) < 1e-12);
    y[3] = -1.0;
    assert_int_equal(hc_power_law_fit(x, y, N, &r), HC_EINVAL);
    gsl_rng_free(rng);
}

/* A linear impulse gives back its slope; the overlap follows from it as
 * D_w F / sqrt(R). */
static void linear_impulse_gives_slope(void **state)
{
    (void)state;
    enum { N = 1000 };
    double t[N], I[N], F[N];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 5);
    const double slope = 2.5e-7, R = 6.0, dw = 19.0;
    for (int i = 0; i < N; i++) {
        t[i] = 90000.0 + 10.0 * i;
        F[i] = slope * (1.0 + 0.5 * sin(0.37 * i)) ;
        I[i] = 1e-4 + slope * t[i] + gsl_ran_gaussian(rng, 1e-9);
    }
    hc_wall_impulse_side s;
    assert_int_equal(hc_wall_impulse_fit(t, I, F, N, dw, R, &s), HC_OK);
    assert_within(s.slope, slope, s.slope_stderr, 3.0);
    assert_true(fabs(s.slope / slope - 1.0) < 1e-3);
    assert_true(fabs(s.mean_force / slope - 1.0) < 0.02);
    assert_true(fabs(s.overlap_32 - dw * s.slope / sqrt(R)) < 1e-18);
    assert_true(s.r2 > 0.999);
    assert_int_equal(hc_wall_impulse_fit(t, I, F, N, 0.0, R, &s), HC_ENODATA);
    assert_false(s.present);
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(erfc_recovers_parameters),
        cmocka_unit_test(erfc_converges_through_gaps),
        cmocka_unit_test(erfc_without_a_transition_gives_no_numbers),
        cmocka_unit_test(erfc_only_reports_a_decay_inside_the_run),
        cmocka_unit_test(power_law_recovers_exponent),
        cmocka_unit_test(linear_impulse_gives_slope),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
