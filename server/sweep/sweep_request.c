/* hertzchain — parsing and checking a sweep request.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Every error names the JSON pointer of the field at fault and the message
 * starts with it, as the spec parser's do.  Fields the request does not
 * know are allowed (the "extra fields welcome": a client may keep
 * its own notes in a request).
 */
#include "sweep/sweep.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Fills err with field and a message that starts with the field. */
#define FAIL(field, ...)                                                      \
    do {                                                                      \
        char m_[HC_ERROR_MESSAGE_MAX];                                        \
        snprintf(m_, sizeof m_, __VA_ARGS__);                                 \
        rc = hc_error_set(err, HC_EINVAL, (field), "%s: %s", (field), m_);    \
        goto fail;                                                            \
    } while (0)

/* Frees a request and everything it owns; accepts NULL. */
void hc_sweep_request_free(hc_sweep_request *req)
{
    if (!req)
        return;
    for (size_t a = 0; a < req->n_axes; a++) {
        for (size_t i = 0; i < req->axes[a].n_paths; i++)
            free(req->axes[a].paths[i]);
        json_decref(req->axes[a].values);
    }
    json_decref(req->base);
    json_decref(req->specs);
    free(req);
}

/* Number of points: the product of the axes' lengths, or the list's. */
size_t hc_sweep_point_count(const hc_sweep_request *req)
{
    if (req->specs)
        return json_array_size(req->specs);
    size_t n = 1;
    for (size_t a = 0; a < req->n_axes; a++)
        n *= json_array_size(req->axes[a].values);
    return n;
}

/* Parses one axis object at /axes/a into ax (which owns what it gets). */
static int parse_axis(const json_t *jax, size_t a, hc_sweep_request *req,
                      hc_error *err)
{
    int rc = HC_OK;
    char field[HC_ERROR_FIELD_MAX];
    hc_sweep_axis *ax = &req->axes[a];
    if (!json_is_object(jax)) {
        snprintf(field, sizeof field, "/axes/%zu", a);
        FAIL(field, "must be an object {\"paths\": [...], \"values\": [...]}");
    }
    const json_t *paths = json_object_get(jax, "paths");
    snprintf(field, sizeof field, "/axes/%zu/paths", a);
    if (!paths)
        FAIL(field, "is required");
    if (!json_is_array(paths) || json_array_size(paths) == 0)
        FAIL(field, "must be a non-empty array of spec paths");
    if (json_array_size(paths) > HC_SWEEP_MAX_PATHS)
        FAIL(field, "%zu paths; at most %d move together",
             json_array_size(paths), HC_SWEEP_MAX_PATHS);
    for (size_t i = 0; i < json_array_size(paths); i++) {
        const json_t *jp = json_array_get(paths, i);
        snprintf(field, sizeof field, "/axes/%zu/paths/%zu", a, i);
        if (!json_is_string(jp))
            FAIL(field, "must be a string such as \"chain.n\"");
        const char *p = json_string_value(jp);
        hc_error perr;
        if (hc_sweep_check_path(p, &perr) != HC_OK)
            FAIL(field, "%s", perr.message);
        /* One path in two places would make the point depend on the order
         * in which the axes are applied. */
        for (size_t b = 0; b <= a; b++)
            for (size_t j = 0; j < req->axes[b].n_paths; j++) {
                const char *q = req->axes[b].paths[j];
                size_t lq = strlen(q), lp = strlen(p);
                bool clash = strcmp(p, q) == 0 ||
                             (lq < lp && strncmp(p, q, lq) == 0 && p[lq] == '.') ||
                             (lp < lq && strncmp(p, q, lp) == 0 && q[lp] == '.');
                if (clash)
                    FAIL(field, "%s overlaps %s of /axes/%zu", p, q, b);
            }
        ax->paths[i] = strdup(p);
        if (!ax->paths[i]) {
            rc = hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
            goto fail;
        }
        ax->n_paths = i + 1;
    }

    json_t *values = json_object_get(jax, "values");
    snprintf(field, sizeof field, "/axes/%zu/values", a);
    if (!values)
        FAIL(field, "is required");
    if (!json_is_array(values) || json_array_size(values) == 0)
        FAIL(field, "must be a non-empty array");
    if (json_array_size(values) > HC_SWEEP_MAX_RUNS)
        FAIL(field, "%zu values; a sweep has at most %d runs",
             json_array_size(values), HC_SWEEP_MAX_RUNS);
    for (size_t i = 0; i < json_array_size(values); i++)
        for (size_t j = 0; j < ax->n_paths; j++) {
            hc_error verr;
            if (hc_sweep_check_value(ax->paths[j], json_array_get(values, i),
                                     &verr) != HC_OK) {
                snprintf(field, sizeof field, "/axes/%zu/values/%zu", a, i);
                FAIL(field, "%s", verr.message);
            }
        }
    ax->values = json_incref(values);
    return HC_OK;
fail:
    return rc;
}

