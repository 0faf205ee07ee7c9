/* hertzchain — the analysis sections of results.json (the key names other
 * parts rely on are listed in server/analysis/README.md).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "json/analysis_json.h"

#include <math.h>

#include "hertzchain/spec.h"
#include "json/json_build.h"

/* What every stderr in these sections means, stated in results.json
 * itself so that no reader takes it for more. */
#define HC_UNCERTAINTIES_NOTE                                                 \
    "stderr of a window average (late K/E, contacts, kappa, kT, forces) is "  \
    "a blocking (Flyvbjerg-Petersen) error that accounts for the "           \
    "correlation in time; stderr of a fitted parameter (erfc_fit) is a "     \
    "Newey-West error that accounts for autocorrelated residuals, and "      \
    "stderr_iid is the figure as if they were independent. Neither "         \
    "includes the chaotic spread between trajectories: a run whose kick "   \
    "differs by 1e-6 lands elsewhere (tau* by 3-12 %). Only an ensemble "    \
    "of nudged replicas measures that (a job with \"ensemble\": "             \
    "{\"replicas\": K}, whose results.ensemble has it, or a sweep with "     \
    "replicas)."

/* Every set below goes through these, which remember an allocation failure
 * in b->ok instead of leaking or aborting (json_build.h). */
typedef struct builder {
    int ok;
} builder;

static void put(builder *b, json_t *obj, const char *key, json_t *v)
{
    hc__json_set(&b->ok, obj, key, v);
}

/* NaN and infinities become null. */
static void put_real(builder *b, json_t *obj, const char *key, double x)
{
    put(b, obj, key, hc__json_real_or_null(x));
}

static void put_int(builder *b, json_t *obj, const char *key, long long x)
{
    put(b, obj, key, json_integer(x));
}

/* A new section object: computed true, or false with the error. */
static json_t *section(builder *b, const hc_section_status *st)
{
    json_t *o = json_object();
    if (!o) {
        b->ok = 0;
        return NULL;
    }
    put(b, o, "computed", json_boolean(st->code == HC_OK));
    if (st->code != HC_OK) {
        put(b, o, "error", json_string(hc_status_name(st->code)));
        put(b, o, "message", json_string(st->message));
    }
    return o;
}

/* A fit that does not describe the data has converged false, a reason a
 * physicist can read, and no numbers. */
static void put_reason(builder *b, json_t *o, const hc_section_status *st)
{
    if (st->code != HC_OK)
        put(b, o, "reason", json_string(st->message));
}

static json_t *erfc_json(builder *b, const hc_erfc_fit_result *e)
{
    json_t *o = section(b, &e->status);
    put(b, o, "converged", json_boolean(e->converged));
    put_int(b, o, "points", (long long)e->points);
    if (!e->converged) {
        put_reason(b, o, &e->status);
        return o;
    }
    put_real(b, o, "v_a_mm_us", e->v_a_mm_us);
    put_real(b, o, "tau_star_us", e->tau_star_us);
    put_real(b, o, "sigma_us", e->sigma_us);
    put_real(b, o, "v_b_mm_us", e->v_b_mm_us);
    json_t *se = json_object();
    put_real(b, se, "v_a_mm_us", e->stderr_v_a_mm_us);
    put_real(b, se, "tau_star_us", e->stderr_tau_star_us);
    put_real(b, se, "sigma_us", e->stderr_sigma_us);
    put_real(b, se, "v_b_mm_us", e->stderr_v_b_mm_us);
    put(b, o, "stderr", se);
    json_t *si = json_object();
    put_real(b, si, "v_a_mm_us", e->stderr_iid_v_a_mm_us);
    put_real(b, si, "tau_star_us", e->stderr_iid_tau_star_us);
    put_real(b, si, "sigma_us", e->stderr_iid_sigma_us);
    put_real(b, si, "v_b_mm_us", e->stderr_iid_v_b_mm_us);
    put(b, o, "stderr_iid", si);
    put_real(b, o, "r2", e->r2);
    put_real(b, o, "rss_mm2_us2", e->rss);
    put_real(b, o, "sample_us", e->sample_us);
    put_real(b, o, "decay_inside", e->decay_inside);
    put_real(b, o, "residual_tau_int_points", e->residual_tau_int);
    put_int(b, o, "hac_bandwidth_points", (long long)e->hac_bandwidth);
    put_int(b, o, "iterations", (long long)e->iterations);
    return o;
}

