/* hertzchain — which analyses apply to a spec, what they add to the record
 * plan, and the driver that computes them from a collector.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "analysis/analysis_internal.h"

#include "common/clock.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_rstat.h>

#define BIT(id) HC_ANALYSIS_BIT(id)

/* Fixed-resolution requests (see hc_analysis_extend_plan). */
#define DCT_MAX_INTERVAL_US 50.0       /* Nyquist 10 kHz */
#define LATE_SNAPSHOTS 4000.0          /* late-window velocity snapshots */
#define ENERGY_SAMPLES 10000.0         /* per-grain energy samples per run */
#define KE_SAMPLES_PER_INTERVAL 10.0   /* series points per tau, at least */

/* All analyses that can be computed for spec. */
unsigned hc_analysis_default_set(const hc_spec *spec)
{
    unsigned set = BIT(HC_ANALYSIS_ERFC_FIT) | BIT(HC_ANALYSIS_KE_FLUCTUATION) |
                   BIT(HC_ANALYSIS_ENERGY_PARTITION) |
                   BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN) | BIT(HC_ANALYSIS_CONTACTS);
    if (!spec)
        return set;
    bool left = spec->left.kind != HC_WALL_ABSENT;
    bool right = spec->right.kind != HC_WALL_ABSENT;
    if (left || right)
        set |= BIT(HC_ANALYSIS_WALL_IMPULSE);
    /* The far wall is decided by the kicks at run time; a rebound needs at
     * least one wall to happen. */
    if (left || right)
        set |= BIT(HC_ANALYSIS_WALL_REBOUND);
    if (spec->record.n_grain_velocities > 0)
        set |= BIT(HC_ANALYSIS_DCT);
    if (spec->n >= 2)
        set |= BIT(HC_ANALYSIS_ERGODICITY);
    return set;
}

/* The spec's list, or the default set. */
unsigned hc_analysis_selected(const hc_spec *spec)
{
    if (spec && spec->analyses_given)
        return spec->analyses & ((1u << HC_ANALYSIS_COUNT) - 1u);
    return hc_analysis_default_set(spec);
}

/* Tighten an interval to at most max_us (0 means off: switch it on). */
static void at_most(double *every_us, double max_us)
{
    if (!(*every_us > 0.0) || *every_us > max_us)
        *every_us = max_us;
}

/* See the header: only what the selected analyses need, never more. */
void hc_analysis_extend_plan(const hc_spec *spec, hc_record_plan *plan)
{
    unsigned sel = hc_analysis_selected(spec);
    double t_end = spec->t_end_us;
    const unsigned series_users =
        BIT(HC_ANALYSIS_ERFC_FIT) | BIT(HC_ANALYSIS_KE_FLUCTUATION) |
        BIT(HC_ANALYSIS_ENERGY_PARTITION) | BIT(HC_ANALYSIS_CONTACTS) |
        BIT(HC_ANALYSIS_WALL_IMPULSE) | BIT(HC_ANALYSIS_WALL_REBOUND);
    const unsigned late_users =
        BIT(HC_ANALYSIS_ENERGY_PARTITION) | BIT(HC_ANALYSIS_CONTACTS) |
        BIT(HC_ANALYSIS_WALL_IMPULSE) | BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN);
    /* The analyses see the series at analysis_options.sample_every_us
     * (HC_ANALYSIS_RATE_US by default; or the stored
     * interval when that is finer), whatever is stored. */
    double sample = spec->analysis_options.sample_every_us > 0.0
                        ? spec->analysis_options.sample_every_us
                        : HC_ANALYSIS_RATE_US;
    if (sel & series_users) {
        double rate = sample;
        if (plan->series_every_us > 0.0 && plan->series_every_us < rate)
            rate = plan->series_every_us;
        plan->series_analysis_every_us = rate;
    }
    if (sel & BIT(HC_ANALYSIS_KE_FLUCTUATION)) {
        /* sigma_K needs several samples per interval. */
        double tau = spec->analysis_options.ke_interval_us > 0.0
                         ? spec->analysis_options.ke_interval_us : 100.0;
        at_most(&plan->series_analysis_every_us, tau / KE_SAMPLES_PER_INTERVAL);
    }
    if ((sel & late_users) &&
        !(plan->late_fraction > 0.0 && plan->late_fraction <= 1.0))
        plan->late_fraction = 0.1;
    if ((sel & BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN)) && !(plan->late_every_us > 0.0))
        plan->late_every_us = plan->late_fraction * t_end / LATE_SNAPSHOTS;
    if ((sel & BIT(HC_ANALYSIS_DCT)) && plan->n_grains > 0) {
        double rate = sample;
        if (plan->grains_every_us > 0.0 && plan->grains_every_us < rate)
            rate = plan->grains_every_us;
        at_most(&rate, DCT_MAX_INTERVAL_US);
        plan->grains_analysis_every_us = rate;
    }
    if ((sel & BIT(HC_ANALYSIS_ERGODICITY)) && !(plan->energies_every_us > 0.0))
        plan->energies_every_us = t_end / ENERGY_SAMPLES;
}

