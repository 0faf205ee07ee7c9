/* hertzchain — rescaling results.json and curves between two unit systems
 * of one canonical system (see derive_json.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Every number is one product value × factor (≤ ½ ulp of rounding on top of
 * the source's own); the factor comes from the unit its key carries, the
 * project's naming rule (README "Units"), so a new key with a unit suffix
 * is rescaled without a change here.  Integers (counts) are never scaled:
 * only keys with a unit are, and no count carries one.
 */
#include "json/derive_json.h"

#include <math.h>
#include <string.h>

#include "common/unconst.h"
#include "json/json_build.h"

json_t *hc_canonical_factors_to_json(const hc_canonical_factors *f)
{
    json_t *o = json_object();
    int ok = 1;
    hc__json_set(&ok, o, "time", json_real(f->time));
    hc__json_set(&ok, o, "velocity", json_real(f->velocity));
    hc__json_set(&ok, o, "mass", json_real(f->mass));
    hc__json_set(&ok, o, "length", json_real(f->length));
    hc__json_set(&ok, o, "energy", json_real(f->energy));
    hc__json_set(&ok, o, "force", json_real(f->force));
    hc__json_set(&ok, o, "impulse", json_real(f->impulse));
    hc__json_set(&ok, o, "frequency", json_real(f->frequency));
    return hc__json_built(o, ok);
}

/* Keys whose numbers are in their parent's unit. */
static bool statistic(const char *key)
{
    static const char *const k[] = {"mean", "stderr", "std", "median",
                                    "values", "value", "min", "max"};
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
        if (strcmp(key, k[i]) == 0)
            return true;
    return false;
}

/* The factor for the numbers under key (parent: the enclosing factor).
 * d_w and overlap_32 (wall_impulse) are set afterwards from the derived
 * job's own walls (fix_wall): copied here. */
static double factor_for(const char *key, double parent,
                         const hc_canonical_factors *f, bool *known)
{
    if (strcmp(key, "d_w") == 0 || strcmp(key, "overlap_32") == 0) {
        *known = true;
        return 1.0;
    }
    if (statistic(key)) {
        *known = true;
        return parent;
    }
    return hc_canonical_factor_of(key, f, known);
}

/* Deep copy of v with its numbers × factor (objects' members by their own
 * keys); NULL when out of memory. */
static json_t *scaled_in(const json_t *v, double factor, bool known,
                         bool unit_parent, const hc_canonical_factors *f,
                         size_t *unknown);

static json_t *scaled(const json_t *v, double factor, bool known,
                      const hc_canonical_factors *f, size_t *unknown)
{
    return scaled_in(v, factor, known, false, f, unknown);
}

/* unit_parent: v is the value of a key with a unit ("intervals_us"):
 * members without one of their own ("series") are in that unit. */
static json_t *scaled_in(const json_t *v, double factor, bool known,
                         bool unit_parent, const hc_canonical_factors *f,
                         size_t *unknown)
{
    if (json_is_real(v)) {
        if (!known && unknown)
            (*unknown)++;
        return json_real(json_real_value(v) * factor);
    }
    if (json_is_integer(v)) {
        /* An integer under a key with a unit (t_us = 0, an exact 1 µs):
         * a real like the others; counts stay integers. */
        if (known && factor != 1.0)
            return json_real((double)json_integer_value(v) * factor);
        if (!known && unknown)
            (*unknown)++;
        return json_deep_copy(v);
    }
    if (json_is_array(v)) {
        json_t *a = json_array();
        int ok = a != NULL;
        size_t i;
        const json_t *e;
        json_array_foreach(v, i, e)
            hc__json_append(&ok, a, scaled(e, factor, known, f, unknown));
        return hc__json_built(a, ok);
    }
    if (json_is_object(v)) {
        json_t *o = json_object();
        int ok = o != NULL;
        const char *k;
        const json_t *m;
        json_object_foreach((json_t *)hc__unconst(v), k, m) {
            bool kk;
            double fk = factor_for(k, factor, f, &kk);
            bool unit = kk && !statistic(k);
            if (!kk && unit_parent) {
                kk = true;
                fk = factor;
            } else if (!kk && (json_is_object(m) || json_is_array(m))) {
                /* An object under a key without a unit ("left",
                 * "erfc_fit") is a section: its members speak for
                 * themselves. */
                kk = true;
                fk = 1.0;
            }
            hc__json_set(&ok, o, k,
                         scaled_in(m, fk, kk, unit && json_is_object(m), f,
                                   unknown));
        }
        return hc__json_built(o, ok);
    }
    return json_deep_copy(v);   /* strings, booleans, null */
}

