/* hertzchain — errors of averages and fits over correlated samples.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Consecutive samples of a chain's trajectory are strongly correlated (a
 * solitary wave takes hundreds of µs to cross the chain, the series is
 * sampled every µs), so the textbook sd/sqrt(n) understates the error of a
 * window average many times over, and so does a least-squares covariance
 * that treats the residuals as independent.
 *
 * Window averages: Flyvbjerg–Petersen blocking (J. Chem. Phys. 91, 461
 * (1989)).  Level j holds the means of consecutive blocks of 2^j samples;
 * the variance of the mean estimated at level j, s_j/(n_j - 1), grows with
 * j until the blocks are longer than the correlation time and then stays on
 * a plateau.  The plateau is found by Jonsson's test (Phys. Rev. E 98,
 * 043304 (2018)): with gamma_j the lag-1 autocovariance of the level-j
 * block means, M_k = sum_{j >= k} n_j (gamma_j / s_j)^2 is chi-square with
 * (levels - k) degrees of freedom when the block means of levels >= k are
 * uncorrelated; the first k whose M_k is below the 99 % quantile is found,
 * and the estimate two levels above it is reported (less biased, see
 * hc_blocking_get).
 * The accumulator is streaming (O(levels) memory), so a window of any
 * length costs a fixed 48 levels.
 *
 * Fits: the Newey–West (HAC) sandwich A (sum_l w_l sum_i r_i r_{i+l}
 * J_i^T J_{i+l}) A with A = (J^T J)^-1 and the Bartlett weights
 * w_l = 1 - l/(L+1); the bandwidth L is eight integrated autocorrelation
 * times of the residuals (Sokal's self-consistent window, c = 5), so it
 * follows the data: the Bartlett weights bias the variance low by about
 * tau/L x 2 (12 % at 8 tau; 24 % at 4 tau, measured as 0.81x the spread
 * of AR(1) realisations).  Tested on synthetic erfc data with AR(1) noise of known
 * correlation and against the spread of nudged replicas (tests/analysis).
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

/* Levels with fewer blocks than this are not used: their variance and
 * lag-1 covariance are too noisy to test or to report. */
#define BLOCKING_MIN_BLOCKS 4
/* A plateau is claimed only where the test passed with this many blocks
 * (with fewer it has no power: a random walk passes at 4-8 blocks). */
#define BLOCKING_PLATEAU_BLOCKS 32
/* Levels above the first uncorrelated one are reported only with at least
 * this many blocks. */
#define BLOCKING_REPORT_BLOCKS 16
/* Significance of Jonsson's test. */
#define BLOCKING_ALPHA 0.01

/* See the header. */
void hc_blocking_init(hc_blocking *b)
{
    memset(b, 0, sizeof *b);
}

/* Add v to level j and carry pairs upwards. */
static void level_push(hc_blocking *b, int j, double v)
{
    while (j < HC_BLOCKING_LEVELS) {
        hc_blocking_level *l = &b->level[j];
        if (l->n == 0)
            l->first = v;
        else
            l->sumlag += l->last * v;
        l->last = v;
        l->sum += v;
        l->sumsq += v * v;
        l->n++;
        if (!l->has_pending) {
            l->pending = v;
            l->has_pending = true;
            return;
        }
        l->has_pending = false;
        v = 0.5 * (l->pending + v);
        j++;
    }
}

/* See the header.  Values are shifted by the first one so that the sums
 * of squares do not cancel for a mean far from zero (contacts ~ 30 ± 2). */
void hc_blocking_push(hc_blocking *b, double x)
{
    if (!isfinite(x)) {
        b->nonfinite++;
        return;
    }
    if (b->n == 0)
        b->shift = x;
    b->n++;
    level_push(b, 0, x - b->shift);
}

/* Mean, variance (ddof 0) and lag-1 autocovariance (1/n normalised) of
 * level l. */
static void level_moments(const hc_blocking_level *l, double *mu, double *s,
                          double *gamma)
{
    double n = (double)l->n;
    *mu = l->sum / n;
    *s = l->sumsq / n - *mu * *mu;
    if (*s < 0.0)
        *s = 0.0;
    *gamma = (l->sumlag - *mu * (2.0 * l->sum - l->first - l->last) +
              (n - 1.0) * *mu * *mu) / n;
}