static json_t *ke_json(builder *b, const hc_ke_fluctuation_result *k)
{
    json_t *o = section(b, &k->status);
    put_real(b, o, "interval_us", k->interval_us);
    put_real(b, o, "virial_ke_j", k->virial_ke_j);
    put_int(b, o, "intervals", (long long)k->intervals);
    put_real(b, o, "kappa_final", k->kappa_final);
    put_real(b, o, "kappa_stderr", k->kappa_stderr);
    put_real(b, o, "sigma_k_final", k->sigma_k_final);
    return o;
}

static json_t *partition_json(builder *b, const hc_energy_partition_result *e)
{
    json_t *o = section(b, &e->status);
    put_real(b, o, "ke_fraction", e->ke_fraction);
    put_real(b, o, "ke_fraction_std", e->ke_fraction_std);
    put_real(b, o, "ke_fraction_stderr", e->ke_fraction_stderr);
    put_real(b, o, "virial", e->virial);
    put_real(b, o, "deviation", e->deviation);
    put_real(b, o, "late_start_us", e->late_start_us);
    put_int(b, o, "points", (long long)e->points);
    return o;
}

static json_t *mb_json(builder *b, const hc_maxwell_boltzmann_result *m)
{
    json_t *o = section(b, &m->status);
    put_real(b, o, "kt_j", m->kt_j);
    put_real(b, o, "kt_stderr_j", m->kt_stderr_j);
    put_real(b, o, "kt_stderr_iid_j", m->kt_stderr_iid_j);
    put(b, o, "kt_method", json_string("maximum likelihood: the variance of "
                                       "sqrt(m)*v about its mean"));
    put_real(b, o, "kt_moment_j", m->kt_moment_j);
    put_real(b, o, "mean_sqrt_j", m->mean_sqrt_j);
    put_real(b, o, "ke_from_kt_j", m->ke_from_kt_j);
    put_real(b, o, "ke_mean_j", m->ke_mean_j);
    put_real(b, o, "ke_mean_stderr_j", m->ke_mean_stderr_j);
    put_real(b, o, "ke_ratio", m->ke_ratio);
    put_real(b, o, "ke_ratio_stderr", m->ke_ratio_stderr);
    /* Is the late window Maxwell–Boltzmann? */
    put(b, o, "consistent", m->status.code == HC_OK ? json_boolean(m->consistent)
                                                    : json_null());
    put(b, o, "errors_plateau",
        json_pack("{s:b, s:b, s:b}", "kt", m->kt_plateau, "kurtosis",
                  m->kurtosis_plateau, "ks", m->ks_plateau));
    put_real(b, o, "n_eff", m->n_eff);
    put_real(b, o, "ks_statistic", m->ks_statistic);
    put_real(b, o, "ks_n_eff", m->ks_n_eff);
    put_real(b, o, "ks_modified", m->ks_modified);
    put_real(b, o, "ks_critical_5pct", HC_MB_KS_CRITICAL_5PCT);
    put(b, o, "ks_consistent", json_boolean(m->ks_consistent));
    put_real(b, o, "excess_kurtosis", m->excess_kurtosis);
    put_real(b, o, "excess_kurtosis_stderr", m->excess_kurtosis_stderr);
    put(b, o, "kurtosis_consistent", json_boolean(m->kurtosis_consistent));
    /* The histogram fit: the figure's curve. */
    put(b, o, "converged", json_boolean(m->converged));
    put_real(b, o, "kt_hist_j", m->kt_hist_j);
    put_real(b, o, "kt_hist_stderr_iid_j", m->kt_hist_stderr_iid_j);
    put_real(b, o, "hist_mean_sqrt_j", m->hist_mean_sqrt_j);
    put_real(b, o, "amplitude", m->amplitude);
    put_real(b, o, "ke_ratio_hist", m->ke_ratio_hist);
    put_real(b, o, "r2", m->r2);
    put_real(b, o, "bin_width_sqrt_j", m->bin_width_sqrt_j);
    put_int(b, o, "bins", m->bins);
    put_int(b, o, "grains", m->grains);
    put_int(b, o, "samples", (long long)m->samples);
    put_int(b, o, "snapshots", (long long)m->snapshots);
    put_real(b, o, "late_start_us", m->late_start_us);
    put(b, o, "variable", json_string("sqrt(m)*v"));
    return o;
}

