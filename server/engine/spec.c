/* hertzchain — defaults and physical range checks of the v1 job spec.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "hertzchain/spec.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const analysis_names[HC_ANALYSIS_COUNT] = {
#define HC__ANAME(name, bit, key, description, needs) [bit] = key,
    HC_ANALYSIS_TABLE(HC__ANAME)
#undef HC__ANAME
};

static const char *const analysis_descriptions[HC_ANALYSIS_COUNT] = {
#define HC__ADESC(name, bit, key, description, needs) [bit] = description,
    HC_ANALYSIS_TABLE(HC__ADESC)
#undef HC__ADESC
};

static const char *const analysis_needs[HC_ANALYSIS_COUNT] = {
#define HC__ANEEDS(name, bit, key, description, needs) [bit] = needs,
    HC_ANALYSIS_TABLE(HC__ANEEDS)
#undef HC__ANEEDS
};

const char *hc_analysis_name(int id)
{
    if (id < 0 || id >= HC_ANALYSIS_COUNT)
        return NULL;
    return analysis_names[id];
}

const char *hc_analysis_description(int id)
{
    if (id < 0 || id >= HC_ANALYSIS_COUNT)
        return NULL;
    return analysis_descriptions[id];
}

const char *hc_analysis_needs(int id)
{
    if (id < 0 || id >= HC_ANALYSIS_COUNT)
        return NULL;
    return analysis_needs[id];
}

int hc_analysis_from_name(const char *name)
{
    if (!name)
        return -1;
    for (int i = 0; i < HC_ANALYSIS_COUNT; i++)
        if (strcmp(analysis_names[i], name) == 0)
            return i;
    return -1;
}

static const struct {
    const char *key, *description;
    int order, forces;
} integrators[HC_INTEGRATOR_COUNT] = {
#define HC__IROW(name, id, k, o, nf, d) [id] = {k, d, o, nf},
    HC_INTEGRATOR_TABLE(HC__IROW)
#undef HC__IROW
};

static const struct {
    const char *key, *description;
} precisions[HC_PRECISION_COUNT] = {
#define HC__PROW(name, id, k, d) [id] = {k, d},
    HC_PRECISION_TABLE(HC__PROW)
#undef HC__PROW
};

const char *hc_integrator_name(int id)
{
    if (id == HC_CHOICE_AUTO)
        return "auto";
    return id >= 0 && id < HC_INTEGRATOR_COUNT ? integrators[id].key : NULL;
}

const char *hc_integrator_description(int id)
{
    return id >= 0 && id < HC_INTEGRATOR_COUNT ? integrators[id].description
                                               : NULL;
}

int hc_integrator_order(int id)
{
    return id >= 0 && id < HC_INTEGRATOR_COUNT ? integrators[id].order : 0;
}

int hc_integrator_force_evaluations(int id)
{
    return id >= 0 && id < HC_INTEGRATOR_COUNT ? integrators[id].forces : 0;
}

int hc_integrator_from_name(const char *name)
{
    if (!name)
        return -2;
    if (strcmp(name, "auto") == 0)
        return HC_CHOICE_AUTO;
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++)
        if (strcmp(integrators[i].key, name) == 0)
            return i;
    return -2;
}

const char *hc_precision_name(int id)
{
    if (id == HC_CHOICE_AUTO)
        return "auto";
    return id >= 0 && id < HC_PRECISION_COUNT ? precisions[id].key : NULL;
}

const char *hc_precision_description(int id)
{
    return id >= 0 && id < HC_PRECISION_COUNT ? precisions[id].description
                                              : NULL;
}

int hc_precision_from_name(const char *name)
{
    if (!name)
        return -2;
    if (strcmp(name, "auto") == 0)
        return HC_CHOICE_AUTO;
    for (int i = 0; i < HC_PRECISION_COUNT; i++)
        if (strcmp(precisions[i].key, name) == 0)
            return i;
    return -2;
}

void hc_spec_init(hc_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->n = 38;
    spec->radius_mm = 6.0;
    spec->material = *hc_material_find("stainless_steel");
    spec->left.kind = HC_WALL_MATERIAL;
    spec->left.material = spec->material;
    spec->right = spec->left;
    spec->n_kicks = 1;
    spec->kicks[0].grain = 1;
    spec->kicks[0].velocity_mm_us = HC_PAPER_V0_MM_US;
    spec->contact_exponent = 2.5;
    spec->t_end_us = 0;
    spec->dt_us = 0;
    spec->tolerance = HC_DEFAULT_TOLERANCE;
    spec->integrator = HC_INTEGRATOR_VERLET;
    spec->precision = HC_PRECISION_DOUBLE;
    spec->record.every_us = 1.0;
    spec->record.ke_density_every_us = 0;
    spec->record.grain_velocities_every_us = 0; /* 0: same as every_us */
    spec->record.late_fraction = 0.1;
    spec->analyses_given = false;
    spec->analyses = 0;
    spec->analysis_options.ke_interval_us = 100.0;
    spec->analysis_options.dct_window_us = 100000.0;
    spec->analysis_options.dct_cut_hz = 200.0;
    spec->analysis_options.histogram_bins = 60;
    spec->analysis_options.rebound_fraction = 0.1;
    spec->analysis_options.sample_every_us = 1.0; /* HC_ANALYSIS_RATE_US */
    spec->cache = true;
    spec->ensemble.replicas = 1;
    spec->ensemble.perturbation = HC_ENSEMBLE_DEFAULT_PERTURBATION;
    spec->ensemble.mode = HC_REPLICA_NUDGE;
}

