/* hertzchain — the v1 job spec as JSON: strict parsing, the canonical
 * form and its hash.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Parsing is in two passes: this file checks structure and types (unknown
 * fields, wrong types, integers that are not integers, list lengths, the
 * rules that only make sense on the JSON form such as "dt_us together with
 * tolerance" or a wall with two kinds) and fills the struct; then
 * hc_spec_check applies the physical ranges the engine relies on.  Every
 * error names the JSON pointer of the field at fault, and the message
 * starts with it.
 */
#include "json/spec_json.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/sha256.h"
#include "common/unconst.h"
#include "json/json_build.h"

#define PATH_MAX_LEN HC_ERROR_FIELD_MAX

/* Fill err with HC_EINVAL at path; the message is "<path>: <text>" (or
 * "(root): <text>" for the whole document).  Returns HC_EINVAL. */
static int fail(hc_error *err, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static int fail(hc_error *err, const char *path, const char *fmt, ...)
{
    char text[HC_ERROR_MESSAGE_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    return hc_error_set(err, HC_EINVAL, path, "%s: %s",
                        path[0] ? path : "(root)", text);
}

/* path/key as a JSON pointer (RFC 6901: '~' -> "~0", '/' -> "~1"),
 * truncated to the buffer. */
static void child_key(char out[PATH_MAX_LEN], const char *parent,
                      const char *key)
{
    size_t n = (size_t)snprintf(out, PATH_MAX_LEN, "%s/", parent);
    for (const char *k = key; *k && n + 3 < PATH_MAX_LEN; k++) {
        if (*k == '~') {
            out[n++] = '~';
            out[n++] = '0';
        } else if (*k == '/') {
            out[n++] = '~';
            out[n++] = '1';
        } else {
            out[n++] = *k;
        }
    }
    out[n < PATH_MAX_LEN ? n : PATH_MAX_LEN - 1] = '\0';
}

/* path/index as a JSON pointer. */
static void child_index(char out[PATH_MAX_LEN], const char *parent, size_t i)
{
    snprintf(out, PATH_MAX_LEN, "%s/%zu", parent, i);
}

/* A JSON type as a user would call it. */
static const char *type_name(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "an array";
    case JSON_STRING: return "a string";
    case JSON_INTEGER:
    case JSON_REAL: return "a number";
    case JSON_TRUE:
    case JSON_FALSE: return "a boolean";
    case JSON_NULL: return "null";
    }
    return "an unknown value";
}

/* The same without the article, for "expected X, got Y" messages. */
static const char *got_name(const json_t *v)
{
    const char *t = type_name(v);
    if (strncmp(t, "an ", 3) == 0)
        return t + 3;
    if (strncmp(t, "a ", 2) == 0)
        return t + 2;
    return t;
}

/* Fail unless v is an object whose keys are all in allowed (NULL-ended);
 * the message of an unknown key lists the allowed ones. */
static int check_object(const json_t *v, const char *path,
                        const char *const *allowed, hc_error *err)
{
    if (!json_is_object(v))
        return fail(err, path, "expected an object, got %s", got_name(v));
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)hc__unconst(v), key, value) {
        bool known = false;
        for (size_t i = 0; allowed[i]; i++)
            if (strcmp(key, allowed[i]) == 0)
                known = true;
        if (!known) {
            char p[PATH_MAX_LEN], list[256];
            size_t n = 0;
            list[0] = '\0';
            for (size_t i = 0; allowed[i] && n < sizeof list; i++)
                n += (size_t)snprintf(list + n, sizeof list - n, "%s%s",
                                      i ? ", " : "", allowed[i]);
            child_key(p, path, key);
            return fail(err, p, "unknown field (known fields here: %s)",
                        list);
        }
    }
    return HC_OK;
}

/* Read a number; values too large for a double cannot occur (jansson
 * rejects them), integers are converted exactly up to 2^53. */
static int read_number(const json_t *v, const char *path, double *out,
                       hc_error *err)
{
    if (!json_is_number(v))
        return fail(err, path, "expected a number, got %s", got_name(v));
    *out = json_number_value(v);
    if (!isfinite(*out))
        return fail(err, path, "must be a finite number");
    return HC_OK;
}

/* Read an integer that fits an int.  A real with an integral value (38.0)
 * is accepted: JSON does not distinguish them and "1.0 vs 1" must mean the
 * same spec. */
static int read_int(const json_t *v, const char *path, int *out,
                    hc_error *err)
{
    if (json_is_integer(v)) {
        json_int_t i = json_integer_value(v);
        if (i < INT_MIN || i > INT_MAX)
            return fail(err, path, "%" JSON_INTEGER_FORMAT " is out of range",
                        i);
        *out = (int)i;
        return HC_OK;
    }
    if (json_is_real(v)) {
        double d = json_real_value(v);
        if (d != floor(d))
            return fail(err, path, "expected an integer, got %.17g", d);
        if (d < (double)INT_MIN || d > (double)INT_MAX)
            return fail(err, path, "%.17g is out of range", d);
        *out = (int)d;
        return HC_OK;
    }
    return fail(err, path, "expected an integer, got %s", got_name(v));
}

/* Read a JSON boolean (no 0/1 or "true" strings). */
static int read_bool(const json_t *v, const char *path, bool *out,
                     hc_error *err)
{
    if (!json_is_boolean(v))
        return fail(err, path, "expected a boolean, got %s", got_name(v));
    *out = json_is_true(v);
    return HC_OK;
}

/* The optional member key of obj, or NULL when missing; *given (may be
 * NULL) says whether it was there, and p receives its path for messages. */
static const json_t *opt_member(const json_t *obj, const char *path,
                                const char *key, bool *given,
                                char p[PATH_MAX_LEN])
{
    const json_t *v = json_object_get(obj, key);
    if (given)
        *given = v != NULL;
    if (v)
        child_key(p, path, key);
    return v;
}

/* Optional members: each returns HC_OK and leaves *out alone when the key
 * is missing; *given (may be NULL) says whether it was there. */
static int opt_number(const json_t *obj, const char *path, const char *key,
                      double *out, bool *given, hc_error *err)
{
    char p[PATH_MAX_LEN];
    const json_t *v = opt_member(obj, path, key, given, p);
    return v ? read_number(v, p, out, err) : HC_OK;
}