static json_t *contacts_json(builder *b, const hc_contacts_result *c)
{
    json_t *o = section(b, &c->status);
    put_real(b, o, "grain_grain_mean", c->grain_grain_mean);
    put_real(b, o, "grain_grain_std", c->grain_grain_std);
    put_real(b, o, "grain_grain_stderr", c->grain_grain_stderr);
    put_real(b, o, "grain_wall_mean", c->grain_wall_mean);
    put_real(b, o, "grain_wall_std", c->grain_wall_std);
    put_real(b, o, "grain_wall_stderr", c->grain_wall_stderr);
    put_real(b, o, "late_start_us", c->late_start_us);
    put_int(b, o, "points", (long long)c->points);
    return o;
}

static json_t *impulse_side_json(builder *b, const hc_wall_impulse_side *s)
{
    json_t *o = section(b, &s->status);
    put(b, o, "present", json_boolean(s->present));
    put_real(b, o, "slope", s->slope);
    put_real(b, o, "slope_stderr", s->slope_stderr);
    put_real(b, o, "slope_stderr_iid", s->slope_stderr_iid);
    put_real(b, o, "intercept", s->intercept);
    put_real(b, o, "r2", s->r2);
    put_real(b, o, "mean_force", s->mean_force);
    put_real(b, o, "mean_force_stderr", s->mean_force_stderr);
    put_real(b, o, "overlap_32", s->overlap_32);
    put_real(b, o, "overlap_32_direct", s->overlap_32_direct);
    put_real(b, o, "d_w", s->d_w);
    put_real(b, o, "radius_mm", s->radius_mm);
    put_int(b, o, "points", (long long)s->points);
    return o;
}

static json_t *impulse_json(builder *b, const hc_wall_impulse_result *w)
{
    json_t *o = section(b, &w->status);
    put(b, o, "left", impulse_side_json(b, &w->left));
    put(b, o, "right", impulse_side_json(b, &w->right));
    put_real(b, o, "late_start_us", w->late_start_us);
    put(b, o, "units", json_string("slope and mean_force in kN (mg mm/us^2), "
                                   "overlap_32 in mm^1.5"));
    return o;
}

static json_t *rebound_json(builder *b, const hc_wall_rebound_result *w)
{
    json_t *o = section(b, &w->status);
    put(b, o, "wall", w->wall == 0 ? json_string("left")
                      : w->wall == 1 ? json_string("right") : json_null());
    put_real(b, o, "fraction", w->fraction);
    put_real(b, o, "contact_us", w->contact_us);
    put_real(b, o, "arrival_us", w->arrival_us);
    put_real(b, o, "peak_us", w->peak_us);
    put_real(b, o, "peak_force", w->peak_force);
    put_real(b, o, "release_us", w->release_us);
    put_real(b, o, "dwell_us", w->dwell_us);
    put_real(b, o, "sample_us", w->sample_us);
    return o;
}

static json_t *dct_json(builder *b, const hc_dct_result *d)
{
    json_t *o = section(b, &d->status);
    put_int(b, o, "grain", d->grain);
    /* peak_hz is what its name says: the maximum of the smoothed power in
     * the strongest band (that band's peak_hz).  The engine's d->peak_hz
     * is that band's power-weighted centre; it is given as centre_hz.  When
     * no band stands out of the noise (peak_defined false) both are null
     * and peak_reason says why. */
    bool peak = d->peak_defined && d->n_bands > 0 && !isnan(d->peak_hz);
    put_real(b, o, "peak_hz", peak ? d->bands[0].peak_hz : NAN);
    put_real(b, o, "centre_hz", peak ? d->bands[0].centre_hz : NAN);
    put(b, o, "peak_defined", json_boolean(d->peak_defined));
    if (!d->peak_defined && d->status.code == HC_OK)
        put(b, o, "peak_reason", json_string(d->peak_reason));
    json_t *bands = json_array();
    for (int k = 0; bands && k < d->n_bands; k++) {
        const hc_dct_band *bd = &d->bands[k];
        json_t *x = json_object();
        put_real(b, x, "lo_hz", bd->lo_hz);
        put_real(b, x, "hi_hz", bd->hi_hz);
        put_real(b, x, "centre_hz", bd->centre_hz);
        put_real(b, x, "peak_hz", bd->peak_hz);
        put_real(b, x, "power", bd->power);
        put_real(b, x, "fraction", bd->fraction);
        hc__json_append(&b->ok, bands, x);
    }
    put(b, o, "bands", bands);
    put_real(b, o, "window_us", d->window_us);
    put_real(b, o, "dt_us", d->dt_us);
    put_real(b, o, "resolution_hz", d->resolution_hz);
    put_real(b, o, "cut_hz", d->cut_hz);
    put_real(b, o, "smoothing_hz", d->smoothing_hz);
    put_int(b, o, "samples", (long long)d->samples);
    return o;
}