int hc_spec_replica(const hc_spec *base, hc_replica_mode mode, int r,
                    double eps, hc_spec *out, hc_error *err)
{
    if (r < 0 || r >= HC_ENSEMBLE_MAX_REPLICAS)
        return hc_error_set(err, HC_EINVAL, "/ensemble/replicas",
                            "/ensemble/replicas: replica %d is outside 0 … %d",
                            r, HC_ENSEMBLE_MAX_REPLICAS - 1);
    if (out != base)
        *out = *base;
    out->ensemble.replicas = 1;
    if (r == 0)
        return HC_OK;
    double factor = mode == HC_REPLICA_SCALE ? 1.0 + (double)r * eps : 1.0;
    int middle = (out->n + 1) / 2;
    double v_ref = 0.0;
    int at_middle = -1;
    for (int i = 0; i < out->n_kicks; i++) {
        if (fabs(out->kicks[i].velocity_mm_us) > v_ref)
            v_ref = fabs(out->kicks[i].velocity_mm_us);
        if (out->kicks[i].grain == middle)
            at_middle = i;
    }
    double nudge = mode == HC_REPLICA_NUDGE ? (double)r * eps * v_ref : 0.0;
    if (nudge != 0.0 && at_middle < 0 && out->n_kicks >= HC_MAX_KICKS)
        return hc_error_set(err, HC_EINVAL, "/ensemble/replicas",
                            "/ensemble/replicas: the spec has %d kicks; a "
                            "nudged replica needs one more at grain %d (at "
                            "most %d)",
                            out->n_kicks, middle, HC_MAX_KICKS);
    for (int i = 0; i < out->n_kicks; i++) {
        out->kicks[i].velocity_mm_us *= factor;
        if (i == at_middle)
            out->kicks[i].velocity_mm_us += nudge;
    }
    if (nudge != 0.0 && at_middle < 0) {
        out->kicks[out->n_kicks].grain = middle;
        out->kicks[out->n_kicks].velocity_mm_us = nudge;
        out->n_kicks++;
    }
    return HC_OK;
}

/* A positive finite number, the common case of every range check. */
static int positive(double x)
{
    return isfinite(x) && x > 0;
}