/* Rows per bin when nrows rows are thinned to at most max_rows. */
static size_t thin_stride(size_t nrows, size_t max_rows)
{
    return nrows > max_rows ? (nrows + max_rows - 1) / max_rows : 1;
}

/* Thin src (nrows x ncols, row-major) to at most max_rows rows into a new
 * array: consecutive bins of thin_stride() rows, each kept as one of
 * its rows — the one whose column env is largest when env >= 0 (an
 * envelope such as |v_max|: every spike of the figure stays), else the
 * bin's first.  *out_rows receives the count.  NULL on allocation
 * failure. */
static double *thin_rows(const double *src, size_t nrows, size_t ncols,
                         size_t max_rows, int env, size_t *out_rows)
{
    size_t k = thin_stride(nrows, max_rows);
    size_t m = nrows ? (nrows - 1) / k + 1 : 0;
    double *d = malloc((m ? m : 1) * ncols * sizeof *d);
    if (!d)
        return NULL;
    for (size_t i = 0; i < m; i++) {
        size_t best = i * k;
        size_t end = best + k < nrows ? best + k : nrows;
        for (size_t j = best + 1; env >= 0 && j < end; j++)
            if (src[j * ncols + (size_t)env] > src[best * ncols + (size_t)env])
                best = j;
        memcpy(d + i * ncols, src + best * ncols, ncols * sizeof *d);
    }
    *out_rows = m;
    return d;
}

static int run_erfc(const hc_collector *c, hc_analysis_results *r)
{
    size_t n = c->vmax.rows;
    double *t = malloc((n ? n : 1) * sizeof *t), *y = malloc((n ? n : 1) * sizeof *y);
    if (!t || !y) {
        free(t);
        free(y);
        return HC_ENOMEM;
    }
    hc__dbuf_column(&c->vmax, 0, t);
    hc__dbuf_column(&c->vmax, 1, y);
    int rc = hc_erfc_fit(t, y, n, &r->erfc_fit);
    free(t);
    free(y);
    if (rc == HC_ENOMEM)
        return rc;
    /* The figure's |v_max| is the envelope of the kept rows (each bin's
     * largest), the fitted curve evaluated at the same times. */
    static const char *const cols[] = {"t_us", "vmax_mm_us", "fit_mm_us"};
    size_t m;
    double *kept = thin_rows(c->vmax.data, n, 2, HC__PLOT_ROWS, 1, &m);
    double *d = kept ? hc__results_add_curve(r, "erfc_fit", 3, cols, m, NULL)
                     : NULL;
    if (d) {
        const hc_erfc_fit_result *e = &r->erfc_fit;
        for (size_t i = 0; i < m; i++) {
            d[3 * i] = kept[2 * i];
            d[3 * i + 1] = kept[2 * i + 1];
            d[3 * i + 2] = e->converged
                               ? hc_erfc_model(kept[2 * i], e->v_a_mm_us,
                                               e->tau_star_us, e->sigma_us,
                                               e->v_b_mm_us)
                               : NAN;
        }
    }
    free(kept);
    return d ? HC_OK : HC_ENOMEM;
}

