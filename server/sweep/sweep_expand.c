/* hertzchain — expanding a sweep into its runs, the derived quantities of
 * each point, and the stored form of an expansion.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Invariants: run r belongs to point r / replicas and is replica
 * r % replicas.  A sweep's replicas K are one ensemble job per point (its
 * spec gets "ensemble": {K, eps, mode}, so replicas = 1 run per point):
 * replica 0 is the point spec itself, replica k differs by the
 * deterministic perturbation of hc_spec_replica (size k·eps), so that the
 * same request always gives the same specs while a chaotic system gets
 * distinct trajectories.  Sweeps stored before kept K runs per point.
 */
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hertzchain/material.h"
#include "hertzchain/spec.h"
#include "json/json_build.h"
#include "json/spec_json.h"

/* Frees an expansion and everything it owns; accepts NULL. */
void hc_sweep_expansion_free(hc_sweep_expansion *ex)
{
    if (!ex)
        return;
    for (size_t a = 0; a < ex->n_axes; a++)
        free(ex->axis_labels[a]);
    if (ex->points)
        for (size_t p = 0; p < ex->n_points; p++)
            json_decref(ex->points[p].values);
    if (ex->runs)
        for (size_t r = 0; r < ex->n_runs; r++)
            json_decref(ex->runs[r].spec);
    free(ex->points);
    free(ex->runs);
    free(ex);
}

/* Whether two materials have the same constants (names may differ). */
static bool same_material(const hc_material *a, const hc_material *b)
{
    return a->youngs_modulus_gpa == b->youngs_modulus_gpa &&
           a->poisson_ratio == b->poisson_ratio &&
           a->density_mg_mm3 == b->density_mg_mm3;
}

/* D of the contact between the end grain of material end and wall w, or NAN
 * when the wall is absent. */
static double wall_d(const hc_wall *w, const hc_material *end)
{
    switch (w->kind) {
    case HC_WALL_PREFACTOR: return w->d_prefactor;
    case HC_WALL_MATERIAL: return hc_contact_d(end, &w->material);
    case HC_WALL_ABSENT: break;
    }
    return NAN;
}

/* Fills d with the quantities the table and the fits derive from a parsed
 * spec. */
static void derive_from_spec(const hc_spec *s, hc_sweep_derived *d)
{
    memset(d, 0, sizeof *d);
    d->n = s->n;
    d->rho_mg_mm3 = s->material.density_mg_mm3;
    d->d_grain = hc_contact_d(&s->material, &s->material);
    d->rho_d = d->rho_mg_mm3 * d->d_grain;
    d->d_w_left = wall_d(&s->left, hc_spec_grain_material(s, 1));
    d->d_w_right = wall_d(&s->right, hc_spec_grain_material(s, s->n));
    /* rho of the grains, as in the paper's Fig. 8 (rho D_w). */
    d->rho_d_w_left = hc_spec_grain_material(s, 1)->density_mg_mm3 * d->d_w_left;
    d->rho_d_w_right =
        hc_spec_grain_material(s, s->n)->density_mg_mm3 * d->d_w_right;
    d->homogeneous = s->n_segments == 0 && s->left.kind == HC_WALL_MATERIAL &&
                     s->right.kind == HC_WALL_MATERIAL &&
                     same_material(&s->left.material, &s->material) &&
                     same_material(&s->right.material, &s->material);
}

/* Derived quantities of a JSON point spec. */
int hc_sweep_derive(const json_t *spec, hc_sweep_derived *out, hc_error *err)
{
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    int rc = hc_spec_from_json(spec, s, err);
    if (rc == HC_OK)
        derive_from_spec(s, out);
    free(s);
    return rc;
}

/* Appends text to buf[len] without overflowing, cutting before a UTF-8
 * continuation byte so that the result stays valid UTF-8. */
static void append_utf8(char *buf, size_t cap, const char *text)
{
    size_t used = strlen(buf);
    size_t room = cap - 1 - used;
    size_t n = strlen(text);
    if (n > room) {
        n = room;
        while (n > 0 && ((unsigned char)text[n] & 0xC0) == 0x80)
            n--;
    }
    memcpy(buf + used, text, n);
    buf[used + n] = '\0';
}

