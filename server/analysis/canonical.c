/* hertzchain — the canonical (dimensionless) form of a spec and the
 * factors between two unit systems of one canonical system.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Derivation of the scales (T, L) and what the form holds:
 * include/hertzchain/canonical.h.  The form is a text, hashed; it is built
 * from the same record plan the runner uses (hc_record_plan_from_spec and
 * hc_analysis_extend_plan) and the engine's own choice of integrator,
 * precision and dt (hc_choose_settings), and counts steps and strides
 * exactly as the engine's clocks do (sim.c: steps = ceil(t_end/dt·(1−1e−12)),
 * stride = max(1, nearbyint(every/dt)), the late window's first step
 * ceil(start/dt − 1e−9)).  Equal texts therefore mean equal step counts and
 * equal sample steps, and dimensionless parameters equal to 10 digits.
 * Pure: no I/O; allocates only the system and the text.
 */
#include "hertzchain/canonical.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/sha256.h"
#include "common/textbuf.h"
#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"
#include "hertzchain/system.h"

/* The text stays far below this even at n = 100000 (runs are
 * run-length coded); beyond it there is no form. */
#define CANON_TEXT_MAX ((size_t)64 << 20)

/* x rounded to HC_CANONICAL_DIGITS significant digits, as text. */
static bool put_real(hc__textbuf *b, double x)
{
    if (x == 0.0)
        return hc__textbuf_puts(b, "0 ");
    return hc__textbuf_printf(b, "%.*e ", HC_CANONICAL_DIGITS - 1, x);
}

/* values[0..n-1]/ref, run-length coded ("count*value"), rounded. */
static bool put_ratios(hc__textbuf *b, const char *label, const double *values,
                       int n, double ref)
{
    bool ok = hc__textbuf_printf(b, "%s:", label);
    char prev[40] = "", cur[40];
    int run = 0;
    for (int i = 0; i <= n && ok; i++) {
        if (i < n) {
            double r = values[i] / ref;
            if (r == 0.0)
                snprintf(cur, sizeof cur, "0");
            else
                snprintf(cur, sizeof cur, "%.*e", HC_CANONICAL_DIGITS - 1, r);
        }
        if (i < n && run > 0 && strcmp(cur, prev) == 0) {
            run++;
            continue;
        }
        if (run > 0)
            ok = hc__textbuf_printf(b, " %d*%s", run, prev);
        if (i < n) {
            memcpy(prev, cur, sizeof prev);
            run = 1;
        }
    }
    return ok && hc__textbuf_puts(b, "\n");
}

/* The engine's clock of a stream: steps between samples (0 = off). */
static long long stride_of(double every_us, double dt)
{
    if (!(every_us > 0))
        return 0;
    double k = nearbyint(every_us / dt);
    return k < 1 ? 1 : (long long)k;
}

/* No form: out->reason says why. */
static int undefined(hc_canonical *out, const char *why)
{
    out->defined = false;
    snprintf(out->reason, sizeof out->reason, "%s", why);
    return HC_OK;
}