/* Optional integer member, as read_int. */
static int opt_int(const json_t *obj, const char *path, const char *key,
                   int *out, bool *given, hc_error *err)
{
    char p[PATH_MAX_LEN];
    const json_t *v = opt_member(obj, path, key, given, p);
    return v ? read_int(v, p, out, err) : HC_OK;
}

/* Optional boolean member; *out keeps its default when missing. */
static int opt_bool(const json_t *obj, const char *path, const char *key,
                    bool *out, hc_error *err)
{
    char p[PATH_MAX_LEN];
    const json_t *v = opt_member(obj, path, key, NULL, p);
    return v ? read_bool(v, p, out, err) : HC_OK;
}

/* Fail when a required key is missing. */
static int require(const json_t *obj, const char *path, const char *key,
                   hc_error *err)
{
    if (json_object_get(obj, key))
        return HC_OK;
    char p[PATH_MAX_LEN];
    child_key(p, path, key);
    return fail(err, p, "is required");
}

/* The table's names, comma-separated, for "unknown material" messages. */
static void material_names(char *buf, size_t len)
{
    size_t count = 0, n = 0;
    const hc_material *t = hc_material_table(&count);
    buf[0] = '\0';
    for (size_t i = 0; i < count && n < len; i++)
        n += (size_t)snprintf(buf + n, len - n, "%s%s", i ? ", " : "",
                              t[i].name);
}

/* A material: a table name, or {youngs_modulus_gpa, poisson_ratio,
 * density_mg_mm3} (all three required; the ranges are hc_spec_check's). */
static int parse_material(const json_t *v, const char *path, hc_material *out,
                          hc_error *err)
{
    if (json_is_string(v)) {
        const hc_material *m = hc_material_find(json_string_value(v));
        if (!m) {
            char names[400];
            material_names(names, sizeof names);
            return fail(err, path, "unknown material \"%.40s\"; valid names: %s",
                        json_string_value(v), names);
        }
        *out = *m;
        return HC_OK;
    }
    if (!json_is_object(v))
        return fail(err, path,
                    "expected a material name or an object, got %s",
                    got_name(v));
    static const char *const keys[] = {"youngs_modulus_gpa", "poisson_ratio",
                                       "density_mg_mm3", NULL};
    int rc = check_object(v, path, keys, err);
    for (size_t i = 0; rc == HC_OK && keys[i]; i++)
        rc = require(v, path, keys[i], err);
    if (rc != HC_OK)
        return rc;
    hc_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "custom");
    if ((rc = opt_number(v, path, "youngs_modulus_gpa", &m.youngs_modulus_gpa,
                         NULL, err)) ||
        (rc = opt_number(v, path, "poisson_ratio", &m.poisson_ratio, NULL,
                         err)) ||
        (rc = opt_number(v, path, "density_mg_mm3", &m.density_mg_mm3, NULL,
                         err)))
        return rc;
    *out = m;
    return HC_OK;
}

/* One segment {first, last (required), radius_mm, material}; the range
 * checks against n are hc_spec_check's. */
static int parse_segment(const json_t *v, const char *path, hc_segment *seg,
                         hc_error *err)
{
    static const char *const keys[] = {"first", "last", "radius_mm",
                                       "material", NULL};
    int rc = check_object(v, path, keys, err);
    if (rc || (rc = require(v, path, "first", err)) ||
        (rc = require(v, path, "last", err)))
        return rc;
    memset(seg, 0, sizeof *seg);
    if ((rc = opt_int(v, path, "first", &seg->first, NULL, err)) ||
        (rc = opt_int(v, path, "last", &seg->last, NULL, err)) ||
        (rc = opt_number(v, path, "radius_mm", &seg->radius_mm,
                         &seg->has_radius, err)))
        return rc;
    const json_t *m = json_object_get(v, "material");
    if (m) {
        char p[PATH_MAX_LEN];
        child_key(p, path, "material");
        if ((rc = parse_material(m, p, &seg->material, err)))
            return rc;
        seg->has_material = true;
    }
    return HC_OK;
}

/* "chain": n (required), radius_mm, material, segments. */
static int parse_chain(const json_t *v, hc_spec *s, hc_error *err)
{
    const char *path = "/chain";
    static const char *const keys[] = {"n", "radius_mm", "material",
                                       "segments", NULL};
    int rc = check_object(v, path, keys, err);
    if (rc || (rc = require(v, path, "n", err)) ||
        (rc = opt_int(v, path, "n", &s->n, NULL, err)) ||
        (rc = opt_number(v, path, "radius_mm", &s->radius_mm, NULL, err)))
        return rc;
    const json_t *m = json_object_get(v, "material");
    if (m && (rc = parse_material(m, "/chain/material", &s->material, err)))
        return rc;
    const json_t *segs = json_object_get(v, "segments");
    if (!segs)
        return HC_OK;
    if (!json_is_array(segs))
        return fail(err, "/chain/segments", "expected an array, got %s",
                    got_name(segs));
    if (json_array_size(segs) > HC_MAX_SEGMENTS)
        return fail(err, "/chain/segments", "at most %d segments, got %zu",
                    HC_MAX_SEGMENTS, json_array_size(segs));
    s->n_segments = 0;
    size_t i;
    const json_t *seg;
    json_array_foreach(segs, i, seg) {
        char p[PATH_MAX_LEN];
        child_index(p, "/chain/segments", i);
        if ((rc = parse_segment(seg, p, &s->segments[i], err)))
            return rc;
        s->n_segments = (int)i + 1;
    }
    return HC_OK;
}

/* A wall: exactly one of {"material"}, {"d_prefactor"}, {"absent": true}. */
static int parse_wall(const json_t *v, const char *path, hc_wall *w,
                      hc_error *err)
{
    static const char *const keys[] = {"material", "d_prefactor", "absent",
                                       NULL};
    int rc = check_object(v, path, keys, err);
    if (rc)
        return rc;
    if (json_object_size(v) != 1)
        return fail(err, path,
                    "give exactly one of \"material\", \"d_prefactor\" or "
                    "\"absent\" (got %zu)",
                    json_object_size(v));
    char p[PATH_MAX_LEN];
    const json_t *m = json_object_get(v, "material");
    if (m) {
        child_key(p, path, "material");
        if ((rc = parse_material(m, p, &w->material, err)))
            return rc;
        w->kind = HC_WALL_MATERIAL;
        w->d_prefactor = 0;
        return HC_OK;
    }
    if (json_object_get(v, "d_prefactor")) {
        if ((rc = opt_number(v, path, "d_prefactor", &w->d_prefactor, NULL,
                             err)))
            return rc;
        w->kind = HC_WALL_PREFACTOR;
        return HC_OK;
    }
    bool absent = false;
    if ((rc = opt_bool(v, path, "absent", &absent, err)))
        return rc;
    if (!absent) {
        child_key(p, path, "absent");
        return fail(err, p,
                    "must be true (leave the wall out for the default, a "
                    "wall of the chain's material)");
    }
    w->kind = HC_WALL_ABSENT;
    w->d_prefactor = 0;
    return HC_OK;
}