/* A short text of one value for names and CSV cells: a string as is, a
 * number by %.6g, an object by its "name" or as compact JSON.  Caller frees. */
char *hc__sweep_value_text(const json_t *v)
{
    char tmp[64];
    if (json_is_string(v))
        return strdup(json_string_value(v));
    if (json_is_integer(v)) {
        snprintf(tmp, sizeof tmp, "%lld", (long long)json_integer_value(v));
        return strdup(tmp);
    }
    if (json_is_real(v)) {
        snprintf(tmp, sizeof tmp, "%.10g", json_real_value(v));
        return strdup(tmp);
    }
    if (json_is_object(v) && json_is_string(json_object_get(v, "name")))
        return strdup(json_string_value(json_object_get(v, "name")));
    return json_dumps(v, JSON_COMPACT | JSON_SORT_KEYS | JSON_ENCODE_ANY);
}

/* The point's name: "<sweep> [label=value, …]" or "<sweep> [i]", then
 * " r<k>" for replicas k > 0; cut to fit the spec's name field. */
static void point_name(const hc_sweep_expansion *ex, size_t p, int k,
                       char out[HC_SPEC_NAME_MAX])
{
    char tail[16] = "";
    if (k > 0)
        snprintf(tail, sizeof tail, " r%d", k);
    char body[HC_SPEC_NAME_MAX] = "";
    append_utf8(body, sizeof body, ex->name);
    append_utf8(body, sizeof body, " [");
    if (ex->n_axes == 0) {
        char idx[24];
        snprintf(idx, sizeof idx, "%zu", p);
        append_utf8(body, sizeof body, idx);
    }
    for (size_t a = 0; a < ex->n_axes; a++) {
        char *vt = hc__sweep_value_text(json_array_get(ex->points[p].values, a));
        const char *label = ex->axis_labels[a];
        const char *plus = strchr(label, '+');
        char first[96];
        snprintf(first, sizeof first, "%.*s",
                 (int)(plus ? (size_t)(plus - label) : strlen(label)), label);
        if (a)
            append_utf8(body, sizeof body, ", ");
        append_utf8(body, sizeof body, first);
        append_utf8(body, sizeof body, "=");
        append_utf8(body, sizeof body, vt ? vt : "?");
        free(vt);
    }
    append_utf8(body, sizeof body, "]");
    out[0] = '\0';
    append_utf8(out, HC_SPEC_NAME_MAX - strlen(tail), body);
    strcat(out, tail);
}

/* Maps the spec parser's error for point p to the request's field: the axis
 * value when the bad field lies under one of the axis paths, else the
 * base's or the listed spec's field. */
static int point_error(const hc_sweep_request *req, size_t p,
                       const size_t *idx, const hc_error *inner, hc_error *err)
{
    char dotted[HC_ERROR_FIELD_MAX];
    const char *f = inner->field[0] == '/' ? inner->field + 1 : inner->field;
    snprintf(dotted, sizeof dotted, "%s", f);
    for (char *c = dotted; *c; c++)
        if (*c == '/')
            *c = '.';
    char field[HC_ERROR_FIELD_MAX];
    if (req->specs)
        snprintf(field, sizeof field, "/specs/%zu%.100s", p, inner->field);
    else
        snprintf(field, sizeof field, "/base%.100s", inner->field);
    for (size_t a = 0; !req->specs && a < req->n_axes; a++)
        for (size_t j = 0; j < req->axes[a].n_paths; j++) {
            const char *q = req->axes[a].paths[j];
            size_t lq = strlen(q);
            if (strncmp(dotted, q, lq) == 0 &&
                (dotted[lq] == '\0' || dotted[lq] == '.'))
                snprintf(field, sizeof field, "/axes/%zu/values/%zu", a,
                         idx[a]);
        }
    return hc_error_set(err, inner->code, field, "%s: point %zu: %s", field, p,
                        inner->message);
}

