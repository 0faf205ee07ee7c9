/* hertzchain — discrete cosine transform of a grain's squared speed and
 * its frequency bands (Fig. 10).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The DCT-II is FFTW's REDFT10: Y_k = 2 sum_j x_j cos(pi k (j + 1/2)/n).
 * The reported coefficient is c_k = Y_k / n, so that x = A cos(2 pi f t)
 * sampled every dt gives c_k = A at f_k = k/(2 n dt) (f in Hz with dt in
 * µs times 1e6).  Coefficients below the cut (default 200 Hz, the paper's)
 * are zeroed.  The power c_k^2 is smoothed by a centred moving average of
 * smoothing_hz (HC_DCT_SMOOTHING_HZ = 250 Hz by default: wide enough to merge
 * the sub-peaks of one breather band, narrow enough to separate the
 * paper's 1000 Hz and 4000 Hz bands) and its bands are
 * found around the local maxima of the smoothed power: a band spans the
 * bins where the smoothed power stays above half of its maximum; its power
 * is the sum of c_k^2 over it and its centre the power-weighted mean
 * frequency.  Bands are reported strongest (by power) first; peak_hz is the
 * centre of the strongest.
 *
 * Planning: FFTW_ESTIMATE (no measurement; arrays are not touched).  The
 * planner is not thread-safe and the daemon runs analyses on several
 * worker threads, so fftw_make_planner_thread_safe() (libfftw3_threads,
 * FFTW >= 3.3.5) is called once, through pthread_once, before the first
 * plan.  That once-flag is the only static state of the library: a
 * process-wide, write-once initialisation of FFTW, not mutable data.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

static pthread_once_t fftw_thread_safe_once = PTHREAD_ONCE_INIT;

static void make_fftw_thread_safe(void)
{
    fftw_make_planner_thread_safe();
}

typedef struct band_candidate {
    size_t peak, lo, hi;
} band_candidate;

/* qsort order of doubles, ascending. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The bin of the candidate whose peak frequency is peak_hz. */
static size_t acc_peak_of(const band_candidate *acc, size_t nacc,
                          double peak_hz, const double *f)
{
    for (size_t a = 0; a < nacc; a++)
        if (f[acc[a].peak] == peak_hz)
            return acc[a].peak;
    return acc[0].peak;
}

/* Centred moving average of p over 2h+1 bins (fewer at the ends). */
static void smooth(const double *p, size_t n, size_t h, double *s)
{
    double sum = 0.0;
    size_t lo = 0, hi = 0;      /* window [lo, hi) */
    for (size_t k = 0; k < n; k++) {
        size_t want_lo = k > h ? k - h : 0;
        size_t want_hi = k + h + 1 < n ? k + h + 1 : n;
        while (hi < want_hi)
            sum += p[hi++];
        while (lo < want_lo)
            sum -= p[lo++];
        s[k] = sum / (double)(hi - lo);
    }
}

/* Find up to HC_DCT_MAX_BANDS bands of the smoothed power s (bins first ..
 * n-1 are above the cut) with raw power p; fills out->bands. */
static void find_bands(const double *p, const double *s, const double *f,
                       size_t first, size_t n, double total,
                       hc_dct_result *out)
{
    enum { CANDIDATES = 2 * HC_DCT_MAX_BANDS };
    band_candidate acc[CANDIDATES];
    size_t nacc = 0;
    /* Visit local maxima from the highest down; each new band must not
     * contain an accepted band's peak and is clipped to not overlap one. */
    while (nacc < CANDIDATES) {
        size_t best = n;
        for (size_t k = first; k < n; k++) {
            bool left = k == first || s[k] >= s[k - 1];
            bool right = k + 1 == n || s[k] > s[k + 1];
            if (!left || !right || !(s[k] > 0.0))
                continue;
            bool taken = false;
            for (size_t a = 0; a < nacc && !taken; a++)
                taken = k >= acc[a].lo && k <= acc[a].hi;
            if (!taken && (best == n || s[k] > s[best]))
                best = k;
        }
        if (best == n)
            break;
        size_t lo = best, hi = best;
        double half = 0.5 * s[best];
        while (lo > first && s[lo - 1] > half)
            lo--;
        while (hi + 1 < n && s[hi + 1] > half)
            hi++;
        for (size_t a = 0; a < nacc; a++) {
            if (acc[a].hi < best && acc[a].hi >= lo)
                lo = acc[a].hi + 1;
            if (acc[a].lo > best && acc[a].lo <= hi)
                hi = acc[a].lo - 1;
        }
        acc[nacc].peak = best;
        acc[nacc].lo = lo;
        acc[nacc].hi = hi;
        nacc++;
    }
    hc_dct_band bands[CANDIDATES];
    for (size_t a = 0; a < nacc; a++) {
        double pw = 0.0, pf = 0.0;
        for (size_t k = acc[a].lo; k <= acc[a].hi; k++) {
            pw += p[k];
            pf += p[k] * f[k];
        }
        bands[a].lo_hz = f[acc[a].lo];
        bands[a].hi_hz = f[acc[a].hi];
        bands[a].peak_hz = f[acc[a].peak];
        bands[a].centre_hz = pw > 0.0 ? pf / pw : f[acc[a].peak];
        bands[a].power = pw;
        bands[a].fraction = total > 0.0 ? pw / total : NAN;
    }
    /* Strongest first (insertion sort of at most 10). */
    for (size_t a = 1; a < nacc; a++)
        for (size_t b = a; b > 0 && bands[b].power > bands[b - 1].power; b--) {
            hc_dct_band t = bands[b];
            bands[b] = bands[b - 1];
            bands[b - 1] = t;
        }
    out->n_bands = nacc < HC_DCT_MAX_BANDS ? (int)nacc : HC_DCT_MAX_BANDS;
    memcpy(out->bands, bands, (size_t)out->n_bands * sizeof bands[0]);
    out->peak_hz = NAN;
    if (out->n_bands == 0)
        return;
    /* Is the strongest band a peak, and the strongest?  The noise floor
     * is the median of the smoothed power above the cut. */
    size_t m = n - first;
    double *tmp = malloc(m * sizeof *tmp);
    double floor_ = NAN;
    if (tmp) {
        memcpy(tmp, s + first, m * sizeof *tmp);
        qsort(tmp, m, sizeof *tmp, cmp_double);
        floor_ = tmp[m / 2];
        free(tmp);
    }
    double top = s[acc_peak_of(acc, nacc, out->bands[0].peak_hz, f)];
    if (isfinite(floor_) && !(top >= HC_DCT_MIN_PEAK_OVER_FLOOR * floor_)) {
        snprintf(out->peak_reason, sizeof out->peak_reason,
                 "no band stands out of the spectrum: the strongest "
                 "(%.0f Hz) is %.1f times the median power, at least %g "
                 "needed", out->bands[0].centre_hz,
                 floor_ > 0.0 ? top / floor_ : 0.0,
                 HC_DCT_MIN_PEAK_OVER_FLOOR);
        return;
    }
    if (out->n_bands >= 2 &&
        !(out->bands[0].power >= HC_DCT_MIN_LEAD * out->bands[1].power)) {
        snprintf(out->peak_reason, sizeof out->peak_reason,
                 "two bands of comparable power: %.0f Hz holds %.0f %% and "
                 "%.0f Hz %.0f %% of the power; which is the strongest is "
                 "not defined by this run (an ensemble decides)",
                 out->bands[0].centre_hz, 100.0 * out->bands[0].fraction,
                 out->bands[1].centre_hz, 100.0 * out->bands[1].fraction);
        return;
    }
    out->peak_defined = true;
    out->peak_hz = out->bands[0].centre_hz;
}