/* "walls": left, right; a wall left out is of the chain's own material
 * (the paper's homogeneous chain), so it is filled after the chain. */
static int parse_walls(const json_t *v, hc_spec *s, hc_error *err)
{
    static const char *const keys[] = {"left", "right", NULL};
    int rc = check_object(v, "/walls", keys, err);
    if (rc)
        return rc;
    const json_t *l = json_object_get(v, "left");
    const json_t *r = json_object_get(v, "right");
    if (l && (rc = parse_wall(l, "/walls/left", &s->left, err)))
        return rc;
    if (r && (rc = parse_wall(r, "/walls/right", &s->right, err)))
        return rc;
    return HC_OK;
}

/* "kicks": [{grain, velocity_mm_us}], at most one kick per grain. */
static int parse_kicks(const json_t *v, hc_spec *s, hc_error *err)
{
    const char *path = "/kicks";
    if (!json_is_array(v))
        return fail(err, path, "expected an array, got %s", got_name(v));
    if (json_array_size(v) > HC_MAX_KICKS)
        return fail(err, path, "at most %d kicks, got %zu", HC_MAX_KICKS,
                    json_array_size(v));
    static const char *const keys[] = {"grain", "velocity_mm_us", NULL};
    s->n_kicks = 0;
    size_t i;
    const json_t *k;
    json_array_foreach(v, i, k) {
        char p[PATH_MAX_LEN], pg[PATH_MAX_LEN];
        child_index(p, path, i);
        int rc = check_object(k, p, keys, err);
        if (rc || (rc = require(k, p, "grain", err)) ||
            (rc = require(k, p, "velocity_mm_us", err)))
            return rc;
        hc_kick kick;
        if ((rc = opt_int(k, p, "grain", &kick.grain, NULL, err)) ||
            (rc = opt_number(k, p, "velocity_mm_us", &kick.velocity_mm_us,
                             NULL, err)))
            return rc;
        for (size_t j = 0; j < i; j++)
            if (s->kicks[j].grain == kick.grain) {
                child_key(pg, p, "grain");
                return fail(err, pg,
                            "grain %d is already kicked by /kicks/%zu "
                            "(one kick per grain)",
                            kick.grain, j);
            }
        s->kicks[i] = kick;
        s->n_kicks = (int)i + 1;
    }
    return HC_OK;
}

/* "record": the streams and their intervals. */
static int parse_record(const json_t *v, hc_spec *s, unsigned *given,
                        hc_error *err)
{
    const char *path = "/record";
    static const char *const keys[] = {
        "every_us", "ke_density_every_us", "grain_velocities",
        "grain_velocities_every_us", "late_fraction", "late_velocities",
        NULL};
    hc_record *r = &s->record;
    bool gv_every_given = false, every_given = false, ke_given = false;
    int rc = check_object(v, path, keys, err);
    if (rc ||
        (rc = opt_number(v, path, "every_us", &r->every_us, &every_given,
                         err)) ||
        (rc = opt_number(v, path, "ke_density_every_us",
                         &r->ke_density_every_us, &ke_given, err)) ||
        (rc = opt_number(v, path, "grain_velocities_every_us",
                         &r->grain_velocities_every_us, &gv_every_given,
                         err)) ||
        (rc = opt_number(v, path, "late_fraction", &r->late_fraction, NULL,
                         err)) ||
        (rc = opt_bool(v, path, "late_velocities", &r->late_velocities, err)))
        return rc;
    /* What is absent comes from the row budget (hc_record_budget_apply,
     * once t_end_us is known); the listed grains' interval defaults to the
     * series interval (absent or 0 both mean that).  Stored resolved, so
     * that the canonical form shows the intervals used. */
    *given = (every_given ? HC_RECORD_GIVEN_EVERY : 0u) |
             (ke_given ? HC_RECORD_GIVEN_KE_DENSITY : 0u) |
             (gv_every_given ? HC_RECORD_GIVEN_GRAINS_EVERY : 0u);
    const json_t *g = json_object_get(v, "grain_velocities");
    if (!g)
        return HC_OK;
    const char *gp = "/record/grain_velocities";
    if (!json_is_array(g))
        return fail(err, gp, "expected an array of grain numbers, got %s",
                    got_name(g));
    if (json_array_size(g) > HC_MAX_LISTED_GRAINS)
        return fail(err, gp, "at most %d grains, got %zu",
                    HC_MAX_LISTED_GRAINS, json_array_size(g));
    r->n_grain_velocities = 0;
    size_t i;
    const json_t *e;
    json_array_foreach(g, i, e) {
        char p[PATH_MAX_LEN];
        child_index(p, gp, i);
        int grain;
        if ((rc = read_int(e, p, &grain, err)))
            return rc;
        for (size_t j = 0; j < i; j++)
            if (r->grain_velocities[j] == grain)
                return fail(err, p, "grain %d is listed twice", grain);
        r->grain_velocities[i] = grain;
        r->n_grain_velocities = (int)i + 1;
    }
    return HC_OK;
}

/* "analyses": names from HC_ANALYSIS_TABLE, each at most once. */
static int parse_analyses(const json_t *v, hc_spec *s, hc_error *err)
{
    const char *path = "/analyses";
    if (!json_is_array(v))
        return fail(err, path, "expected an array of analysis names, got %s",
                    got_name(v));
    s->analyses_given = true;
    s->analyses = 0;
    size_t i;
    const json_t *e;
    json_array_foreach(v, i, e) {
        char p[PATH_MAX_LEN];
        child_index(p, path, i);
        if (!json_is_string(e))
            return fail(err, p, "expected an analysis name, got %s",
                        got_name(e));
        int id = hc_analysis_from_name(json_string_value(e));
        if (id < 0) {
            char names[256];
            size_t n = 0;
            names[0] = '\0';
            for (int a = 0; a < HC_ANALYSIS_COUNT && n < sizeof names; a++)
                n += (size_t)snprintf(names + n, sizeof names - n, "%s%s",
                                      a ? ", " : "", hc_analysis_name(a));
            return fail(err, p, "unknown analysis \"%.40s\"; valid names: %s",
                        json_string_value(e), names);
        }
        if (s->analyses & HC_ANALYSIS_BIT(id))
            return fail(err, p, "\"%s\" is listed twice",
                        hc_analysis_name(id));
        s->analyses |= HC_ANALYSIS_BIT(id);
    }
    return HC_OK;
}