/* Expands a request; see sweep.h. */
int hc_sweep_expand(const hc_sweep_request *req, hc_sweep_expansion **out,
                    hc_error *err)
{
    int rc = HC_OK;
    *out = NULL;
    hc_error_clear(err);
    hc_spec *spec = NULL;
    hc_sweep_expansion *ex = calloc(1, sizeof *ex);
    if (!ex)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    snprintf(ex->name, sizeof ex->name, "%s", req->name);
    /* Replicas are one ensemble job per point ("ensemble" in its spec:
     * the replicas run in parallel inside it, with the one nudge rule of
     * hc_spec_replica); a point is one run. */
    ex->replicas = 1;
    ex->ensemble_replicas = req->replicas;
    ex->n_axes = req->n_axes;
    if (req->specs) {
        /* An explicit list has one pseudo-axis: each spec's name, so that
         * the table's rows say which system they are. */
        ex->n_axes = 1;
        ex->axis_labels[0] = strdup("name");
        if (!ex->axis_labels[0])
            goto nomem;
    }
    for (size_t a = 0; a < req->n_axes; a++) {
        size_t len = 1;
        for (size_t j = 0; j < req->axes[a].n_paths; j++)
            len += strlen(req->axes[a].paths[j]) + 1;
        ex->axis_labels[a] = calloc(1, len);
        if (!ex->axis_labels[a])
            goto nomem;
        for (size_t j = 0; j < req->axes[a].n_paths; j++) {
            if (j)
                strcat(ex->axis_labels[a], "+");
            strcat(ex->axis_labels[a], req->axes[a].paths[j]);
        }
    }
    ex->n_points = hc_sweep_point_count(req);
    ex->n_runs = ex->n_points;
    ex->points = calloc(ex->n_points, sizeof *ex->points);
    ex->runs = calloc(ex->n_runs, sizeof *ex->runs);
    spec = malloc(sizeof *spec);
    if (!ex->points || !ex->runs || !spec)
        goto nomem;

    for (size_t p = 0; p < ex->n_points; p++) {
        size_t idx[HC_SWEEP_MAX_AXES] = {0};
        json_t *pj;
        hc_sweep_point *pt = &ex->points[p];
        pt->values = json_array();
        if (!pt->values)
            goto nomem;
        if (req->specs) {
            pj = json_deep_copy(json_array_get(req->specs, p));
            if (pj && !json_is_string(json_object_get(pj, "name"))) {
                char name[HC_SPEC_NAME_MAX] = "";
                char suffix[24];
                snprintf(suffix, sizeof suffix, " [%zu]", p);
                append_utf8(name, sizeof name - strlen(suffix), ex->name);
                strcat(name, suffix);
                json_object_set_new(pj, "name", json_string(name));
            }
            if (pj)
                json_array_append(pt->values, json_object_get(pj, "name"));
        } else {
            pj = json_deep_copy(req->base);
            /* First axis slowest: p = ((i0 * n1) + i1) * n2 + i2 … */
            size_t rest = p;
            for (size_t a = req->n_axes; a-- > 0;) {
                size_t k = json_array_size(req->axes[a].values);
                idx[a] = rest % k;
                rest /= k;
            }
            for (size_t a = 0; pj && a < req->n_axes; a++) {
                json_t *v = json_array_get(req->axes[a].values, idx[a]);
                json_array_append(pt->values, v);
                for (size_t j = 0; j < req->axes[a].n_paths; j++) {
                    hc_error serr;
                    if (hc_sweep_set_path(pj, req->axes[a].paths[j], v,
                                          &serr) != HC_OK) {
                        char field[HC_ERROR_FIELD_MAX];
                        snprintf(field, sizeof field, "/axes/%zu/values/%zu",
                                 a, idx[a]);
                        json_decref(pj);
                        rc = hc_error_set(err, serr.code, field, "%s: %s",
                                          field, serr.message);
                        goto fail;
                    }
                }
            }
        }
        if (!pj)
            goto nomem;

        hc_error perr;
        if (hc_spec_from_json(pj, spec, &perr) != HC_OK) {
            json_decref(pj);
            rc = point_error(req, p, idx, &perr, err);
            goto fail;
        }
        derive_from_spec(spec, &pt->derived);

        hc_sweep_run *run = &ex->runs[p];
        run->point = p;
        run->replica = 0;
        run->spec = pj;
        if (req->replicas > 1) {
            if (spec->ensemble.replicas > 1) {
                rc = hc_error_set(err, HC_EINVAL, "/replicas",
                                  "/replicas: point %zu's spec is an ensemble "
                                  "of %d already; give the replicas once "
                                  "(the sweep's replicas, or the spec's "
                                  "ensemble)", p, spec->ensemble.replicas);
                goto fail;
            }
            /* The nudge of the last replica must fit the kick table. */
            hc_spec *last = malloc(sizeof *last);
            hc_error nerr;
            int nrc = last ? hc_spec_replica(spec, req->replica_mode,
                                             req->replicas - 1,
                                             req->replica_perturbation, last,
                                             &nerr)
                           : HC_ENOMEM;
            free(last);
            if (nrc == HC_ENOMEM)
                goto nomem;
            if (nrc != HC_OK) {
                rc = hc_error_set(err, HC_EINVAL, "/replicas",
                                  "/replicas: point %zu has %d kicks; a "
                                  "nudged replica needs one more (at most %d)",
                                  p, spec->n_kicks, HC_MAX_KICKS);
                goto fail;
            }
            json_t *en = json_pack(
                "{s:i, s:f, s:s}", "replicas", req->replicas, "perturbation",
                req->replica_perturbation, "mode",
                req->replica_mode == HC_REPLICA_SCALE ? "scale" : "nudge");
            if (!en || json_object_set_new(run->spec, "ensemble", en))
                goto nomem;
        }
        /* A listed spec keeps its own name; an axis point is named by its
         * values so that its job is recognisable in a job list. */
        if (!req->specs) {
            char name[HC_SPEC_NAME_MAX];
            point_name(ex, p, 0, name);
            if (json_object_set_new(run->spec, "name", json_string(name)))
                goto nomem;
        }
    }
    free(spec);
    *out = ex;
    return HC_OK;
nomem:
    rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
fail:
    free(spec);
    hc_sweep_expansion_free(ex);
    return rc;
}

