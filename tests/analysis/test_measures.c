/* The statistical measurements on synthetic input with known answers:
 * Maxwell–Boltzmann kT, sigma_K / kappa, K/E, contacts, the wall-rebound
 * dwell, DCT peaks and the ergodicity exponent.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "hertzchain/analysis.h"

static gsl_rng *rng_new(unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    return r;
}

/* Gaussian w = sqrt(m) v of variance kT: the histogram fit gives kT back
 * within 3 stderr and 2 %, N kT / 2 follows, and KS is small.  A uniform
 * distribution of the same variance is rejected by a much larger KS. */
static void gaussian_samples_give_kt(void **state)
{
    (void)state;
    const double kt = 2.3e-6;
    const size_t n = 38 * 4000;
    gsl_rng *rng = rng_new(2024);
    double *w = malloc(n * sizeof *w);
    for (size_t i = 0; i < n; i++)
        w[i] = gsl_ran_gaussian(rng, sqrt(kt));
    double cen[60], den[60], fit[60];
    hc_maxwell_boltzmann_result r;
    assert_int_equal(hc_maxwell_boltzmann_fit(w, n, 60, 38, cen, den, fit, &r), HC_OK);
    assert_true(r.converged);
    if (fabs(r.kt_j - kt) > 3.0 * r.kt_stderr_j)
        fail_msg("kT %.5g vs %.5g (stderr %.3g)", r.kt_j, kt, r.kt_stderr_j);
    assert_true(fabs(r.kt_j / kt - 1.0) < 0.02);
    assert_true(fabs(r.kt_moment_j / kt - 1.0) < 0.02);
    assert_true(fabs(r.ke_from_kt_j - 19.0 * r.kt_j) < 1e-18);
    assert_true(fabs(r.amplitude - 1.0) < 0.02);
    assert_true(r.ks_statistic < 0.01);
    assert_true(r.r2 > 0.99);
    /* The stored histogram is a normalised density. */
    double integral = 0.0;
    for (int b = 0; b < 60; b++)
        integral += den[b] * r.bin_width_sqrt_j;
    assert_true(fabs(integral - 1.0) < 1e-9);

    double half = sqrt(3.0 * kt);
    for (size_t i = 0; i < n; i++)
        w[i] = gsl_ran_flat(rng, -half, half);
    assert_int_equal(hc_maxwell_boltzmann_fit(w, n, 60, 38, NULL, NULL, NULL, &r), HC_OK);
    assert_true(r.ks_statistic > 0.03);
    assert_int_equal(hc_maxwell_boltzmann_fit(w, 100, 60, 38, NULL, NULL, NULL, &r),
                     HC_ENODATA);
    free(w);
    gsl_rng_free(rng);
}

/* K(t) = K_v (1 + a sin(2 pi t / 20 µs)) sampled every 1 µs: each 100 µs
 * interval holds whole periods, so sigma_K = a / sqrt 2 exactly; only
 * complete intervals count; kappa is the running mean. */
static void ke_fluctuation_of_a_sine(void **state)
{
    (void)state;
    const double kv = 5e-6, a = 0.3;
    enum { N = 10001 };
    static double t[N], k[N];
    for (int i = 0; i < N; i++) {
        t[i] = i;
        k[i] = kv * (1.0 + a * sin(2.0 * M_PI * t[i] / 20.0));
    }
    double tm[200], sg[200], kp[200];
    hc_ke_fluctuation_result r;
    assert_int_equal(hc_ke_fluctuation(t, k, N, kv, 100.0, tm, sg, kp, 200, &r), HC_OK);
    assert_int_equal(r.intervals, 100);
    assert_true(fabs(r.kappa_final - a / sqrt(2.0)) < 1e-12);
    assert_true(fabs(sg[42] - a / sqrt(2.0)) < 1e-12);
    assert_true(fabs(tm[42] - 4200.0) < 1e-12);

    /* A decaying excess: sigma_K falls, kappa is the mean of the sigmas. */
    for (int i = 0; i < N; i++)
        k[i] = kv * (1.0 + exp(-t[i] / 1000.0));
    assert_int_equal(hc_ke_fluctuation(t, k, N, kv, 100.0, tm, sg, kp, 200, &r), HC_OK);
    double sum = 0.0;
    for (size_t m = 0; m < r.intervals; m++) {
        sum += sg[m];
        assert_true(fabs(kp[m] - sum / (double)(m + 1)) < 1e-12);
        if (m)
            assert_true(sg[m] < sg[m - 1]);
    }
    /* Interval 0: rms of exp(-t/1000) over t = 0..99. */
    double ss = 0.0;
    for (int i = 0; i < 100; i++)
        ss += exp(-2.0 * i / 1000.0);
    assert_true(fabs(sg[0] - sqrt(ss / 100.0)) < 1e-12);
    assert_int_equal(hc_ke_fluctuation(t, k, 50, kv, 100.0, NULL, NULL, NULL, 0, &r),
                     HC_ENODATA);
}