/* "analysis_options": each member optional, defaults from hc_spec_init. */
static int parse_analysis_options(const json_t *v, hc_spec *s, hc_error *err)
{
    const char *path = "/analysis_options";
    static const char *const keys[] = {"ke_interval_us", "dct_window_us",
                                       "dct_cut_hz", "histogram_bins",
                                       "rebound_fraction", "sample_every_us",
                                       NULL};
    hc_analysis_options *o = &s->analysis_options;
    int rc = check_object(v, path, keys, err);
    if (rc ||
        (rc = opt_number(v, path, "ke_interval_us", &o->ke_interval_us, NULL,
                         err)) ||
        (rc = opt_number(v, path, "dct_window_us", &o->dct_window_us, NULL,
                         err)) ||
        (rc = opt_number(v, path, "dct_cut_hz", &o->dct_cut_hz, NULL, err)) ||
        (rc = opt_int(v, path, "histogram_bins", &o->histogram_bins, NULL,
                      err)) ||
        (rc = opt_number(v, path, "rebound_fraction", &o->rebound_fraction,
                         NULL, err)) ||
        (rc = opt_number(v, path, "sample_every_us", &o->sample_every_us,
                         NULL, err)))
        return rc;
    return HC_OK;
}

/* "ensemble": {"replicas": K, "perturbation"?: eps, "mode"?: "nudge" |
 * "scale"}; ranges in hc_spec_check. */
static int parse_ensemble(const json_t *v, hc_spec *s, hc_error *err)
{
    const char *path = "/ensemble";
    static const char *const keys[] = {"replicas", "perturbation", "mode",
                                       NULL};
    hc_ensemble *e = &s->ensemble;
    int rc = check_object(v, path, keys, err);
    if (rc || (rc = require(v, path, "replicas", err)) ||
        (rc = opt_int(v, path, "replicas", &e->replicas, NULL, err)) ||
        (rc = opt_number(v, path, "perturbation", &e->perturbation, NULL,
                         err)))
        return rc;
    const json_t *mode = json_object_get(v, "mode");
    if (mode) {
        const char *m = json_string_value(mode);
        if (m && strcmp(m, "nudge") == 0)
            e->mode = HC_REPLICA_NUDGE;
        else if (m && strcmp(m, "scale") == 0)
            e->mode = HC_REPLICA_SCALE;
        else
            return fail(err, "/ensemble/mode",
                        "must be \"nudge\" (the middle grain gets r x eps x "
                        "the largest kick) or \"scale\" (every kick x "
                        "(1 + r x eps))");
    }
    return HC_OK;
}

/* "integrator" / "precision": a name of its table or "auto". */
static int parse_choice(const json_t *root, const char *key, int *out,
                        int (*from_name)(const char *),
                        const char *(*name_of)(int), int count,
                        hc_error *err)
{
    const json_t *v = json_object_get(root, key);
    if (!v)
        return HC_OK;
    char p[PATH_MAX_LEN];
    child_key(p, "", key);
    char names[256];
    size_t n = 0;
    names[0] = '\0';
    for (int i = 0; i < count && n < sizeof names; i++)
        n += (size_t)snprintf(names + n, sizeof names - n, "\"%s\", ",
                              name_of(i));
    if (n < sizeof names)
        snprintf(names + n, sizeof names - n, "\"auto\"");
    if (!json_is_string(v))
        return fail(err, p, "expected one of %s, got %s", names, got_name(v));
    int id = from_name(json_string_value(v));
    if (id == -2)
        return fail(err, p, "unknown value \"%.40s\"; valid values: %s",
                    json_string_value(v), names);
    *out = id;
    return HC_OK;
}

/* Structure and types of the whole document, into s (already at its
 * defaults).  The ranges come after, in hc_spec_check. */
static int parse_root(const json_t *root, hc_spec *s, hc_error *err)
{
    static const char *const keys[] = {
        "name", "chain", "walls", "kicks", "contact_exponent", "t_end_us",
        "dt_us", "tolerance", "integrator", "precision", "record",
        "analyses", "analysis_options", "cache", "ensemble", NULL};
    if (!root)
        return fail(err, "", "no document");
    int rc = check_object(root, "", keys, err);
    if (rc)
        return rc;

    const json_t *name = json_object_get(root, "name");
    if (name) {
        if (!json_is_string(name))
            return fail(err, "/name", "expected a string, got %s",
                        got_name(name));
        if (json_string_length(name) >= HC_SPEC_NAME_MAX)
            return fail(err, "/name", "at most %d bytes, got %zu",
                        HC_SPEC_NAME_MAX - 1, json_string_length(name));
        snprintf(s->name, sizeof s->name, "%s", json_string_value(name));
    }

    if ((rc = require(root, "", "chain", err)) ||
        (rc = parse_chain(json_object_get(root, "chain"), s, err)))
        return rc;
    /* Default walls are of the chain's own material, whatever it is. */
    s->left.kind = HC_WALL_MATERIAL;
    s->left.material = s->material;
    s->left.d_prefactor = 0;
    s->right = s->left;
    const json_t *walls = json_object_get(root, "walls");
    if (walls && (rc = parse_walls(walls, s, err)))
        return rc;
    const json_t *kicks = json_object_get(root, "kicks");
    if (kicks && (rc = parse_kicks(kicks, s, err)))
        return rc;

    if ((rc = opt_number(root, "", "contact_exponent", &s->contact_exponent,
                         NULL, err)) ||
        (rc = require(root, "", "t_end_us", err)) ||
        (rc = opt_number(root, "", "t_end_us", &s->t_end_us, NULL, err)))
        return rc;

    bool dt_given = false, tol_given = false;
    double dt = 0, tol = 0;
    if ((rc = opt_number(root, "", "dt_us", &dt, &dt_given, err)) ||
        (rc = opt_number(root, "", "tolerance", &tol, &tol_given, err)))
        return rc;
    if (dt_given && tol_given)
        return fail(err, "/tolerance",
                    "give either dt_us or tolerance, not both");
    if (dt_given) {
        /* A fixed step: there is no tolerance to choose it from. */
        s->dt_us = dt;
        s->tolerance = 0;
        if (!(dt > 0))
            return fail(err, "/dt_us", "must be > 0, got %.17g", dt);
    } else if (tol_given) {
        s->dt_us = 0;
        s->tolerance = tol;
        if (!(tol > 0))
            return fail(err, "/tolerance", "must be > 0, got %.17g", tol);
    }

    if ((rc = parse_choice(root, "integrator", &s->integrator,
                           hc_integrator_from_name, hc_integrator_name,
                           HC_INTEGRATOR_COUNT, err)) ||
        (rc = parse_choice(root, "precision", &s->precision,
                           hc_precision_from_name, hc_precision_name,
                           HC_PRECISION_COUNT, err)))
        return rc;

    const json_t *rec = json_object_get(root, "record");
    unsigned given = 0;
    if (rec)
        rc = parse_record(rec, s, &given, err);
    if (rc)
        return rc;
    hc_record_budget_apply(s, given);
    const json_t *an = json_object_get(root, "analyses");
    if (an && (rc = parse_analyses(an, s, err)))
        return rc;
    const json_t *ao = json_object_get(root, "analysis_options");
    if (ao && (rc = parse_analysis_options(ao, s, err)))
        return rc;
    const json_t *en = json_object_get(root, "ensemble");
    if (en && (rc = parse_ensemble(en, s, err)))
        return rc;
    return opt_bool(root, "", "cache", &s->cache, err);
}