/* The derived quantities as JSON (a new reference; NAN as null). */
json_t *hc__sweep_derived_to_json(const hc_sweep_derived *d)
{
    json_t *o = json_object();
    if (!o)
        return NULL;
    json_object_set_new(o, "n", json_integer(d->n));
    json_object_set_new(o, "rho_mg_mm3", hc__json_real_or_null(d->rho_mg_mm3));
    json_object_set_new(o, "d_grain_mm_us2_mg", hc__json_real_or_null(d->d_grain));
    json_object_set_new(o, "rho_d_us2_mm2", hc__json_real_or_null(d->rho_d));
    json_object_set_new(o, "d_w_left_mm_us2_mg", hc__json_real_or_null(d->d_w_left));
    json_object_set_new(o, "d_w_right_mm_us2_mg", hc__json_real_or_null(d->d_w_right));
    json_object_set_new(o, "rho_d_w_left_us2_mm2",
                        hc__json_real_or_null(d->rho_d_w_left));
    json_object_set_new(o, "rho_d_w_right_us2_mm2",
                        hc__json_real_or_null(d->rho_d_w_right));
    json_object_set_new(o, "homogeneous", json_boolean(d->homogeneous));
    return o;
}

/* A point's derived quantities as stored in format 2: an array in the
 * order of hc_sweep_derived (n, rho, D, rho D, D_w left and right, rho D_w
 * left and right, homogeneous), NAN as null.  Half the size of the API's
 * named object, 10 000 times over. */
static json_t *derived_to_stored(const hc_sweep_derived *d)
{
    return json_pack("[i,o,o,o,o,o,o,o,b]", d->n,
                     hc__json_real_or_null(d->rho_mg_mm3),
                     hc__json_real_or_null(d->d_grain),
                     hc__json_real_or_null(d->rho_d),
                     hc__json_real_or_null(d->d_w_left),
                     hc__json_real_or_null(d->d_w_right),
                     hc__json_real_or_null(d->rho_d_w_left),
                     hc__json_real_or_null(d->rho_d_w_right),
                     (int)d->homogeneous);
}