int hc_canonical_text(const hc_spec *spec, hc_canonical *out, char **text_out,
                      hc_error *err)
{
    if (text_out)
        *text_out = NULL;
    if (!spec || !out)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "hc_canonical_of: spec and out must not be NULL");
    memset(out, 0, sizeof *out);
    int rc = hc_spec_check(spec, err);
    if (rc != HC_OK)
        return rc;
    if (spec->n_kicks < 1 || !(fabs(spec->kicks[0].velocity_mm_us) > 0))
        return undefined(out, "the first kick is zero: no velocity scale");
    hc_record_plan plan;
    if ((rc = hc_record_plan_from_spec(spec, &plan, err)) != HC_OK)
        return rc;
    hc_analysis_extend_plan(spec, &plan);
    hc_system *sys = hc_system_new(spec, err);
    if (!sys)
        return err ? err->code : HC_EINVAL;

    int n = sys->n;
    double p = sys->exponent;
    double a_ref = n >= 2 ? sys->a[1] : (sys->a[0] > 0 ? sys->a[0] : sys->a[n]);
    if (!(a_ref > 0)) {
        hc_system_free(sys);
        return undefined(out, "a single grain without walls has no contact: "
                              "no time scale");
    }
    double m = sys->mass_mg[0];
    double v0 = fabs(spec->kicks[0].velocity_mm_us);
    /* m L / T² = a L^(p−1) with L = v₀ T  ⇔  T^p = (m/a) v₀^(2−p). */
    double T = pow(m / a_ref, 1.0 / p) * pow(v0, (2.0 - p) / p);
    if (!(T > 0) || !isfinite(T)) {
        hc_system_free(sys);
        return undefined(out, "the time scale is not a finite number");
    }
    out->scales.time_us = T;
    out->scales.velocity_mm_us = v0;
    out->scales.length_mm = v0 * T;
    out->scales.mass_mg = m;

    /* The engine's timing: the integrator, precision and dt the tolerance
     * rule settles on (hc_choose_settings, as hc_sim_new does; it depends
     * only on dimensionless numbers: t_c/T, tolerance, steps, n), and its
     * step count. */
    hc_settings set;
    if (hc_choose_settings(sys, spec, &set) != HC_OK || !(set.dt_us > 0) ||
        !isfinite(set.dt_us)) {
        hc_system_free(sys);
        return undefined(out, "no time step for this spec");
    }
    double dt = set.dt_us;
    long long steps = (long long)set.steps;
    if (steps < 1)
        steps = 1;
    double late_start = (1.0 - plan.late_fraction) * (double)steps * dt;
    long long late_first = (long long)ceil(late_start / dt - 1e-9);
    bool listed = plan.n_grains > 0;
    unsigned sel = hc_analysis_selected(spec);
    const hc_analysis_options *o = &spec->analysis_options;

    hc__textbuf b;
    hc__textbuf_init(&b, CANON_TEXT_MAX);
    bool ok = hc__textbuf_printf(&b, "%s %s\nintegrator=%s precision=%s\nn=%d p=",
                                 HC_CANONICAL_VERSION, HC_ENGINE_VERSION,
                                 hc_integrator_name(set.integrator),
                                 hc_precision_name(set.precision), n) &&
              put_real(&b, p) && hc__textbuf_puts(&b, "\n") &&
              put_ratios(&b, "mass", sys->mass_mg, n, m) &&
              put_ratios(&b, "radius", sys->radius_mm, n, sys->radius_mm[0]) &&
              put_ratios(&b, "a", sys->a, n + 1, a_ref) &&
              hc__textbuf_puts(&b, "kicks:");
    for (int k = 0; k < spec->n_kicks && ok; k++)
        ok = hc__textbuf_printf(&b, " %d:", spec->kicks[k].grain) &&
             put_real(&b, spec->kicks[k].velocity_mm_us / v0);
    ok = ok && hc__textbuf_printf(&b, "\nsteps=%lld dt=", steps) &&
         put_real(&b, dt / T) && hc__textbuf_puts(&b, "t_end=") &&
         put_real(&b, spec->t_end_us / T) &&
         hc__textbuf_printf(
             &b, "\nstrides series=%lld series_an=%lld ke=%lld grains=%lld "
                 "grains_an=%lld late=%lld@%lld energies=%lld\nlate_fraction=",
             stride_of(plan.series_every_us, dt),
             stride_of(plan.series_analysis_every_us, dt),
             stride_of(plan.ke_density_every_us, dt),
             stride_of(listed ? plan.grains_every_us : 0, dt),
             stride_of(listed ? plan.grains_analysis_every_us : 0, dt),
             stride_of(plan.late_every_us, dt), late_first,
             stride_of(plan.energies_every_us, dt)) &&
         put_real(&b, plan.late_fraction) &&
         hc__textbuf_printf(&b, "late_stored=%d grains:", plan.late_stored ? 1 : 0);
    for (int g = 0; g < plan.n_grains && ok; g++)
        ok = hc__textbuf_printf(&b, " %d", plan.grains[g]);
    /* Options in units of T (Hz × µs × 10⁻⁶), each only when its analysis
     * is selected: an option nothing reads does not split a system.  The
     * DCT's smoothing is a fixed frequency (HC_DCT_SMOOTHING_HZ), so with
     * the DCT selected only specs of one time scale share a form. */
#define SEL(id) ((sel & HC_ANALYSIS_BIT(id)) != 0)
    ok = ok && hc__textbuf_printf(&b, "\nanalyses=%u", sel);
    if (SEL(HC_ANALYSIS_KE_FLUCTUATION))
        ok = ok && hc__textbuf_puts(&b, " ke_interval=") &&
             put_real(&b, o->ke_interval_us / T);
    if (SEL(HC_ANALYSIS_DCT))
        ok = ok && hc__textbuf_puts(&b, " dct_window=") &&
             put_real(&b, fmin(o->dct_window_us, spec->t_end_us) / T) &&
             hc__textbuf_puts(&b, "dct_cut=") &&
             put_real(&b, o->dct_cut_hz * 1e-6 * T) &&
             hc__textbuf_puts(&b, "dct_smoothing=") &&
             put_real(&b, HC_DCT_SMOOTHING_HZ * 1e-6 * T);
    if (SEL(HC_ANALYSIS_MAXWELL_BOLTZMANN))
        ok = ok && hc__textbuf_printf(&b, " bins=%d", o->histogram_bins);
    if (SEL(HC_ANALYSIS_WALL_REBOUND))
        ok = ok && hc__textbuf_puts(&b, " rebound=") &&
             put_real(&b, o->rebound_fraction);