/* Parse and validate; on failure out is reset to the defaults so that a
 * half-parsed spec is never mistaken for a valid one. */
int hc_spec_from_json(const json_t *root, hc_spec *out, hc_error *err)
{
    hc_error_clear(err);
    hc_spec_init(out);
    int rc = parse_root(root, out, err);
    if (rc == HC_OK) {
        hc_error local;
        hc_error_clear(&local);
        rc = hc_spec_check(out, &local);
        if (rc != HC_OK) {
            /* Keep the contract that the message starts with the field. */
            size_t fl = strlen(local.field);
            if (fl > 0 && strncmp(local.message, local.field, fl) != 0)
                hc_error_set(err, rc, local.field, "%s: %s", local.field,
                             local.message);
            else if (err)
                *err = local;
        }
    }
    if (rc != HC_OK)
        hc_spec_init(out);
    return rc;
}

/* Parse text with duplicate keys rejected (a spec with two "n" is a
 * mistake, not a choice).  Any JSON value is decoded so that a non-object
 * document gets the same "expected an object" message as from
 * hc_spec_from_json.  jansson bounds the nesting depth while parsing
 * (2048 levels), so a hostile document cannot exhaust the stack. */
int hc_spec_from_text(const char *text, size_t len, hc_spec *out,
                      hc_error *err)
{
    json_error_t jerr;
    hc_spec_init(out);
    json_t *root = json_loadb(text ? text : "", text ? len : 0,
                              JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &jerr);
    if (!root)
        return hc_error_set(err, HC_EINVAL, "",
                            "(root): not valid JSON (line %d, column %d): %s",
                            jerr.line, jerr.column, jerr.text);
    int rc = hc_spec_from_json(root, out, err);
    json_decref(root);
    return rc;
}

/* ------------------------------------------------------------------ */
/* Output                                                              */

/* A material as its table name when it is exactly that table entry, else
 * as the object of its three constants. */
static json_t *material_to_json(const hc_material *m)
{
    const hc_material *t = hc_material_find(m->name);
    if (t && t->youngs_modulus_gpa == m->youngs_modulus_gpa &&
        t->poisson_ratio == m->poisson_ratio &&
        t->density_mg_mm3 == m->density_mg_mm3)
        return json_string(t->name);
    int ok = 1;
    json_t *o = json_object();
    hc__json_set(&ok, o, "youngs_modulus_gpa",
                 hc__json_real_or_null(m->youngs_modulus_gpa));
    hc__json_set(&ok, o, "poisson_ratio",
                 hc__json_real_or_null(m->poisson_ratio));
    hc__json_set(&ok, o, "density_mg_mm3",
                 hc__json_real_or_null(m->density_mg_mm3));
    return hc__json_built(o, ok);
}

/* A wall as the one-member object of its kind.  New reference. */
static json_t *wall_to_json(const hc_wall *w)
{
    int ok = 1;
    json_t *o = json_object();
    switch (w->kind) {
    case HC_WALL_MATERIAL:
        hc__json_set(&ok, o, "material", material_to_json(&w->material));
        break;
    case HC_WALL_PREFACTOR:
        hc__json_set(&ok, o, "d_prefactor",
                     hc__json_real_or_null(w->d_prefactor));
        break;
    case HC_WALL_ABSENT:
        hc__json_set(&ok, o, "absent", json_true());
        break;
    }
    return hc__json_built(o, ok);
}

/* The full spec in the schema's key order.  "analyses" is written only
 * when the spec lists them: its default ("all that apply") depends on the
 * rest of the spec and on the analyses the server knows, so it is kept as
 * a default rather than frozen into a list. */
