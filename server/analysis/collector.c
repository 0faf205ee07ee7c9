/* hertzchain — the collector: receives a run's samples and keeps only what
 * the selected analyses need, within fixed bounds.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * What is kept (bounds in analysis_internal.h; memory is O(those bounds +
 * n + t_end/tau), whatever the run's length):
 *   erfc_fit         (t, |v_max|) averaged in bins of 2^k series samples,
 *                    at most HC__VMAX_CAP rows (the fit's model is smooth
 *                    on that scale, and it is linear in y);
 *   ke_fluctuation   one sigma_K per complete interval (exact, streaming);
 *   energy_partition, contacts
 *                    running mean/variance over the late window with its
 *                    blocking error (exact, streaming, 48 levels);
 *   wall_impulse     late-window (t, I_left, I_right), every 2^k-th sample,
 *                    at most HC__IMPULSE_CAP rows, and the running mean of
 *                    each force (exact);
 *   wall_rebound     the far wall's force from the sample before the first
 *                    contact until 25 % past the pulse's release, every
 *                    2^k-th sample, at most HC__REBOUND_CAP rows;
 *   maxwell_boltzmann
 *                    late-window snapshots of sqrt(m) v, every 2^k-th, at
 *                    most HC__LATE_VALUES_CAP values, and the running mean
 *                    of sum m v^2/2 over every snapshot (exact);
 *   dct              squared speeds of the listed grains with 0 <= t < window,
 *                    averaged in bins of 2^k samples (a low-pass that keeps
 *                    the spectrum below the new Nyquist frequency), at most
 *                    HC__DCT_VALUES_CAP values in all;
 *   ergodicity       running sums of each grain's energy (n doubles) and
 *                    Omega at every energies sample, every 2^k-th of them,
 *                    at most HC__OMEGA_CAP rows.
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

#define WANTS(c, id) (((c)->selected & HC_ANALYSIS_BIT(id)) != 0)

/* Options with out-of-range values replaced by the schema's defaults. */
static hc_analysis_options options_checked(const hc_analysis_options *o)
{
    hc_analysis_options r = *o;
    if (!(r.ke_interval_us > 0.0))
        r.ke_interval_us = 100.0;
    if (!(r.dct_window_us > 0.0))
        r.dct_window_us = 100000.0;
    if (!(r.dct_cut_hz >= 0.0))
        r.dct_cut_hz = 200.0;
    if (r.histogram_bins < 5)
        r.histogram_bins = 60;
    if (!(r.rebound_fraction > 0.0 && r.rebound_fraction < 1.0))
        r.rebound_fraction = 0.1;
    return r;
}

/* The wall the larger share of the kick energy travels towards, if it
 * exists; -1 otherwise. */
static int far_wall_of(const hc_spec *spec, const hc_system *sys)
{
    double e[2] = {0.0, 0.0};
    for (int k = 0; k < spec->n_kicks; k++) {
        const hc_kick *kk = &spec->kicks[k];
        if (kk->grain < 1 || kk->grain > sys->n)
            continue;
        double ek = 0.5 * sys->mass_mg[kk->grain - 1] * kk->velocity_mm_us *
                    kk->velocity_mm_us;
        e[kk->velocity_mm_us > 0.0 ? 1 : 0] += ek;
    }
    int w = e[1] >= e[0] ? 1 : 0;
    return sys->d[w ? sys->n : 0] > 0.0 ? w : -1;
}