static int run_ke_fluctuation(const hc_collector *c, hc_analysis_results *r)
{
    hc_ke_fluctuation_result *k = &r->ke_fluctuation;
    memset(k, 0, sizeof *k);
    k->interval_us = c->ke.tau_us;
    k->virial_ke_j = c->ke.kv_j;
    k->kappa_final = k->sigma_k_final = k->kappa_stderr = NAN;
    k->intervals = c->ke.n;
    if (!(c->ke.kv_j > 0.0)) {
        hc__status_set(&k->status, HC_ENODATA,
                       "ke_fluctuation: the total energy is 0 (no kick)");
        return HC_OK;
    }
    if (c->ke.n == 0) {
        hc__status_set(&k->status, HC_ENODATA,
                       "ke_fluctuation: the run is shorter than one interval "
                       "of %g µs", c->ke.tau_us);
        return HC_OK;
    }
    /* At most HC__PLOT_ROWS_SMOOTH rows: sigma_K of each bin's first
     * interval and kappa, the running mean, there (exact: the sum runs
     * over every interval). */
    static const char *const cols[] = {"t_us", "sigma_k", "kappa"};
    size_t stride = thin_stride(c->ke.n, HC__PLOT_ROWS_SMOOTH);
    size_t rows = (c->ke.n - 1) / stride + 1;
    double *d = hc__results_add_curve(r, "ke_fluctuation", 3, cols, rows, NULL);
    if (!d)
        return HC_ENOMEM;
    double sum = 0.0;
    for (size_t m = 0; m < c->ke.n; m++) {
        sum += c->ke.sigma[m];
        if (m % stride != 0)
            continue;
        double *row = d + 3 * (m / stride);
        row[0] = (double)c->ke.index[m] * c->ke.tau_us;
        row[1] = c->ke.sigma[m];
        row[2] = sum / (double)(m + 1);
    }
    k->kappa_final = sum / (double)c->ke.n;
    k->sigma_k_final = c->ke.sigma[c->ke.n - 1];
    k->kappa_stderr = hc__kappa_stderr(c->ke.sigma, c->ke.n);
    hc__status_ok(&k->status);
    return HC_OK;
}

static void run_energy_partition(const hc_collector *c, hc_analysis_results *r)
{
    hc_energy_partition_result *e = &r->energy_partition;
    memset(e, 0, sizeof *e);
    e->virial = hc_virial_ke_fraction(c->exponent);
    e->late_start_us = c->late_start_us;
    hc_blocking_result br;
    hc_blocking_get(&c->late_ke_frac, &br);
    e->points = br.n;
    e->ke_fraction = e->ke_fraction_std = e->deviation = NAN;
    e->ke_fraction_stderr = NAN;
    if (e->points < 2) {
        hc__status_set(&e->status, HC_ENODATA,
                       "energy_partition: %zu samples in the late window, at "
                       "least 2 needed", e->points);
        return;
    }
    e->ke_fraction = br.mean;
    e->ke_fraction_std = br.sd;
    e->ke_fraction_stderr = br.stderr;
    e->deviation = e->ke_fraction - e->virial;
    hc__status_ok(&e->status);
}

static void run_contacts(const hc_collector *c, hc_analysis_results *r)
{
    hc_contacts_result *k = &r->contacts;
    memset(k, 0, sizeof *k);
    k->late_start_us = c->late_start_us;
    hc_blocking_result gg, gw;
    hc_blocking_get(&c->late_gg, &gg);
    hc_blocking_get(&c->late_gw, &gw);
    k->points = gg.n;
    k->grain_grain_mean = k->grain_grain_std = NAN;
    k->grain_wall_mean = k->grain_wall_std = NAN;
    k->grain_grain_stderr = k->grain_wall_stderr = NAN;
    if (k->points < 2) {
        hc__status_set(&k->status, HC_ENODATA,
                       "contacts: %zu samples in the late window, at least 2 "
                       "needed", k->points);
        return;
    }
    k->grain_grain_mean = gg.mean;
    k->grain_grain_std = gg.sd;
    k->grain_grain_stderr = gg.stderr;
    k->grain_wall_mean = gw.mean;
    k->grain_wall_std = gw.sd;
    k->grain_wall_stderr = gw.stderr;
    hc__status_ok(&k->status);
}