/* See the header. */
void hc_blocking_get(const hc_blocking *b, hc_blocking_result *out)
{
    memset(out, 0, sizeof *out);
    out->n = b->n;
    out->mean = out->sd = out->stderr = out->stderr_iid = NAN;
    out->tau_int = NAN;
    out->level = -1;
    if (b->n == 0)
        return;
    const hc_blocking_level *l0 = &b->level[0];
    double mu0, s0, g0;
    level_moments(l0, &mu0, &s0, &g0);
    out->mean = b->shift + mu0;
    if (b->n < 2)
        return;
    out->sd = sqrt(s0 * (double)b->n / (double)(b->n - 1));
    out->stderr_iid = out->sd / sqrt((double)b->n);
    int d = 0;
    while (d < HC_BLOCKING_LEVELS && b->level[d].n >= BLOCKING_MIN_BLOCKS)
        d++;
    if (d == 0) {
        out->stderr = out->stderr_iid;
        return;
    }
    double m[HC_BLOCKING_LEVELS], var[HC_BLOCKING_LEVELS];
    for (int j = 0; j < d; j++) {
        double mu, s, g;
        level_moments(&b->level[j], &mu, &s, &g);
        double nj = (double)b->level[j].n;
        var[j] = s / (nj - 1.0);
        m[j] = s > 0.0 ? nj * (g / s) * (g / s) : 0.0;
    }
    /* Cumulative M_k from the top level down. */
    for (int j = d - 2; j >= 0; j--)
        m[j] += m[j + 1];
    int k = -1;
    for (int j = 0; j < d; j++)
        if (m[j] < gsl_cdf_chisq_Qinv(BLOCKING_ALPHA, (double)(d - j))) {
            k = j;
            break;
        }
    if (k >= 0) {
        /* At the first level whose blocks test as uncorrelated they still
         * are, a little: on AR(1) series the variance there is 13 % low
         * at tau = 10 samples and 22 % at tau = 100.  Two levels up (blocks
         * 4x longer) the bias is 4 % and 9 %, while enough blocks remain. */
        out->plateau = b->level[k].n >= BLOCKING_PLATEAU_BLOCKS;
        int up = k;
        while (up < k + 2 && up + 1 < d &&
               b->level[up + 1].n >= BLOCKING_REPORT_BLOCKS)
            up++;
        k = up;
        out->level = k;
    } else {
        /* No level is free of correlation: the window is too short for
         * its correlation time.  Report the largest level estimate (the
         * most conservative one) and say so through plateau. */
        k = 0;
        for (int j = 1; j < d; j++)
            if (var[j] > var[k])
                k = j;
        out->level = k;
    }
    out->blocks = b->level[k].n;
    out->stderr = sqrt(var[k]);
    if (out->stderr < out->stderr_iid && !out->plateau)
        out->stderr = out->stderr_iid;
    out->tau_int = out->stderr_iid > 0.0
                       ? 0.5 * (out->stderr / out->stderr_iid) *
                             (out->stderr / out->stderr_iid)
                       : NAN;
}

/* See the header. */
int hc_blocking_error(const double *x, size_t n, hc_blocking_result *out)
{
    hc_blocking b;
    hc_blocking_init(&b);
    for (size_t i = 0; x && i < n; i++)
        hc_blocking_push(&b, x[i]);
    hc_blocking_get(&b, out);
    return x && n >= 2 ? HC_OK : HC_ENODATA;
}

/* See analysis_internal.h. */
double hc__tau_int(const double *r, size_t n, size_t *window)
{
    double mean = 0.0, c0 = 0.0;
    for (size_t i = 0; i < n; i++)
        mean += r[i];
    mean /= (double)(n ? n : 1);
    for (size_t i = 0; i < n; i++)
        c0 += (r[i] - mean) * (r[i] - mean);
    *window = 0;
    if (n < 4 || !(c0 > 0.0))
        return 0.5;
    double tau = 0.5;
    size_t m = 1;
    for (; m < n / 4; m++) {
        double cm = 0.0;
        for (size_t i = 0; i + m < n; i++)
            cm += (r[i] - mean) * (r[i + m] - mean);
        tau += cm / c0;
        /* Sokal's window: stop once m >= c tau, c = 5. */
        if ((double)m >= 5.0 * tau)
            break;
    }
    *window = m;
    return tau > 0.5 ? tau : 0.5;
}

/* G = sum_i g_i g_{i+lag}^T over the m = n - lag pairs of the scores
 * g_i = r_i J_i (n x P row-major), for a fixed P: the P² sums stay in
 * registers, each one summed in i order (deterministic, whatever the
 * compiler vectorises across the sums). */