json_t *hc_spec_to_json(const hc_spec *s)
{
    int ok = 1;
    json_t *root = json_object();
    hc__json_set(&ok, root, "name", json_string(s->name));

    json_t *chain = json_object();
    hc__json_set(&ok, chain, "n", json_integer(s->n));
    hc__json_set(&ok, chain, "radius_mm", hc__json_real_or_null(s->radius_mm));
    hc__json_set(&ok, chain, "material", material_to_json(&s->material));
    json_t *segs = json_array();
    for (int i = 0; i < s->n_segments; i++) {
        const hc_segment *g = &s->segments[i];
        json_t *o = json_object();
        hc__json_set(&ok, o, "first", json_integer(g->first));
        hc__json_set(&ok, o, "last", json_integer(g->last));
        if (g->has_radius)
            hc__json_set(&ok, o, "radius_mm",
                         hc__json_real_or_null(g->radius_mm));
        if (g->has_material)
            hc__json_set(&ok, o, "material", material_to_json(&g->material));
        hc__json_append(&ok, segs, o);
    }
    hc__json_set(&ok, chain, "segments", segs);
    hc__json_set(&ok, root, "chain", chain);

    json_t *walls = json_object();
    hc__json_set(&ok, walls, "left", wall_to_json(&s->left));
    hc__json_set(&ok, walls, "right", wall_to_json(&s->right));
    hc__json_set(&ok, root, "walls", walls);

    json_t *kicks = json_array();
    for (int i = 0; i < s->n_kicks; i++) {
        json_t *o = json_object();
        hc__json_set(&ok, o, "grain", json_integer(s->kicks[i].grain));
        hc__json_set(&ok, o, "velocity_mm_us",
                     hc__json_real_or_null(s->kicks[i].velocity_mm_us));
        hc__json_append(&ok, kicks, o);
    }
    hc__json_set(&ok, root, "kicks", kicks);

    hc__json_set(&ok, root, "contact_exponent",
                 hc__json_real_or_null(s->contact_exponent));
    hc__json_set(&ok, root, "t_end_us", hc__json_real_or_null(s->t_end_us));
    if (s->dt_us > 0)
        hc__json_set(&ok, root, "dt_us", hc__json_real_or_null(s->dt_us));
    else
        hc__json_set(&ok, root, "tolerance",
                     hc__json_real_or_null(s->tolerance));
    hc__json_set(&ok, root, "integrator",
                 json_string(hc_integrator_name(s->integrator)));
    hc__json_set(&ok, root, "precision",
                 json_string(hc_precision_name(s->precision)));

    const hc_record *r = &s->record;
    json_t *rec = json_object();
    hc__json_set(&ok, rec, "every_us", hc__json_real_or_null(r->every_us));
    hc__json_set(&ok, rec, "ke_density_every_us",
                 hc__json_real_or_null(r->ke_density_every_us));
    json_t *gv = json_array();
    for (int i = 0; i < r->n_grain_velocities; i++)
        hc__json_append(&ok, gv, json_integer(r->grain_velocities[i]));
    hc__json_set(&ok, rec, "grain_velocities", gv);
    hc__json_set(&ok, rec, "grain_velocities_every_us",
                 hc__json_real_or_null(r->grain_velocities_every_us > 0
                                           ? r->grain_velocities_every_us
                                           : r->every_us));
    hc__json_set(&ok, rec, "late_fraction",
                 hc__json_real_or_null(r->late_fraction));
    hc__json_set(&ok, rec, "late_velocities", json_boolean(r->late_velocities));
    hc__json_set(&ok, root, "record", rec);

    if (s->analyses_given) {
        json_t *an = json_array();
        for (int id = 0; id < HC_ANALYSIS_COUNT; id++)
            if (s->analyses & HC_ANALYSIS_BIT(id))
                hc__json_append(&ok, an, json_string(hc_analysis_name(id)));
        hc__json_set(&ok, root, "analyses", an);
    }
    const hc_analysis_options *o = &s->analysis_options;
    json_t *ao = json_object();
    hc__json_set(&ok, ao, "ke_interval_us",
                 hc__json_real_or_null(o->ke_interval_us));
    hc__json_set(&ok, ao, "dct_window_us",
                 hc__json_real_or_null(o->dct_window_us));
    hc__json_set(&ok, ao, "dct_cut_hz", hc__json_real_or_null(o->dct_cut_hz));
    hc__json_set(&ok, ao, "histogram_bins", json_integer(o->histogram_bins));
    hc__json_set(&ok, ao, "rebound_fraction",
                 hc__json_real_or_null(o->rebound_fraction));
    hc__json_set(&ok, ao, "sample_every_us",
                 hc__json_real_or_null(o->sample_every_us));
    hc__json_set(&ok, root, "analysis_options", ao);

    hc__json_set(&ok, root, "cache", json_boolean(s->cache));
    /* Only an ensemble writes the section: a single run's canonical form
     * (and so its cache key) is what it was before ensembles existed.  An
     * ensemble's is part of the cache key: K replicas are another job. */
    if (s->ensemble.replicas > 1) {
        json_t *en = json_object();
        hc__json_set(&ok, en, "replicas", json_integer(s->ensemble.replicas));
        hc__json_set(&ok, en, "perturbation",
                     hc__json_real_or_null(s->ensemble.perturbation));
        hc__json_set(&ok, en, "mode",
                     json_string(s->ensemble.mode == HC_REPLICA_SCALE
                                     ? "scale" : "nudge"));
        hc__json_set(&ok, root, "ensemble", en);
    }
    return hc__json_built(root, ok);
}

/* A custom material whose three constants are exactly a table entry's is
 * that entry: the grains and every recorded number are the same. */
static void name_table_material(hc_material *m)
{
    size_t count;
    const hc_material *t = hc_material_table(&count);
    for (size_t i = 0; i < count; i++)
        if (t[i].youngs_modulus_gpa == m->youngs_modulus_gpa &&
            t[i].poisson_ratio == m->poisson_ratio &&
            t[i].density_mg_mm3 == m->density_mg_mm3) {
            *m = t[i];
            return;
        }
}

/* Whether naming table materials changes m's JSON (material_to_json):
 * its constants are a table entry's and it is not written as that entry's
 * name already. */
static bool material_renamed(const hc_material *m)
{
    hc_material t = *m;
    name_table_material(&t);
    return strcmp(t.name, m->name) != 0;
}

/* A heap copy of spec with its materials named (name_table_material), or
 * NULL when that changes nothing (the spec's own JSON is canonical) or
 * there is no memory (*oom). */
static hc_spec *named_copy(const hc_spec *spec, bool *oom)
{
    *oom = false;
    bool renamed = material_renamed(&spec->material);
    for (int i = 0; !renamed && i < spec->n_segments; i++)
        renamed = spec->segments[i].has_material &&
                  material_renamed(&spec->segments[i].material);
    renamed = renamed ||
              (spec->left.kind == HC_WALL_MATERIAL &&
               material_renamed(&spec->left.material)) ||
              (spec->right.kind == HC_WALL_MATERIAL &&
               material_renamed(&spec->right.material));
    if (!renamed)
        return NULL;
    hc_spec *norm = malloc(sizeof *norm);
    if (!norm) {
        *oom = true;
        return NULL;
    }
    *norm = *spec;
    name_table_material(&norm->material);
    for (int i = 0; i < norm->n_segments; i++)
        if (norm->segments[i].has_material)
            name_table_material(&norm->segments[i].material);
    if (norm->left.kind == HC_WALL_MATERIAL)
        name_table_material(&norm->left.material);
    if (norm->right.kind == HC_WALL_MATERIAL)
        name_table_material(&norm->right.material);
    return norm;
}