static int check_material(const hc_material *m, const char *path,
                          hc_error *err)
{
    char f[HC_ERROR_FIELD_MAX];
    if (!positive(m->youngs_modulus_gpa) || m->youngs_modulus_gpa > 1e5) {
        snprintf(f, sizeof f, "%s/youngs_modulus_gpa", path);
        return hc_error_set(err, HC_EINVAL, f,
                            "%s: %g is not a Young's modulus in (0, 1e5] GPa",
                            f, m->youngs_modulus_gpa);
    }
    if (!isfinite(m->poisson_ratio) || m->poisson_ratio <= -1.0 ||
        m->poisson_ratio > 0.5) {
        snprintf(f, sizeof f, "%s/poisson_ratio", path);
        return hc_error_set(err, HC_EINVAL, f,
                            "%s: %g is outside (-1, 0.5]", f,
                            m->poisson_ratio);
    }
    if (!positive(m->density_mg_mm3) || m->density_mg_mm3 > 1e3) {
        snprintf(f, sizeof f, "%s/density_mg_mm3", path);
        return hc_error_set(err, HC_EINVAL, f,
                            "%s: %g is not a density in (0, 1000] mg/mm^3", f,
                            m->density_mg_mm3);
    }
    return HC_OK;
}

static int check_wall(const hc_wall *w, const char *path, hc_error *err)
{
    char f[HC_ERROR_FIELD_MAX];
    switch (w->kind) {
    case HC_WALL_ABSENT:
        return HC_OK;
    case HC_WALL_MATERIAL:
        snprintf(f, sizeof f, "%s/material", path);
        return check_material(&w->material, f, err);
    case HC_WALL_PREFACTOR:
        if (!positive(w->d_prefactor) || w->d_prefactor > 1e12) {
            snprintf(f, sizeof f, "%s/d_prefactor", path);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: %g is not a prefactor D_w in (0, 1e12] "
                                "mm us^2/mg",
                                f, w->d_prefactor);
        }
        return HC_OK;
    }
    return hc_error_set(err, HC_EINVAL, path, "%s: unknown wall kind", path);
}