/* Parses a sweep request; see sweep.h. */
int hc_sweep_request_from_json(const json_t *root, hc_sweep_request **out,
                               hc_error *err)
{
    int rc = HC_OK;
    *out = NULL;
    hc_error_clear(err);
    hc_sweep_request *req = calloc(1, sizeof *req);
    if (!req)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    req->replicas = 1;
    req->replica_perturbation = HC_SWEEP_DEFAULT_PERTURBATION;

    if (!json_is_object(root))
        FAIL("/", "a sweep request must be a JSON object");

    const json_t *name = json_object_get(root, "name");
    if (!name)
        snprintf(req->name, sizeof req->name, "sweep");
    else if (!json_is_string(name) || json_string_length(name) == 0)
        FAIL("/name", "must be a non-empty string");
    else if (json_string_length(name) >= HC_SWEEP_NAME_MAX)
        FAIL("/name", "is %zu bytes; at most %d", json_string_length(name),
             HC_SWEEP_NAME_MAX - 1);
    else
        snprintf(req->name, sizeof req->name, "%s", json_string_value(name));

    json_t *base = json_object_get(root, "base");
    json_t *specs = json_object_get(root, "specs");
    const json_t *axes = json_object_get(root, "axes");
    if (base && specs)
        FAIL("/specs", "give either base (with axes) or specs, not both");
    if (!base && !specs)
        FAIL("/base", "is required (or an explicit list in specs)");
    if (specs && axes)
        FAIL("/axes", "axes apply to base; an explicit specs list has none");

    if (base) {
        if (!json_is_object(base))
            FAIL("/base", "must be a v1 job spec object");
        req->base = json_incref(base);
        if (axes) {
            if (!json_is_array(axes))
                FAIL("/axes", "must be an array of {\"paths\", \"values\"}");
            if (json_array_size(axes) > HC_SWEEP_MAX_AXES)
                FAIL("/axes", "%zu axes; at most %d", json_array_size(axes),
                     HC_SWEEP_MAX_AXES);
            for (size_t a = 0; a < json_array_size(axes); a++) {
                req->n_axes = a + 1;
                rc = parse_axis(json_array_get(axes, a), a, req, err);
                if (rc != HC_OK)
                    goto fail;
            }
        }
    } else {
        if (!json_is_array(specs) || json_array_size(specs) == 0)
            FAIL("/specs", "must be a non-empty array of v1 job specs");
        for (size_t i = 0; i < json_array_size(specs); i++)
            if (!json_is_object(json_array_get(specs, i))) {
                char field[HC_ERROR_FIELD_MAX];
                snprintf(field, sizeof field, "/specs/%zu", i);
                FAIL(field, "must be a v1 job spec object");
            }
        req->specs = json_incref(specs);
    }

    const json_t *rep = json_object_get(root, "replicas");
    if (rep) {
        if (!json_is_integer(rep) || json_integer_value(rep) < 1 ||
            json_integer_value(rep) > HC_SWEEP_MAX_REPLICAS)
            FAIL("/replicas", "must be an integer from 1 to %d",
                 HC_SWEEP_MAX_REPLICAS);
        req->replicas = (int)json_integer_value(rep);
    }
    const json_t *eps = json_object_get(root, "replica_perturbation");
    if (eps) {
        double e = json_number_value(eps);
        if (!json_is_number(eps) || !isfinite(e) || e < 0.0 ||
            e > HC_SWEEP_MAX_PERTURBATION)
            FAIL("/replica_perturbation",
                 "must be a number from 0 to %g (replica k scales the kicks "
                 "by 1 + k*eps)", HC_SWEEP_MAX_PERTURBATION);
        req->replica_perturbation = e;
    }
    const json_t *mode = json_object_get(root, "replica_mode");
    if (mode) {
        const char *m = json_string_value(mode);
        if (m && strcmp(m, "nudge") == 0)
            req->replica_mode = HC_REPLICA_NUDGE;
        else if (m && strcmp(m, "scale") == 0)
            req->replica_mode = HC_REPLICA_SCALE;
        else
            FAIL("/replica_mode", "must be \"nudge\" (the middle grain gets "
                 "k*eps*v_ref) or \"scale\" (every kick times 1 + k*eps)");
    }
    if (req->replicas > 1 && req->replica_perturbation == 0.0)
        FAIL("/replica_perturbation",
             "must be > 0 when replicas > 1, or every replica is the same run");

    /* The limit on the number of runs, checked without overflow. */
    size_t runs = (size_t)req->replicas;
    if (req->specs)
        runs *= json_array_size(req->specs);
    else
        for (size_t a = 0; a < req->n_axes; a++) {
            size_t k = json_array_size(req->axes[a].values);
            if (runs > HC_SWEEP_MAX_RUNS / k) {
                runs = HC_SWEEP_MAX_RUNS + 1;
                break;
            }
            runs *= k;
        }
    if (runs > HC_SWEEP_MAX_RUNS)
        FAIL(req->specs ? "/specs" : "/axes",
             "the sweep would have more than %d runs (points x replicas); "
             "the limit is %d", HC_SWEEP_MAX_RUNS, HC_SWEEP_MAX_RUNS);

    *out = req;
    return HC_OK;
fail:
    hc_sweep_request_free(req);
    return rc;
}