static int run_wall_impulse(const hc_collector *c, hc_analysis_results *r)
{
    hc_wall_impulse_result *w = &r->wall_impulse;
    memset(w, 0, sizeof *w);
    w->late_start_us = c->late_start_us;
    size_t n = c->impulse.rows;
    double *t = malloc((n ? n : 1) * sizeof *t), *I = malloc((n ? n : 1) * sizeof *I);
    if (!t || !I) {
        free(t);
        free(I);
        return HC_ENOMEM;
    }
    hc__dbuf_column(&c->impulse, 0, t);
    hc_wall_impulse_side *side[2] = {&w->left, &w->right};
    static const char *const names[2] = {"wall_impulse_left", "wall_impulse_right"};
    static const char *const cols[] = {"t_us", "impulse_mg_mm_us", "fit_mg_mm_us"};
    int rc = HC_OK;
    bool any = false;
    for (int s = 0; s < 2 && rc == HC_OK; s++) {
        hc__dbuf_column(&c->impulse, (size_t)s + 1, I);
        hc_wall_impulse_fit(t, I, NULL, n, c->d_wall[s], c->r_end_mm[s], side[s]);
        if (side[s]->status.code != HC_OK)
            continue;
        any = true;
        /* The direct mean over every late sample, not only the kept ones. */
        hc_blocking_result fr;
        hc_blocking_get(&c->late_f[s], &fr);
        side[s]->mean_force = fr.mean;
        side[s]->mean_force_stderr = fr.stderr;
        side[s]->overlap_32_direct =
            hc_overlap_32(c->d_wall[s], side[s]->mean_force, c->r_end_mm[s]);
        size_t k = thin_stride(n, HC__PLOT_ROWS_SMOOTH);
        size_t m = (n - 1) / k + 1;
        double *d = hc__results_add_curve(r, names[s], 3, cols, m, NULL);
        if (!d) {
            rc = HC_ENOMEM;
            break;
        }
        for (size_t i = 0; i < m; i++) {
            d[3 * i] = t[i * k];
            d[3 * i + 1] = I[i * k];
            d[3 * i + 2] = side[s]->intercept + side[s]->slope * t[i * k];
        }
    }
    if (any)
        hc__status_ok(&w->status);
    else if (c->d_wall[0] > 0.0 || c->d_wall[1] > 0.0)
        w->status = c->d_wall[0] > 0.0 ? w->left.status : w->right.status;
    else
        hc__status_set(&w->status, HC_ENODATA, "wall_impulse: the chain has no walls");
    free(t);
    free(I);
    return rc;
}

static int run_wall_rebound(const hc_collector *c, hc_analysis_results *r)
{
    hc_wall_rebound_result *b = &r->wall_rebound;
    memset(b, 0, sizeof *b);
    if (c->far_wall < 0) {
        b->wall = -1;
        b->fraction = c->opt.rebound_fraction;
        b->contact_us = b->arrival_us = b->peak_us = b->peak_force = NAN;
        b->release_us = b->dwell_us = b->sample_us = NAN;
        hc__status_set(&b->status, HC_ENODATA,
                       "wall_rebound: there is no wall where the kick energy "
                       "travels");
        return HC_OK;
    }
    b->wall = c->far_wall;
    size_t n = c->rebound.rows;
    double *t = malloc((n ? n : 1) * sizeof *t), *f = malloc((n ? n : 1) * sizeof *f);
    if (!t || !f) {
        free(t);
        free(f);
        return HC_ENOMEM;
    }
    hc__dbuf_column(&c->rebound, 0, t);
    hc__dbuf_column(&c->rebound, 1, f);
    hc_wall_rebound(t, f, n, c->opt.rebound_fraction, b);
    free(t);
    free(f);
    if (n == 0)
        return HC_OK;
    static const char *const cols[] = {"t_us", "force_kn"};
    size_t m;
    double *d = thin_rows(c->rebound.data, n, 2, HC__PLOT_ROWS, 1, &m);
    if (!d)
        return HC_ENOMEM;
    double *dst = hc__results_add_curve(r, "wall_rebound", 2, cols, m, d);
    free(d);
    return dst ? HC_OK : HC_ENOMEM;
}