int hc_spec_check(const hc_spec *s, hc_error *err)
{
    char f[HC_ERROR_FIELD_MAX];
    int rc;

    if (s->n < 1 || s->n > HC_MAX_GRAINS)
        return hc_error_set(err, HC_EINVAL, "/chain/n",
                            "/chain/n: %d is outside 1 … %d", s->n,
                            HC_MAX_GRAINS);
    if (!positive(s->radius_mm) || s->radius_mm > 1e4)
        return hc_error_set(err, HC_EINVAL, "/chain/radius_mm",
                            "/chain/radius_mm: %g is not a radius in (0, 1e4] mm",
                            s->radius_mm);
    if ((rc = check_material(&s->material, "/chain/material", err)))
        return rc;
    if (s->n_segments < 0 || s->n_segments > HC_MAX_SEGMENTS)
        return hc_error_set(err, HC_EINVAL, "/chain/segments",
                            "/chain/segments: at most %d segments",
                            HC_MAX_SEGMENTS);
    for (int i = 0; i < s->n_segments; i++) {
        const hc_segment *g = &s->segments[i];
        if (g->first < 1 || g->first > s->n) {
            snprintf(f, sizeof f, "/chain/segments/%d/first", i);
            return hc_error_set(err, HC_EINVAL, f, "%s: %d is %s n = %d", f,
                                g->first, g->first < 1 ? "below 1, not within" : "beyond",
                                s->n);
        }
        if (g->last < g->first || g->last > s->n) {
            snprintf(f, sizeof f, "/chain/segments/%d/last", i);
            if (g->last > s->n)
                return hc_error_set(err, HC_EINVAL, f,
                                    "%s: %d is beyond n = %d", f, g->last,
                                    s->n);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: %d is before first = %d", f, g->last,
                                g->first);
        }
        if (g->has_radius && (!positive(g->radius_mm) || g->radius_mm > 1e4)) {
            snprintf(f, sizeof f, "/chain/segments/%d/radius_mm", i);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: %g is not a radius in (0, 1e4] mm", f,
                                g->radius_mm);
        }
        if (g->has_material) {
            snprintf(f, sizeof f, "/chain/segments/%d/material", i);
            if ((rc = check_material(&g->material, f, err)))
                return rc;
        }
    }
    if ((rc = check_wall(&s->left, "/walls/left", err)) ||
        (rc = check_wall(&s->right, "/walls/right", err)))
        return rc;

    if (s->n_kicks < 1 || s->n_kicks > HC_MAX_KICKS)
        return hc_error_set(err, HC_EINVAL, "/kicks",
                            "/kicks: give between 1 and %d kicks",
                            HC_MAX_KICKS);
    double energy_scale = 0;
    for (int i = 0; i < s->n_kicks; i++) {
        const hc_kick *k = &s->kicks[i];
        if (k->grain < 1 || k->grain > s->n) {
            snprintf(f, sizeof f, "/kicks/%d/grain", i);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: grain %d does not exist (grains are 1 … %d)",
                                f, k->grain, s->n);
        }
        for (int j = 0; j < i; j++)
            if (s->kicks[j].grain == k->grain) {
                snprintf(f, sizeof f, "/kicks/%d/grain", i);
                return hc_error_set(err, HC_EINVAL, f,
                                    "%s: grain %d is already kicked by "
                                    "/kicks/%d",
                                    f, k->grain, j);
            }
        if (!isfinite(k->velocity_mm_us) || fabs(k->velocity_mm_us) > 10.0) {
            snprintf(f, sizeof f, "/kicks/%d/velocity_mm_us", i);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: %g is not a speed in [-10, 10] mm/us "
                                "(10 km/s)",
                                f, k->velocity_mm_us);
        }
        energy_scale += fabs(k->velocity_mm_us);
    }
    if (!(energy_scale > 0))
        return hc_error_set(err, HC_EINVAL, "/kicks",
                            "/kicks: every kick is zero, the chain would have "
                            "no energy");

    if (!isfinite(s->contact_exponent) || s->contact_exponent <= 1.0 ||
        s->contact_exponent > 10.0)
        return hc_error_set(err, HC_EINVAL, "/contact_exponent",
                            "/contact_exponent: %g is outside (1, 10] (5/2 "
                            "for spheres)",
                            s->contact_exponent);
    if (!positive(s->t_end_us) || s->t_end_us > 1e10)
        return hc_error_set(err, HC_EINVAL, "/t_end_us",
                            "/t_end_us: %g is not a duration in (0, 1e10] us",
                            s->t_end_us);
    if (s->dt_us != 0) {
        if (!positive(s->dt_us) || s->dt_us > s->t_end_us)
            return hc_error_set(err, HC_EINVAL, "/dt_us",
                                "/dt_us: %g is not a step in (0, t_end_us = %g] us",
                                s->dt_us, s->t_end_us);
        if (s->t_end_us / s->dt_us > 1e14)
            return hc_error_set(err, HC_EINVAL, "/dt_us",
                                "/dt_us: %g gives more than 1e14 steps",
                                s->dt_us);
    } else if (!positive(s->tolerance) || s->tolerance > 0.1 ||
               s->tolerance < 1e-15) {
        return hc_error_set(err, HC_EINVAL, "/tolerance",
                            "/tolerance: %g is outside [1e-15, 0.1]",
                            s->tolerance);
    }

    if (s->integrator != HC_CHOICE_AUTO &&
        (s->integrator < 0 || s->integrator >= HC_INTEGRATOR_COUNT))
        return hc_error_set(err, HC_EINVAL, "/integrator",
                            "/integrator: %d is not an integrator",
                            s->integrator);
    if (s->precision != HC_CHOICE_AUTO &&
        (s->precision < 0 || s->precision >= HC_PRECISION_COUNT))
        return hc_error_set(err, HC_EINVAL, "/precision",
                            "/precision: %d is not a precision", s->precision);
    /* The rule chooses against a tolerance; a fixed step has none. */
    if (s->dt_us != 0 && s->integrator == HC_CHOICE_AUTO)
        return hc_error_set(err, HC_EINVAL, "/integrator",
                            "/integrator: \"auto\" is chosen for a tolerance; "
                            "give tolerance instead of dt_us, or name the "
                            "integrator");
    if (s->dt_us != 0 && s->precision == HC_CHOICE_AUTO)
        return hc_error_set(err, HC_EINVAL, "/precision",
                            "/precision: \"auto\" is chosen for a tolerance; "
                            "give tolerance instead of dt_us, or name the "
                            "precision");

    const hc_record *r = &s->record;
    if (!positive(r->every_us))
        return hc_error_set(err, HC_EINVAL, "/record/every_us",
                            "/record/every_us: %g is not an interval > 0 us",
                            r->every_us);
    if (!isfinite(r->ke_density_every_us) || r->ke_density_every_us < 0)
        return hc_error_set(err, HC_EINVAL, "/record/ke_density_every_us",
                            "/record/ke_density_every_us: %g is not an "
                            "interval >= 0 us (0 = off)",
                            r->ke_density_every_us);
    if (!isfinite(r->grain_velocities_every_us) ||
        r->grain_velocities_every_us < 0)
        return hc_error_set(err, HC_EINVAL,
                            "/record/grain_velocities_every_us",
                            "/record/grain_velocities_every_us: %g is not an "
                            "interval >= 0 us",
                            r->grain_velocities_every_us);
    if (r->n_grain_velocities < 0 ||
        r->n_grain_velocities > HC_MAX_LISTED_GRAINS)
        return hc_error_set(err, HC_EINVAL, "/record/grain_velocities",
                            "/record/grain_velocities: at most %d grains",
                            HC_MAX_LISTED_GRAINS);
    for (int i = 0; i < r->n_grain_velocities; i++) {
        int g = r->grain_velocities[i];
        if (g < 1 || g > s->n) {
            snprintf(f, sizeof f, "/record/grain_velocities/%d", i);
            return hc_error_set(err, HC_EINVAL, f,
                                "%s: grain %d does not exist (grains are 1 … %d)",
                                f, g, s->n);
        }
        for (int j = 0; j < i; j++)
            if (r->grain_velocities[j] == g) {
                snprintf(f, sizeof f, "/record/grain_velocities/%d", i);
                return hc_error_set(err, HC_EINVAL, f,
                                    "%s: grain %d is listed twice", f, g);
            }
    }
    if (!isfinite(r->late_fraction) || r->late_fraction <= 0 ||
        r->late_fraction > 1)
        return hc_error_set(err, HC_EINVAL, "/record/late_fraction",
                            "/record/late_fraction: %g is outside (0, 1]",
                            r->late_fraction);

    const hc_ensemble *en = &s->ensemble;
    if (en->replicas < 1 || en->replicas > HC_ENSEMBLE_MAX_REPLICAS)
        return hc_error_set(err, HC_EINVAL, "/ensemble/replicas",
                            "/ensemble/replicas: %d is outside 1 … %d (the "
                            "limit of replicas per job)",
                            en->replicas, HC_ENSEMBLE_MAX_REPLICAS);
    if (!isfinite(en->perturbation) || en->perturbation < 0 ||
        en->perturbation > HC_ENSEMBLE_MAX_PERTURBATION)
        return hc_error_set(err, HC_EINVAL, "/ensemble/perturbation",
                            "/ensemble/perturbation: %g is outside (0, %g] "
                            "(replica r nudges by r x eps x the largest kick)",
                            en->perturbation, HC_ENSEMBLE_MAX_PERTURBATION);
    if (en->replicas > 1 && en->perturbation == 0)
        return hc_error_set(err, HC_EINVAL, "/ensemble/perturbation",
                            "/ensemble/perturbation: must be > 0 when "
                            "replicas > 1, or every replica is the same run");
    if (en->mode != HC_REPLICA_NUDGE && en->mode != HC_REPLICA_SCALE)
        return hc_error_set(err, HC_EINVAL, "/ensemble/mode",
                            "/ensemble/mode: unknown replica mode %d",
                            (int)en->mode);
    /* The last replica's nudge must fit the kick table. */
    if (en->replicas > 1 && en->mode == HC_REPLICA_NUDGE &&
        s->n_kicks >= HC_MAX_KICKS) {
        bool middle = false;
        for (int i = 0; i < s->n_kicks; i++)
            middle |= s->kicks[i].grain == (s->n + 1) / 2;
        if (!middle)
            return hc_error_set(err, HC_EINVAL, "/ensemble/replicas",
                                "/ensemble/replicas: the spec has %d kicks; "
                                "nudged replicas need one more at grain %d "
                                "(at most %d)",
                                s->n_kicks, (s->n + 1) / 2, HC_MAX_KICKS);
    }

    if (s->analyses >= HC_ANALYSIS_BIT(HC_ANALYSIS_COUNT))
        return hc_error_set(err, HC_EINVAL, "/analyses",
                            "/analyses: unknown analysis bit");
    const hc_analysis_options *o = &s->analysis_options;
    if (!positive(o->ke_interval_us))
        return hc_error_set(err, HC_EINVAL, "/analysis_options/ke_interval_us",
                            "/analysis_options/ke_interval_us: %g is not an "
                            "interval > 0 us",
                            o->ke_interval_us);
    if (!positive(o->dct_window_us))
        return hc_error_set(err, HC_EINVAL, "/analysis_options/dct_window_us",
                            "/analysis_options/dct_window_us: %g is not a "
                            "window > 0 us",
                            o->dct_window_us);
    if (!isfinite(o->dct_cut_hz) || o->dct_cut_hz < 0)
        return hc_error_set(err, HC_EINVAL, "/analysis_options/dct_cut_hz",
                            "/analysis_options/dct_cut_hz: %g is not a "
                            "frequency >= 0 Hz",
                            o->dct_cut_hz);
    if (o->histogram_bins < 5 || o->histogram_bins > 10000)
        return hc_error_set(err, HC_EINVAL, "/analysis_options/histogram_bins",
                            "/analysis_options/histogram_bins: %d is outside "
                            "5 … 10000",
                            o->histogram_bins);
    if (!positive(o->sample_every_us) || o->sample_every_us > 1e6)
        return hc_error_set(err, HC_EINVAL, "/analysis_options/sample_every_us",
                            "/analysis_options/sample_every_us: %g is not an "
                            "interval in (0, 1e6] us",
                            o->sample_every_us);
    if (!isfinite(o->rebound_fraction) || o->rebound_fraction <= 0 ||
        o->rebound_fraction >= 1)
        return hc_error_set(err, HC_EINVAL,
                            "/analysis_options/rebound_fraction",
                            "/analysis_options/rebound_fraction: %g is "
                            "outside (0, 1)",
                            o->rebound_fraction);
    return HC_OK;
}

/* The last segment that covers grain i, or NULL. */
static const hc_segment *segment_of(const hc_spec *s, int i, int want_radius)
{
    /* An unchecked spec may carry any count: never read past segments[]. */
    int count = s->n_segments < 0               ? 0
                : s->n_segments > HC_MAX_SEGMENTS ? HC_MAX_SEGMENTS
                                                  : s->n_segments;
    for (int k = count - 1; k >= 0; k--) {
        const hc_segment *g = &s->segments[k];
        if (i >= g->first && i <= g->last &&
            (want_radius ? g->has_radius : g->has_material))
            return g;
    }
    return NULL;
}

double hc_spec_grain_radius(const hc_spec *s, int i)
{
    const hc_segment *g = segment_of(s, i, 1);
    return g ? g->radius_mm : s->radius_mm;
}

const hc_material *hc_spec_grain_material(const hc_spec *s, int i)
{
    const hc_segment *g = segment_of(s, i, 0);
    return g ? &g->material : &s->material;
}