/* wall_impulse.{left,right}: the wall's own D_w and end-grain radius, and
 * overlap_32 = D_w F / √R from the rescaled force. */
static void fix_wall(json_t *w, const json_t *src_w, double d_to, double r_to,
                     const hc_canonical_factors *f)
{
    if (!json_is_object(w) || !json_is_object(src_w))
        return;
    double d_from = json_number_value(json_object_get(src_w, "d_w"));
    double r_from = json_number_value(json_object_get(src_w, "radius_mm"));
    if (json_is_number(json_object_get(src_w, "d_w")))
        json_object_set_new(w, "d_w", json_real(d_to));
    if (json_is_number(json_object_get(src_w, "radius_mm")))
        json_object_set_new(w, "radius_mm", json_real(r_to));
    const json_t *o = json_object_get(src_w, "overlap_32");
    if (json_is_number(o) && d_from > 0 && r_from > 0)
        json_object_set_new(w, "overlap_32",
                            json_real(json_number_value(o) * (d_to / d_from) *
                                      f->force * sqrt(r_from / r_to)));
}

json_t *hc_results_rescale(const json_t *src, const hc_canonical_factors *f,
                           const hc_spec *to_spec, const hc_system *to_sys,
                           size_t *unknown)
{
    if (unknown)
        *unknown = 0;
    if (!json_is_object(src) || !f || !to_spec || !to_sys)
        return NULL;
    size_t unk = 0;
    json_t *out = scaled(src, 1.0, true, f, &unk);
    if (!out)
        return NULL;
    const json_t *swi = json_object_get(src, "wall_impulse");
    json_t *wi = json_object_get(out, "wall_impulse");
    if (json_is_object(swi) && json_is_object(wi)) {
        int n = to_sys->n;
        fix_wall(json_object_get(wi, "left"), json_object_get(swi, "left"),
                 to_sys->d[0], to_sys->radius_mm[0], f);
        fix_wall(json_object_get(wi, "right"), json_object_get(swi, "right"),
                 to_sys->d[n], to_sys->radius_mm[n - 1], f);
    }
    int ok = 1;
    hc__json_set(&ok, out, "name", json_string(to_spec->name));
    hc__json_set(&ok, out, "derived", hc_canonical_factors_to_json(f));
    if (!ok) {
        json_decref(out);
        return NULL;
    }
    if (unknown)
        *unknown = unk;
    return out;
}

json_t *hc_curve_rescale(const json_t *curve, const hc_canonical_factors *f,
                         size_t *unknown)
{
    if (unknown)
        *unknown = 0;
    const json_t *cols = json_object_get(curve, "columns");
    const json_t *data = json_object_get(curve, "data");
    if (!json_is_array(cols) || !json_is_array(data) ||
        json_array_size(cols) != json_array_size(data))
        return NULL;
    json_t *out = json_deep_copy(curve);
    json_t *nd = json_array();
    int ok = out && nd;
    for (size_t c = 0; c < json_array_size(cols); c++) {
        const char *name = json_string_value(json_array_get(cols, c));
        bool known;
        double fc = hc_canonical_factor_of(name, f, &known);
        if (!known && unknown)
            (*unknown)++;
        hc__json_append(&ok, nd, scaled(json_array_get(data, c), fc, true, f, NULL));
    }
    hc__json_set(&ok, out, "data", nd);
    return hc__json_built(out, ok);
}
