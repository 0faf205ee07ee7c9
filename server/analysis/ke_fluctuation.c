/* hertzchain — kinetic-energy fluctuations about the virial value, the
 * paper's Eqs. (4)–(5).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * sigma_K(t_m) = (1/<K>_v) sqrt( (1/n_tau) sum_{t in [t_m, t_m+tau)}
 *                                (K(t) - <K>_v)^2 ),   t_m = m tau,
 * with <K>_v = n/(n+2) E_total the virial value (not the interval's own
 * mean), and kappa(t_M) = (1/M) sum_{m'=1..M} sigma_K(t_m'), the running
 * mean from the start of the run.  tau defaults to 100 µs.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* n/(n+2) for V ~ delta^n. */
double hc_virial_ke_fraction(double exponent)
{
    return exponent / (exponent + 2.0);
}

/* An empty accumulator for intervals of tau_us about kv_j. */
void hc__ke_acc_init(hc__ke_acc *a, double tau_us, double kv_j)
{
    memset(a, 0, sizeof *a);
    a->tau_us = tau_us;
    a->kv_j = kv_j;
    a->current = -1;
}

void hc__ke_acc_free(hc__ke_acc *a)
{
    free(a->sigma);
    free(a->index);
    a->sigma = NULL;
    a->index = NULL;
    a->n = a->alloc = 0;
}

/* Close the current interval: append its sigma_K. */
static int ke_acc_close(hc__ke_acc *a)
{
    if (a->current < 0 || a->count == 0)
        return 0;
    if (a->n == a->alloc) {
        size_t want = a->alloc ? 2 * a->alloc : 1024;
        double *s = realloc(a->sigma, want * sizeof *s);
        if (!s)
            return HC_ENOMEM;
        a->sigma = s;
        long *ix = realloc(a->index, want * sizeof *ix);
        if (!ix)
            return HC_ENOMEM;
        a->index = ix;
        a->alloc = want;
    }
    a->sigma[a->n] = sqrt(a->sumsq / (double)a->count) / a->kv_j;
    a->index[a->n] = a->current;
    a->n++;
    return 0;
}

/* Add one sample (t ascending). */
int hc__ke_acc_push(hc__ke_acc *a, double t_us, double kinetic_j)
{
    /* The 1e-9 keeps a sample at t = m*tau (up to rounding) in interval m. */
    long m = (long)floor(t_us / a->tau_us + 1e-9);
    if (m != a->current) {
        int rc = ke_acc_close(a);
        if (rc)
            return rc;
        a->current = m;
        a->sumsq = 0.0;
        a->count = 0;
    }
    double dk = kinetic_j - a->kv_j;
    a->sumsq += dk * dk;
    a->count++;
    return 0;
}

/* sigma_K and kappa of a whole series; see the header. */
/* kappa is the mean of sigma_K over every interval since t = 0, through
 * the kick's transient: a trend, not a fluctuation, which blocking would
 * count as noise (it then overstates the error 3.5x against nudged
 * replicas, steel N = 38, D_w = 19, 100000 µs, 8 replicas).  The first
 * tenth of the run (mirroring the paper's last-tenth late window) is taken
 * as that transient and treated as fixed by the initial condition; the
 * error is the blocking error of the mean of the other intervals, times
 * their share of all.  Measured against the same replicas: 1.3x their
 * spread, all 8 covered at 2 stderr (the late half alone, scaled, gives
 * 0.56x and covers 5 of 8: the chaos starts well before mid-run). */
double hc__kappa_stderr(const double *sigma_k, size_t n)
{
    hc_blocking_result br;
    size_t skip = n / 10;
    hc_blocking_error(sigma_k + skip, n - skip, &br);
    return br.stderr * (double)(n - skip) / (double)n;
}

int hc_ke_fluctuation(const double *t_us, const double *kinetic_j, size_t n,
                      double virial_ke_j, double interval_us,
                      double *t_m_us, double *sigma_k, double *kappa,
                      size_t max_intervals, hc_ke_fluctuation_result *out)
{
    memset(out, 0, sizeof *out);
    out->interval_us = interval_us;
    out->virial_ke_j = virial_ke_j;
    out->kappa_final = out->sigma_k_final = out->kappa_stderr = NAN;
    if (!t_us || !kinetic_j)
        return hc__status_set(&out->status, HC_EINVAL,
                              "ke_fluctuation: t_us and kinetic_j must not be NULL");
    if (!(interval_us > 0.0) || !(virial_ke_j > 0.0))
        return hc__status_set(&out->status, HC_EINVAL,
                              "ke_fluctuation: interval_us and the virial KE "
                              "must be > 0");
    hc__ke_acc acc;
    hc__ke_acc_init(&acc, interval_us, virial_ke_j);
    for (size_t i = 0; i < n; i++)
        if (hc__ke_acc_push(&acc, t_us[i], kinetic_j[i])) {
            hc__ke_acc_free(&acc);
            return hc__status_set(&out->status, HC_ENOMEM,
                                  "ke_fluctuation: out of memory");
        }
    out->intervals = acc.n;
    if (acc.n == 0) {
        hc__ke_acc_free(&acc);
        return hc__status_set(&out->status, HC_ENODATA,
                              "ke_fluctuation: the run is shorter than one "
                              "interval of %g µs", interval_us);
    }
    double sum = 0.0;
    for (size_t m = 0; m < acc.n; m++) {
        sum += acc.sigma[m];
        if (m < max_intervals) {
            if (t_m_us)
                t_m_us[m] = (double)acc.index[m] * interval_us;
            if (sigma_k)
                sigma_k[m] = acc.sigma[m];
            if (kappa)
                kappa[m] = sum / (double)(m + 1);
        }
    }
    out->kappa_final = sum / (double)acc.n;
    out->sigma_k_final = acc.sigma[acc.n - 1];
    out->kappa_stderr = hc__kappa_stderr(acc.sigma, acc.n);
    hc__ke_acc_free(&acc);
    hc__status_ok(&out->status);
    return HC_OK;
}
