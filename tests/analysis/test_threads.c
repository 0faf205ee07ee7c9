/* The analyses are safe to run on several threads at once (the daemon's
 * worker pool): DCTs (FFTW planning) and fits (GSL) computed concurrently
 * give exactly the results computed one after another.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_math.h>

#include "hertzchain/analysis.h"

#define THREADS 4
#define ROUNDS 6
#define N 1500

typedef struct job {
    int id;
    double peak_hz[ROUNDS];
    double tau_us[ROUNDS];
    int dct_rc[ROUNDS], fit_rc[ROUNDS];   /* what each call returned */
    char fit_message[HC_SECTION_MESSAGE_MAX];
} job;

/* Round r of job id: a DCT of a cosine and an erfc fit, both depending on
 * id and r so that threads do different work. */
static void *work(void *arg)
{
    job *j = arg;
    static const double dt = 40.0;
    double x[N], t[N], y[N];
    for (int r = 0; r < ROUNDS; r++) {
        double f = 1000.0 + 250.0 * j->id + 10.0 * r;
        for (int i = 0; i < N; i++) {
            x[i] = cos(2.0 * M_PI * f * 1e-6 * (i + 0.5) * dt);
            t[i] = 10.0 * i;
            y[i] = hc_erfc_model(t[i], 1.0, 5000.0 + 100.0 * j->id, 2000.0 + r, 0.1) +
                   0.01 * sin(0.7 * i * (j->id + 1));
        }
        hc_dct_result d = {0};
        j->dct_rc[r] = hc_dct_spectrum(x, N, dt, 200.0, HC_DCT_SMOOTHING_HZ,
                                       NULL, NULL, NULL, &d);
        j->peak_hz[r] = d.peak_hz;
        hc_erfc_fit_result e;
        j->fit_rc[r] = hc_erfc_fit(t, y, N, &e);
        if (j->fit_rc[r] != HC_OK)
            memcpy(j->fit_message, e.status.message, sizeof j->fit_message);
        j->tau_us[r] = e.tau_star_us;
    }
    return NULL;
}

static void concurrent_equals_serial(void **state)
{
    (void)state;
    job serial[THREADS], par[THREADS];
    for (int k = 0; k < THREADS; k++) {
        serial[k].id = par[k].id = k;
        work(&serial[k]);
    }
    pthread_t th[THREADS];
    for (int k = 0; k < THREADS; k++)
        assert_int_equal(pthread_create(&th[k], NULL, work, &par[k]), 0);
    for (int k = 0; k < THREADS; k++)
        assert_int_equal(pthread_join(th[k], NULL), 0);
    for (int k = 0; k < THREADS; k++)
        for (int r = 0; r < ROUNDS; r++) {
            /* every call succeeded, on its own thread and serially */
            const job *both[2] = {&serial[k], &par[k]};
            for (int b = 0; b < 2; b++) {
                if (both[b]->dct_rc[r] != HC_OK)
                    fail_msg("job %d round %d (%s): DCT returned %s", k, r,
                             b ? "threaded" : "serial",
                             hc_status_name(both[b]->dct_rc[r]));
                if (both[b]->fit_rc[r] != HC_OK)
                    fail_msg("job %d round %d (%s): erfc fit returned %s: %s",
                             k, r, b ? "threaded" : "serial",
                             hc_status_name(both[b]->fit_rc[r]),
                             both[b]->fit_message);
            }
            assert_true(isfinite(serial[k].peak_hz[r]) && isfinite(serial[k].tau_us[r]));
            assert_memory_equal(&serial[k].peak_hz[r], &par[k].peak_hz[r], sizeof(double));
            assert_memory_equal(&serial[k].tau_us[r], &par[k].tau_us[r], sizeof(double));
        }
    /* and the answers are the right ones */
    assert_true(fabs(serial[1].peak_hz[0] - 1250.0) < 10.0);
    assert_true(fabs(serial[2].tau_us[0] - 5200.0) < 50.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(concurrent_equals_serial),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