/* K/E around 5/9 with noise: its mean and the virial share 5/9 for 5/2. */
static void energy_partition_and_contacts(void **state)
{
    (void)state;
    enum { N = 5000 };
    static double k[N], e[N];
    static int gg[N], gw[N];
    gsl_rng *rng = rng_new(11);
    for (int i = 0; i < N; i++) {
        e[i] = 1e-5;
        k[i] = e[i] * (5.0 / 9.0 + 0.05 * sin(0.1 * i) + gsl_ran_gaussian(rng, 0.01));
        gg[i] = 20 + (i % 5);           /* mean 22, population var 2 */
        gw[i] = i % 2 ? 2 : 1;          /* mean 1.5 */
    }
    hc_energy_partition_result p;
    assert_int_equal(hc_energy_partition(k, e, N, 2.5, &p), HC_OK);
    assert_true(fabs(p.virial - 5.0 / 9.0) < 1e-15);
    assert_true(fabs(p.ke_fraction - 5.0 / 9.0) < 0.002);
    assert_true(fabs(hc_virial_ke_fraction(2.0) - 0.5) < 1e-15);
    hc_contacts_result c;
    assert_int_equal(hc_contacts(gg, gw, N, &c), HC_OK);
    assert_true(fabs(c.grain_grain_mean - 22.0) < 1e-12);
    assert_true(fabs(c.grain_grain_std - sqrt(2.0 * N / (N - 1.0))) < 1e-9);
    assert_true(fabs(c.grain_wall_mean - 1.5) < 1e-12);
    gsl_rng_free(rng);
}

/* F = F_p sin(pi (t - t0)/W) on (t0, t0 + W): the dwell above f F_p is
 * W (1 - 2 asin(f)/pi); a wider (softer-wall) pulse dwells longer. */
static void rebound_dwell_of_a_sine_pulse(void **state)
{
    (void)state;
    enum { N = 20000 };
    static double t[N], f[N];
    double dwell[2];
    const double widths[2] = {1600.0, 400.0};
    for (int w = 0; w < 2; w++) {
        const double t0 = 3000.3, W = widths[w];
        for (int i = 0; i < N; i++) {
            t[i] = i;
            double x = (t[i] - t0) / W;
            /* A second, later pulse must not change the first one's dwell. */
            f[i] = x > 0.0 && x < 1.0 ? 2.0 * sin(M_PI * x)
                   : t[i] > 12000.0 ? 5.0 : 0.0;
        }
        hc_wall_rebound_result r = {.wall = 1};
        assert_int_equal(hc_wall_rebound(t, f, N, 0.1, &r), HC_OK);
        double expect = W * (1.0 - 2.0 * asin(0.1) / M_PI);
        assert_true(fabs(r.dwell_us - expect) < 1.0);
        assert_true(fabs(r.arrival_us - (t0 + W * asin(0.1) / M_PI)) < 1.0);
        assert_true(fabs(r.peak_us - (t0 + W / 2)) <= 1.0);
        assert_true(fabs(r.peak_force - 2.0) < 1e-4);
        assert_int_equal(r.wall, 1);
        dwell[w] = r.dwell_us;
    }
    assert_true(dwell[0] > dwell[1]);
    for (int i = 0; i < N; i++)
        f[i] = 0.0;
    hc_wall_rebound_result r = {0};
    assert_int_equal(hc_wall_rebound(t, f, N, 0.1, &r), HC_ENODATA);
    for (int i = 0; i < N; i++)
        f[i] = i > 100 ? 1.0 + 1e-3 * i : 0.0;      /* never released */
    assert_int_equal(hc_wall_rebound(t, f, N, 0.1, &r), HC_ENODATA);
    assert_int_equal(hc_wall_rebound(t, f, N, 1.5, &r), HC_EINVAL);
}

/* A pure cosine has its DCT peak at its frequency; with two cosines the
 * stronger is the first band and the weaker the second; components below
 * the cut are removed. */