/* The stored form; see sweep.h.  Format 2 keeps no run specs: every run's
 * job row carries its own spec already, and for 10 000 runs the copies
 * were 17 MB of text printed, written to the WAL and parsed back on every
 * GET.  A point keeps its axis values and derived quantities (a few
 * hundred bytes); a run is implied by its index (point r / replicas). */
json_t *hc_sweep_expansion_to_json(const hc_sweep_expansion *ex)
{
    json_t *root = json_object(), *axes = json_array(), *points = json_array();
    if (!root || !axes || !points)
        goto fail;
    json_object_set_new(root, "format", json_integer(2));
    json_object_set_new(root, "name", json_string(ex->name));
    json_object_set_new(root, "replicas", json_integer(ex->replicas));
    if (ex->ensemble_replicas > 1)
        json_object_set_new(root, "ensemble_replicas",
                            json_integer(ex->ensemble_replicas));
    for (size_t a = 0; a < ex->n_axes; a++)
        json_array_append_new(axes, json_string(ex->axis_labels[a]));
    for (size_t p = 0; p < ex->n_points; p++)
        json_array_append_new(
            points, json_pack("{s:O, s:o}", "values", ex->points[p].values,
                              "derived",
                              derived_to_stored(&ex->points[p].derived)));
    if (json_array_size(points) != ex->n_points)
        goto fail;
    /* set_new takes each member over, released when it fails. */
    int bad = json_object_set_new(root, "axes", axes);
    bad |= json_object_set_new(root, "points", points);
    if (bad) {
        json_decref(root);
        return NULL;
    }
    return root;
fail:
    json_decref(root);
    json_decref(axes);
    json_decref(points);
    return NULL;
}

/* A stored derived number: a real or integer, null for NAN. */
static bool derived_number(const json_t *a, size_t i, double *out)
{
    const json_t *v = json_array_get(a, i);
    if (json_is_null(v)) {
        *out = NAN;
        return true;
    }
    if (!json_is_number(v))
        return false;
    *out = json_number_value(v);
    return true;
}

/* The derived quantities of a format-2 point, as derived_to_stored wrote
 * them. */
static bool derived_from_stored(const json_t *a, hc_sweep_derived *d)
{
    memset(d, 0, sizeof *d);
    const json_t *n = json_array_get(a, 0);
    const json_t *h = json_array_get(a, 8);
    if (!json_is_array(a) || json_array_size(a) != 9 || !json_is_integer(n) ||
        !json_is_boolean(h) || json_integer_value(n) < 1 ||
        json_integer_value(n) > HC_MAX_GRAINS)
        return false;
    d->n = (int)json_integer_value(n);
    d->homogeneous = json_is_true(h);
    return derived_number(a, 1, &d->rho_mg_mm3) &&
           derived_number(a, 2, &d->d_grain) &&
           derived_number(a, 3, &d->rho_d) &&
           derived_number(a, 4, &d->d_w_left) &&
           derived_number(a, 5, &d->d_w_right) &&
           derived_number(a, 6, &d->rho_d_w_left) &&
           derived_number(a, 7, &d->rho_d_w_right);
}

/* Reads the stored form back.  Format 2 (no "runs"): the derived
 * quantities as stored with the points, the runs implied.  Sweeps stored
 * before it keep every run's spec in "runs"; their derived quantities are
 * recomputed from each point's replica-0 spec, as they always were. */