#undef SEL
    ok = ok && hc__textbuf_puts(&b, "\n");
    /* An ensemble (issue 14): replica r of it is hc_spec_replica(spec, r),
     * whose extra velocity is r·eps times the largest kick (nudge) or
     * whose kicks are × (1 + r·eps) (scale) — relative, so eps is already a
     * pure number, and the largest kick and the middle grain are fixed by
     * the kick ratios and n above.  Two ensembles with this line equal are
     * therefore K replicas of one system each, replica by replica.  A
     * single run (K = 1) has no line: its text is the one it always had. */
    if (spec->ensemble.replicas > 1)
        ok = ok && hc__textbuf_printf(&b, "ensemble replicas=%d mode=%s eps=",
                                      spec->ensemble.replicas,
                                      spec->ensemble.mode == HC_REPLICA_SCALE
                                          ? "scale" : "nudge") &&
             put_real(&b, spec->ensemble.perturbation) &&
             hc__textbuf_puts(&b, "\n");
    hc_system_free(sys);
    size_t len = 0;
    char *text = ok ? hc__textbuf_take(&b, &len) : NULL;
    if (!text) {
        hc__textbuf_finish(&b);
        return undefined(out, "the canonical text does not fit in memory");
    }
    hc_sha256_hex_of(text, len, out->key);
    if (text_out)
        *text_out = text;
    else
        free(text);
    out->defined = true;
    return HC_OK;
}

int hc_canonical_of(const hc_spec *spec, hc_canonical *out, hc_error *err)
{
    return hc_canonical_text(spec, out, NULL, err);
}

void hc_canonical_factors_between(const hc_canonical_scales *from,
                                  const hc_canonical_scales *to,
                                  hc_canonical_factors *f)
{
    f->time = to->time_us / from->time_us;
    f->velocity = to->velocity_mm_us / from->velocity_mm_us;
    f->mass = to->mass_mg / from->mass_mg;
    f->length = f->time * f->velocity;
    f->energy = f->mass * f->velocity * f->velocity;
    f->force = f->mass * f->velocity / f->time;
    f->impulse = f->mass * f->velocity;
    f->frequency = 1.0 / f->time;
}

/* Does name end with suffix? */
static bool ends(const char *name, const char *suffix)
{
    size_t n = strlen(name), s = strlen(suffix);
    return n >= s && strcmp(name + n - s, suffix) == 0;
}

/* Names that are pure numbers: counts, ratios, fits' quality, flags
 * stored as numbers.  Prefix matches end in '*'. */
static const char *const k_pure[] = {
    "n", "steps", "tolerance", "max_rel_error", "final_rel_error",
    "guard_rel_error", "stiffest_contact_index", "points", "intervals",
    "kappa*", "sigma_k*", "ke_fraction*", "virial", "deviation", "r2",
    "n_eff", "ks_*", "excess_kurtosis*", "amplitude", "ke_ratio*", "bins",
    "grains", "samples", "snapshots", "grain_grain_*", "grain_wall_*",
    "fraction", "grain", "exponent*", "rms_log", "vmax_grain",
    "contacts_*", "wall_seconds", "analysis_seconds", "ns_per_grain_step",
    "index", "replica", "replicas", "k", "energy_max_rel_error",
};

bool hc_canonical_dimensionless(const char *name)
{
    for (size_t i = 0; i < sizeof k_pure / sizeof k_pure[0]; i++) {
        const char *p = k_pure[i];
        size_t len = strlen(p);
        if (p[len - 1] == '*' ? strncmp(name, p, len - 1) == 0
                              : strcmp(name, p) == 0)
            return true;
    }
    /* KE density columns g<i>_ke_fraction; relative errors */
    return ends(name, "_ke_fraction") || ends(name, "_rel_error");
}

double hc_canonical_factor_of(const char *name, const hc_canonical_factors *f,
                              bool *known)
{
    if (known)
        *known = true;
    if (!name)
        goto unknown;
    /* Longest suffixes first: "_mm_us" before "_us", "_sqrt_j" before "_j". */
    if (ends(name, "_per_sqrt_j"))
        return 1.0 / sqrt(f->energy);
    if (ends(name, "_sqrt_j"))
        return sqrt(f->energy);
    if (ends(name, "_mm4_us4") || strcmp(name, "power") == 0)
        return pow(f->velocity, 4);
    if (ends(name, "_mm2_us2"))
        return f->velocity * f->velocity;
    if (ends(name, "_mg_mm_us") || strcmp(name, "intercept") == 0 ||
        strcmp(name, "impulse_left") == 0 || strcmp(name, "impulse_right") == 0)
        return f->impulse;
    if (ends(name, "_mm_us"))
        return f->velocity;
    if (ends(name, "_mm1_5") || strcmp(name, "overlap_32_direct") == 0)
        return pow(f->length, 1.5);
    if (ends(name, "_j2"))
        return f->energy * f->energy;
    if (ends(name, "_j"))
        return f->energy;
    if (ends(name, "_kn") || strcmp(name, "force_left") == 0 ||
        strcmp(name, "force_right") == 0 || strncmp(name, "slope", 5) == 0 ||
        strncmp(name, "mean_force", 10) == 0 || strcmp(name, "peak_force") == 0)
        return f->force;
    if (ends(name, "_hz"))
        return f->frequency;
    if (ends(name, "_us"))
        return f->time;
    if (ends(name, "_mm"))
        return f->length;
    if (hc_canonical_dimensionless(name))
        return 1.0;
unknown:
    if (known)
        *known = false;
    return 1.0;
}