static int run_maxwell_boltzmann(const hc_collector *c, hc_analysis_results *r)
{
    hc_maxwell_boltzmann_result *mb = &r->maxwell_boltzmann;
    int bins = c->opt.histogram_bins;
    size_t nv = c->late_w.rows * c->late_w.ncols;
    double *cen = malloc((size_t)bins * sizeof *cen);
    double *den = malloc((size_t)bins * sizeof *den);
    double *fit = malloc((size_t)bins * sizeof *fit);
    int rc = HC_ENOMEM;
    if (!cen || !den || !fit)
        goto done;
    rc = hc_maxwell_boltzmann_fit(c->late_w.data ? c->late_w.data : cen, nv, bins,
                                  c->n, cen, den, fit, mb);
    hc_blocking_result kr;
    hc_blocking_get(&c->late_ke, &kr);
    mb->snapshots = kr.n;
    mb->late_start_us = c->late_start_us;
    mb->ke_mean_j = kr.n ? kr.mean : NAN;
    mb->ke_mean_stderr_j = kr.stderr;
    if (rc == HC_ENOMEM)
        goto done;
    rc = HC_OK;
    if (mb->status.code != HC_OK)
        goto done;
    mb->ke_ratio = mb->ke_from_kt_j / mb->ke_mean_j;
    mb->ke_ratio_hist = 0.5 * mb->grains * mb->kt_hist_j / mb->ke_mean_j;
    static const char *const cols[] = {"w_sqrt_j", "density_per_sqrt_j",
                                       "fit_per_sqrt_j"};
    double *d = hc__results_add_curve(r, "maxwell_boltzmann", 3, cols,
                                      (size_t)bins, NULL);
    if (!d) {
        rc = HC_ENOMEM;
        goto done;
    }
    for (int b = 0; b < bins; b++) {
        d[3 * b] = cen[b];
        d[3 * b + 1] = den[b];
        d[3 * b + 2] = fit[b];
    }
done:
    free(fit);
    free(den);
    free(cen);
    return rc;
}

/* The largest n' <= n whose prime factors are all <= 7: FFTW's REDFT10 is
 * fast for such sizes, and 7-smooth numbers are dense (the trim loses well
 * under 1 % of a window of thousands of samples). */
static size_t smooth_length(size_t n)
{
    for (size_t m = n; m > 1; m--) {
        size_t k = m;
        const size_t primes[] = {2, 3, 5, 7};
        for (size_t p = 0; p < 4; p++)
            while (k % primes[p] == 0)
                k /= primes[p];
        if (k == 1)
            return m;
    }
    return n;
}

static int run_dct(const hc_collector *c, hc_analysis_results *r)
{
    r->n_dct = 0;
    size_t rows = c->dct.rows, n = smooth_length(rows);
    if (c->n_listed == 0) {
        hc__status_set(&r->dct_status, HC_ENODATA,
                       "dct: no grains are listed in record.grain_velocities");
        return HC_OK;
    }
    size_t a = rows ? rows : 1;
    double *t = malloc(a * sizeof *t), *x = malloc(a * sizeof *x);
    double *f = malloc(a * sizeof *f), *co = malloc(a * sizeof *co);
    double *sm = malloc(a * sizeof *sm);
    int rc = HC_ENOMEM;
    if (!t || !x || !f || !co || !sm)
        goto done;
    hc__dbuf_column(&c->dct, 0, t);
    /* Bins are uniform in time: the spacing is the span over the rows. */
    double dt = n > 1 ? (t[n - 1] - t[0]) / (double)(n - 1) : 0.0;
    bool any = false;
    rc = HC_OK;
    for (int g = 0; g < c->n_listed; g++) {
        hc_dct_result *d = &r->dct[r->n_dct++];
        d->grain = c->listed[g];
        hc__dbuf_column(&c->dct, (size_t)g + 1, x);
        if (hc_dct_spectrum(x, n, dt > 0.0 ? dt : 1.0, c->opt.dct_cut_hz,
                            HC_DCT_SMOOTHING_HZ, f, co, sm, d) == HC_ENOMEM) {
            rc = HC_ENOMEM;
            break;
        }
        if (d->status.code != HC_OK)
            continue;
        any = true;
        char name[64];
        snprintf(name, sizeof name, "dct_grain_%d", d->grain);
        static const char *const cols[] = {"frequency_hz", "dct_mm2_us2",
                                           "power_smoothed_mm4_us4"};
        double *cd = hc__results_add_curve(r, name, 3, cols, n, NULL);
        if (!cd) {
            rc = HC_ENOMEM;
            break;
        }
        for (size_t k = 0; k < n; k++) {
            cd[3 * k] = f[k];
            cd[3 * k + 1] = co[k];
            cd[3 * k + 2] = sm[k];
        }
    }
    if (any)
        hc__status_ok(&r->dct_status);
    else if (r->n_dct > 0)
        r->dct_status = r->dct[0].status;
done:
    free(sm);
    free(co);
    free(f);
    free(x);
    free(t);
    return rc;
}