/* See the header. */
hc_collector *hc_collector_new(const hc_spec *spec, const hc_system *sys,
                               const hc_record_plan *plan, hc_error *err)
{
    if (!spec || !sys || !plan) {
        hc_error_set(err, HC_EINVAL, NULL,
                     "hc_collector_new: spec, sys and plan must not be NULL");
        return NULL;
    }
    if (sys->n < 1 || sys->n != spec->n) {
        hc_error_set(err, HC_EINVAL, "/chain/n",
                     "hc_collector_new: the system has %d grains, the spec %d",
                     sys->n, spec->n);
        return NULL;
    }
    hc_collector *c = calloc(1, sizeof *c);
    if (!c)
        goto nomem;
    c->selected = hc_analysis_selected(spec);
    c->opt = options_checked(&spec->analysis_options);
    c->n = sys->n;
    c->exponent = sys->exponent;
    c->e_total_j = sys->total_energy_j;
    c->t_end_us = spec->t_end_us;
    double lf = plan->late_fraction > 0.0 && plan->late_fraction <= 1.0
                    ? plan->late_fraction : 0.1;
    c->late_start_us = (1.0 - lf) * spec->t_end_us;
    c->d_wall[0] = sys->d[0];
    c->d_wall[1] = sys->d[sys->n];
    c->r_end_mm[0] = sys->radius_mm[0];
    c->r_end_mm[1] = sys->radius_mm[sys->n - 1];
    c->far_wall = far_wall_of(spec, sys);
    c->n_listed = plan->grains_analysis_every_us > 0.0 ? plan->n_grains : 0;
    if (c->n_listed > HC_MAX_LISTED_GRAINS)
        c->n_listed = HC_MAX_LISTED_GRAINS;
    memcpy(c->listed, plan->grains, (size_t)c->n_listed * sizeof(int));
    c->dct_window_us = c->opt.dct_window_us < spec->t_end_us
                           ? c->opt.dct_window_us : spec->t_end_us;
    c->mass_mg = malloc((size_t)c->n * sizeof *c->mass_mg);
    c->scratch = malloc((size_t)c->n * sizeof *c->scratch);
    if (!c->mass_mg || !c->scratch)
        goto nomem;
    memcpy(c->mass_mg, sys->mass_mg, (size_t)c->n * sizeof *c->mass_mg);

    hc__ke_acc_init(&c->ke, c->opt.ke_interval_us,
                    hc_virial_ke_fraction(c->exponent) * c->e_total_j);
    size_t late_rows = HC__LATE_VALUES_CAP / (size_t)c->n;
    size_t dct_rows = HC__DCT_VALUES_CAP / (size_t)(c->n_listed + 1);
    if (hc__dbuf_init(&c->vmax, 2, HC__VMAX_CAP, HC__DBUF_AVERAGE) ||
        hc__dbuf_init(&c->impulse, 3, HC__IMPULSE_CAP, HC__DBUF_SUBSAMPLE) ||
        hc__dbuf_init(&c->rebound, 2, HC__REBOUND_CAP, HC__DBUF_SUBSAMPLE) ||
        hc__dbuf_init(&c->late_w, (size_t)c->n, late_rows < 2 ? 2 : late_rows,
                      HC__DBUF_SUBSAMPLE) ||
        hc__dbuf_init(&c->dct, (size_t)c->n_listed + 1, dct_rows,
                      HC__DBUF_AVERAGE) ||
        hc__dbuf_init(&c->omega, 2, HC__OMEGA_CAP, HC__DBUF_SUBSAMPLE))
        goto nomem;
    hc_blocking_init(&c->late_ke_frac);
    hc_blocking_init(&c->late_gg);
    hc_blocking_init(&c->late_gw);
    hc_blocking_init(&c->late_f[0]);
    hc_blocking_init(&c->late_f[1]);
    hc_blocking_init(&c->late_ke);
    if (WANTS(c, HC_ANALYSIS_ERGODICITY)) {
        c->e_sum = calloc((size_t)c->n, sizeof *c->e_sum);
        c->e_bar = calloc((size_t)c->n, sizeof *c->e_bar);
        if (!c->e_sum || !c->e_bar)
            goto nomem;
    }
    return c;
nomem:
    hc_collector_free(c);
    hc_error_set(err, HC_ENOMEM, NULL, "hc_collector_new: out of memory");
    return NULL;
}

/* Accepts NULL. */
void hc_collector_free(hc_collector *c)
{
    if (!c)
        return;
    free(c->e_bar);
    free(c->e_sum);
    hc__dbuf_free(&c->omega);
    hc__dbuf_free(&c->dct);
    hc__dbuf_free(&c->late_w);
    hc__dbuf_free(&c->rebound);
    hc__dbuf_free(&c->impulse);
    hc__dbuf_free(&c->vmax);
    hc__ke_acc_free(&c->ke);
    free(c->scratch);
    free(c->mass_mg);
    free(c);
}

/* Follow the far wall's first force pulse with hc_wall_rebound's rule
 * (running peak, release below fraction * peak) and keep its samples. */
static int collect_rebound(hc_collector *c, double t, double f)
{
    if (c->rebound_released && c->rebound_extra == 0)
        return 0;
    double row[2] = {t, f};
    if (!c->rebound_started) {
        if (!(f > 0.0)) {
            c->rebound_prev[0] = t;
            c->rebound_prev[1] = f;
            return 0;
        }
        c->rebound_started = true;
        c->rebound_peak = f;
        if (c->rebound_prev[0] < t && hc__dbuf_push(&c->rebound, c->rebound_prev))
            return HC_ENOMEM;
    }
    if (hc__dbuf_push(&c->rebound, row))
        return HC_ENOMEM;
    if (c->rebound_released) {
        c->rebound_extra--;
        return 0;
    }
    c->rebound_rows_to_release++;
    if (f > c->rebound_peak)
        c->rebound_peak = f;
    else if (f < c->opt.rebound_fraction * c->rebound_peak) {
        c->rebound_released = true;
        c->rebound_extra = c->rebound_rows_to_release / 4 + 1;
    }
    return 0;
}