static json_t *ergodicity_json(builder *b, const hc_ergodicity_result *e)
{
    json_t *o = section(b, &e->status);
    put(b, o, "converged", json_boolean(e->converged));
    put_reason(b, o, &e->status);
    put_real(b, o, "exponent", e->exponent);
    put_real(b, o, "exponent_stderr", e->exponent_stderr);
    put_real(b, o, "exponent_stderr_iid", e->exponent_stderr_iid);
    put_real(b, o, "r2", e->r2);
    put_real(b, o, "rms_log", e->rms_log);
    put_real(b, o, "exponent_early", e->exponent_early);
    put_real(b, o, "exponent_late", e->exponent_late);
    put_real(b, o, "fit_from_us", e->fit_from_us);
    put_real(b, o, "fit_to_us", e->fit_to_us);
    put_real(b, o, "omega_first_j2", e->omega_first);
    put_real(b, o, "omega_final_j2", e->omega_final);
    put_int(b, o, "grains", e->grains);
    put_int(b, o, "points", (long long)e->points);
    return o;
}

/* See the header. */
int hc_analysis_results_add_json(const hc_analysis_results *r, json_t *results)
{
    if (!r || !results)
        return -1;
    builder b = {1};
    unsigned s = r->selected;
#define SEL(id) ((s & HC_ANALYSIS_BIT(id)) != 0)
    if (SEL(HC_ANALYSIS_ERFC_FIT))
        put(&b, results, "erfc_fit", erfc_json(&b, &r->erfc_fit));
    if (SEL(HC_ANALYSIS_KE_FLUCTUATION))
        put(&b, results, "ke_fluctuation", ke_json(&b, &r->ke_fluctuation));
    if (SEL(HC_ANALYSIS_ENERGY_PARTITION))
        put(&b, results, "energy_partition",
            partition_json(&b, &r->energy_partition));
    if (SEL(HC_ANALYSIS_MAXWELL_BOLTZMANN))
        put(&b, results, "maxwell_boltzmann", mb_json(&b, &r->maxwell_boltzmann));
    if (SEL(HC_ANALYSIS_CONTACTS))
        put(&b, results, "contacts", contacts_json(&b, &r->contacts));
    if (SEL(HC_ANALYSIS_WALL_IMPULSE))
        put(&b, results, "wall_impulse", impulse_json(&b, &r->wall_impulse));
    if (SEL(HC_ANALYSIS_WALL_REBOUND))
        put(&b, results, "wall_rebound", rebound_json(&b, &r->wall_rebound));
    if (SEL(HC_ANALYSIS_DCT)) {
        /* An array, one entry per listed grain; when the section as a whole
         * could not be computed (no listed grain) it is an empty array and
         * "dct_status" says why. */
        json_t *arr = json_array();
        for (int g = 0; arr && g < r->n_dct; g++)
            hc__json_append(&b.ok, arr, dct_json(&b, &r->dct[g]));
        put(&b, results, "dct", arr);
        if (r->dct_status.code != HC_OK)
            put(&b, results, "dct_status", section(&b, &r->dct_status));
    }
    if (SEL(HC_ANALYSIS_ERGODICITY))
        put(&b, results, "ergodicity", ergodicity_json(&b, &r->ergodicity));
#undef SEL
    put(&b, results, "uncertainties", json_string(HC_UNCERTAINTIES_NOTE));
    put_real(&b, results, "analysis_seconds", r->analysis_seconds);
    return b.ok ? 0 : -1;
}