static int run_ergodicity(const hc_collector *c, hc_analysis_results *r)
{
    hc_ergodicity_result *e = &r->ergodicity;
    e->grains = c->n;
    size_t n = c->omega.rows;
    double *t = malloc((n ? n : 1) * sizeof *t), *o = malloc((n ? n : 1) * sizeof *o);
    if (!t || !o) {
        free(t);
        free(o);
        return HC_ENOMEM;
    }
    hc__dbuf_column(&c->omega, 0, t);
    hc__dbuf_column(&c->omega, 1, o);
    int rc = hc_ergodicity_exponent(t, o, n, e);
    free(t);
    free(o);
    if (rc == HC_ENOMEM)
        return rc;
    if (n == 0)
        return HC_OK;
    static const char *const cols[] = {"t_us", "omega_j2"};
    size_t m;
    double *d = thin_rows(c->omega.data, n, 2, HC__PLOT_ROWS_SMOOTH, -1, &m);
    if (!d)
        return HC_ENOMEM;
    double *dst = hc__results_add_curve(r, "ergodicity", 2, cols, m, d);
    free(d);
    return dst ? HC_OK : HC_ENOMEM;
}

/* See the header. */
int hc_analysis_run(const hc_collector *c, const hc_run_summary *summary,
                    hc_analysis_results **out, hc_error *err)
{
    if (!c || !out)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "hc_analysis_run: collector and out must not be NULL");
    *out = NULL;
    /* Process-wide, idempotent (see hc__gsl_quiet): a GSL failure inside a
     * fit must come back as a status, never abort the daemon. */
    hc__gsl_quiet();
    double t0 = hc__now_monotonic();
    hc_analysis_results *r = calloc(1, sizeof *r);
    if (!r)
        return hc_error_set(err, HC_ENOMEM, NULL, "hc_analysis_run: out of memory");
    r->selected = c->selected;
    /* summary may be NULL: the collector knows the run's windows from the
     * spec and plan it was made with (the engine's late start differs from
     * (1 - late_fraction) t_end by less than one step). */
    (void)summary;
    int rc = HC_OK;
    unsigned sel = c->selected;
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_ERFC_FIT)))
        rc = run_erfc(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_KE_FLUCTUATION)))
        rc = run_ke_fluctuation(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_ENERGY_PARTITION)))
        run_energy_partition(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN)))
        rc = run_maxwell_boltzmann(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_CONTACTS)))
        run_contacts(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_WALL_IMPULSE)))
        rc = run_wall_impulse(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_WALL_REBOUND)))
        rc = run_wall_rebound(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_DCT)))
        rc = run_dct(c, r);
    if (rc == HC_OK && (sel & BIT(HC_ANALYSIS_ERGODICITY)))
        rc = run_ergodicity(c, r);
    if (rc != HC_OK) {
        hc_analysis_results_free(r);
        return hc_error_set(err, HC_ENOMEM, NULL, "hc_analysis_run: out of memory");
    }
    const hc_section_status *st[HC_ANALYSIS_COUNT] = {
        &r->erfc_fit.status, &r->ke_fluctuation.status,
        &r->energy_partition.status, &r->maxwell_boltzmann.status,
        &r->contacts.status, &r->wall_impulse.status, &r->wall_rebound.status,
        &r->dct_status, &r->ergodicity.status};
    for (int id = 0; id < HC_ANALYSIS_COUNT; id++)
        if ((sel & BIT(id)) && st[id]->code == HC_OK)
            r->computed |= BIT(id);
    r->analysis_seconds = hc__now_monotonic() - t0;
    *out = r;
    return HC_OK;
}