/* See the header. */
int hc_dct_spectrum(const double *x, size_t n, double dt_us, double cut_hz,
                    double smoothing_hz, double *freq_hz, double *coef,
                    double *smoothed, hc_dct_result *out)
{
    int grain = out->grain;
    memset(out, 0, sizeof *out);
    out->grain = grain;
    out->peak_hz = NAN;
    out->samples = n;
    out->dt_us = dt_us;
    out->cut_hz = cut_hz;
    out->smoothing_hz = smoothing_hz;
    out->window_us = (double)n * dt_us;
    if (!x)
        return hc__status_set(&out->status, HC_EINVAL,
                              "dct: x must not be NULL");
    if (!(dt_us > 0.0) || !(cut_hz >= 0.0) || !(smoothing_hz >= 0.0))
        return hc__status_set(&out->status, HC_EINVAL,
                              "dct: dt_us must be > 0, cut_hz and "
                              "smoothing_hz >= 0");
    if (n < 16)
        return hc__status_set(&out->status, HC_ENODATA,
                              "dct: %zu samples, at least 16 needed", n);
    out->resolution_hz = 1e6 / (2.0 * (double)n * dt_us);

    int rc = HC_ENOMEM;
    double *in = fftw_malloc(n * sizeof *in);
    double *y = fftw_malloc(n * sizeof *y);
    double *f = malloc(n * sizeof *f), *p = malloc(n * sizeof *p),
           *s = malloc(n * sizeof *s);
    fftw_plan plan = NULL;
    if (!in || !y || !f || !p || !s)
        goto done;
    pthread_once(&fftw_thread_safe_once, make_fftw_thread_safe);
    plan = fftw_plan_r2r_1d((int)n, in, y, FFTW_REDFT10, FFTW_ESTIMATE);
    if (!plan)
        goto done;
    memcpy(in, x, n * sizeof *in);
    fftw_execute(plan);

    size_t first = n;
    double total = 0.0;
    for (size_t k = 0; k < n; k++) {
        f[k] = (double)k * out->resolution_hz;
        double c = y[k] / (double)n;
        if (f[k] < cut_hz)
            c = 0.0;
        else if (first == n)
            first = k;
        y[k] = c;
        p[k] = c * c;
        total += p[k];
    }
    size_t h = (size_t)floor(0.5 * smoothing_hz / out->resolution_hz);
    smooth(p, n, h, s);
    if (first < n && total > 0.0)
        find_bands(p, s, f, first, n, total, out);
    for (size_t k = 0; k < n; k++) {
        if (freq_hz)
            freq_hz[k] = f[k];
        if (coef)
            coef[k] = y[k];
        if (smoothed)
            smoothed[k] = s[k];
    }
    if (out->n_bands == 0) {
        rc = hc__status_set(&out->status, HC_ENODATA,
                            "dct: no power above the %g Hz cut", cut_hz);
        goto done;
    }
    hc__status_ok(&out->status);
    rc = HC_OK;
done:
    if (rc == HC_ENOMEM)
        hc__status_set(&out->status, HC_ENOMEM, "dct: out of memory");
    if (plan)
        fftw_destroy_plan(plan);
    free(s);
    free(p);
    free(f);
    fftw_free(y);
    fftw_free(in);
    return rc;
}