int hc_sweep_expansion_from_json(const json_t *root, hc_sweep_expansion **out,
                                 hc_error *err)
{
    *out = NULL;
    const json_t *axes = json_object_get(root, "axes");
    const json_t *points = json_object_get(root, "points");
    const json_t *runs = json_object_get(root, "runs");
    const json_t *rep = json_object_get(root, "replicas");
    const json_t *format = json_object_get(root, "format");
    /* Format 2 has "format": 2 and no runs; the first format has runs and
     * no "format". */
    bool v2 = json_is_integer(format) && json_integer_value(format) == 2 &&
              !runs;
    if (!json_is_object(root) || !json_is_array(axes) ||
        !json_is_array(points) || (!v2 && (format || !json_is_array(runs))) ||
        !json_is_integer(rep) || json_integer_value(rep) < 1 ||
        json_integer_value(rep) > HC_SWEEP_MAX_RUNS ||
        json_array_size(axes) > HC_SWEEP_MAX_AXES ||
        json_array_size(points) > HC_SWEEP_MAX_RUNS ||
        (!v2 && json_array_size(runs) !=
                    json_array_size(points) * (size_t)json_integer_value(rep)))
        return hc_error_set(err, HC_EINVAL, "", "not a stored sweep expansion");
    hc_sweep_expansion *ex = calloc(1, sizeof *ex);
    if (!ex)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    int rc = HC_OK;
    const char *name = json_string_value(json_object_get(root, "name"));
    snprintf(ex->name, sizeof ex->name, "%s", name ? name : "sweep");
    ex->replicas = (int)json_integer_value(rep);
    /* Sweeps stored before replicas became ensembles have K runs per
     * point and no "ensemble_replicas". */
    const json_t *er = json_object_get(root, "ensemble_replicas");
    ex->ensemble_replicas = json_is_integer(er) ? (int)json_integer_value(er)
                                                : 1;
    ex->n_axes = json_array_size(axes);
    for (size_t a = 0; a < ex->n_axes; a++) {
        const char *l = json_string_value(json_array_get(axes, a));
        ex->axis_labels[a] = strdup(l ? l : "?");
        if (!ex->axis_labels[a])
            goto nomem;
    }
    ex->n_points = json_array_size(points);
    ex->n_runs = v2 ? ex->n_points * (size_t)ex->replicas
                    : json_array_size(runs);
    ex->points = calloc(ex->n_points ? ex->n_points : 1, sizeof *ex->points);
    ex->runs = calloc(ex->n_runs ? ex->n_runs : 1, sizeof *ex->runs);
    if (!ex->points || !ex->runs)
        goto nomem;
    if (v2) {
        for (size_t r = 0; r < ex->n_runs; r++) {
            ex->runs[r].point = r / (size_t)ex->replicas;
            ex->runs[r].replica = (int)(r % (size_t)ex->replicas);
        }
        for (size_t p = 0; p < ex->n_points; p++) {
            const json_t *jp = json_array_get(points, p);
            json_t *v = json_object_get(jp, "values");
            ex->points[p].values = json_is_array(v) ? json_incref(v)
                                                    : json_array();
            if (!derived_from_stored(json_object_get(jp, "derived"),
                                   &ex->points[p].derived)) {
                rc = hc_error_set(err, HC_EINVAL, "",
                                  "stored point %zu: no derived quantities",
                                  p);
                goto fail;
            }
        }
        *out = ex;
        return HC_OK;
    }
    for (size_t r = 0; r < ex->n_runs; r++) {
        const json_t *jr = json_array_get(runs, r);
        json_t *spec = json_object_get(jr, "spec");
        if (!json_is_object(spec)) {
            rc = hc_error_set(err, HC_EINVAL, "", "stored run %zu has no spec", r);
            goto fail;
        }
        ex->runs[r].point = r / (size_t)ex->replicas;
        ex->runs[r].replica = (int)(r % (size_t)ex->replicas);
        ex->runs[r].spec = json_incref(spec);
    }
    for (size_t p = 0; p < ex->n_points; p++) {
        json_t *v = json_object_get(json_array_get(points, p), "values");
        ex->points[p].values = json_is_array(v) ? json_incref(v) : json_array();
        hc_error derr;
        if (hc_sweep_derive(ex->runs[p * (size_t)ex->replicas].spec,
                            &ex->points[p].derived, &derr) != HC_OK) {
            rc = hc_error_set(err, HC_EINVAL, "", "stored point %zu: %s", p,
                              derr.message);
            goto fail;
        }
    }
    *out = ex;
    return HC_OK;
nomem:
    rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
fail:
    hc_sweep_expansion_free(ex);
    return rc;
}