static void dct_of_cosines(void **state)
{
    (void)state;
    enum { N = 2000 };
    static double x[N], fr[N], co[N], sm[N];
    const double dt = 50.0;     /* µs: Nyquist 10 kHz; window 100000 µs */
    for (int i = 0; i < N; i++) {
        double t = (i + 0.5) * dt;
        x[i] = 1.0 + cos(2.0 * M_PI * 4500e-6 * t);
    }
    hc_dct_result r = {.grain = 19};
    assert_int_equal(hc_dct_spectrum(x, N, dt, 200.0, HC_DCT_SMOOTHING_HZ, fr, co, sm, &r),
                     HC_OK);
    assert_int_equal(r.grain, 19);
    assert_true(fabs(r.resolution_hz - 5.0) < 1e-12);
    assert_true(fabs(r.peak_hz - 4500.0) < r.resolution_hz);
    assert_true(r.bands[0].lo_hz <= 4500.0 && r.bands[0].hi_hz >= 4500.0);
    assert_true(r.bands[0].fraction > 0.99);
    assert_true(fabs(co[900] - 1.0) < 1e-9);     /* amplitude at k = 900 */
    assert_true(co[0] == 0.0);                   /* the DC part is cut */

    for (int i = 0; i < N; i++) {
        double t = (i + 0.5) * dt;
        x[i] = 3.0 * cos(2.0 * M_PI * 100e-6 * t) + 0.5 * cos(2.0 * M_PI * 1000e-6 * t) +
               cos(2.0 * M_PI * 4000e-6 * t);
    }
    assert_int_equal(hc_dct_spectrum(x, N, dt, 200.0, HC_DCT_SMOOTHING_HZ, NULL, NULL,
                                     NULL, &r), HC_OK);
    assert_true(r.n_bands >= 2);
    assert_true(fabs(r.bands[0].centre_hz - 4000.0) < 10.0);
    assert_true(fabs(r.bands[1].centre_hz - 1000.0) < 10.0);
    for (int b = 0; b < r.n_bands; b++)
        assert_true(r.bands[b].lo_hz >= 200.0);
    assert_int_equal(hc_dct_spectrum(x, 8, dt, 200.0, 100.0, NULL, NULL, NULL, &r),
                     HC_ENODATA);
}

/* Independent random grain energies: time averages converge like 1/t, so
 * Omega decays with exponent 1.  Grains with different fixed energies
 * (no exchange: not ergodic) give an Omega that does not decay. */
static void ergodicity_of_independent_grains(void **state)
{
    (void)state;
    enum { ROWS = 4000, G = 400 };
    double *e = malloc((size_t)ROWS * G * sizeof *e);
    double *om = malloc(ROWS * sizeof *om), *t = malloc(ROWS * sizeof *t);
    gsl_rng *rng = rng_new(31337);
    for (int k = 0; k < ROWS; k++) {
        t[k] = 10.0 * k;
        for (int i = 0; i < G; i++)
            e[(size_t)(k * G + i)] = gsl_ran_exponential(rng, 1e-7);
    }
    assert_int_equal(hc_ergodicity_omega(e, ROWS, G, om), HC_OK);
    hc_ergodicity_result r = {.grains = G};
    assert_int_equal(hc_ergodicity_exponent(t, om, ROWS, &r), HC_OK);
    if (fabs(r.exponent - 1.0) > 0.1)
        fail_msg("exponent %.3f ± %.3f", r.exponent, r.exponent_stderr);
    assert_int_equal(r.grains, G);
    assert_true(fabs(r.fit_from_us - 0.1 * t[ROWS - 1]) < 1e-9);

    for (int k = 0; k < ROWS; k++)
        for (int i = 0; i < G; i++)
            e[(size_t)(k * G + i)] = 1e-7 * (1.0 + 0.5 * sin(i)) +
                                   gsl_ran_gaussian(rng, 1e-8);
    assert_int_equal(hc_ergodicity_omega(e, ROWS, G, om), HC_OK);
    assert_int_equal(hc_ergodicity_exponent(t, om, ROWS, &r), HC_OK);
    assert_true(fabs(r.exponent) < 0.1);
    free(e);
    free(om);
    free(t);
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gaussian_samples_give_kt),
        cmocka_unit_test(ke_fluctuation_of_a_sine),
        cmocka_unit_test(energy_partition_and_contacts),
        cmocka_unit_test(rebound_dwell_of_a_sine_pulse),
        cmocka_unit_test(dct_of_cosines),
        cmocka_unit_test(ergodicity_of_independent_grains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