/* hc_spec_to_json(s) without "name" and "cache", printed (shortest reals,
 * compact); and, when the pieces are asked for, the printed "name" string
 * and "ensemble" object that the stored text puts back (NULL when the spec
 * has no ensemble).  NULL out of memory (and nothing allocated). */
static char *print_body(const hc_spec *s, char **name_text, char **ens_text)
{
    json_t *j = hc_spec_to_json(s);
    if (!j)
        return NULL;
    char *name = NULL, *ens = NULL;
    bool ok = true;
    if (name_text) {
        name = hc__json_dumps_shortest(json_object_get(j, "name"),
                                       JSON_COMPACT | JSON_ENCODE_ANY);
        const json_t *e = json_object_get(j, "ensemble");
        ens = e ? hc__json_dumps_shortest(e, JSON_COMPACT) : NULL;
        ok = name && (!e || ens);
    }
    json_object_del(j, "name");
    json_object_del(j, "cache");
    char *body = ok ? hc__json_dumps_shortest(j, JSON_COMPACT) : NULL;
    json_decref(j);
    if (!body) {
        free(name);
        free(ens);
        return NULL;
    }
    if (name_text) {
        *name_text = name;
        *ens_text = ens;
    }
    return body;
}

/* SHA-256 of text then the engine version, so that an engine change never
 * serves a stale cached result. */
static void hash_body(const char *text, char hex[65])
{
    hc_sha256_ctx ctx;
    unsigned char digest[HC_SHA256_DIGEST_SIZE];
    hc_sha256_init(&ctx);
    hc_sha256_update(&ctx, text, strlen(text));
    hc_sha256_update(&ctx, HC_ENGINE_VERSION, strlen(HC_ENGINE_VERSION));
    hc_sha256_final(&ctx, digest);
    hc_sha256_hex(digest, hex);
}

/* The stored text from the printed body and pieces.  hc_spec_to_json's
 * members are "name" first, then the body's members, with "cache" after
 * "analysis_options" and before the optional "ensemble", which is last:
 *   {"name":N,<body members up to ensemble>,"cache":B[,"ensemble":E]}
 * The body is {<members>[,"ensemble":E]}, so "cache" goes in just before
 * the ensemble member (whose printed length is known) or the final '}'.
 * test_spec_json checks the result against the whole printing. */
static char *stored_text(const char *body, const char *name, const char *ens,
                         bool cache)
{
    size_t lb = strlen(body), ln = strlen(name);
    size_t tail = 1 + (ens ? strlen(",\"ensemble\":") + strlen(ens) : 0);
    const char *cache_m = cache ? ",\"cache\":true" : ",\"cache\":false";
    size_t lc = strlen(cache_m);
    /* A spec's body has members (chain, t_end_us, ...) before any
     * ensemble: "{" + members + tail. */
    if (lb < tail + 2)
        return NULL;
    char *out = malloc(8 + ln + 1 + lb + lc + 1);
    if (!out)
        return NULL;
    char *o = out;
    memcpy(o, "{\"name\":", 8);
    o += 8;
    memcpy(o, name, ln);
    o += ln;
    *o++ = ',';
    /* The body's members before the ensemble (without its '{'). */
    size_t mid = lb - 1 - tail;
    memcpy(o, body + 1, mid);
    o += mid;
    memcpy(o, cache_m, lc);
    o += lc;
    memcpy(o, body + lb - tail, tail + 1);   /* ensemble, '}', NUL */
    return out;
}

int hc_spec_canonical_text(const hc_spec *spec, char **text, char hex[65])
{
    *text = NULL;
    hex[0] = '\0';
    bool oom;
    hc_spec *norm = named_copy(spec, &oom);
    if (oom)
        return HC_ENOMEM;
    char *name = NULL, *ens = NULL;
    char *body = print_body(spec, &name, &ens);
    char *stored = body ? stored_text(body, name, ens, spec->cache) : NULL;
    /* The hash's text: the body itself unless a material was renamed (a
     * custom material with a table entry's constants), then the renamed
     * spec's body. */
    bool renamed = norm != NULL;
    char *hbody = renamed && stored ? print_body(norm, NULL, NULL) : NULL;
    free(norm);
    const char *hashed = renamed ? hbody : body;
    if (stored && hashed)
        hash_body(hashed, hex);
    free(hbody);
    free(body);
    free(name);
    free(ens);
    if (!hex[0]) {
        free(stored);
        return HC_ENOMEM;
    }
    *text = stored;
    return HC_OK;
}

void hc_spec_canonical_hash(const hc_spec *spec, char hex[65])
{
    char *text = NULL;
    if (hc_spec_canonical_text(spec, &text, hex) != HC_OK)
        hex[0] = '\0';
    free(text);
}

/* ------------------------------------------------------------------------
 * What a client needs to know of the spec before writing one: the
 * materials with their contact constants, the defaults, and the analyses.
 * All of it is computed here from the engine's tables and hc_spec_init, so
 * a client (the web form) never keeps its own copy of a formula or a
 * default.
 * ---------------------------------------------------------------------- */

json_t *hc_materials_to_json(void)
{
    size_t n;
    const hc_material *t = hc_material_table(&n);
    int ok = 1;
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++) {
        /* D of two bodies of the material, Eq. (2), and rho*D: the
         * paper's appendix table. */
        double d = hc_contact_d(&t[i], &t[i]);
        json_t *o = json_object();
        hc__json_set(&ok, o, "name", json_string(t[i].name));
        hc__json_set(&ok, o, "youngs_modulus_gpa",
                     hc__json_real_or_null(t[i].youngs_modulus_gpa));
        hc__json_set(&ok, o, "poisson_ratio",
                     hc__json_real_or_null(t[i].poisson_ratio));
        hc__json_set(&ok, o, "density_mg_mm3",
                     hc__json_real_or_null(t[i].density_mg_mm3));
        hc__json_set(&ok, o, "d_mm_us2_mg", hc__json_real_or_null(d));
        hc__json_set(&ok, o, "rho_d_us2_mm2",
                     hc__json_real_or_null(t[i].density_mg_mm3 * d));
        /* the unit-less name of the first API version, kept for clients */
        hc__json_set(&ok, o, "rho_d",
                     hc__json_real_or_null(t[i].density_mg_mm3 * d));
        hc__json_append(&ok, arr, o);
    }
    json_t *root = json_object();
    hc__json_set(&ok, root, "materials", arr);
    return hc__json_built(root, ok);
}