#define HAC_LAG(P)                                                            \
    static void hac_lag_##P(const double *g, size_t m, size_t lag,            \
                            double G[HC__NLIN_MAX_P][HC__NLIN_MAX_P])         \
    {                                                                         \
        double acc[P][P] = {{0}};                                             \
        const double *a = g, *c = g + lag * P;                                \
        for (size_t i = 0; i < m; i++, a += P, c += P)                        \
            for (int k = 0; k < P; k++)                                       \
                for (int l = 0; l < P; l++)                                   \
                    acc[k][l] += a[k] * c[l];                                 \
        for (int k = 0; k < P; k++)                                           \
            for (int l = 0; l < P; l++)                                       \
                G[k][l] = acc[k][l];                                          \
    }
HAC_LAG(1)
HAC_LAG(2)
HAC_LAG(3)
HAC_LAG(4)
#undef HAC_LAG

/* See analysis_internal.h.  S = sum over lags of the Bartlett weight w
 * times sum_i r_i r_{i+l} (J_i^T J_{i+l} + J_{i+l}^T J_i), i.e. with the
 * scores g_i = r_i J_i and G(l) = sum_i g_i g_{i+l}^T:
 *     S = G(0) + sum_{l >= 1} w(l) (G(l) + G(l)^T),
 * P² multiply-adds per pair and lag instead of the 4 P² of the direct
 * form (the erfc fit's HAC was 20-30 % of a scene run's CPU). */
size_t hc__hac_covariance(const double *J, const double *r, size_t n, size_t p,
                          double A[HC__NLIN_MAX_P][HC__NLIN_MAX_P],
                          double out[HC__NLIN_MAX_P][HC__NLIN_MAX_P])
{
    size_t win;
    double tau = hc__tau_int(r, n, &win);
    size_t L = (size_t)ceil(8.0 * tau);
    if (L > n / 4)
        L = n / 4;
    double S[HC__NLIN_MAX_P][HC__NLIN_MAX_P] = {{0}};
    double *g = p >= 1 && p <= HC__NLIN_MAX_P && n > 0
                    ? malloc(n * p * sizeof *g) : NULL;
    if (g) {
        for (size_t i = 0; i < n; i++)
            for (size_t k = 0; k < p; k++)
                g[i * p + k] = r[i] * J[i * p + k];
        for (size_t lag = 0; lag <= L && lag < n; lag++) {
            double G[HC__NLIN_MAX_P][HC__NLIN_MAX_P];
            size_t m = n - lag;
            switch (p) {
            case 1: hac_lag_1(g, m, lag, G); break;
            case 2: hac_lag_2(g, m, lag, G); break;
            case 3: hac_lag_3(g, m, lag, G); break;
            default: hac_lag_4(g, m, lag, G); break;
            }
            double w = lag == 0 ? 1.0 : 1.0 - (double)lag / (double)(L + 1);
            for (size_t k = 0; k < p; k++)
                for (size_t l = 0; l < p; l++)
                    S[k][l] += lag == 0 ? G[k][l] : w * (G[k][l] + G[l][k]);
        }
        free(g);
    } else {
        /* No memory for the scores: the direct form. */
        for (size_t lag = 0; lag <= L; lag++) {
            double w = lag == 0 ? 1.0 : 1.0 - (double)lag / (double)(L + 1);
            for (size_t i = 0; i + lag < n; i++) {
                double ri = r[i] * r[i + lag] * w;
                const double *a = J + i * p, *c = J + (i + lag) * p;
                for (size_t k = 0; k < p; k++)
                    for (size_t l = 0; l < p; l++)
                        S[k][l] += ri * (lag == 0 ? a[k] * c[l]
                                                  : a[k] * c[l] + c[k] * a[l]);
            }
        }
    }
    double T[HC__NLIN_MAX_P][HC__NLIN_MAX_P] = {{0}};
    for (size_t k = 0; k < p; k++)
        for (size_t l = 0; l < p; l++)
            for (size_t q = 0; q < p; q++)
                T[k][l] += A[k][q] * S[q][l];
    for (size_t k = 0; k < p; k++)
        for (size_t l = 0; l < p; l++) {
            double s = 0.0;
            for (size_t q = 0; q < p; q++)
                s += T[k][q] * A[q][l];
            out[k][l] = s;
        }
    return L;
}