/* One row of the series. */
int hc_collector_series(hc_collector *c, const hc_sample *s)
{
    c->series_seen++;
    if (WANTS(c, HC_ANALYSIS_ERFC_FIT)) {
        double row[2] = {s->t_us, fabs(s->vmax_mm_us)};
        if (hc__dbuf_push(&c->vmax, row))
            return HC_ENOMEM;
    }
    if (WANTS(c, HC_ANALYSIS_KE_FLUCTUATION) &&
        hc__ke_acc_push(&c->ke, s->t_us, s->kinetic_j))
        return HC_ENOMEM;
    if (WANTS(c, HC_ANALYSIS_WALL_REBOUND) && c->far_wall >= 0 &&
        collect_rebound(c, s->t_us,
                        c->far_wall ? s->force_right : s->force_left))
        return HC_ENOMEM;
    /* The late window; the 1e-9 absorbs the engine's rounding of times to
     * whole steps. */
    if (s->t_us < c->late_start_us - 1e-9 * c->t_end_us)
        return 0;
    if (WANTS(c, HC_ANALYSIS_ENERGY_PARTITION) && s->total_j > 0.0)
        hc_blocking_push(&c->late_ke_frac, s->kinetic_j / s->total_j);
    if (WANTS(c, HC_ANALYSIS_CONTACTS)) {
        hc_blocking_push(&c->late_gg, (double)s->contacts_grain_grain);
        hc_blocking_push(&c->late_gw, (double)s->contacts_grain_wall);
    }
    if (WANTS(c, HC_ANALYSIS_WALL_IMPULSE)) {
        double row[3] = {s->t_us, s->impulse_left, s->impulse_right};
        if (hc__dbuf_push(&c->impulse, row))
            return HC_ENOMEM;
        hc_blocking_push(&c->late_f[0], s->force_left);
        hc_blocking_push(&c->late_f[1], s->force_right);
    }
    return 0;
}

/* One vector sample. */
int hc_collector_vector(hc_collector *c, hc_stream stream, int64_t step,
                        double t_us, const double *values, size_t count)
{
    (void)step;
    switch (stream) {
    case HC_STREAM_LATE_VELOCITIES: {
        if (!WANTS(c, HC_ANALYSIS_MAXWELL_BOLTZMANN) || count != (size_t)c->n)
            return 0;
        double *row = c->scratch, ke = 0.0;
        for (size_t i = 0; i < count; i++) {
            row[i] = sqrt(c->mass_mg[i]) * values[i];
            ke += 0.5 * row[i] * row[i];
        }
        hc_blocking_push(&c->late_ke, ke);
        return hc__dbuf_push(&c->late_w, row) ? HC_ENOMEM : 0;
    }
    case HC_STREAM_GRAIN_VELOCITIES: {
        if (!WANTS(c, HC_ANALYSIS_DCT) || c->n_listed == 0 ||
            count != (size_t)c->n_listed ||
            t_us >= c->dct_window_us - 1e-9 * c->t_end_us)
            return 0;
        double row[HC_MAX_LISTED_GRAINS + 1];
        row[0] = t_us;
        for (size_t g = 0; g < count; g++)
            row[g + 1] = values[g] * values[g];
        return hc__dbuf_push(&c->dct, row) ? HC_ENOMEM : 0;
    }
    case HC_STREAM_GRAIN_ENERGIES: {
        if (!WANTS(c, HC_ANALYSIS_ERGODICITY) || !c->e_sum ||
            count != (size_t)c->n || c->n < 2)
            return 0;
        c->e_rows++;
        for (size_t i = 0; i < count; i++) {
            c->e_sum[i] += values[i];
            c->e_bar[i] = c->e_sum[i] / (double)c->e_rows;
        }
        double row[2] = {t_us, gsl_stats_tss(c->e_bar, 1, count) / (double)count};
        return hc__dbuf_push(&c->omega, row) ? HC_ENOMEM : 0;
    }
    case HC_STREAM_KE_DENSITY:
    default:
        return 0;
    }
}