/* The defaults as hc_spec_to_json writes them for hc_spec_init's spec
 * (walls: the default chain's material; "tolerance", as no dt is given),
 * without the members a spec must give. */
json_t *hc_spec_defaults_to_json(void)
{
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    hc_spec_init(s);
    json_t *spec = hc_spec_to_json(s);
    free(s);
    if (!spec)
        return NULL;
    /* The stored intervals depend on t_end_us and n (the row budget,
     * hc_record_budget_apply): not single values, so they are given as the
     * budget's rule instead. */
    json_t *rec = json_object_get(spec, "record");
    int ok = json_object_del(spec, "name") == 0 &&
             json_object_del(spec, "t_end_us") == 0 &&
             json_object_del(json_object_get(spec, "chain"), "n") == 0 &&
             json_object_del(rec, "every_us") == 0 &&
             json_object_del(rec, "ke_density_every_us") == 0 &&
             json_object_del(rec, "grain_velocities_every_us") == 0;
    json_t *required = json_array();
    hc__json_append(&ok, required, json_string("/chain/n"));
    hc__json_append(&ok, required, json_string("/t_end_us"));
    json_t *fields = json_array();
    hc__json_append(&ok, fields, json_string("/record/every_us"));
    hc__json_append(&ok, fields, json_string("/record/ke_density_every_us"));
    hc__json_append(&ok, fields,
                    json_string("/record/grain_velocities_every_us"));
    json_t *budget = json_object();
    hc__json_set(&ok, budget, "series_rows", json_real(HC_BUDGET_SERIES_ROWS));
    hc__json_set(&ok, budget, "ke_density_rows", json_real(HC_BUDGET_KE_ROWS));
    hc__json_set(&ok, budget, "ke_density_values",
                 json_real(HC_BUDGET_KE_VALUES));
    hc__json_set(&ok, budget, "ke_density_min_rows",
                 json_real(HC_BUDGET_KE_MIN_ROWS));
    hc__json_set(&ok, budget, "min_every_us", json_real(HC_ANALYSIS_RATE_US));
    hc__json_set(&ok, budget, "fields", fields);
    /* The values the enumerated members accept, from the engine's tables,
     * so that a form offers exactly what the parser takes. */
    json_t *choices = json_object();
    json_t *ci = json_array(), *cp = json_array();
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++) {
        json_t *o = json_object();
        hc__json_set(&ok, o, "name", json_string(hc_integrator_name(i)));
        hc__json_set(&ok, o, "order", json_integer(hc_integrator_order(i)));
        hc__json_set(&ok, o, "force_evaluations_per_step",
                     json_integer(hc_integrator_force_evaluations(i)));
        hc__json_set(&ok, o, "description",
                     json_string(hc_integrator_description(i)));
        hc__json_append(&ok, ci, o);
    }
    for (int i = 0; i < HC_PRECISION_COUNT; i++) {
        json_t *o = json_object();
        hc__json_set(&ok, o, "name", json_string(hc_precision_name(i)));
        hc__json_set(&ok, o, "description",
                     json_string(hc_precision_description(i)));
        hc__json_append(&ok, cp, o);
    }
    json_t *ca = json_object();
    hc__json_set(&ok, ca, "name", json_string("auto"));
    hc__json_set(&ok, ca, "description",
                 json_string("the tolerance rule chooses (needs a tolerance, "
                             "not dt_us)"));
    hc__json_append(&ok, ci, ca);
    hc__json_append(&ok, cp, json_deep_copy(ca));
    hc__json_set(&ok, choices, "integrator", ci);
    hc__json_set(&ok, choices, "precision", cp);
    json_t *root = json_object();
    hc__json_set(&ok, root, "spec", spec);
    hc__json_set(&ok, root, "required", required);
    hc__json_set(&ok, root, "record_budget", budget);
    hc__json_set(&ok, root, "choices", choices);
    return hc__json_built(root, ok);
}

/* Which analysis reads which member of "analysis_options". */
static const struct {
    const char *key;
    int analysis;
} option_owner[] = {
    {"ke_interval_us", HC_ANALYSIS_KE_FLUCTUATION},
    {"histogram_bins", HC_ANALYSIS_MAXWELL_BOLTZMANN},
    {"rebound_fraction", HC_ANALYSIS_WALL_REBOUND},
    {"dct_window_us", HC_ANALYSIS_DCT},
    {"dct_cut_hz", HC_ANALYSIS_DCT},
    /* read by every analysis of the series or the listed grains */
    {"sample_every_us", HC_ANALYSIS_ERFC_FIT},
    {"sample_every_us", HC_ANALYSIS_KE_FLUCTUATION},
    {"sample_every_us", HC_ANALYSIS_ENERGY_PARTITION},
    {"sample_every_us", HC_ANALYSIS_CONTACTS},
    {"sample_every_us", HC_ANALYSIS_WALL_IMPULSE},
    {"sample_every_us", HC_ANALYSIS_WALL_REBOUND},
    {"sample_every_us", HC_ANALYSIS_DCT},
};

json_t *hc_analyses_to_json(void)
{
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    hc_spec_init(s);
    json_t *spec = hc_spec_to_json(s);
    free(s);
    if (!spec)
        return NULL;
    const json_t *defaults = json_object_get(spec, "analysis_options");
    int ok = defaults != NULL;
    json_t *arr = json_array();
    for (int id = 0; id < HC_ANALYSIS_COUNT; id++) {
        json_t *o = json_object(), *opts = json_object();
        hc__json_set(&ok, o, "name", json_string(hc_analysis_name(id)));
        hc__json_set(&ok, o, "description",
                     json_string(hc_analysis_description(id)));
        hc__json_set(&ok, o, "needs", json_string(hc_analysis_needs(id)));
        for (size_t k = 0; k < sizeof option_owner / sizeof option_owner[0];
             k++) {
            if (option_owner[k].analysis != id)
                continue;
            /* a key the spec writer lacks fails the reply, never drops */
            json_t *v = json_object_get(defaults, option_owner[k].key);
            hc__json_set(&ok, opts, option_owner[k].key,
                         v ? json_incref(v) : NULL);
        }
        hc__json_set(&ok, o, "options", opts);
        hc__json_append(&ok, arr, o);
    }
    json_decref(spec);
    json_t *root = json_object();
    hc__json_set(&ok, root, "analyses", arr);
    return hc__json_built(root, ok);
}
